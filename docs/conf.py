"""Sphinx configuration of the railmbs documentation (built strict in CI: tests/test_docs.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / "_ext"))

project = "railmbs"
author = "railmbs developers"
copyright = "2026, railmbs developers"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.mathjax", "clihelp"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "five_classes", "_ext"]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False}
html_theme = "alabaster"
suppress_warnings = ["myst.header"]
nitpicky = False
