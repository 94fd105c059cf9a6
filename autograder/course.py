"""The course manifest, ``course.toml`` at the repository's top: per chapter its page, its assignment,
its widgets, its glue prefix and its lessonkit modules (the file's header says what each key means).

Read with the standard library only (``tomllib``), so the book's Sphinx extension, the tests and the
grader's ``new`` command all read the same file the same way::

    python -m autograder.course toc      # rewrite book/_toc.yml from the manifest
    python -m autograder.course check    # exit 1 when book/_toc.yml disagrees with it
"""
from __future__ import annotations

import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "course.toml"
_ASSIGNMENT = re.compile(r"^ch(\d\d)-[a-z0-9]+(?:-[a-z0-9]+)*$")


@dataclass(frozen=True)
class Chapter:
    number: int
    page: str            # book/<page>.md ("" = no page yet, e.g. a chapter scaffolded by ``new``)
    caption: str
    assignments: tuple   # the first is the one the page's exercise box links
    widgets: tuple
    glue: str
    modules: tuple

    @property
    def assignment(self) -> str:
        """The chapter's own assignment (its exercise box links it), "" when it has none."""
        return self.assignments[0] if self.assignments else ""

    @property
    def tag(self) -> str:
        """``chNN``: the chapter's id in assignment names and in the chapter's exercise box."""
        return f"ch{self.number:02d}"


@dataclass(frozen=True)
class Page:
    page: str
    caption: str
    modules: tuple = ()


@dataclass(frozen=True)
class Course:
    chapters: tuple
    pages: tuple

    def chapter(self, number: int) -> Chapter:
        for c in self.chapters:
            if c.number == number:
                return c
        raise ValueError(f"chapter: the manifest has no chapter {number}")

    def assignments(self) -> list:
        """Assignment names, in chapter order."""
        return [a for c in self.chapters for a in c.assignments]

    def assignment_chapter(self, assignment: str) -> Chapter:
        for c in self.chapters:
            if assignment in c.assignments:
                return c
        raise ValueError(f"assignment: the manifest has no assignment {assignment!r}")

    def widget_order(self) -> list:
        """Widget names in the order the chapters first show them."""
        out = []
        for c in self.chapters:
            out += [w for w in c.widgets if w not in out]
        return out

    def api_modules(self) -> list:
        """The modules the API page documents: the chapters' in chapter order, then the api page's own."""
        out = []
        for mods in [c.modules for c in self.chapters] + [p.modules for p in self.pages if p.page == "api"]:
            out += [m for m in mods if m not in out]
        return out

    def toc_yaml(self) -> str:
        """book/_toc.yml: one part per caption (in first-appearance order), the chapters then the pages."""
        entries = [(c.caption, c.page) for c in self.chapters if c.page] + [(p.caption, p.page) for p in self.pages]
        captions = []
        for cap, _ in entries:
            if cap not in captions:
                captions.append(cap)
        lines = ["# Table of contents: generated from course.toml (python -m autograder.course toc); do not edit.",
                 "format: jb-book", "root: index", "parts:"]
        for cap in captions:
            lines += [f"  - caption: {cap}", "    chapters:"]
            lines += [f"      - file: {page}" for c, page in entries if c == cap]
        return "\n".join(lines) + "\n"


def _strings(entry, key, where):
    value = entry.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ValueError(f"{where}: {key} must be a list of names, got {value!r}")
    return tuple(value)


def load(path=None) -> Course:
    """The manifest at ``path`` (default: the repository's course.toml), validated."""
    path = Path(path or MANIFEST)
    data = tomllib.loads(path.read_text())
    chapters = []
    for i, e in enumerate(data.get("chapter", [])):
        where = f"{path.name}: chapter entry {i + 1}"
        n = e.get("number")
        if not isinstance(n, int) or n < 0:
            raise ValueError(f"{where}: number must be an int >= 0, got {n!r}")
        names = _strings(e, "assignments", where)
        for a in names:
            m = _ASSIGNMENT.match(a)
            if m is None or int(m.group(1)) != n:
                raise ValueError(f"{where}: an assignment of chapter {n} must be named ch{n:02d}-slug, got {a!r}")
        for key in ("page", "caption", "glue"):
            if not isinstance(e.get(key, ""), str):
                raise ValueError(f"{where}: {key} must be a string")
        chapters.append(Chapter(n, e.get("page", ""), e.get("caption", ""), names, _strings(e, "widgets", where),
                                e.get("glue", f"ch{n}_"), _strings(e, "modules", where)))
    numbers = [c.number for c in chapters]
    if numbers != sorted(set(numbers)):
        raise ValueError(f"{path.name}: chapter numbers must be unique and in order, got {numbers}")
    names = [a for c in chapters for a in c.assignments]
    if len(names) != len(set(names)):
        raise ValueError(f"{path.name}: an assignment is listed twice")
    pages = tuple(Page(e["page"], e["caption"], _strings(e, "modules", f"{path.name}: page {e['page']}"))
                  for e in data.get("page", []))
    return Course(tuple(chapters), pages)


def add_assignment(name: str, path=None) -> Chapter:
    """Record assignment ``name`` (``chNN-slug``) in the manifest: appended to chapter NN's
    ``assignments``, or as a new chapter entry without a page yet. Returns the chapter."""
    path = Path(path or MANIFEST)
    m = _ASSIGNMENT.match(name)
    if m is None:
        raise ValueError(f"name: expected chNN-slug (lower case, digits and hyphens), got {name!r}")
    n = int(m.group(1))
    course = load(path)
    if name in course.assignments():
        raise ValueError(f"name: {name!r} is already in {path.name}")
    text = path.read_text()
    have = [c for c in course.chapters if c.number == n]
    if have:
        listed = ", ".join(f'"{a}"' for a in have[0].assignments + (name,))
        blocks = re.split(r"(?m)^(?=\[\[)", text)
        for i, b in enumerate(blocks):
            if b.startswith("[[chapter]]") and re.search(rf"(?m)^number = {n}\s*$", b):
                blocks[i], count = re.subn(r"(?m)^assignments = \[.*\]\s*?$", f"assignments = [{listed}]", b, count=1)
                if not count:
                    raise ValueError(f"{path.name}: chapter {n} has no one-line 'assignments = [...]' to add to")
        text = "".join(blocks)
    else:
        entry = (f'[[chapter]]\nnumber = {n}\npage = ""\ncaption = "Exercises"\nassignments = ["{name}"]\n'
                 f'widgets = []\nglue = "ch{n}_"\nmodules = []\n\n')
        later = [c for c in course.chapters if c.number > n]
        if later:  # keep the chapters in order
            at = re.search(rf"(?m)^\[\[chapter\]\]\nnumber = {later[0].number}\n", text).start()
        else:
            pages = text.find("\n# Pages that are not chapters")
            at = pages + 1 if pages >= 0 else len(text)
        text = text[:at] + entry + text[at:]
    path.write_text(text)
    return load(path).assignment_chapter(name)


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    toc = REPO / "book" / "_toc.yml"
    if args == ["toc"]:
        toc.write_text(load().toc_yaml())
        print(f"wrote {toc}")
        return 0
    if args == ["check"]:
        ok = toc.read_text() == load().toc_yaml()
        print("book/_toc.yml agrees with course.toml" if ok else
              "book/_toc.yml is out of date: run python -m autograder.course toc")
        return 0 if ok else 1
    print("usage: python -m autograder.course toc|check", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
