"""Every figure a chapter shows carries its picture: a figure that fails to draw must fail the tests.

(myst-nb glues a matplotlib Figure whose drawing raised as its text repr, "<Figure size ...>", and the
build still succeeds; so look at every output of every executed chapter.)
"""
import pytest

from book_paths import WRITTEN, executed_notebook

IMAGE = ("image/svg+xml", "image/png", "image/jpeg")


def _figure_outputs(cells):
    for cell in cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            meta = out.get("metadata", {}).get("scrapbook") or {}
            prefix = meta.get("mime_prefix", "")
            plain = {k[len(prefix):] if prefix and k.startswith(prefix) else k: v for k, v in data.items()}
            text = plain.get("text/plain", "")
            text = "".join(text) if isinstance(text, list) else text
            if text.startswith("<Figure") or meta.get("name", "").split("_", 2)[-1].startswith("fig"):
                yield meta.get("name", f"cell {cell.get('id')}"), plain


@pytest.mark.parametrize("chapter", WRITTEN, ids=[p.stem for p in WRITTEN])
def test_every_figure_has_its_image(built_book, chapter):
    figures = list(_figure_outputs(executed_notebook(chapter).cells))
    broken = [name for name, data in figures if not any(k in data for k in IMAGE)]
    assert broken == [], f"{chapter.stem}: figures without an image (did drawing raise?): {broken}"


def test_the_check_sees_a_figure_that_failed_to_draw():
    broken = {"id": "c1", "outputs": [{"output_type": "display_data",
                                       "data": {"application/papermill.record/text/plain": "<Figure size 900x400 with 1 Axes>"},
                                       "metadata": {"scrapbook": {"name": "ch5_fig_band",
                                                                  "mime_prefix": "application/papermill.record/"}}}]}
    good = {"id": "c2", "outputs": [{"output_type": "display_data",
                                     "data": {"text/plain": "<Figure size 900x400 with 1 Axes>", "image/svg+xml": "<svg/>"},
                                     "metadata": {}}]}
    found = dict(_figure_outputs([broken, good]))
    assert not any(k in found["ch5_fig_band"] for k in IMAGE)
    assert "image/svg+xml" in found["cell c2"]
