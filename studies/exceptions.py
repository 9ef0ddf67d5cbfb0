"""Typed errors of the studies package (a bad argument is also a ValueError).

Every CLI reports a StudyError in one line, ``error: <message>``, exit status 2
(studies.common.cli); the message names the Config field, what was expected and what was
found.
"""

__all__ = ["StudyError", "InvalidConfigError", "InfeasibleSpecificationError"]


class StudyError(Exception):
    """Base class of every error raised by bridgeflap.studies."""


class InvalidConfigError(StudyError, ValueError):
    """A Config field is out of range, non-finite or of the wrong kind; the message names it."""


class InfeasibleSpecificationError(StudyError, ValueError):
    """A specification that no design of the study can meet, shown before any design is
    tried (e.g. a speed margin above what static divergence allows without springs)."""
