"""pytest imports test files by basename (rootdir-relative, no packages): two files with one basename in
different folders break collection of the whole suite. Keep basenames unique."""
from collections import Counter
from pathlib import Path


def test_test_module_basenames_are_unique():
    here = Path(__file__).parent
    names = Counter(p.name for p in here.rglob("*.py") if p.name != "conftest.py" and "fixtures" not in p.parts)
    dupes = sorted(n for n, c in names.items() if c > 1)
    assert not dupes, f"duplicate test module basenames: {dupes}"


def test_ci_has_the_system_tools_the_suite_needs():
    """Browser and sandbox tests skip where their tool is missing (a developer's laptop); in CI a
    missing tool would turn them into silent skips, so CI requires the tools .ci/run installs."""
    import os
    import shutil

    import pytest

    if os.environ.get("CI", "").lower() not in ("1", "true", "yes"):
        pytest.skip("only enforced in CI (CI=true)")
    missing = [t for t in ("chromium", "bwrap", "node", "npm") if shutil.which(t) is None]
    assert not missing, f".ci/run should have installed: {missing}"
