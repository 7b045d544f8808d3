"""Sphinx configuration of grasp-opt's documentation (``make docs``).

Stack: Sphinx + MyST (Markdown pages) + myst-nb (the notebooks, executed at build time) +
autodoc/napoleon (the API reference) + sphinx-argparse (the CLI reference, from the parser in
``grasp_opt/cli.py``) + furo. ``_ext/grasp_docs.py`` writes the tables generated from the
registries and copies the notebooks before any page is read.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(ROOT))  # the checkout's grasp_opt, also when it is not installed

import grasp_opt  # noqa: E402

project = "grasp-opt"
author = "grasp-opt developers"
copyright = "2026, grasp-opt developers"
release = version = grasp_opt.__version__

extensions = [
    "myst_nb",  # MyST Markdown pages and notebooks (it loads myst_parser itself)
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinxarg.ext",
    "grasp_docs",
]

exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints", "README.md", "tables"]  # tables: included by the pages
# docs/*.png and *.gif are referenced from the pages (and the README) where they are
html_theme = "furo"
html_title = f"grasp-opt {release}"
html_static_path: list[str] = []

# --- MyST ------------------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 4  # [text](page.md#a-heading) links, as on GitHub
suppress_warnings = ["myst.header"]  # pages moved from the README start a level below a title at times

# --- myst-nb: each notebook executed once, at build time, cached in the build folder ----------
# "cache": a notebook runs again only when its code changes (jupyter-cache, keyed on the code
# cells), so a rebuild of unchanged notebooks costs nothing; a failing assert fails the build.
nb_execution_mode = os.environ.get("GRASP_OPT_NB_EXECUTION", "cache")
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# --- autodoc -----------------------------------------------------------------------------------
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
napoleon_google_docstring = True
napoleon_numpy_docstring = False
