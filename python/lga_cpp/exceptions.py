"""Exceptions of lga_cpp.

The compiled core raises ``ValueError`` for bad shapes, values and parameters, ``IndexError`` for
indices out of range and ``RuntimeError`` for numerical breakdown; the two classes below are
specific to this package.
"""

from __future__ import annotations

from sklearn.exceptions import NotFittedError as _SklearnNotFittedError

__all__ = ["NotFittedError", "ParseError"]


class NotFittedError(_SklearnNotFittedError):
    """A model was used before ``fit`` (also a ``ValueError`` and ``AttributeError``, as in scikit-learn)."""


class ParseError(ValueError):
    """A malformed line in an input file; ``file`` and ``line`` say where."""

    def __init__(self, message: str, file: str = "", line: int = 0) -> None:
        super().__init__(message)
        self.file = file
        self.line = line

    def __reduce__(self):  # picklable across Dask workers
        return (type(self), (self.args[0], self.file, self.line))
