"""gears"""
