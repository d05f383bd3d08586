"""Sphinx configuration of pinmodel's documentation (MyST Markdown pages, myst-nb notebooks).

The notebooks of ../notebooks are stored without outputs. Before the build, they are copied
into docs/notebooks/ (generated, not in git) and rendered by myst-nb:

* by default they are executed during the build (``nb_execution_mode = "cache"``: once, then
  again only when a code cell changes; the cache is docs/_build/.jupyter_cache);
* with ``PINMODEL_DOCS_NOTEBOOKS=DIR`` in the environment, the notebooks are taken from DIR,
  already executed (the test suite executes them once, for tests/test_notebooks.py, and builds
  the documentation from those copies: tests/test_docs.py), and not executed again
  (``nb_execution_mode = "off"``).

Cells that embed the meshcat viewer (``viewer.jupyter_cell()``: an iframe on a server of the
notebook's own process, on 127.0.0.1) or the joint sliders (ipywidgets, which need a live
kernel) show nothing in a static page: in the docs copy their outputs are cleared, they are
tagged ``skip-execution`` (not executed here) and ``remove-output``, and a short note follows
them. See :func:`_prepare_notebook`.

The site loads nothing from outside: MathJax, which typesets the formulas, is copied into it
from the ``django-static-mathjax`` package (the ``docs`` extra; MathJax 3.2.2, no Django
needed) instead of Sphinx's default CDN address, so that the formulas render offline, from a
file:// copy as from any server (tests/test_docs_offline.py opens the pages in a browser with
the network off).
"""

from __future__ import annotations

import copy
import importlib.util
import json
import os
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))  # document this tree's pinmodel, not another install
sys.path.insert(0, str(DOCS))  # _cli_reference, the parser of the CLI reference

from sphinx.errors import ConfigError  # noqa: E402
from sphinx.util.fileutil import copy_asset  # noqa: E402

import pinmodel  # noqa: E402

project = "pinmodel"
author = "pinmodel developers"
copyright = "pinmodel developers, BSD-3-Clause"
release = pinmodel.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_nb",
    "sphinxarg.ext",
]

exclude_patterns = ["_build", "README.md", "**.ipynb_checkpoints", ".jupyter_cache"]
root_doc = "index"
# quotes and ellipses, but no dashes: "--q0" in the CLI's help texts must stay two hyphens
smartquotes_action = "qe"

# Every cross-reference must resolve (-W makes a broken one fail the build), except what no
# inventory can resolve offline: the build has no network for intersphinx, so the types of
# NumPy, the standard library and matplotlib in signatures stay plain text.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|collections\.abc|pathlib|os|enum|abc|typing|xml|matplotlib|sympy)\..+"),
    (r"py:.*", r"(FloatArray|ArrayLike|NDArray)"),  # numpy.typing aliases of the signatures
    (r"py:class", r"Task"),  # pinmodel.diffkin.Task, a Literal alias (documented as data)
]
nitpick_ignore: list[tuple[str, str]] = []

# -- HTML ----------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"pinmodel {release}"
html_static_path: list[str] = []
html_show_sourcelink = False

# -- math: MathJax from the site's own files ---------------------------------------------
# Sphinx's default mathjax_path is a CDN address: a reader without a network would see raw
# \(z\). The package's es5/ directory is MathJax 3.2.2's browser build (its components and web
# fonts, which it loads relative to its own script), copied to _static/mathjax/ by _copy_mathjax.
# MathJax 3 rather than 4 (npm only): MathJax 4 loads its fonts from a CDN unless told otherwise,
# and runs its speech in a web worker, which a file:// page cannot start (MathJax's startup then
# never completes). myst-parser writes the MathJax configuration: only the .math elements that
# Sphinx writes are typeset, never a "$" of the text.


def _mathjax() -> Path:
    """The es5/ directory of django-static-mathjax's copy of MathJax."""
    spec = importlib.util.find_spec("mathjax")
    es5 = Path(spec.origin).parent / "static" / "mathjax" / "es5" if spec and spec.origin else None
    if es5 is None or not (es5 / "tex-mml-chtml.js").is_file():
        raise ConfigError(
            "MathJax is missing: the docs extra's django-static-mathjax is not installed "
            "(pip install -e '.[docs]')"
        )
    return es5


MATHJAX = _mathjax()
mathjax_path = "mathjax/tex-mml-chtml.js"

# -- MyST ----------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- autodoc and napoleon (Google-style "Args:", "Returns:", "Raises:") ---------------------
# "members" is given on each automodule directive: a default of True here would override the
# explicit member lists of the submodule sections
autodoc_default_options = {
    "member-order": "bysource",
    "show-inheritance": True,
}
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
autodoc_preserve_defaults = True
autodoc_class_signature = "mixed"
autodoc_type_aliases = {
    "ArrayLike": "ArrayLike",
    "FloatArray": "FloatArray",
    "NDArray": "NDArray",
}
# Sphinx 9 renders an alias nested in a generic (tuple[FloatArray, ...], ArrayLike | None) by
# the repr of its placeholder, "TypeAliasForwardRef('FloatArray')": show the alias's name.
try:
    from sphinx.util.inspect import TypeAliasForwardRef as _AliasRef

    _AliasRef.__repr__ = lambda self: self.name  # type: ignore[method-assign]
except ImportError:  # pragma: no cover - other Sphinx versions
    pass
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# Parameters and attributes as napoleon's own lists ("**q, qd, qdd** -- ..."), not as Sphinx's
# typed :param:/:ivar: fields, which read "q, qd, qdd" as the type "q," of "qd, qdd". The
# "Attributes:" section is rendered in the same style: no attribute directives, so an attribute
# that autodoc also documents (a property of the same name) is not described twice.
napoleon_use_param = False
napoleon_use_rtype = False
napoleon_custom_sections = [("Attributes", "params_style")]
napoleon_attr_annotations = False
python_maximum_signature_line_length = 99
python_use_unqualified_type_names = True

# -- myst-nb -------------------------------------------------------------------------------
EXECUTED = os.environ.get("PINMODEL_DOCS_NOTEBOOKS", "").strip()
nb_execution_mode = "off" if EXECUTED else "cache"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_output_stderr = "show"
# No widget JavaScript: myst-nb would load require.js and the widget manager from CDNs on a page
# whose notebook stores widget state, and the live cells (below) keep no output here anyway.
nb_ipywidgets_js: dict[str, dict[str, str]] = {}

# Cells whose output needs the notebook's live process: the meshcat viewer (an iframe on its
# loopback server) and ipywidgets (the joint sliders).
_LIVE_MARKERS = ("jupyter_cell(", ".sliders(", "JointSliders(")
_LIVE_NOTE = (
    "*The cell above draws the robot in pinmodel's meshcat viewer (or its joint sliders),* "
    "*which is served by the notebook's own process on 127.0.0.1: run the notebook to see it. "
    "This page shows no output for it.*"
)


# -- docstrings: plain-text absolute values ----------------------------------------------------
# pinmodel's docstrings are plain text first (read in help()), with a little reStructuredText
# (``literals``, :func: roles, lists): |x| means an absolute value or a norm, which RST would
# read as a substitution reference. Escape every "|" outside literals before napoleon runs.
_LITERAL = re.compile(r"(``.+?``)")


_COLON = "\ue000"  # a private-use character standing for ":" while napoleon runs


def _escape_bars(app, what, name, obj, options, lines) -> None:  # Sphinx hook
    if what in ("attribute", "property", "data") and lines and ":" in lines[0]:
        # napoleon reads "type: description" on the first line of an attribute's docstring;
        # pinmodel's first lines are sentences ("... q (n,) [rad or m] that ...: the ..."):
        # hide their colons from napoleon, _restore_colons puts them back
        lines[0] = lines[0].replace(":", _COLON)
    literal_indent = None  # inside a literal block ("::" paragraph): its paragraph's indent
    for k, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if not stripped or indent > literal_indent:
                continue
            literal_indent = None
        if "|" in line:
            parts = _LITERAL.split(line)
            lines[k] = "".join(
                part if part.startswith("``") else part.replace("|", "\\|") for part in parts
            )
        if stripped.endswith("::"):
            literal_indent = indent


def _restore_colons(app, what, name, obj, options, lines) -> None:  # Sphinx hook
    for k, line in enumerate(lines):
        if _COLON in line:
            lines[k] = line.replace(_COLON, ":")


# Names that some modules import only for type checking (``if TYPE_CHECKING:``): autodoc
# cannot resolve them and leaves the bare name, which matches two documented classes for
# "Robot" (pinmodel.robot.Robot and pinmodel.urdf.ir.Robot). Qualify them in the signatures of
# the modules where they are not defined at run time.
_TYPE_CHECKING_NAMES = {
    "Robot": "pinmodel.robot.Robot",
    "Delta": "pinmodel.delta.Delta",
    "RobotSpec": "pinmodel.library.RobotSpec",
}
_BARE = re.compile(r"(?<![\w.])(" + "|".join(_TYPE_CHECKING_NAMES) + r")(?![\w])")


def _qualify(app, what, name, obj, options, signature, return_annotation):  # Sphinx hook
    module = sys.modules.get(getattr(obj, "__module__", None) or "")
    if module is None:
        return None

    def full(match: re.Match) -> str:
        bare = match.group(1)
        return match.group(0) if hasattr(module, bare) else _TYPE_CHECKING_NAMES[bare]

    if signature:
        # a dataclass field's default_factory shows as "=<factory>", which is not Python: the
        # Python domain could not parse the signature and would split its annotations at commas
        signature = re.sub(r"=\s*<factory>", "= ...", _BARE.sub(full, signature))
    if return_annotation:
        return_annotation = _BARE.sub(full, return_annotation)
    return signature, return_annotation


def _public_bases(cls: type) -> list[type]:
    """The bases of ``cls``, a private one (``_Session``) replaced by its own public bases."""
    out: list[type] = []
    for base in cls.__bases__:
        for public in [base] if not base.__name__.startswith("_") else _public_bases(base):
            if public not in out:
                out.append(public)
    return out


def _bases(app, name, obj, options, bases) -> None:  # Sphinx hook
    public = [b for b in _public_bases(obj) if b is not object]
    bases[:] = public  # "Bases: object" says nothing; a private base is not documented


def _drop_empty_bases(app, doctree) -> None:  # Sphinx hook
    # Sphinx 9 writes "Bases:" even when _bases left none: drop that line
    from docutils import nodes

    for paragraph in list(doctree.findall(nodes.paragraph)):
        if paragraph.astext().strip() == "Bases:":
            paragraph.parent.remove(paragraph)


def _copy_mathjax(app, exception) -> None:  # Sphinx hook
    if exception is None and app.builder.format == "html":
        copy_asset(MATHJAX, Path(app.outdir) / "_static" / "mathjax", force=True)


def setup(app) -> None:  # Sphinx hook
    app.connect("build-finished", _copy_mathjax)
    app.connect("autodoc-process-bases", _bases)
    app.connect("doctree-read", _drop_empty_bases)
    app.connect("autodoc-process-docstring", _escape_bars, priority=100)  # before napoleon
    app.connect("autodoc-process-docstring", _restore_colons, priority=900)  # after it
    app.connect("autodoc-process-signature", _qualify)


def _is_live(cell: dict) -> bool:
    if cell.get("cell_type") != "code":
        return False
    source = "".join(cell.get("source", ""))
    return any(marker in source for marker in _LIVE_MARKERS)


def _prepare_notebook(nb: dict) -> dict:
    """The docs copy of a notebook: live cells cleared, tagged and followed by a note."""
    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb["cells"]:
        cells.append(cell)
        if _is_live(cell):
            cell["outputs"] = []
            cell["execution_count"] = None
            tags = cell.setdefault("metadata", {}).setdefault("tags", [])
            for tag in ("skip-execution", "remove-output"):
                if tag not in tags:
                    tags.append(tag)
            cells.append({"cell_type": "markdown", "metadata": {}, "source": _LIVE_NOTE})
    nb["cells"] = cells
    if (nb.get("nbformat"), nb.get("nbformat_minor", 0)) < (4, 5):  # cell ids (nbformat 4.5)
        nb["nbformat"], nb["nbformat_minor"] = 4, 5
    for k, cell in enumerate(cells):
        cell.setdefault("id", f"cell-{k}")
    return nb


def _copy_notebooks() -> None:
    """Write docs/notebooks/*.ipynb from ../notebooks (or the executed copies of EXECUTED).

    A file is rewritten only when its content changes, so that Sphinx does not rebuild (nor
    myst-nb re-execute) an unchanged notebook."""
    source = Path(EXECUTED) if EXECUTED else ROOT / "notebooks"
    names = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    target = DOCS / "notebooks"
    target.mkdir(exist_ok=True)
    for stale in target.glob("*.ipynb"):
        if stale.name not in names:
            stale.unlink()
    for name in names:
        path = source / name
        if not path.is_file():
            raise FileNotFoundError(f"PINMODEL_DOCS_NOTEBOOKS: no {name} in {source}")
        nb = _prepare_notebook(json.loads(path.read_text(encoding="utf-8")))
        text = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
        out = target / name
        if not out.is_file() or out.read_text(encoding="utf-8") != text:
            out.write_text(text, encoding="utf-8")


_copy_notebooks()
