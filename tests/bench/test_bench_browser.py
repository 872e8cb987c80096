"""The report page in a real headless browser (Debian's Chromium driven by Selenium, with the network
cut: the page is offline by design; the ``browser`` fixture is in ``tests/conftest.py``).

Skips, saying why, when Selenium, Chromium or chromedriver is missing; ``.ci/run`` installs Chromium so
that in CI this test really runs.
"""

from __future__ import annotations

from pathlib import Path


def test_report_page_shows_the_table_and_every_figure(browser, small_report):
    from selenium.webdriver.common.by import By

    index: Path = small_report["index"]
    browser.get(index.resolve().as_uri())
    assert "benchmark report" in browser.title
    table = browser.find_element(By.ID, "table-ii")
    assert table.is_displayed()
    body_rows = table.find_elements(By.CSS_SELECTOR, "tbody tr")
    assert len(body_rows) == len(small_report["rows"])
    labels = {r.find_elements(By.TAG_NAME, "td")[1].text for r in body_rows}
    assert {"astar", "exact"} <= {lab.split()[0] for lab in labels}
    # every figure file is on the page, and every image has loaded with a non-zero natural size
    browser.execute_script("window.scrollTo(0, document.body.scrollHeight)")
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth, "
        "i.naturalHeight])"
    )
    srcs = sorted(src for src, *_ in images)
    assert srcs == sorted(f"figures/{p.name}" for p in small_report["figures"])
    for src, complete, w, h in images:
        assert complete and w > 0 and h > 0, src


def test_report_page_plays_the_convergence_animation(browser, small_report):
    """Each map's best BC-ACO run is embedded as matplotlib's offline player (in an iframe); pressing
    Play makes its frame counter (the slider) advance."""
    import time

    from selenium.webdriver.common.by import By

    assert small_report["animations"]  # both maps of the small suite are small enough
    browser.get(small_report["index"].resolve().as_uri())
    frames = browser.find_elements(By.CSS_SELECTOR, "iframe.animation")
    assert len(frames) == len(small_report["animations"])
    browser.switch_to.frame(frames[0])
    try:
        slider = browser.find_element(By.CSS_SELECTOR, "input.anim-slider")
        assert int(slider.get_attribute("max")) >= 1
        browser.find_element(By.CSS_SELECTOR, "button[title='First frame']").click()
        start = int(slider.get_attribute("value"))
        browser.find_element(By.CSS_SELECTOR, "button[title='Play']").click()
        seen = {start}
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and len(seen) < 3:
            seen.add(int(slider.get_attribute("value")))
            time.sleep(0.05)
        assert len(seen) >= 3, f"the frame counter stayed at {sorted(seen)}"
        shown = browser.execute_script(
            "const i = document.querySelector('.animation img'); return [i.complete, i.naturalWidth]"
        )
        assert shown[0] and shown[1] > 0
    finally:
        browser.switch_to.default_content()
