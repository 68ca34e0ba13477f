"""Sphinx configuration of the scarapid documentation (``make docs``: warnings are errors)."""

from __future__ import annotations

import os
import re
from importlib.metadata import version as _version

os.environ.setdefault("MPLBACKEND", "Agg")

project = "scarapid"
author = "scarapid developers"
copyright = "2026, scarapid developers"
release = _version("scarapid")
version = release

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip", "gallery/*.json"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autosummary_generate = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "show_memory": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
}

html_theme = "furo"
html_title = f"scarapid {release}"
html_static_path: list[str] = []

# The docstrings write absolute values as |x| (|e(t_f)|, |sin(beta2 - beta1)|), which reStructuredText
# would read as substitutions: escape the bars outside inline literals.
_ABS = re.compile(r"(?<![\\`|])\|(?=[^\s|])([^|`\n]*?[^\s|\\])\|(?![|`])")


def _escape_bars(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        if "``" in line:
            parts = line.split("``")
            lines[i] = "``".join(_ABS.sub(r"\\|\1\\|", p) if k % 2 == 0 else p for k, p in enumerate(parts))
        else:
            lines[i] = _ABS.sub(r"\\|\1\\|", line)


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)
