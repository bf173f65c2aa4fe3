"""One exception family for everything dtp-course refuses to do.

Every error is a :class:`DTPError`; each subclass also derives from the
built-in exception a Python user would expect (``KeyError`` for an unknown
id, ``ValueError`` for bad input, ...), so ``except ValueError`` still works.
Messages say what was wrong and what to do about it.
"""


class DTPError(Exception):
    """Base class of every error raised by dtp-course."""


class UnknownDatasetError(DTPError, KeyError):
    """The dataset id is neither on disk nor one this project can make."""

    def __str__(self):  # KeyError would print the message in quotes
        return str(self.args[0]) if self.args else ""


class DatasetUnavailableError(DTPError, FileNotFoundError):
    """The dataset is known but cannot be had here (for example: offline)."""


class CorruptFileError(DTPError, OSError):
    """A dataset or policy file exists but cannot be read."""


class InvalidInputError(DTPError, ValueError):
    """An argument or an array has the wrong value, shape or content."""


class NotFittedError(DTPError, AttributeError):
    """A policy was used before ``fit`` (or ``load``)."""


class EnvironmentMismatchError(DTPError, ValueError):
    """A policy is used with an environment it was not trained for."""
