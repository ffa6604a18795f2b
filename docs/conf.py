"""Sphinx configuration of fuzzynav's documentation site (`make docs-site`).

Build it from the repository root with ``make docs-site``, that is
``python -m sphinx -c docs -W --keep-going -n -b html . build/site``, and open
``build/site/index.html``. ``tests/test_docs_site.py`` runs the same build with the
network cut off and fails on any warning.

Why Sphinx (with MyST and numpydoc) rather than MkDocs + mkdocstrings: the docstrings of
``src/fuzzynav`` are numpydoc written for Sphinx, with several hundred ``:func:``,
``:class:``, ``:mod:``, ``:meth:``, ``:attr:`` and ``:data:`` roles. Sphinx's nitpicky
mode (``-n``) resolves every one of them and, with ``-W``, fails on a target that does
not exist; docutils and numpydoc fail on a malformed section, table or inline markup.
mkdocstrings would print those roles as literal text and check none of them. MyST
resolves the links between the Markdown pages and their ``#anchors``
(``myst_heading_anchors``, with GitHub's slugs, so an anchor that works on GitHub works
here) and warns on a missing page, heading, image or local file. The theme (furo) ships
its assets in its wheel and no extension used here fetches anything (no intersphinx, no
linkcheck): the build needs no network, and the site needs none to be read.

Layout: the source directory is the repository root, restricted by ``include_patterns``
to ``README.md`` (the home page, unchanged, so its links to ``docs/...`` resolve as they
do on GitHub), ``docs/*.md``, the two pages of ``benchmarks/`` that the docs link to, and
``docs/api/`` (the API reference). This file is in ``docs/``, hence ``-c docs``.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))

project = "fuzzynav"
author = "fuzzynav developers"
copyright = "2026, fuzzynav developers"

extensions = ["myst_parser", "sphinx.ext.autodoc", "numpydoc"]

root_doc = "README"
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
include_patterns = [
    "README.md",
    "docs/*.md",
    "docs/api/**",
    # pages the docs link to (`../benchmarks/RESULTS.md`): part of the site, so checked too
    "benchmarks/README.md",
    "benchmarks/RESULTS.md",
]
templates_path = [str(HERE / "_templates")]

# --- Strictness ----------------------------------------------------------------------
# Every warning is an error (-W); nitpicky (-n) also warns on every cross-reference to a
# Python object that is not documented.
nitpicky = True
# The exceptions, all of them. Other projects' objects (`concurrent.futures.Executor`,
# `matplotlib.figure.Figure`...) cannot be resolved without their inventories, which
# intersphinx would download: references into these packages are not checked. A new
# package named in a docstring fails the build until it is added here.
_EXTERNAL = (
    "collections",
    "concurrent",
    "dataclasses",
    "matplotlib",
    "multiprocessing",
    "pathlib",
    "pettingzoo",
    "gymnasium",
    "pydantic",
    "scipy",
)
nitpick_ignore_regex = [
    (r"py:.*", rf"({'|'.join(_EXTERNAL)})(\..+)?"),
    # Sphinx writes the value of a type alias (`Number = Annotated[float,
    # BeforeValidator(_not_bool_float), ...]`) as "alias of ..." with a link for each part,
    # private validators included; they are not API.
    (r"py:class", r"fuzzynav\.scenario\._(not_bool_int|not_bool_float|within_range)"),
]
# Exceptions for single references, while a docstring being changed elsewhere is fixed:
# each one a (module whose page shows the docstring, role, target) triple, so that the
# same mistake anywhere else still fails (`_pending_fix` below). None are left.
_PENDING_FIXES: set[tuple[str, str, str]] = set()

# --- Markdown (README.md, docs/*.md) -------------------------------------------------
myst_heading_anchors = 4  # `[...](page.md#a-heading)` down to ####, GitHub's slugs
myst_enable_extensions = ["dollarmath"]

# --- API reference -------------------------------------------------------------------
# One page per module, docs/api/generated/MODULE.rst, written at the start of each build
# (`_write_api_pages`; git ignores the folder) and listed by docs/api/index.rst.
# TO ADD A MODULE TO THE REFERENCE, ADD ITS DOTTED NAME HERE (one line).
api_modules = [
    "fuzzynav",
    "fuzzynav.atomic",
    "fuzzynav.bench",
    "fuzzynav.bench.command",
    "fuzzynav.bench.report",
    "fuzzynav.bench.runner",
    "fuzzynav.bench.store",
    "fuzzynav.bench.suite",
    "fuzzynav.bench.tracking",
    "fuzzynav.bridges",
    "fuzzynav.bridges.irsim",
    "fuzzynav.bridges.ros",
    "fuzzynav.cli",
    "fuzzynav.cli_interop",
    "fuzzynav.config",
    "fuzzynav.console",
    "fuzzynav.controller_files",
    "fuzzynav.controllers",
    "fuzzynav.controllers.base",
    "fuzzynav.controllers.baselines",
    "fuzzynav.controllers.dwa",
    "fuzzynav.controllers.orca",
    "fuzzynav.controllers.paper",
    "fuzzynav.controllers.plus",
    "fuzzynav.crowd",
    "fuzzynav.envs",
    "fuzzynav.envs.core",
    "fuzzynav.envs.parallel",
    "fuzzynav.envs.single",
    "fuzzynav.errors",
    "fuzzynav.extras",
    "fuzzynav.families",
    "fuzzynav.fpmath",
    "fuzzynav.fuzzy",
    "fuzzynav.fuzzy.fast",
    "fuzzynav.fuzzy.inference",
    "fuzzynav.fuzzy.interop",
    "fuzzynav.fuzzy.interop.fcl",
    "fuzzynav.fuzzy.interop.fll",
    "fuzzynav.fuzzy.params",
    "fuzzynav.fuzzy.system",
    "fuzzynav.fuzzy.yaml_io",
    "fuzzynav.geometry",
    "fuzzynav.io",
    "fuzzynav.jit",
    "fuzzynav.kinematics",
    "fuzzynav.localisation",
    "fuzzynav.logtable",
    "fuzzynav.mapping",
    "fuzzynav.metrics",
    "fuzzynav.motion",
    "fuzzynav.notebook",
    "fuzzynav.perception",
    "fuzzynav.polygon_motion",
    "fuzzynav.plot",
    "fuzzynav.plot.animate",
    "fuzzynav.plot.fuzzy",
    "fuzzynav.plot.run",
    "fuzzynav.plot.tune",
    "fuzzynav.record",
    "fuzzynav.replay",
    "fuzzynav.reproducibility",
    "fuzzynav.runlog",
    "fuzzynav.scenario",
    "fuzzynav.sensor_layout",
    "fuzzynav.sensors",
    "fuzzynav.sim",
    "fuzzynav.sim.batch",
    "fuzzynav.sim.events",
    "fuzzynav.sim.log",
    "fuzzynav.sim.simulator",
    "fuzzynav.sim.streams",
    "fuzzynav.sim.sweep",
    "fuzzynav.simulate",
    "fuzzynav.spatial",
    "fuzzynav.stats",
    "fuzzynav.trajectory",
    "fuzzynav.tune",
    "fuzzynav.tune.command",
    "fuzzynav.tune.holdout",
    "fuzzynav.tune.objective",
    "fuzzynav.tune.runner",
    "fuzzynav.tune.search",
    "fuzzynav.tune.space",
    "fuzzynav.tune.store",
    "fuzzynav.version",
    "fuzzynav.world",
]
# A module that imports an optional package at its top (say a ROS bridge importing rclpy)
# cannot be imported here, and the build fails on it: import the package where it is used
# (as fuzzynav.extras.require does), or name it in autodoc_mock_imports.
autodoc_mock_imports: list[str] = []
# A module's page documents what its __all__ lists (or, without __all__, every public name
# it defines), with or without a docstring of its own (undoc-members: constants with
# their values, dataclass fields), so that the docstrings' `:data:` and `:attr:` roles
# have targets. A package's page documents the names it re-exports
# (`fuzzynav.fuzzy.evaluate`), which the docstrings also cite.
autodoc_default_options = {"members": True, "undoc-members": True, "member-order": "bysource"}
# The docstrings give every parameter's type, shape, unit and frame (numpydoc); the
# signatures' annotations (NDArray[np.float64], pydantic types...) would point at numpy's
# and pydantic's own documentation, which an offline build cannot link to.
autodoc_typehints = "none"
numpydoc_show_class_members = False  # autodoc documents the members once, in place
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# numpydoc's autodoc-process-signature handler replaces a signature with one written on a
# docstring's first line (a convention of C extensions; no fuzzynav docstring has one).
# It is switched off: under Sphinx 9.0 it breaks the build ("error while formatting
# signature ... list assignment index out of range") on a type alias that is callable
# (`fuzzynav.scenario.Point = tuple[Number, Number]`), and it costs time on every object.
# numpydoc connects it by name when it is set up, after this file runs.
import numpydoc.numpydoc as _numpydoc  # noqa: E402

_numpydoc.mangle_signature = lambda *args: None

# --- HTML ----------------------------------------------------------------------------
html_theme = "furo"
html_title = "fuzzynav"
# build/site/index.html sends the browser to the home page, README.html
html_additional_pages = {"index": "redirect.html"}

# --- Navigation ----------------------------------------------------------------------
# The site's table of contents, in README's order. README.md is the home page and stays
# plain Markdown (GitHub shows it), so the toctree is appended to it at build time
# (`_add_toctree` below) rather than written in it. Every docs/*.md page must be listed
# here: Sphinx warns (and -W fails) on a page in no toctree, and tests/test_docs_site.py
# compares this list with docs/*.md.
NAV: dict[str, list[str]] = {
    "Documentation": [
        "docs/results",
        "docs/deviations",
        "docs/scenarios",
        "docs/controllers",
        "docs/simulator",
        "docs/rl",
        "docs/interop",
        "docs/watching",
        "docs/navigator",
        "docs/benchmark",
        "docs/benchmark-standard-tables",
        "docs/tuning",
        "docs/metrics",
        "docs/reproducibility",
        "docs/ros",
        "docs/dask",
        "docs/irsim",
        "docs/performance",
    ],
    "Benchmarks": ["benchmarks/README", "benchmarks/RESULTS"],
    "API reference": ["docs/api/index"],
}


def _add_toctree(app: object, docname: str, source: list[str]) -> None:
    """Append the hidden toctrees of `NAV` to the home page as Sphinx reads it."""
    if docname != root_doc:
        return
    for caption, pages in NAV.items():
        entries = "\n".join(f"/{page}" for page in pages)
        source[0] += f"\n\n```{{toctree}}\n:hidden:\n:caption: {caption}\n\n{entries}\n```\n"


def _write_api_pages(app) -> None:  # app: sphinx.application.Sphinx
    """Write docs/api/generated/MODULE.rst for each of `api_modules`, remove the others.

    A page whose text is unchanged is not rewritten, so an incremental build rereads
    only what changed.
    """
    folder = Path(app.srcdir) / "docs" / "api" / "generated"
    folder.mkdir(parents=True, exist_ok=True)
    wanted = {
        f"{name}.rst": f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n"
        for name in app.config.api_modules
    }
    for path in folder.glob("*.rst"):
        if path.name not in wanted:
            path.unlink()
    for file_name, text in wanted.items():
        path = folder / file_name
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")


def _pending_fix(app, env, node, contnode):  # app: sphinx.application.Sphinx
    """Leave a reference of `_PENDING_FIXES` unlinked, without a warning."""
    key = (node.get("py:module"), node.get("reftype"), node.get("reftarget"))
    if node.get("refdomain") == "py" and key in _PENDING_FIXES:
        return contnode
    return None


def setup(app) -> dict[str, bool]:  # app: sphinx.application.Sphinx
    # `-D api_modules=fuzzynav.geometry,fuzzynav.io` builds the reference of those only
    app.add_config_value("api_modules", [], "env", types=frozenset({list}))
    app.connect("builder-inited", _write_api_pages)
    app.connect("source-read", _add_toctree)
    app.connect("missing-reference", _pending_fix)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
