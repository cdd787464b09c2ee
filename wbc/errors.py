"""One error hierarchy for the whole package.

Everything the package raises on purpose derives from :class:`WbcError`, so a caller
(the CLI above all) can catch it in one place and print one line.
"""

from __future__ import annotations


class WbcError(Exception):
    """Base class of every error raised on purpose by wbc and tasks."""


class ConfigError(WbcError):
    """A robot or scenario file is malformed; the message names the field."""


class ModelError(WbcError):
    """The robot model is missing, unreadable, or lacks a name the config uses."""


class DivergenceError(WbcError):
    """The closed loop produced non-finite numbers or left the physically valid range."""


class OutputError(WbcError):
    """An output directory cannot be created or written; the message names it."""
