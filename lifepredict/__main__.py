import sys

from lifepredict.cli import main

sys.exit(main())
