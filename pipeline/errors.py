"""The one base class of every error the pipeline reports to its user.

A `PipelineError` carries a message that names the problem (which file, which key, what was expected); the
stage commands catch this base class alone, print the message and exit non-zero. Anything else is a bug and
keeps its traceback.
"""


class PipelineError(Exception):
    """A problem with the user's input, files or configuration, with a message that says what to fix."""

    exit_code = 1
    """The stage command's exit status for this error."""


class MissingInputError(PipelineError, FileNotFoundError):
    """A file a stage reads is not there (usually: the upstream stage has not run)."""
