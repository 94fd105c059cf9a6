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


# --------------------------------------------------------------------------------------------------
# Issue 25 item 4: the prose's {eval}`lkb.text("name:fmt")` / {eval}`lkb.md("name")` read the recorded
# values in a live kernel; glue happens only in a book build (LESSONKIT_BOOK_BUILD=1).
def _glue_calls(monkeypatch):
    import myst_nb

    calls = []
    monkeypatch.setattr(myst_nb, "glue", lambda *a, **k: calls.append((a, k)))
    return calls


def test_outside_a_book_build_put_records_silently(monkeypatch):
    monkeypatch.delenv(book.BOOK_BUILD_ENV, raising=False)
    calls = _glue_calls(monkeypatch)
    assert not book.in_book_build()
    book.put("t_x", 0.1234567)
    book.put_md("t_v", "**over**confident")
    assert calls == []
    assert book.text("t_x:.3f") == "0.123"
    assert book.md("t_v").data == "**over**confident"
    assert book.md("t_v:myst").data == "**over**confident"


def test_in_a_book_build_put_glues_without_display(monkeypatch):
    monkeypatch.setenv(book.BOOK_BUILD_ENV, "1")
    calls = _glue_calls(monkeypatch)
    book.put("t_y", 2.5)
    assert calls == [(("t_y", 2.5), {"display": False})]


@pytest.mark.parametrize("value,fmt", [(0.00098123, ".5f"), (5.0238, ".3f"), (4.0, ".0f"), (1234.5, "g"),
                                       (0.7, ".1%"), (3.0, "d"), (1.52e-23, ".2e"), (2.5, "")])
def test_text_formats_as_the_books_glue_text_role(value, fmt):
    from myst_nb.core.variables import format_plain_text

    book.put("t_f", value)
    key = f"t_f:{fmt}" if fmt else "t_f"
    # the book's eval role pastes glue:text of the glued float (its text/plain is repr(value))
    assert book.text(key) == format_plain_text(repr(value), fmt or "s")


def test_text_and_md_name_what_is_missing():
    with pytest.raises(LookupError, match="key: nothing was put under 'never_put'"):
        book.text("never_put:.3f")
    with pytest.raises(ValueError, match="key: expected"):
        book.md("")


def test_put_figure_shows_the_figure_outside_a_book_build(monkeypatch):
    import IPython.display

    monkeypatch.delenv(book.BOOK_BUILD_ENV, raising=False)
    calls, shown = _glue_calls(monkeypatch), []
    monkeypatch.setattr(IPython.display, "display", lambda obj: shown.append(obj))
    fig = object()
    assert book.put_figure("t_fig", fig) is None          # shown once, not echoed again as Out[n]
    assert shown == [fig] and calls == []
    monkeypatch.setenv(book.BOOK_BUILD_ENV, "1")
    book.put_figure("t_fig", fig)
    assert shown == [fig] and calls == [(("t_fig", fig), {"display": False})]


def test_a_cell_ending_in_put_echoes_nothing():
    """A live chapter's setup cell ends in ``lkb.put(...)``: the value comes back (and computes as the
    float or str it is) but IPython's formatter gives it no data, so ipykernel sends no Out[n]."""
    from IPython.core.formatters import DisplayFormatter

    v, t = book.put("t_echo", 1.25), book.put_md("t_echo_md", "consistent")
    assert v == 1.25 and v * 2 == 2.5 and isinstance(v, float)
    assert t == "consistent" and t.upper() == "CONSISTENT"
    fmt = DisplayFormatter()
    assert fmt.format(v) == ({}, {}) and fmt.format(t) == ({}, {})
    assert fmt.format(1.25)[0]["text/plain"] == "1.25"        # a plain float would be echoed
