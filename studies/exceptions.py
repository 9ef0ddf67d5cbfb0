"""Typed errors of the studies package (a bad argument is also a ValueError).

Every CLI reports the ones that are ValueErrors (bad input: a configuration, a result
file, or a specification no design meets) in one line, ``error: <message>``, exit status 2
(studies.common.cli); the message names the Config field, what was expected and what was
found.
"""

__all__ = ["StudyError", "InvalidConfigError", "InfeasibleSpecificationError",
           "InvalidResultError", "InvalidDocumentError", "NoDesignFoundError",
           "SubprocessFailedError"]


class StudyError(Exception):
    """Base class of every error raised by bridgeflap.studies."""


class InvalidConfigError(StudyError, ValueError):
    """A Config field is out of range, non-finite or of the wrong kind; the message names it."""


class InfeasibleSpecificationError(StudyError, ValueError):
    """A specification that no design of the study can meet, shown before any design is
    tried (e.g. a speed margin above what static divergence allows without springs)."""


class InvalidResultError(StudyError, ValueError):
    """A result file (e.g. a result.json) that does not match its record type
    (studies.records.io.read_result); the message names the file and the field."""


class InvalidDocumentError(StudyError, ValueError):
    """A document that a tool writes into (the README's generated tables,
    studies.readme_tables) lacks the block it needs or has it twice; the message names the
    file and the block."""


class NoDesignFoundError(StudyError, ValueError):
    """The study's syntheses found no design for its specification anywhere they looked,
    each by synth's verdict (synth.exceptions.NoDesignError: evidence, not a proof that none
    exists); the message says what was asked and what was found. Failures of the tool are
    not this error: they keep their own type."""


class SubprocessFailedError(StudyError, RuntimeError):
    """A command that a study runs as its own process (studies.main_job_time: the main job)
    ended with a non-zero exit status; the message names the command, the status and its
    log file. A failure of the tool (exit status 1), not bad input: the study chose the
    command's arguments."""
