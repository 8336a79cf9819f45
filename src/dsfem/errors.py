"""Every error dsfem raises on purpose (the bottom layer: imports nothing of dsfem).

The CLI shows an ``InputError``'s message as one line ``dsfem: error: ...`` and exits with
code 2; ``Interrupted`` (Ctrl-C after the computed part was written) exits with 130; anything
else is a bug (``dsfem: internal error: ...``, exit 1). The modules that raise these errors
re-export them where their old import paths were public (``dsfem.model.drillstring.
BucklingError``, ``dsfem.model.options.RangeError``, ``dsfem.io.report.NoResultsError``, ...).

    InputError            bad input: a config, an option, a model outside its domain
      ConfigError         an invalid configuration (file, field, allowed range)
      CLIError            bad command-line input
      RangeError          a value outside its range (field, rule and bound as attributes)
      MemoryLimitError    a computation that would not fit in the available memory
      BucklingError       the static state is not stable (the lateral stiffness is indefinite)
      NoResultsError      a folder holds nothing a report could show (or a broken result file)
    StaticsError          no static equilibrium was found (a ValueError)
    PointStatus           a sweep point with a definite outcome that is not a set of metrics
    Interrupted           Ctrl-C: the computed part is kept (written) and the run stopped
"""

from __future__ import annotations

__all__ = ["InputError", "ConfigError", "CLIError", "RangeError", "MemoryLimitError",
           "BucklingError", "NoResultsError", "StaticsError", "StiffStringError", "PointStatus",
           "Interrupted", "one_line"]


def one_line(message) -> str:
    """``message`` as a single line (line breaks become spaces)."""
    return " ".join(str(message).splitlines())


class InputError(ValueError):
    """Bad input from the user (a config, an option, a model outside its domain): the CLI
    shows its one-line message and exits with code 2."""


class ConfigError(InputError):
    """An invalid configuration. The message is always a single line."""

    def __init__(self, message: str):
        super().__init__(one_line(message))


class CLIError(InputError):
    """Bad command-line input. The message is a single line."""

    def __init__(self, message: str):
        super().__init__(one_line(message))


class RangeError(InputError):
    """A value outside its allowed range. ``field`` is the name in the message, ``value`` the
    offending value, ``rule`` one of "finite" (a finite number), "positive" (> 0), "minimum"
    (>= ``bound``), "below" (< ``bound``), "at least" (>= the field ``bound_field`` =
    ``bound``), "at most" (<= the field ``bound_field`` = ``bound``) or "unique"; ``unit``
    the unit of the bound."""

    def __init__(self, message: str, field: str, value=None, rule: str = "", bound: float | None = None,
                 bound_field: str | None = None, unit: str = ""):
        super().__init__(message)
        self.field, self.value, self.rule = field, value, rule
        self.bound, self.bound_field, self.unit = bound, bound_field, unit


class MemoryLimitError(InputError):
    """A computation would need more memory than this machine has available."""


class BucklingError(InputError):
    """The static state is not stable: the lateral stiffness Ke + Kg with the static tension is
    not positive definite (docs/theory/borehole.md). Past buckling the model has no valid
    state."""


class NoResultsError(InputError):
    """A folder holds nothing a report could show, or a result file in it cannot be read (the
    message names the file and the error)."""


class StaticsError(InputError):
    """No static equilibrium was found (the message says where the continuation stopped and
    why): an input outside what the model can hold at rest, shown as one line."""


class StiffStringError(InputError):
    """No equilibrium of the stiff string in the hole was found (one line)."""


#: record statuses of a sweep that PointStatus may not take
RESERVED_STATUSES = ("ok", "error")


def _valid_status(status) -> bool:
    return isinstance(status, str) and 0 < len(status) <= 40 and all(
        c.isascii() and (c.islower() or c == "_") for c in status)


class PointStatus(Exception):
    """Raised by a sweep task for a point with a definite outcome that is not a set of metrics,
    e.g. a point outside the model's domain. Its record gets ``status`` (a lower-case word other
    than "ok" and "error") and the message as ``error``; it is finished (resume and
    --retry-failed keep it) and does not count as failed."""

    def __init__(self, status: str, message: str):
        if not _valid_status(status) or status in RESERVED_STATUSES:
            raise InputError(f"status = {status!r}: must be a lower-case word other than "
                             f"{' and '.join(map(repr, RESERVED_STATUSES))}")
        super().__init__(status, message)
        self.status, self.message = status, message

    def __str__(self) -> str:
        return self.message


class Interrupted(Exception):
    """Ctrl-C stopped a run after what it computed was kept: ``result`` holds it (and was
    written where the caller asked). The CLI prints its message and exits with 130."""

    def __init__(self, result=None, message: str = "interrupted"):
        super().__init__(message)
        self.result = result
