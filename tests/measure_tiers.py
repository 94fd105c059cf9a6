"""Regenerate tests/slow_tests.txt: the unit-tier tests too slow for ``make test-fast``.

Reads a pytest log made with ``--durations=0`` (``make measure-tiers`` runs the unit tier that way)
and writes every test whose setup + call + teardown took longer than the threshold. The listed tests
are marked ``slow`` by tests/conftest.py: they still run in ``make test`` (the whole suite), only the
inner loop skips them.

    python tests/measure_tiers.py LOG [--threshold 0.3]
"""
from __future__ import annotations

import argparse
import collections
import re
from pathlib import Path

OUT = Path(__file__).with_name("slow_tests.txt")
LINE = re.compile(r"^([\d.]+)s (?:call|setup|teardown)\s+(\S+)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", type=Path)
    ap.add_argument("--threshold", type=float, default=0.3, help="seconds (default 0.3)")
    args = ap.parse_args(argv)
    spent = collections.Counter()
    for line in args.log.read_text().splitlines():
        m = LINE.match(line)
        if m:
            spent[m.group(2)] += float(m.group(1))
    if not spent:
        raise SystemExit(f"{args.log}: no --durations=0 lines found")
    slow = sorted(k for k, v in spent.items() if v > args.threshold)
    head = (f"# unit-tier tests over {args.threshold} s (setup + call + teardown), measured with\n"
            f"# `make measure-tiers` (python tests/measure_tiers.py): {len(slow)} of the {len(spent)} tests pytest\n"
            f"# timed (it hides those under 5 ms),"
            f" {sum(spent[k] for k in slow):.0f} s of {sum(spent.values()):.0f} s. tests/conftest.py marks them slow.\n")
    OUT.write_text(head + "".join(f"{k}\n" for k in slow))
    print(f"{OUT}: {len(slow)} tests ({sum(spent[k] for k in slow):.0f} s of {sum(spent.values()):.0f} s)")


if __name__ == "__main__":
    main()
