"""pytest imports test files by basename (rootdir-relative, no packages): two files with one basename in
different folders break collection of the whole suite. Keep basenames unique."""
from collections import Counter
from pathlib import Path


def test_test_module_basenames_are_unique():
    here = Path(__file__).parent
    names = Counter(p.name for p in here.rglob("*.py") if p.name != "conftest.py" and "fixtures" not in p.parts)
    dupes = sorted(n for n, c in names.items() if c > 1)
    assert not dupes, f"duplicate test module basenames: {dupes}"
