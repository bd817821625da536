"""Sphinx configuration of the mountopt manual.

Build it (from the repository root, with ``pip install -e ".[docs]"``)::

    python -m sphinx -W --keep-going -n -b html docs docs/_build/html

The API reference, the CLI reference, the notebook gallery and the figures of
``mountopt reproduce`` are generated at build time by ``docs/_ext/mountopt_docs.py``
from the package itself (each subpackage's ``__all__``, the argparse parser,
``notebooks/``), so nothing here names a module path that could move.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import mountopt  # noqa: E402

project = "mountopt"
author = "the mountopt developers"
copyright = "the mountopt developers"  # noqa: A001 - Sphinx's name
release = mountopt.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
    "mountopt_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "Thumbs.db", ".DS_Store"]
templates_path: list[str] = []

# --- the theme ---------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"mountopt {release}"
html_theme_options = {
    "navigation_depth": 2,
    "header_links_before_dropdown": 8,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_static_path: list[str] = []
html_show_sourcelink = False

# --- MyST and the notebooks ----------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
# The notebooks are rendered as committed (no outputs) and not executed here: the test suite
# executes every one of them (tests/test_notebooks.py), and CI's time goes to that run.
nb_execution_mode = "off"
nb_merge_streams = True

# --- autodoc and numpydoc ------------------------------------------------------------------
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "signature"
autodoc_class_signature = "separated"
autodoc_preserve_defaults = True
autosummary_generate = False          # the stubs are written by mountopt_docs from __all__
python_use_unqualified_type_names = True
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# --- warnings ------------------------------------------------------------------------------
nitpicky = True
# Third-party types seen in signatures and docstrings: there is no intersphinx here (the
# build must work offline), so references into these libraries cannot resolve. Every
# mountopt name must resolve; mountopt_docs maps an implementation path (a module that
# may be renamed) to the public page of the same object.
nitpick_ignore_regex = [
    ("py:.*", r"(numpy|np|numpy\.typing|npt|casadi|ca|pandas|pd|matplotlib|mpl|scipy|"
              r"distributed|dask|concurrent\.futures|ipywidgets|widgets|pint|tqdm|"
              r"argparse|collections\.abc|typing|types|pathlib|os|io|json|threading|"
              r"multiprocessing|dataclasses|enum)(\..*)?"),
    # Python's own names as written in annotations and numpydoc type fields.
    ("py:.*", r"(Path|PathLike|Callable|Iterable|Iterator|Sequence|Mapping|"
              r"MutableMapping|Any|Literal|ArrayLike|NDArray|DataFrame|Axes|Figure|"
              r"Executor|Future|Client|SX|MX|DM|Function|ndarray|Namespace|"
              r"ArgumentParser|TextIO|Enum|Self)"),
]
# A method that overrides a library's (an Executor's submit) keeps its own docstring or none.
autodoc_inherit_docstrings = False
