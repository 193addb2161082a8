"""Shared pieces of docstrings, filled in safely (docstrings are None under ``python -OO``)."""

__all__ = ["Substitution"]


class Substitution:
    """Decorator that fills ``{name}`` placeholders of a docstring with shared text.

    As imbalanced-learn's ``Substitution``: only the named placeholders are replaced
    (other braces stay as they are), and an object without a docstring, as every
    object has under ``python -OO``, is returned unchanged.

    Parameters
    ----------
    **pieces : str
        Placeholder name -> text.
    """

    def __init__(self, **pieces):
        self.pieces = pieces

    def __call__(self, obj):
        if obj.__doc__:
            doc = obj.__doc__
            for name, text in self.pieces.items():
                doc = doc.replace("{" + name + "}", text)
            obj.__doc__ = doc
        return obj
