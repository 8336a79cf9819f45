"""Sphinx configuration of the dsfem documentation (``make docs``).

Offline by design: no intersphinx, no theme or font fetched; the default theme ships with
Sphinx. Warnings are errors (``-W``) and references are checked (``-n``); references into
third-party packages (NumPy, SciPy, matplotlib, Dask, the standard library's typing helpers)
cannot be resolved without intersphinx and are listed in ``nitpick_ignore_regex`` instead.
"""

from __future__ import annotations

import io
import logging
import re

import dsfem  # the installed package (make venv installs it editable), generated kernels included

project = "dsfem"
author = "the dsfem developers"
copyright = "the dsfem developers"
release = dsfem.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinxarg.ext",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "tutorials/*.py"]
# A code block that Pygments cannot lex as its stated language (JSON with "..." for elided
# values) is shown without highlighting, not a failed build.
suppress_warnings = ["misc.highlighting_failure"]
# The toctrees of guide/, tutorials/, theory/ and validation/ end in a glob that picks up pages
# added there; a glob that finds nothing new is not a warning (_EmptyGlob below).

# MyST: ::: fences, definition lists, heading anchors for links. Formulas are written in
# Unicode, as in the code's comments, so that pages need no MathJax from the network.
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# The API reference. The docstrings are prose that says what a function does and its units;
# where one has numpydoc sections ("Parameters" over a line of dashes) napoleon's numpydoc
# reader formats it (setup() below). It is not applied to the rest: napoleon reads any
# attribute docstring "words (x): more" as a type "words (x)", which is prose here. Prose that
# is not valid reStructuredText (|x| for a magnitude, an indented formula under a sentence) is
# shown verbatim, as written, rather than misread or failing the build.
# every public module of the package, found by walking it (docs/api.md): a module that moves
# or appears is documented without editing the docs
templates_path = ["_templates"]
autosummary_generate = True
autosummary_ignore_module_all = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
# every public name a module defines (not only its __all__, which lists what it re-exports too)
autodoc_default_options = {"members": True, "undoc-members": True, "ignore-module-all": True}

nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(np|numpy|scipy|matplotlib|dask|distributed|numba)(\..*)?"),
    (r"py:.*", r"(pathlib\.)?Path|os\.PathLike"),
    (r"py:.*", r".*\._[A-Za-z].*"),  # private helpers named in annotations
    (r"py:.*", r"'?tuple\[.*"),  # string annotations the Python domain splits at the comma
    (r"py:.*", r"(typing|collections\.abc|argparse|concurrent\.futures)\..*"),
    (r"py:.*", r"(Callable|Sequence|Iterable|Mapping|Iterator|NamedTuple|Any|Literal)"),
    (r"py:.*", r"(NDArray|ArrayLike|Figure|Axes|Client|Future)"),
]

html_theme = "alabaster"
html_title = f"dsfem {release}"
html_static_path: list[str] = []


_NUMPYDOC_SECTIONS = {"Parameters", "Returns", "Yields", "Raises", "Attributes", "Examples",
                      "Notes", "See Also", "References", "Other Parameters", "Warns"}


def _numpydoc_sections(app, what, name, obj, options, lines):
    """Format numpydoc sections with napoleon, only in docstrings that have them."""
    has_section = any(
        line.strip() in _NUMPYDOC_SECTIONS and nxt.strip() and set(nxt.strip()) == {"-"}
        for line, nxt in zip(lines, lines[1:])
    )
    if not has_section or what not in {"function", "method", "class", "exception", "module"}:
        return
    from sphinx.ext.napoleon import Config
    from sphinx.ext.napoleon.docstring import NumpyDocstring

    config = Config(napoleon_use_param=True, napoleon_use_rtype=True)
    lines[:] = NumpyDocstring(lines, config, app, what, name, obj, options).lines()


_ROLE = re.compile(r":[\w:.+-]+:`")


def _is_clean_rst(lines: list[str]) -> bool:
    """Whether docutils parses the docstring without a warning (Sphinx roles read as plain)."""
    from docutils.core import publish_doctree

    stream = io.StringIO()
    probe = _ROLE.sub("`", "\n".join(lines))
    publish_doctree(probe, settings_overrides={"report_level": 2, "halt_level": 5,
                                               "warning_stream": stream})
    return not stream.getvalue()


def _verbatim_unless_rst(app, what, name, obj, options, lines):
    if lines and not _is_clean_rst(lines):
        lines[:] = ["::", ""] + ["   " + line for line in lines] + [""]


class _EmptyGlob(logging.Filter):
    """A toctree glob that finds no page is not a warning: the guide, tutorials, theory and
    validation toctrees end in a glob for the pages other work adds, and may find none."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "didn't match any documents" not in record.getMessage()


#: the layers bottom first (src/dsfem/__init__.py); a package not listed here follows them
LAYER_ORDER = ["errors", "io", "distributed", "model", "laws", "reduction", "dynamics", "analysis",
               "cli"]


def _packages() -> list[str]:
    """dsfem's top-level modules and packages, the layers in order (the kernels excluded)."""
    import pkgutil

    names = [m.name for m in pkgutil.iter_modules(dsfem.__path__)
             if not m.name.startswith("_") and m.name != "generated"]
    rank = {n: i for i, n in enumerate(LAYER_ORDER)}
    return [f"dsfem.{n}" for n in sorted(names, key=lambda n: (rank.get(n, len(rank)), n))]


def _write_api_index() -> None:
    """docs/_api/layers.rst: the autosummary of every package, written before Sphinx reads the
    sources (autosummary reads the files themselves, so the list cannot be filled in later)."""
    from pathlib import Path

    lines = ["Modules by layer", "================", "", ".. autosummary::", "   :toctree: .",
             "   :recursive:", "", "   dsfem"] + [f"   {p}" for p in _packages()]
    path = Path(__file__).parent / "_api" / "layers.rst"
    path.parent.mkdir(exist_ok=True)
    text = "\n".join(lines) + "\n"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


_write_api_index()


def setup(app):
    app.connect("autodoc-process-docstring", _numpydoc_sections)
    app.connect("autodoc-process-docstring", _verbatim_unless_rst, priority=900)
    logging.getLogger("sphinx.sphinx.directives.other").addFilter(_EmptyGlob())
