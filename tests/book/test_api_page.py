"""The API reference page: built from the docstrings with the site, every public function present."""
import lessonkit


def test_api_page_lists_every_public_function(built_book):
    html = (built_book / "api.html").read_text(encoding="utf-8")
    missing = [name for name in lessonkit.__all__
               if name not in lessonkit.API_MODULES and name not in ("sim", "plots", "palette", "widgets", "book")
               and f'id="lessonkit.{lessonkit._WHERE[name]}.{name}"' not in html]
    assert missing == []
    # numpydoc sections became field lists, and the doctest examples are shown
    assert "Parameters" in html and "&gt;&gt;&gt;" in html
    assert 'id="lessonkit.consistency.nees"' in html and "Normalised Estimation Error Squared" in html
