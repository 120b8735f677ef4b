"""Sphinx configuration of railsim's documentation site (``make docs``).

The user guide and the model are Markdown (MyST); the API reference is generated
from the docstrings (autodoc, autosummary, numpydoc); the gallery's scripts in
``examples/`` run at every build (sphinx-gallery). Warnings are errors (``-W``).
"""

import os
from importlib.metadata import version as _version

os.environ.setdefault("MPLBACKEND", "agg")  # the gallery's figures, without a display

project = "railsim"
author = "the railsim authors"
copyright = "the railsim authors"
release = _version("railsim")
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
# examples/ holds the gallery's sources (sphinx-gallery renders them into auto_examples/).
exclude_patterns = ["_build", "examples", "**/.ipynb_checkpoints"]
# `name` in a docstring links to that object where it is documented, else shows as code.
default_role = "py:obj"

# --- Markdown (MyST) ---
myst_enable_extensions = ["colon_fence", "dollarmath", "amsmath"]
myst_heading_anchors = 4  # [Readings of the paper](#readings-of-the-paper) in model.md

# --- API reference ---
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "member-order": "bysource", "special-members": "__getitem__"}
autodoc_typehints = "none"  # numpydoc's Parameters sections say the types
numpydoc_show_class_members = False  # the class template lists the methods and properties
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
# Types in the Parameters and Returns sections link to railsim's classes (by their short names).
numpydoc_xref_param_type = True
numpydoc_xref_ignore = "all"  # other words of a type ("ndarray of float, shape (n,)") stay text


def _xref_aliases():
    import inspect

    import railsim

    names = {name: f"railsim.{name}" for name in railsim.__all__ if inspect.isclass(getattr(railsim, name))}
    returned = {"Mode": "railsim.linear.stability.Mode", "FloorPoints": "railsim.ride.response.FloorPoints",
                "DiagramBranch": "railsim.cycles.hopf.DiagramBranch", "Branch": "railsim.cycles.continuation.Branch",
                "Orbit": "railsim.cycles.continuation.Orbit", "Fold": "railsim.cycles.continuation.Fold",
                "HuntingRun": "railsim.cycles.nonlinear.HuntingRun", "Profile": "railsim.contact.profiles.Profile",
                "TimeDomainResult": "railsim.cycles.nonlinear.TimeDomainResult",
                "ContactGeometry": "railsim.contact.geometry.ContactGeometry",
                "ConicityCurve": "railsim.contact.conicity.ConicityCurve",
                "ContactTables": "railsim.contact.tables.ContactTables",
                "VehicleModel": "railsim.model.assembly.VehicleModel",
                "RideSensors": "railsim.model.assembly.RideSensors"}
    errors = {"NoBifurcation": "railsim.cycles.hopf.NoBifurcation", "NotFound": "railsim.cycles.critical.NotFound",
              "HuntingNotFound": "railsim.cycles.nonlinear.HuntingNotFound",
              "NewtonFailure": "railsim.cycles.continuation.NewtonFailure"}
    # numpydoc's own aliases point into Python's and numpy's inventories (float, bool, array_like):
    # this site reads no other site's inventory, so they stay words.
    from numpydoc.xref import DEFAULT_LINKS

    words = {word: word for word in DEFAULT_LINKS}
    return {**words, **names, **returned, **errors}


numpydoc_xref_aliases = _xref_aliases()

# --- Gallery ---


class ObjectFigures:
    """Scrape the figures railsim's ``plot()`` methods return.

    They are made by matplotlib's object API, without pyplot, so sphinx-gallery's matplotlib
    scraper does not see them: this one shows every Figure left in an example's namespace by a
    block that was not shown before (figures pyplot manages are left to the matplotlib scraper).
    """

    def __repr__(self):
        return "ObjectFigures"

    def __reduce__(self):  # conf.py is no importable module: the pickled environment keeps the name
        return (str, (repr(self),))

    def __call__(self, block, block_vars, gallery_conf):
        import weakref

        from matplotlib.figure import Figure
        from sphinx_gallery.scrapers import figure_rst

        shown = block_vars.setdefault("railsim_shown_figures", weakref.WeakSet())
        rst = []
        for value in list(block_vars["example_globals"].values()):
            if isinstance(value, Figure) and value.canvas.manager is None and value not in shown:
                path = next(block_vars["image_path_iterator"])
                value.savefig(path)
                shown.add(value)
                rst.append(figure_rst([path], gallery_conf["src_dir"]))
        return "".join(rst)


sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "plot_gallery": "True",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "image_scrapers": (ObjectFigures(), "matplotlib"),
    "matplotlib_animations": False,
    "min_reported_time": 1,
    "show_memory": False,
    "line_numbers": False,
}

# --- HTML ---
html_theme = "pydata_sphinx_theme"
html_title = "railsim"
html_static_path = ["_static"]
html_css_files = ["site-layout.css"]
html_theme_options = {
    "navbar_align": "left",
    "navbar_center": ["site-sections.html"],
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "show_prev_next": True,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "**": ["site-toc.html"]}
html_show_sourcelink = False
html_copy_source = False


def _data_doc(app, what, name, obj, options, lines):
    """The documentation of a constant is the ``#:`` comment above it, never the docstring of its
    type (float, str, dict). A constant of ``railsim`` itself (``railsim.KMH``) is defined in a
    submodule and loaded lazily (``railsim.__getattr__``): its comment is the one there."""
    if what != "data":
        return
    import inspect

    import railsim

    short = name.removeprefix("railsim.")
    if short in getattr(railsim, "_API", {}):
        from sphinx.pycode import ModuleAnalyzer

        comment = ModuleAnalyzer.for_module(railsim._API[short]).find_attr_docs().get(("", short))
        lines[:] = list(comment) if comment else []
    elif "\n".join(lines).strip() == (inspect.getdoc(type(obj)) or "").strip():
        lines[:] = []


def _warm_up(app):
    """Compile railsim's kernels before the gallery runs (``railsim warm-up``; nothing to do where
    they are compiled already), so that no example's output holds a compile notice."""
    if str(app.config.sphinx_gallery_conf.get("plot_gallery", True)).lower() in ("0", "false"):
        return
    import subprocess
    import sys

    subprocess.run([sys.executable, "-m", "railsim.cli", "warm-up"], check=True)


def setup(app):
    app.connect("autodoc-process-docstring", _data_doc, priority=400)  # before numpydoc's
    app.connect("builder-inited", _warm_up, priority=100)  # before sphinx-gallery runs the examples
