"""The glossary's entries that an expert corrected (issue 24 item 8)."""
import re

from book_paths import BOOK

TEXT = (BOOK / "glossary.md").read_text(encoding="utf-8")


def entry(term):
    m = re.search(rf"^{re.escape(term)}\n((?:  .*\n)+)", TEXT, re.M)
    assert m, f"no glossary entry {term!r}"
    return " ".join(line.strip() for line in m.group(1).splitlines())


def test_underconfident_is_not_called_safe_and_names_what_was_inflated():
    text = entry("Underconfident")
    assert "Safe but wasteful" not in text and "slow convergence" not in text
    # wide gates are a hazard in clutter (Chapter 9 Q1), and only an inflated R slows convergence
    assert "wrong associations" in text
    assert "an inflated $R$ gives a sluggish filter that converges slowly" in text
    assert "an inflated $Q$ a fast but noisy one" in text
    assert "$Q$, $R$ and $P_0$ together keeps the honest filter's gain" in text
