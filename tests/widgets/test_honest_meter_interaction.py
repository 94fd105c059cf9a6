"""honest_meter in headless chromium on a static page: the live Wilson interval equals lessonkit's, trials
run animated or not to the same result, paper mode discards honest batches (the same number with and
without animation), and the verdict lamp lights only when the two Wilson intervals separate."""
from __future__ import annotations

import time

import pytest

from lessonkit.trials import wilson_interval
from lessonkit.widgets import HonestMeter

pytestmark = pytest.mark.browser
HOST = "document.querySelector('[data-lessonkit-static=honest_meter] .lessonkit-host').lessonkitModel"


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([HonestMeter()], ".lessonkit-widget[data-widget=honest_meter] [data-stat=interval_a]",
                     width=1100, console=("error",)) as pg:
        yield pg


def root(page):
    return page.locator(".lessonkit-widget[data-widget=honest_meter]")


def state(page, *keys):
    return page.evaluate(f"(keys) => {{ const m = {HOST}; return Object.fromEntries(keys.map((k) => [k, m.get(k)])); }}", list(keys))


def reset(page):
    root(page).get_by_role("button", name="Reset").click()


def test_wilson_interval_is_lessonkits_and_narrows_with_trials(page):
    w = root(page)
    s = state(page, "successes_a", "n_a", "interval")
    assert s["interval"] == pytest.approx(list(wilson_interval(s["successes_a"], s["n_a"])), abs=1e-12)
    assert w.locator(".lk-ticks").count() == 1 and w.locator(".lk-true-a").count() == 0   # true rate hidden
    assert "hidden" in w.locator(".lk-controls").inner_text()
    widths = []
    for n in (20, 80, 320):
        w.get_by_label("Robot A trials", exact=True).fill(str(n))
        s = state(page, "successes_a", "interval")
        assert s["interval"] == pytest.approx(list(wilson_interval(s["successes_a"], n)), abs=1e-12)
        widths.append(s["interval"][1] - s["interval"][0])
    assert widths[0] > widths[1] > widths[2] and widths[0] / widths[2] == pytest.approx(4, rel=0.25)   # 1/sqrt(n)
    w.get_by_label("Reveal true rates").check()
    assert w.locator(".lk-true-a").count() == 1 and "75%" in w.locator(".lk-controls").inner_text()
    reset(page)


def test_run_buttons_animated_or_not_reach_the_same_counts(page):
    w = root(page)
    w.get_by_label("Animate").uncheck()
    w.get_by_role("button", name="Run 20 trials").click()
    instant = state(page, "n_a", "successes_a", "interval")
    assert instant["n_a"] == 40
    reset(page)
    assert state(page, "animate")["animate"] is True
    t0 = time.monotonic()
    w.get_by_role("button", name="Run 20 trials").click()
    page.wait_for_function(f"() => {HOST}.get('n_a') === 40", timeout=30000)
    speed = state(page, "speed")["speed"]                          # trials per second
    assert time.monotonic() - t0 >= 0.8 * 20 / speed                # animated at (no faster than) its speed
    assert state(page, "n_a", "successes_a", "interval") == instant
    # an animation can be skipped: it jumps to where it was going
    w.get_by_role("button", name="Run 20 trials").click()
    w.get_by_role("button", name="Skip animation").click()
    assert state(page, "n_a")["n_a"] == 60
    reset(page)


def test_paper_mode_discards_honest_batches(page):
    w = root(page)
    w.get_by_label("Animate").uncheck()
    w.get_by_role("button", name="Paper mode").click()
    s = state(page, "discarded", "published", "paper_histogram")
    assert s["discarded"] >= 1 and s["published"] >= 18
    assert sum(s["paper_histogram"]) == s["discarded"] + 1 and sum(s["paper_histogram"][18:]) == 1
    assert int(w.locator("[data-stat=discarded]").inner_text()) == s["discarded"]
    assert "PUBLISH!" in w.locator(".lk-stamp").text_content()
    assert w.locator(".lk-published").count() == 1
    # the same round, animated, stamps the same result
    reset(page)
    w.get_by_role("button", name="Paper mode").click()
    page.wait_for_selector(".lessonkit-widget[data-widget=honest_meter] .lk-discarded", timeout=30000)
    assert state(page, "discarded", "published") == {"discarded": s["discarded"], "published": s["published"]}
    # another press is another honest campaign
    w.get_by_label("Animate").uncheck()
    w.get_by_role("button", name="Paper mode").click()
    assert state(page, "paper_round")["paper_round"] == 2 and state(page, "published")["published"] >= 18
    reset(page)
    assert state(page, "discarded")["discarded"] is None


def test_verdict_lamp_lights_only_when_intervals_separate(page):
    w = root(page)
    w.get_by_label("Compare with robot B").check()
    lamp = w.locator("[data-lamp=verdict]")
    for na, nb in ((20, 20), (20, 200), (200, 200), (1000, 1000)):
        w.get_by_label("Robot A trials", exact=True).fill(str(na))
        w.get_by_label("Robot B trials", exact=True).fill(str(nb))
        s = state(page, "successes_a", "successes_b", "separated")
        a, b = wilson_interval(s["successes_a"], na), wilson_interval(s["successes_b"], nb)
        expected = a[0] > b[1] or b[0] > a[1]
        assert s["separated"] is expected
        assert lamp.get_attribute("data-state") == ("ok" if expected else "off"), (na, nb)
    assert lamp.get_attribute("data-state") == "ok"            # 75% vs 85% tell apart with 1000 trials each
    w.get_by_label("Robot A trials", exact=True).fill("20")
    assert lamp.get_attribute("data-state") == "off"           # ... but not with 20 against 1000
    reset(page)
    assert w.locator("[data-lamp=verdict]").count() == 0


def test_new_mystery_robot_hides_a_fresh_rate(page):
    w = root(page)
    w.get_by_label("Reveal true rates").check()
    w.get_by_role("button", name="New mystery robot").click()
    s = state(page, "p_a", "n_a", "reveal", "mystery_round")
    assert s["n_a"] == 0 and s["reveal"] is False and s["mystery_round"] == 1 and 0.5 <= s["p_a"] <= 0.95
    assert "hidden" in w.locator(".lk-controls").inner_text()
    w.get_by_label("Animate").uncheck()
    for _ in range(10):
        w.get_by_role("button", name="Run 20 trials").click()
    s = state(page, "successes_a", "n_a", "interval", "p_a")
    assert s["n_a"] == 200 and s["interval"] == pytest.approx(list(wilson_interval(s["successes_a"], 200)), abs=1e-12)
    reset(page)
    assert state(page, "p_a")["p_a"] == 0.75
