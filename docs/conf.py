"""Sphinx configuration of the sklearn-headmotion documentation."""

import os
import sys
from pathlib import Path

import sklearn_headmotion

sys.path.insert(0, str(Path(__file__).resolve().parent))
from module_map import write_module_map  # noqa: E402
from performance_page import write_performance_page  # noqa: E402
from pose_conventions import write_conventions_table  # noqa: E402

# The Performance page is built from the benchmarks' results files, never by hand; the
# contributing page's map of the package from the modules' docstrings.
write_performance_page()
write_module_map()
write_conventions_table()

project = "sklearn-headmotion"
copyright = "2026, the sklearn-headmotion developers"
release = sklearn_headmotion.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

autosummary_generate = True
numpydoc_show_class_members = False
exclude_patterns = [
    "_build",
    "auto_examples/*.ipynb",
    "auto_examples/*.py",
]
html_theme = "pydata_sphinx_theme"
# A short title keeps the navigation bar readable at narrow widths.
html_title = "sklearn-headmotion"

intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "numpy": ("https://numpy.org/doc/stable", None),
    "scipy": ("https://docs.scipy.org/doc/scipy", None),
    "sklearn": ("https://scikit-learn.org/stable", None),
}
# The build machines have no network: intersphinx inventories are optional.
if os.environ.get("HEADMOTION_DOCS_OFFLINE", "1") == "1":
    intersphinx_mapping = {}


def _executed_examples():
    """Which examples run: all, but the tracker's when the video extra is missing.

    The ``docs`` extra holds what every other example needs; ``plot_video_to_avatar.py``
    needs MediaPipe and PyAV (the ``video`` extra, about 600 MB), so without them it is
    shown, with its note, but not run.
    """
    import importlib.util

    if all(importlib.util.find_spec(name) for name in ("mediapipe", "av")):
        return r"/plot_"
    print(
        "sklearn-headmotion docs: plot_video_to_avatar.py is shown without running it: "
        "it needs the video extra (pip install -e '.[video]')"
    )
    return r"/plot_(?!video_to_avatar)"


sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": _executed_examples(),
    "download_all_examples": False,
    "matplotlib_animations": True,
}
