"""Build the course website: ``python book/build.py`` (what ``make book`` runs).

Steps, each cheap when already done:

1. MathJax 3 from the npm registry (``npm ci`` against ``book/package-lock.json``) into
   ``book/node_modules``; its ``es5/`` tree is staged into ``book/_build/site_extra/mathjax`` and
   shipped with the site through ``html_extra_path``. No CDN is ever referenced. The same ``npm ci``
   installs axe-core, which only the accessibility test (tests/book/test_accessibility.py) injects
   into the built pages; it is not shipped.
2. Check that the ``python3`` kernel the notebooks ask for runs *this* interpreter (the virtualenv's),
   installing a kernelspec into ``sys.prefix`` when it does not.
3. ``jupyter-book build book -W --keep-going``: warnings are errors, a failing cell fails the build
   (``raise_on_error`` in ``_config.yml``), execution is cached in ``book/_build/.jupyter_cache``.
   The kernels run with ``LESSONKIT_BOOK_BUILD=1``: only then does ``lessonkit.book`` glue the values
   the prose shows (in JupyterLab the same chapters evaluate them live and glue nothing).
   The cache is keyed on the cells' code only, so when ``lessonkit`` itself changes (its Python, or
   the widgets' JS/CSS) the cache is cleared and every page re-read: the numbers and widgets on the
   site always come from the library as it is now.

Options: ``--cold`` deletes ``book/_build`` first (a from-scratch build); ``--quiet`` hides Sphinx's
progress output unless the build fails. Exit status is non-zero when anything fails.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

BOOK = Path(__file__).resolve().parent
BUILD = BOOK / "_build"
HTML = BUILD / "html"
EXTRA = BUILD / "site_extra"
MATHJAX_SRC = BOOK / "node_modules" / "mathjax"
# The combined components we do not load; everything else in es5/ (tex-chtml.js, the input/output
# extensions it may autoload, fonts, a11y, ui) is shipped so no request can 404.
_MATHJAX_SKIP = {
    "tex-svg.js", "tex-svg-full.js", "tex-mml-svg.js", "tex-mml-chtml.js", "tex-chtml-full.js",
    "tex-chtml-full-speech.js", "tex-svg-full-speech.js", "mml-svg.js", "mml-chtml.js",
    "node-main.js", "startup.js",
}


def _log(msg: str) -> None:
    print(f"[book] {msg}", flush=True)


def _locked_mathjax_version() -> str:
    lock = json.loads((BOOK / "package-lock.json").read_text())
    return lock["packages"]["node_modules/mathjax"]["version"]


def _stale_npm_packages() -> list[str]:
    """The locked npm packages (MathJax; axe-core, which only the accessibility test uses) that are
    missing from ``book/node_modules`` or installed at another version."""
    lock = json.loads((BOOK / "package-lock.json").read_text())
    stale = []
    for key, meta in lock["packages"].items():
        if not key.startswith("node_modules/"):
            continue
        have_file = BOOK / key / "package.json"
        have = json.loads(have_file.read_text()).get("version") if have_file.exists() else None
        if have != meta.get("version"):
            stale.append(f"{key[len('node_modules/'):]} {meta.get('version')}")
    return stale


def ensure_mathjax() -> str:
    """Install the locked npm packages with ``npm ci`` when any is missing or not the locked version;
    return MathJax's version."""
    want = _locked_mathjax_version()
    stale = _stale_npm_packages()
    if stale:
        npm = shutil.which("npm")
        if npm is None:
            sys.exit("[book] npm is needed to fetch MathJax (Debian: apt-get install npm)")
        _log(f"npm ci ({', '.join(stale)})")
        subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"], cwd=BOOK, check=True)
    return want


def stage_mathjax(version: str) -> None:
    dest = EXTRA / "mathjax"
    stamp = dest / ".version"
    if stamp.exists() and stamp.read_text() == version:
        return
    if dest.exists():
        shutil.rmtree(dest)
    src = MATHJAX_SRC / "es5"
    shutil.copytree(src, dest, ignore=lambda d, names: [n for n in names
                                                        if Path(d) == src and n in _MATHJAX_SKIP])
    stamp.write_text(version)
    _log(f"staged mathjax {version} -> {dest.relative_to(BOOK)}")


def ensure_kernel() -> None:
    """The notebooks' kernelspec ``python3`` must start this interpreter (the venv's python)."""
    from jupyter_client.kernelspec import KernelSpecManager

    spec = KernelSpecManager().get_kernel_spec("python3")
    exe = spec.argv[0]
    # jupyter_client substitutes sys.executable for a bare "python"/"python3" argv[0].
    ok = exe in {"python", "python3", f"python{sys.version_info[0]}.{sys.version_info[1]}"} or \
        Path(exe).resolve() == Path(sys.executable).resolve()
    inside = Path(spec.resource_dir).resolve().is_relative_to(Path(sys.prefix).resolve())
    if not (ok and inside):
        _log(f"kernelspec python3 at {spec.resource_dir} does not run {sys.executable}; installing one")
        subprocess.run([sys.executable, "-m", "ipykernel", "install", "--sys-prefix", "--name", "python3"],
                       check=True)


LESSONKIT = BOOK.parent / "lessonkit"
STAMP = BUILD / ".lessonkit-digest"


def lessonkit_digest() -> str:
    """Digest of every lessonkit source file the pages execute or embed (py, js, mjs, css)."""
    h = hashlib.sha256()
    for path in sorted(LESSONKIT.rglob("*")):
        if path.is_file() and path.suffix in {".py", ".js", ".mjs", ".css"} and "__pycache__" not in path.parts:
            h.update(path.relative_to(LESSONKIT).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def invalidate_if_library_changed(digest: str) -> bool:
    """Clear the execution cache when lessonkit changed since the last build; True if it did."""
    old = STAMP.read_text() if STAMP.exists() else None
    if old == digest:
        return False
    cache = BUILD / ".jupyter_cache"
    if cache.exists():
        _log("lessonkit changed since the last build: re-executing every page")
        shutil.rmtree(cache)
    return True


def cached_pages() -> int:
    """How many executed pages the execution cache holds (0 when it is missing or was emptied)."""
    if not (BUILD / ".jupyter_cache" / "global.db").is_file():
        return 0
    from jupyter_cache import get_cache

    return len(get_cache(str(BUILD / ".jupyter_cache")).list_cache_records())


def cache_lost() -> bool:
    """Sphinx has built the pages before (its environment is there) but the execution cache holds none."""
    return (BUILD / ".doctrees").is_dir() and not cached_pages()


def build(quiet: bool = False, everything: bool = False) -> int:
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    env["PYDEVD_DISABLE_FILE_VALIDATION"] = "1"  # keep the debugger's frozen-modules note off stderr
    env["LESSONKIT_BOOK_BUILD"] = "1"   # lessonkit.book glues only in a book build (also set by _ext)
    cmd = [str(Path(bindir) / "jupyter-book"), "build", str(BOOK), "-W", "--keep-going",
           "--builder", "html"]
    if everything:
        cmd.append("--all")
    if quiet:
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if proc.returncode:
            sys.stdout.write(proc.stdout)
            sys.stderr.write(proc.stderr)
        return proc.returncode
    return subprocess.run(cmd, env=env).returncode


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cold", action="store_true", help="delete book/_build first")
    ap.add_argument("--quiet", action="store_true", help="only print Sphinx output on failure")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    if a.cold and BUILD.exists():
        shutil.rmtree(BUILD)
    version = ensure_mathjax()
    stage_mathjax(version)
    ensure_kernel()
    digest = lessonkit_digest()           # taken before the build: a later edit triggers a rebuild
    changed = invalidate_if_library_changed(digest)
    # Sphinx re-executes only the pages it sees changed: with the execution cache deleted or emptied, an
    # unchanged page would keep its old HTML and have no cached outputs (the book tests read them).
    lost = not changed and cache_lost()   # a changed lessonkit has just emptied the cache on purpose
    if lost:
        _log("the execution cache is missing: re-executing every page")
    rc = build(quiet=a.quiet, everything=changed or lost)
    dt = time.perf_counter() - t0
    if rc:
        _log(f"FAILED after {dt:.1f} s (exit {rc})")
        return rc
    if not (HTML / "mathjax" / "tex-chtml.js").exists():
        _log("FAILED: mathjax was not copied into the site")
        return 1
    STAMP.write_text(digest)
    _log(f"built {HTML.relative_to(BOOK.parent)} in {dt:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
