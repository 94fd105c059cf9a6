"""Keep the chapters readable as live notebooks (JupyterLab + Jupytext + jupyterlab-myst) as well as in
the book: ``python book/_ext/notebook_source.py book/*.md`` rewrites them in place, ``--check`` only
reports (exit 1) what still needs it.

What a chapter's source must look like, and what this converts:

* a computed number in the prose is ``{eval}`lkb.text("name:.3f")``` (was ``{glue:text}`name:.3f```),
  typeset computed text ``{eval}`lkb.md("name")``` (was ``{glue:md}`name```). JupyterLab's kernel
  evaluates the expression (``lessonkit.book.text``/``md``); the book's ``eval`` role
  (``lessonkit_book.py``) pastes the glued value exactly as the glue role did;
* a code cell the book hides (``remove-cell``, ``remove-input``) is also collapsed in JupyterLab
  (``jupyter: {source_hidden: true}`` cell metadata), its options written as the YAML block Jupytext
  itself writes when JupyterLab saves the chapter (so opening and saving a chapter changes nothing but
  the kernel's display name);
* a figure is put with ``lkb.put_figure(name, fig)`` (was myst-nb's ``glue(name, fig, display=False)``):
  glued for the book, shown as the cell's output in JupyterLab; and placed with a ``figure`` directive
  without an image, named after its glue key (``ch2_fig_campaign`` -> ``:name: fig-ch2-campaign``,
  was ``{glue:figure} ch2_fig_campaign``), which jupyterlab-myst renders as the numbered caption. Its
  ``:number:`` (the number the book gives it) is the author's to add: the book build names it;
* the exercise box is an ``admonition`` of class ``exercise-link`` linking the chapter's notebook
  (was ``{exercise-link} chNN``, which JupyterLab cannot render), the assignment from course.toml;
* a citation is ``{eval}`lkb.cite("key")``` (was ``{cite}`key```: JupyterLab has no bibliography);
* Jupytext does not write jupyterlab-myst's evaluated results (``user_expressions`` cell metadata)
  back into the source when a student saves (``cell_metadata_filter`` in the front matter).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

GLUE_ROLE = re.compile(r"\{glue:(text|md)\}`([^`]+)`")
EVAL_ROLE = re.compile(r"\{eval\}`lkb\.(text|md)\(\"([^\"]+)\"\)`")
HIDDEN_TAG = re.compile(r"^:tags: \[[^\]]*\bremove-(?:cell|input)\b[^\]]*\]\s*$")
SOURCE_HIDDEN = ":jupyter: {source_hidden: true}"
FIGURE_GLUE = re.compile(r"^(\s*)glue\((\"[A-Za-z0-9_]+\"), (.+), display=False\)\s*$")
FILTER = "  cell_metadata_filter: -user_expressions"
FENCE = re.compile(r"^(`{3,})\{code-cell\}")
CODE_CELL = re.compile(r"^(`{3,})\{code-cell\}.*?^\1[ \t]*$", re.S | re.M)
GLUE_FIGURE = re.compile(r"^```\{glue:figure\}[ \t]+(\S+)[ \t]*\n:name:[ \t]+(\S+)[ \t]*\n", re.M)
EXERCISE_LINK = re.compile(r"^```\{exercise-link\}[ \t]+(ch\d\d)[ \t]*\n```[ \t]*$", re.M)
CITE_ROLE = re.compile(r"\{cite\}`([^`]+)`")


def eval_role(kind: str, key: str) -> str:
    return f'{{eval}}`lkb.{kind}("{key}")`'


def _figure(m: re.Match) -> str:
    key, name = m.groups()
    sys.path.insert(0, str(Path(__file__).parent))
    try:
        from lessonkit_book import figure_key
    finally:
        sys.path.pop(0)
    if figure_key(name) != key:
        raise ValueError(f"name: the figure pasting {key!r} must be named after it, got {name!r}")
    return f"```{{figure}}\n:name: {name}\n"


def _exercise(m: re.Match) -> str:
    from autograder import course

    a = course.load(Path(__file__).resolve().parents[2] / "course.toml").chapter(int(m.group(1)[2:])).assignment
    return (":::{admonition} Exercise\n:class: tip exercise-link\n\n"
            f"Practise this chapter in the autograded notebook [`exercises/{a}/{a}.ipynb`](../exercises/{a}/{a}.ipynb).\n"
            "Its visible tests use this chapter's worked example; the hidden ones use other inputs.\n:::")


def _prose_markup(prose: str) -> str:
    prose = GLUE_FIGURE.sub(_figure, prose)
    prose = EXERCISE_LINK.sub(_exercise, prose)
    return CITE_ROLE.sub(lambda m: f'{{eval}}`lkb.cite("{m.group(1)}")`', prose)


def convert(source: str) -> str:
    source = _convert_cells(source)
    parts, last = [], 0
    for m in CODE_CELL.finditer(source):
        parts += [_prose_markup(source[last:m.start()]), m.group()]
        last = m.end()
    return "".join(parts + [_prose_markup(source[last:])])


def _convert_cells(source: str) -> str:
    lines = source.split("\n")
    out: list[str] = []
    in_code, fence, header = False, "", False
    front = lines[0] == "---"
    i = 0
    while i < len(lines):
        line = lines[i]
        if front and i > 0 and line == "---":
            front = False
        elif front and line == "jupytext:" and not any(ln.strip().startswith("cell_metadata_filter:")
                                                       for ln in lines[:lines.index("---", 1)]):
            out.append(line)
            out.append(FILTER)
            i += 1
            continue
        if not in_code:
            m = FENCE.match(line)
            if m:
                in_code, fence, header = True, m.group(1), True
                out.append(line)
                i += 1
                continue
            out.append(GLUE_ROLE.sub(lambda mm: eval_role(mm.group(1), mm.group(2)), line))
            i += 1
            continue
        # inside a code cell
        if line.strip() == fence:
            in_code = False
        elif header and line.startswith(":") and HIDDEN_TAG.match(line):
            # the short option form -> the YAML block Jupytext writes on save (so a save is no diff)
            block = [line[1:]]
            j = i + 1
            while j < len(lines) and lines[j].startswith(":"):
                if lines[j] != SOURCE_HIDDEN:
                    block.append(lines[j][1:])
                j += 1
            if j < len(lines) and lines[j] == "":
                j += 1
            out += ["---", *block, "jupyter:", "  source_hidden: true", "---"]
            header = False
            i = j
            continue
        else:
            header = False
            m = FIGURE_GLUE.match(line)
            if m:
                line = f"{m.group(1)}lkb.put_figure({m.group(2)}, {m.group(3)})"
        out.append(line)
        i += 1
    text = "\n".join(out)
    if "glue(" not in re.sub(r"from myst_nb import glue\n", "", text):
        text = text.replace("from myst_nb import glue\n", "")
    return text


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    check = "--check" in args
    paths = [Path(a) for a in args if a != "--check"]
    stale = []
    for path in paths:
        old = path.read_text(encoding="utf-8")
        new = convert(old)
        if new != old:
            stale.append(path)
            if not check:
                path.write_text(new, encoding="utf-8")
    for path in stale:
        print(f"{'needs converting' if check else 'converted'}: {path}")
    return 1 if (check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
