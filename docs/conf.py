"""Sphinx configuration of the aeroelastic-jsbsim documentation.

Build it from the repository root with ``python -m sphinx -W -b html docs docs/_build/html``
(the ``docs`` extra installs what it needs). Warnings are errors in CI: a broken reference, a
docstring that does not parse or a gallery example that fails stops the build.
"""

from __future__ import annotations

import os
import re
import sys
import warnings
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))  # the checkout's package, not an installed copy
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import aeroelastic_jsbsim  # noqa: E402

project = "aeroelastic-jsbsim"
author = "the aeroelastic-jsbsim authors"
copyright = "the aeroelastic-jsbsim authors"  # noqa: A001
release = aeroelastic_jsbsim.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "cli_reference",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_ext", "examples/README.rst", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
# Markdown pages link to the repository's files (scripts, tests, aircraft folders) by relative
# path; those are not documents of the site, so MyST leaves them as plain links.
suppress_warnings: list[str] = []
# Every cross-reference must resolve, to the package's own objects as to the pages: a stale
# :func:`old_module.name` in a docstring fails the build like a broken :doc: link. Objects of
# other libraries are not linked (no intersphinx: the build runs offline).
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|scipy|collections|os|pathlib|argparse|typing|jsbsim|control|dask|distributed)(\..*)?")
]
# Every cross-reference resolves: fix a new unresolved one (a ``~.suffix`` reference, or a literal
# for an undocumented attribute) rather than listing it here.
nitpick_ignore = []

# API reference: autosummary over the subpackages, numpydoc for the docstrings.
autosummary_generate = True
autosummary_imported_members = False
# every public function of a module, whether or not its __all__ names it
autodoc_default_options = {"members": True, "member-order": "bysource", "ignore-module-all": True}
autodoc_typehints = "none"  # numpydoc's Parameters carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": str(DOCS / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "write_computation_times": False,  # each example page gives its own running time
}

html_theme = "alabaster"
html_title = f"aeroelastic-jsbsim {release}"
html_static_path = []
templates_path = ["_templates"]

# A docstring numpydoc cannot parse (an unknown section, a malformed list) is an error.
warnings.filterwarnings("error", category=UserWarning, module=r"numpydoc\.docscrape")

_LITERAL = re.compile(r"(``.*?``|`[^`]*`_?|:math:`[^`]*`)")
_SINGULAR = {"Example": "Examples", "Note": "Notes", "Reference": "References"}


def _plain_text_for_rst(app, what, name, obj, options, lines):
    """Docstrings write |x| for magnitudes, as plain text does; reST would read a substitution.

    Escape each ``|`` outside literals and roles, and accept the singular section titles
    (``Example``) as numpydoc's plural ones. Runs before numpydoc (priority 400).
    """
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped in _SINGULAR and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"}:
            lines[i] = line.replace(stripped, _SINGULAR[stripped])
            lines[i + 1] = lines[i + 1].replace(lines[i + 1].strip(), "-" * len(_SINGULAR[stripped]))
            continue
        if "|" not in line or stripped.startswith(("+-", "+=")):
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if k % 2 else p.replace("|", r"\|") for k, p in enumerate(parts))


def setup(app):
    """Connect the docstring filter."""
    app.connect("autodoc-process-docstring", _plain_text_for_rst, priority=400)
