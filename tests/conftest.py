"""Suite-wide test configuration.

* Puts the project root on ``sys.path`` so that ``from tests.helpers import ...`` works in every pytest
  import mode (see ``tests/helpers.py``).
* ``browser``: a real headless Chromium driven by Selenium with the network cut (pages under test must work
  offline), for the report page and the documentation site; it skips, saying why, without Selenium,
  Chromium or chromedriver (``.ci/run`` installs Chromium).
* Hypothesis profiles: ``default`` (local runs) and ``ci`` (derandomized, so CI failures reproduce).
  Choose one with ``HYPOTHESIS_PROFILE=ci`` (or pytest's ``--hypothesis-profile ci``); ``default``
  is loaded otherwise. Neither has a deadline: numba compiles on first call and CI machines are slow.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

_ROOT = str(Path(__file__).resolve().parent.parent)
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

settings.register_profile(
    "default",
    deadline=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "ci",
    deadline=None,
    max_examples=60,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


CHROMIUM = next((p for p in ("/usr/bin/chromium", "/usr/bin/chromium-browser") if Path(p).exists()), None)
CHROMEDRIVER = (
    "/usr/bin/chromedriver" if Path("/usr/bin/chromedriver").exists() else shutil.which("chromedriver")
)
BROWSER_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    # no network: every request but file:// goes to a proxy that is not there
    "--proxy-server=http://127.0.0.1:9",
    "--proxy-bypass-list=<-loopback>",
)


@pytest.fixture(scope="module")
def browser():
    webdriver = pytest.importorskip(
        "selenium.webdriver", reason="selenium is not installed (pip install selenium)"
    )
    from selenium.webdriver.chrome.service import Service

    if CHROMIUM is None or CHROMEDRIVER is None:
        pytest.skip("no Chromium/chromedriver found (apt-get install chromium chromium-driver)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for f in BROWSER_FLAGS:
        opts.add_argument(f)
    opts.add_argument("--window-size=1400,1000")
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded numpy generator (tests never use the global RNG)."""
    return np.random.default_rng(12345)


def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n`` (pytest-xdist, ``--dist loadgroup``), the ROS 2 tests run in one worker, one
    after another, as they do in a serial run (each starts nodes and a middleware of its own)."""
    for item in items:
        if "tests/ros/" in item.nodeid.replace("\\", "/"):
            item.add_marker(pytest.mark.xdist_group("ros"))
