"""The package's extras as the tests need them.

A test that needs an extra is marked ``@pytest.mark.extra("secure")`` (or a fixture calls
:func:`require_extra`), and is skipped with the extra's name and install command where
its modules are missing, as after ``pip install -e ".[test]"`` alone.
"""

import importlib.util

import pytest

#: The modules each extra of pyproject.toml brings, by the names the package imports.
EXTRA_MODULES = {
    "plot": ("matplotlib",),
    "secure": ("skops",),
    "render": ("av", "PIL"),
    # Part of [render] that [plot] brings too (matplotlib needs Pillow): the heads' titles.
    "pillow": ("PIL",),
    "video": ("mediapipe", "av"),
    "cluster": ("distributed",),
    "avatar": ("pythonosc",),
    "microphone": ("sounddevice",),
}


def missing_modules(extra):
    """The modules of ``extra`` that cannot be imported here."""
    return [name for name in EXTRA_MODULES[extra] if importlib.util.find_spec(name) is None]


def skip_reason(extra):
    """Why a test of ``extra`` is skipped, or None when the extra is installed."""
    missing = missing_modules(extra)
    if not missing:
        return None
    install = "render" if extra == "pillow" else extra
    return (
        f"needs the [{install}] extra ({', '.join(missing)} missing): "
        f"pip install -e '.[{install}]'"
    )


def require_extra(*extras):
    """Skip the calling test or fixture unless every one of ``extras`` is installed."""
    for extra in extras:
        reason = skip_reason(extra)
        if reason:
            pytest.skip(reason)
