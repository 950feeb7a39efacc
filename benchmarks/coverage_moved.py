"""Line coverage of code that moved, before and after a restructuring (issue 19's target).

A restructuring moves a concept from one set of files to another; "coverage not lower" is asked
of the concept, so the script sums the statements and covered lines of each group of files on
both sides. Make the two coverage files with the whole suite on each commit, each in its own
clone and virtual environment (an editable install points at one tree):

    pip install pytest-cov
    CI=true python -m pytest -q --cov=lifepredict --cov=fem --cov=surrogate --cov-report=
    python -m coverage json -o before.json        # (the same on the later commit: after.json)
    python benchmarks/coverage_moved.py before.json after.json

The groups are the moves of issue 19 (commits 87c1ba3 .. 8aef251); a later move adds its own.
"""
import json
import sys

GROUPS = {
    "gear geometry": (["lifepredict/gears/geometry.py", "fem/gear_mesh.py"],
                      ["lifepredict/physics/gear_geometry.py", "lifepredict/gears/geometry.py", "fem/gear_mesh.py"]),
    "FE contact split": (["fem/contact.py", "fem/ordering.py"],
                         ["fem/contact.py", "fem/ordering.py", "fem/factor.py", "fem/compliance.py",
                          "fem/condensation_cache.py"]),
    "tooth contact split": (["fem/tooth_contact.py"], ["fem/tooth_contact.py", "fem/tooth_pair.py"]),
    "gear surrogate": ([f"lifepredict/gears/surrogate_{m}.py" for m in ("model", "doe", "life", "build")],
                       [f"lifepredict/gears/surrogate_{m}.py" for m in ("model", "doe", "life", "build")]
                       + ["surrogate/gear_model.py", "surrogate/gear_doe.py", "surrogate/gear_build.py",
                          "surrogate/loaded.py"]),
    "readers split": (["lifepredict/calibration/readers.py"],
                      ["lifepredict/calibration/readers.py", "lifepredict/calibration/wear_test.py",
                       "lifepredict/calibration/table_text.py"]),
    "FE memory model": (["lifepredict/cli/common.py"], ["lifepredict/cli/common.py", "fem/memory.py"]),
    "kD life scaling": (["lifepredict/gears/life.py"], ["lifepredict/gears/life.py", "lifepredict/physics/kd_band.py"]),
}


def group_coverage(files: dict, paths: list[str]) -> tuple[int, int]:
    """(statements, covered lines) summed over the files of a group that exist on this side."""
    present = [files[p]["summary"] for p in paths if p in files]
    return sum(s["num_statements"] for s in present), sum(s["covered_lines"] for s in present)


def main(before_json: str, after_json: str) -> None:
    before = json.load(open(before_json))["files"]
    after = json.load(open(after_json))["files"]
    print("| moved code | before: statements | covered | after: statements | covered |")
    print("|---|---|---|---|---|")
    for name, (old, new) in GROUPS.items():
        (s0, c0), (s1, c1) = group_coverage(before, old), group_coverage(after, new)
        print(f"| {name} | {s0} | {100 * c0 / max(s0, 1):.1f} % | {s1} | {100 * c1 / max(s1, 1):.1f} % |")
    (s0, c0), (s1, c1) = group_coverage(before, list(before)), group_coverage(after, list(after))
    print(f"| whole package | {s0} | {100 * c0 / s0:.1f} % | {s1} | {100 * c1 / s1:.1f} % |")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python benchmarks/coverage_moved.py BEFORE.json AFTER.json")
    main(sys.argv[1], sys.argv[2])
