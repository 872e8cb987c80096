"""The documentation site builds with Sphinx, warnings as errors (a broken reference or a docstring that
does not parse fails), offline, and has the pages the README links; no page links the outside contract."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tests.helpers import PROJECT_ROOT

DOCS = PROJECT_ROOT / "docs"
PAGES = [
    *("index", "usage", "quickstart", "maps", "data", "corners", "costs", "smoothing", "ros", "errors"),
    *("bcaco", "peers", "tdi-msaco", "benchmarks", "performance", "contract", "api", "architecture"),
]


def test_no_page_links_the_outside_contract():
    for page in [PROJECT_ROOT / "README.md", *DOCS.glob("*.md")]:
        text = page.read_text(encoding="utf-8")
        assert "../shared/SPEC" not in text and "shared/SPEC.md" not in text, page


def test_every_page_the_readme_links_exists_and_is_in_the_site():
    readme = (PROJECT_ROOT / "README.md").read_text(encoding="utf-8")
    linked = set(re.findall(r"\]\(docs/([\w-]+)\.md\)", readme))
    assert linked and linked <= set(PAGES)
    for name in PAGES:
        assert (DOCS / f"{name}.md").exists() or (DOCS / f"{name}.ipynb").exists(), name


def test_every_test_the_bad_input_table_names_exists():
    """docs/errors.md's table names, for every class of bad input, the test that checks it: each named
    test file exists in tests/unit/ and defines that test."""
    table = (DOCS / "errors.md").read_text(encoding="utf-8").split("## Every class of bad input")[1]
    named = re.findall(r"`(test_[\w]+\.py)::(test_\w+)`", table)
    assert len(named) >= 25
    for file, name in named:
        source = PROJECT_ROOT / "tests" / "unit" / file
        assert source.exists(), f"docs/errors.md names {file}, which does not exist"
        assert re.search(rf"^def {name}\(", source.read_text(encoding="utf-8"), re.M), f"{file} has no {name}"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built once for this module's tests: (exit code, stderr, output folder)."""
    pytest.importorskip("sphinx", reason="the docs extra is not installed (pip install -e '.[docs]')")
    pytest.importorskip("myst_nb", reason="the docs extra is not installed (pip install -e '.[docs]')")
    tmp = tmp_path_factory.mktemp("docs")
    out = tmp / "html"
    doctrees = tmp / "doctrees"
    cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q", "-d", str(doctrees),
           str(DOCS), str(out)]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp)
    return proc.returncode, proc.stderr, out


def test_the_site_builds_with_warnings_as_errors(site):
    code, stderr, out = site
    assert code == 0, stderr[-4000:]
    for name in PAGES:
        assert (out / f"{name}.html").is_file(), name
    api = (out / "api.html").read_text(encoding="utf-8")
    assert "bcaco.plan" in api and "bcaco.load_map" in api and "InputError" in api
    bcaco_page = (out / "bcaco.html").read_text(encoding="utf-8")
    assert "eq. 7" in bcaco_page or "eq. (7)" in bcaco_page  # the algorithm page with the paper's equations
    notebook = (out / "quickstart.html").read_text(encoding="utf-8")
    assert "data:image/png" in notebook or "<img" in notebook  # executed: its figures are there


def test_the_site_carries_its_own_mathjax(site):
    """The pages load MathJax from the site itself (``_static/mathjax``), not from a CDN."""
    code, stderr, out = site
    assert code == 0, stderr[-4000:]
    page = (out / "bcaco.html").read_text(encoding="utf-8")
    scripts = re.findall(r'<script[^>]*src="([^"]*mathjax[^"]*)"', page, re.I)
    assert scripts and all(not s.startswith(("http:", "https:", "//")) for s in scripts), scripts
    assert (out / "_static" / "mathjax" / "tex-chtml.js").is_file()


def test_the_equations_render_in_a_browser_without_network(site, browser):
    """Opened in Chromium with the network cut, the BC-ACO page's equations are typeset by MathJax
    (``mjx-container`` elements), none left as raw TeX."""
    from selenium.webdriver.support.ui import WebDriverWait

    code, stderr, out = site
    assert code == 0, stderr[-4000:]
    browser.get((out / "bcaco.html").resolve().as_uri())
    count = "return document.querySelectorAll('mjx-container').length"
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(count) > 0)
    maths = browser.execute_script("return document.querySelectorAll('.math').length")
    assert maths > 0
    assert browser.execute_script(count) >= maths  # every maths element typeset
    text = browser.execute_script("return document.body.innerText")
    assert "\\frac" not in text and "$$" not in text
