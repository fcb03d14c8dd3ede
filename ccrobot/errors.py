"""The ccrobot exception hierarchy.

Every error a user can trigger is a :class:`CcrobotError`. Each class also
inherits the matching builtin so callers may catch either. ``exit_code`` is
what the ``ccrobot`` command returns for it: 2 for unusable input, 1 for a
model/run that was built but is unusable.
"""

from __future__ import annotations

import errno


class CcrobotError(Exception):
    """Base class of all ccrobot errors."""

    exit_code: int = 2


class ConfigError(CcrobotError, ValueError):
    """A configuration value (scenario key, option, argument) is invalid."""


class UrdfError(CcrobotError, ValueError):
    """The robot description cannot be turned into a model (exit code 2)."""


class ModelProblem(CcrobotError, RuntimeError):
    """The model was built but is unusable (exit code 1)."""

    exit_code = 1


class UnreachablePose(CcrobotError, ValueError):
    """No loop-closing configuration in the working mode reaches the pose."""


class InconsistentActuation(CcrobotError, ValueError):
    """Actuator positions that no closed configuration reproduces."""


class SingularConfiguration(CcrobotError, ValueError):
    """The configuration is too close to a singularity for the request."""


class SimulationDiverged(CcrobotError, RuntimeError):
    """The simulated state became non-finite or left the constraint manifold."""

    exit_code = 1

    def __init__(self, message: str, t: float | None = None, state: object | None = None):
        super().__init__(message)
        self.t = t
        self.state = state


class OutputError(CcrobotError, OSError):
    """An output location cannot be used (not writable, not empty, disk full, removed, ...)."""

    @classmethod
    def from_os_error(
        cls, path: object, exc: OSError, doing: str = "write", option: str | None = None
    ) -> OutputError:
        """``"<path>: cannot <doing> (<reason>); <what to do>"`` for an OS-level failure.

        Args:
            path: The file or directory that could not be used.
            exc: The operating system's error.
            doing: What failed, e.g. ``"write the run"``.
            option: The option that chose the location (``"--out"``), named in the advice.
        """
        reason = (exc.strerror or str(exc) or type(exc).__name__).rstrip(".").lower()
        where = f"another {option}" if option else "another location"
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            advice = f"free disk space or choose {where}"
        elif exc.errno == errno.EROFS:
            advice = f"choose {where} on a writable file system"
        else:
            advice = f"choose {where} in a writable directory"
        return cls(f"{path}: cannot {doing} ({reason}); {advice}")


class CompilerUnavailable(CcrobotError, RuntimeError):
    """No working C compiler for code generation."""


__all__ = [
    "CcrobotError",
    "CompilerUnavailable",
    "ConfigError",
    "InconsistentActuation",
    "ModelProblem",
    "OutputError",
    "SimulationDiverged",
    "SingularConfiguration",
    "UnreachablePose",
    "UrdfError",
]
