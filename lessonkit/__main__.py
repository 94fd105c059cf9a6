"""The ``lessonkit`` command (console script and ``python -m lessonkit``): a small dispatcher.

``lessonkit --version`` prints :data:`lessonkit.__version__` (the one place the version is written;
``pyproject.toml`` reads it from there); ``lessonkit check ...`` hands the rest of the command line
to :func:`lessonkit.check.cli.main`. Nothing heavy is imported before a subcommand is chosen.
"""
from __future__ import annotations

import sys

#: subcommand -> (module, one-line help); each module has ``main(argv) -> exit status``
COMMANDS = {
    "check": ("lessonkit.check.cli",
              "consistency (NEES/NIS) and accuracy (ATE/RPE) of an estimator's logs; a CI gate (exit 0/1/2/3)"),
}

USAGE = "usage: lessonkit [-h] [--version] {" + ",".join(COMMANDS) + "} ..."


def _help():
    lines = [USAGE, "", "Tools of the course Evaluating State Estimators.", "", "commands:"]
    lines += [f"  {name:<8} {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", "options:", "  -h, --help  show this help message and exit",
              "  --version   print the version and exit", "",
              "`lessonkit COMMAND --help` describes a command."]
    return "\n".join(lines)


def main(argv=None):
    """Entry point; returns the exit status (2 for bad usage, as argparse does)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print(USAGE + "\nlessonkit: error: a command is required (" + ", ".join(COMMANDS) + ")", file=sys.stderr)
        return 2
    first = argv[0]
    if first in ("-h", "--help"):
        print(_help())
        return 0
    if first == "--version":
        from lessonkit import __version__

        print(f"lessonkit {__version__}")
        return 0
    if first not in COMMANDS:
        print(USAGE + f"\nlessonkit: error: unknown command {first!r} (choose from " + ", ".join(COMMANDS) + ")",
              file=sys.stderr)
        return 2
    import importlib

    return importlib.import_module(COMMANDS[first][0]).main(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
