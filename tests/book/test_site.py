"""The built site, read as files: self-contained, complete, with the reader features the course promises."""
import re
from html.parser import HTMLParser

import pytest

from book_paths import BOOK, CHAPTERS, HTML, ROOT, WRITTEN

PAGES = [p.stem for p in CHAPTERS] + ["index", "glossary", "bibliography", "search"]


class Resources(HTMLParser):
    """Collects the URLs a browser would fetch by itself (not plain <a href> links)."""

    def __init__(self):
        super().__init__()
        self.urls = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "img", "iframe", "audio", "video", "source", "embed") and a.get("src"):
            self.urls.append(a["src"])
        if tag == "link" and a.get("href") and a.get("rel") not in ("canonical",):
            self.urls.append(a["href"])
        if tag == "object" and a.get("data"):
            self.urls.append(a["data"])


def page(name):
    return (HTML / f"{name}.html").read_text()


@pytest.mark.parametrize("name", PAGES)
def test_page_fetches_nothing_from_another_origin(built_book, name):
    parser = Resources()
    parser.feed(page(name))
    foreign = [u for u in parser.urls if re.match(r"^(https?:)?//", u)]
    assert not foreign, f"{name}.html loads resources from other origins: {foreign}"
    css_imports = re.findall(r"@import\s+url\((['\"]?)(https?:)?//", page(name))
    assert not css_imports


def test_mathjax_is_served_from_the_site(built_book):
    html = page("02-nees")
    assert 'src="_static/../mathjax/tex-chtml.js' in html
    assert (HTML / "mathjax" / "tex-chtml.js").is_file()
    assert list((HTML / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").glob("*.woff"))
    # and not under _static, where jupyter-book would add a <script> for every .js file
    assert not (HTML / "_static" / "mathjax").exists()


def test_no_thebe_and_no_launch_buttons(built_book):
    for name in PAGES:
        html = page(name)
        assert "THEBE_JS_URL" not in html and "thebe.js" not in html, name
        assert "launch-buttons" not in html, name


def test_table_of_contents_has_the_four_parts(built_book):
    html = page("index")
    captions = re.findall(r'<p aria-level="2" class="caption"[^>]*>\s*<span class="caption-text">([^<]+)</span>', html)
    assert captions[:4] == ["Orientation", "Instruments", "Lab", "Practice"], captions
    for p in CHAPTERS:
        assert f'href="{p.stem}.html"' in html, f"{p.stem} missing from the navigation"


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_chapter_offers_notebook_and_source_downloads(built_book, chapter):
    html = page(chapter.stem)
    for suffix in (".ipynb", ".md"):
        href = f"_sources/{chapter.stem}{suffix}"
        assert f'href="{href}"' in html, f"no {suffix} download on {chapter.stem}"
        assert (HTML / href).is_file()


@pytest.mark.parametrize("chapter", CHAPTERS[1:], ids=[p.stem for p in CHAPTERS[1:]])
def test_chapter_links_its_exercise(built_book, chapter):
    nn = chapter.stem[:2]
    html = page(chapter.stem)
    notebooks = [p for p in sorted((ROOT / "exercises").glob(f"ch{nn}-*/ch{nn}-*.ipynb")) if p.stem == p.parent.name]
    assert "exercise-link" in html
    if notebooks:
        name = notebooks[0].name
        links = re.findall(rf'href="(_downloads/[0-9a-f]+/{re.escape(name)})"', html)
        assert links, f"{chapter.stem} does not offer {name} for download"
        assert (HTML / links[0]).is_file()
    else:
        assert "not part of this build yet" in html


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_figures_and_equations_are_numbered(built_book, chapter):
    html = page(chapter.stem)
    assert re.search(r'<span class="caption-number">Figure \d+ </span>', html), "no numbered figure"
    assert re.search(r'<span class="eqno">\(\d+\)', html), "no numbered equation"


def test_bibliography_lists_the_nine_sources(built_book):
    html = page("bibliography")
    for needle in ("Bar-Shalom", "Kay", "Tichavsk", "Umeyama", "Sturm", "Geiger", "Wilson", "Brown",
                   "Anderson"):
        assert needle in html, f"{needle} missing from the bibliography"
    # citations in the chapters resolve to it
    assert "bibliography.html#id" in page("02-nees") or "bibliography.html#" in page("02-nees")


def test_glossary_terms_are_linked_from_chapters(built_book):
    glossary = page("glossary")
    for term in ("NEES", "NIS", "CRLB", "Smug divergence", "Fisher information", "ECDF"):
        assert f">{term}<" in glossary, f"{term} not defined in the glossary"
    linked = sum(page(p.stem).count('href="glossary.html#term-') for p in WRITTEN)
    assert linked >= 20


def test_search_index_knows_the_chapters(built_book):
    index = (HTML / "searchindex.js").read_text().lower()
    for word in ("nees", "nis", "innov", "cram", "fisher", "whiten"):
        assert word in index, word


def test_package_lock_pins_mathjax_3():
    import json

    lock = json.loads((BOOK / "package-lock.json").read_text())
    version = lock["packages"]["node_modules/mathjax"]["version"]
    assert version.startswith("3."), version


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_chapter_has_collapsible_answers_and_copy_buttons(built_book, chapter):
    html = page(chapter.stem)
    assert re.search(r'<details class="[^"]*sd-dropdown', html), "no collapsible answer"
    assert "copybutton.js" in html


def test_bibliography_entries_are_list_items(built_book):
    """The bibliography's entries sit in a role=list as role=listitem (axe's aria-required-children);
    docutils' deprecated doc-biblioentry role is gone from every page."""
    html = HTML
    text = page("bibliography")
    assert 'role="list" class="citation-list"' in text
    assert len(re.findall(r'class="citation" id="[^"]+" role="listitem"', text)) >= 5
    assert not [p.name for p in html.glob("*.html") if 'role="doc-biblioentry"' in p.read_text(encoding="utf-8")]
