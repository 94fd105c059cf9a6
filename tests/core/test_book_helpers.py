"""lessonkit.book: the chapters' one glue/embed helper module."""
import pytest

from lessonkit import book


def test_sci_md_typesets_the_lesson_tail_probability():
    assert book.sci_md(1.52e-23) == r"$1.5 \times 10^{-23}$"
    assert book.sci_md(0.00098, digits=2) == r"$9.80 \times 10^{-4}$"


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "seven", None])
def test_put_refuses_what_is_not_a_finite_number(bad):
    with pytest.raises(ValueError, match="value: expected"):
        book.put("x", bad)


def test_put_md_refuses_non_text():
    with pytest.raises(ValueError, match="text: expected a str"):
        book.put_md("x", 3.0)


def test_widget_returns_a_fresh_instance_by_its_data_widget_name():
    w = book.widget("the_lie", sigma_b=0.2)
    assert w.widget_name == "the_lie" and w.sigma_b == 0.2
    assert book.widget("the_lie") is not w


def test_widget_names_the_existing_widgets_when_asked_for_a_missing_one(monkeypatch):
    monkeypatch.setenv("LESSONKIT_BOOK_DRAFT", "1")          # the draft escape hatch is gone: still an error
    with pytest.raises(LookupError, match="widget_name: no widget 'nope'.*the_lie"):
        book.widget("nope")
