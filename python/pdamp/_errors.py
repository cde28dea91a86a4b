"""The exceptions pdamp raises, one class per kind of the library's errors.

Every one is a :class:`PdampError`, and also the built-in exception a Python caller expects of
its kind, so that ``except ValueError`` catches a bad scene key and ``except OSError`` a file
that cannot be read. Each keeps what its message names as attributes.
"""


class PdampError(Exception):
    """Any error of pdamp's. The message is the one the ``pdamp`` command line prints."""


class SceneError(PdampError, ValueError):
    """A scene key out of its bounds, a TOML file that does not parse, or a scene that cannot
    be read. Attributes, where the message names them: ``key`` and ``value`` (a key out of its
    bounds, e.g. ``"run.dt_s"``), ``line`` and ``column`` (a TOML parse error), ``path``."""

    key = None
    value = None
    line = None
    column = None
    path = None


class AnalysisError(PdampError, ValueError):
    """An analysis method refused its input: too short (``needed``, ``got``), degenerate (a
    constant series), or an argument out of its bounds."""

    needed = None
    got = None


class OptionError(PdampError, ValueError):
    """A value of an option outside its bounds; ``option`` names it as the command line does
    (``--freqs``) or as the keyword argument."""

    option = None


class FileError(PdampError, OSError):
    """A file or directory that could not be read, made or written, or that is not what
    pdamp writes there; ``path`` names it."""

    path = None


class RunError(PdampError, RuntimeError):
    """A run or study that could not be done: ``kind`` is one of "step", "settle", "resume",
    "checkpoint", "record", "model", "plot", "unavailable", "stopped", "bug"."""

    kind = None


class Interrupted(PdampError, KeyboardInterrupt):
    """Stopped by Ctrl-C or SIGTERM inside the library; what was written is kept."""
