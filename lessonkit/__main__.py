"""``python -m lessonkit check ...``: the same command line as the ``lessonkit`` console script."""
import sys

from lessonkit.check.cli import main

sys.exit(main())
