"""Every number in the chapters' prose is computed on the page and glued, never typed in.

The check: remove what is not prose (the YAML header, code cells, glue roles, directive option lines
and cross-reference roles), then look for decimal numbers. Integers are allowed (chapter numbers,
"95 %", "50 runs", years); decimals must come from a glue role. Math is *not* exempt: a decimal
typed inside $...$ is still a typed-in number.
"""
import re

import pytest

from book_paths import CHAPTERS, COMPUTED_FIGURE, WRITTEN, figure_key, prose_source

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
    text = CODE_CELL.sub(" ", prose_source(chapter))
    referenced = set(re.findall(r"\{glue:(?:text|md|figure|any)\}`([A-Za-z0-9_]+)", text))
    referenced |= set(re.findall(r"```\{glue:figure\}\s+([A-Za-z0-9_]+)", text))
    referenced |= {figure_key(name) for name, _ in COMPUTED_FIGURE.findall(text)}
    missing = sorted(referenced - set(glue[chapter.stem]))
    assert not missing, f"{chapter.name} references glue keys it never glues: {missing}"


# --------------------------------------------------------------------------------------------------
# Ordinals (issue 24 item 16: "41th percentile"): a suffix typed after a glued number cannot follow
# the number, so glued ordinals come whole from lessonkit.book.put_ordinal.
SUFFIX_AFTER_GLUE = re.compile(r"\{glue:[a-z]+\}`[^`]*`(st|nd|rd|th)\b")
ORDINAL = re.compile(r"^(\d+)(st|nd|rd|th)$")


@pytest.mark.parametrize("n,expected", [(0, "0th"), (1, "1st"), (2, "2nd"), (3, "3rd"), (4, "4th"),
                                        (11, "11th"), (12, "12th"), (13, "13th"), (21, "21st"),
                                        (22, "22nd"), (23, "23rd"), (41, "41st"), (100, "100th"),
                                        (101, "101st"), (111, "111th"), (112, "112th"), (1013, "1013th")])
def test_ordinal(n, expected):
    from lessonkit.book import ordinal
    assert ordinal(n) == expected


@pytest.mark.parametrize("bad", [-1, 2.5, "3", True, None])
def test_ordinal_rejects_what_is_not_a_whole_number(bad):
    from lessonkit.book import ordinal
    with pytest.raises(ValueError, match="value"):
        ordinal(bad)


def test_put_ordinal_rounds_as_the_number_is_printed(monkeypatch):
    from lessonkit import book
    seen = {}
    monkeypatch.setattr(book, "_glue", lambda name, value: seen.__setitem__(name, value))
    monkeypatch.setattr(book, "_md", lambda text: text)
    assert book.put_ordinal("a", 41.3) == "41st" and seen["a"] == "41st"
    assert book.put_ordinal("b", 22.5) == "22nd"      # as f"{22.5:.0f}" prints it (half to even)
    assert book.put_ordinal("c", 12.49) == "12th"
    with pytest.raises(ValueError, match="value"):
        book.put_ordinal("d", float("nan"))


def ordinal_of(x):
    from lessonkit.book import ordinal
    return ordinal(int(f"{x:.0f}"))


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[p.stem for p in CHAPTERS])
def test_no_suffix_typed_after_a_glued_number(chapter):
    found = [m.group() for m in SUFFIX_AFTER_GLUE.finditer(prose_source(chapter))]
    assert not found, f"{chapter.name}: glue an ordinal with put_ordinal instead of typing its suffix: {found}"


def test_glued_ordinals_are_right(glue):
    checked = 0
    for page, values in glue.items():
        for name, v in values.items():
            if isinstance(v, str) and (m := ORDINAL.match(v.strip())):
                assert ordinal_of(int(m.group(1))) == v.strip(), (page, name, v)
                checked += 1
    assert checked >= 1
    g = glue["03-nis"]
    assert g["ch3_nis_cdf_ord"] == ordinal_of(g["ch3_nis_cdf_pct"]) == "41st"


# --------------------------------------------------------------------------------------------------
# One precision per quantity (issue 24 item 10: the 2-DoF band printed as 7.38 and 7.378): every glued
# chi-square band end, chi2.ppf(q, d N) / N, is shown with the same format wherever the book shows it.
GLUE_TEXT = re.compile(r"\{glue:text\}`([A-Za-z0-9_]+):([^`]+)`")


def _references(glue):
    from book_paths import BOOK, glued_values
    pages = {p.stem: p for p in WRITTEN}
    values = dict(glue)
    for extra in ("cheat-sheet", "check-your-filter"):
        pages[extra] = BOOK / f"{extra}.md"
        values[extra] = glued_values(pages[extra])
    for stem, path in pages.items():
        text = CODE_CELL.sub(" ", prose_source(path))
        for name, fmt in GLUE_TEXT.findall(text):
            v = values[stem].get(name)
            if isinstance(v, float):
                yield stem, name, fmt, v


def test_one_precision_per_chi_square_band_end(glue):
    from scipy import stats
    refs = list(_references(glue))
    shown, problems = 0, []
    for dof in range(1, 7):
        for runs in (1, 5, 10, 20, 25, 30, 50, 100, 200, 300, 400):
            for q in (0.025, 0.975):
                end = stats.chi2.ppf(q, dof * runs) / runs
                where = {(fmt, f"{stem}:{name}") for stem, name, fmt, v in refs if abs(v - end) <= 1e-9 * end}
                shown += bool(where)
                if len({f for f, _ in where}) > 1:
                    problems.append(f"chi2({dof}) {runs}-run {q} end {end:.5f} shown as {sorted(where)}")
    assert shown >= 20
    assert not problems, "\n".join(problems)
    upper2 = {fmt for _, _, fmt, v in refs if abs(v - stats.chi2.ppf(0.975, 2)) < 1e-9}
    assert upper2 == {".3f"}


# --------------------------------------------------------------------------------------------------
# The page shows what was glued (issue 25 item 4): the prose's {eval}`lkb.text("name:fmt")` roles, in
# source order, are the page's pasted numbers, each the glued value in its format (myst-nb's glue:text
# rules, which lessonkit.book.text follows in a live kernel).
PASTED = re.compile(r'<span class="pasted-text">([^<]*)</span>')


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_the_page_shows_each_number_as_glued(glue, chapter):
    import html as _html

    from book_paths import EVAL_ROLE, HTML
    from myst_nb.core.variables import format_plain_text

    text = CODE_CELL.sub(" ", chapter.read_text())
    keys = [key for kind, key in EVAL_ROLE.findall(text) if kind == "text"]
    values = glue[chapter.stem]
    expected = []
    for key in keys:
        name, _, fmt = key.partition(":")
        v = values[name]
        expected.append(format_plain_text(repr(v) if isinstance(v, float) else str(v), fmt or "s"))
    page = (HTML / f"{chapter.stem}.html").read_text(encoding="utf-8")
    main = page[page.index('<article class="bd-article">'):]
    shown = [_html.unescape(s) for s in PASTED.findall(main)]
    assert keys and shown == expected
