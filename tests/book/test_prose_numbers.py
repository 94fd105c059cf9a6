"""Every number in the chapters' prose is computed on the page and glued, never typed in.

The check: remove what is not prose (the YAML header, code cells, glue roles, directive option lines
and cross-reference roles), then look for decimal numbers. Integers are allowed (chapter numbers,
"95 %", "50 runs", years); decimals must come from a glue role. Math is *not* exempt: a decimal
typed inside $...$ is still a typed-in number.
"""
import re

import pytest

from book_paths import CHAPTERS, WRITTEN

CODE_CELL = re.compile(r"^```\{code-cell\}.*?^```[ \t]*$", re.S | re.M)
FRONT_MATTER = re.compile(r"\A---\n.*?\n---\n", re.S)
ROLE = re.compile(r"\{[a-z:]+\}`[^`]*`")            # {glue:text}`x:.3f`, {numref}`...`, {cite}`...`
INLINE_CODE = re.compile(r"`[^`\n]*`")                # `lessonkit.nees` and the like
OPTION_LINE = re.compile(r"^:[a-z-]+:.*$", re.M)      # :name: fig-..., :tags: ...
DECIMAL = re.compile(r"(?<![\w.])\d+\.\d+(?![\w.])")


def prose(text: str) -> str:
    for pattern in (FRONT_MATTER, CODE_CELL, ROLE, INLINE_CODE, OPTION_LINE):
        text = pattern.sub(" ", text)
    return text


def test_the_filter_sees_through_roles_and_code():
    sample = ("---\nx: 1.5\n---\nRMSE {glue:text}`ch1_rmse:.3f` m, `0.25` in code, $1.5$ typed.\n"
              "```{code-cell} ipython3\nx = 0.3\n```\n")
    assert DECIMAL.findall(prose(sample)) == ["1.5"]


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[p.stem for p in CHAPTERS])
def test_no_typed_in_decimals(chapter):
    found = []
    for lineno, line in enumerate(prose(chapter.read_text()).splitlines(), 1):
        found += [f"line ~{lineno}: {m.group()} in {line.strip()[:80]!r}" for m in DECIMAL.finditer(line)]
    assert not found, f"{chapter.name} has decimals in its prose that are not glued:\n" + "\n".join(found)


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_every_glue_reference_is_glued_on_the_page(glue, chapter):
    text = CODE_CELL.sub(" ", chapter.read_text())
    referenced = set(re.findall(r"\{glue:(?:text|md|figure|any)\}`([A-Za-z0-9_]+)", text))
    referenced |= set(re.findall(r"```\{glue:figure\}\s+([A-Za-z0-9_]+)", text))
    missing = sorted(referenced - set(glue[chapter.stem]))
    assert not missing, f"{chapter.name} references glue keys it never glues: {missing}"
