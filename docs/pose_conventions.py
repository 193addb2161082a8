"""The table of the generators' pose conventions, built with the documentation.

Written from ``sklearn_headmotion.datasets._generator_formats.CONVENTIONS`` (and the
registry of pose formats), so that the page says what the code does.
"""

from pathlib import Path

__all__ = ["conventions_table", "write_conventions_table"]

HERE = Path(__file__).resolve().parent
#: The table's columns: (title, key of CONVENTIONS).
COLUMNS = (
    ("holds", "holds"),
    ("axes", "axes"),
    ("signs, as seen in the image", "signs"),
    ("unit", "unit"),
    ("rate", "rate"),
    ("first frame", "first_frame"),
    ("how it was checked", "checked"),
)


def conventions_table():
    """The conventions as a reStructuredText list table, one row per format."""
    from sklearn_headmotion.datasets import POSE_FORMATS
    from sklearn_headmotion.datasets._generator_formats import CONVENTIONS

    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 10 12 18 18 10 10 10 18", ""]
    lines.append("   * - format")
    lines += [f"     - {title}" for title, _ in COLUMNS]
    for name, entry in CONVENTIONS.items():
        lines.append(f"   * - ``{name}`` ({POSE_FORMATS[name].suffix})")
        lines += [f"     - {entry[key]}" for _, key in COLUMNS]
    return "\n".join(lines) + "\n"


def write_conventions_table(path=HERE / "pose_conventions.rst"):
    """Write the table where ``drive_a_generator.rst`` includes it."""
    Path(path).write_text(conventions_table())
