"""Sphinx configuration of bcaco's documentation site (``make docs`` builds it into docs/_build/html).

The pages are MyST markdown (the same files read on GitHub), the API reference comes from the docstrings
(autodoc + napoleon), and the quick-start notebook is rendered by myst-nb. The build is offline, and so is
the site: no intersphinx, no remote images or fonts, MathJax copied into it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))  # the source in this checkout, installed or not

from bcaco import __version__  # noqa: E402  (after the path above)

project = "bcaco"
author = "bcaco developers"
copyright = "bcaco developers, MIT licence"
release = version = __version__

# sphinx-mathjax-offline: the site carries its own MathJax (_static/mathjax), read offline as well as online
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx-mathjax-offline"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]

# MyST: $...$ and $$...$$ render as maths; headings get anchors so pages can link to sections
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# myst-nb: the notebook is stored without outputs; it runs in the build (about 10 s with numba's cache
# warm). BCACO_DOCS_EXECUTE=off renders it without running it.
nb_execution_mode = "off" if os.environ.get("BCACO_DOCS_EXECUTE") == "off" else "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True

html_theme = "furo"
html_title = f"bcaco {release}"
html_static_path: list[str] = []
