"""The project's exception hierarchy.

Every error raised on bad input is a ``MechanismError`` whose message names the bad value
and what is allowed, so the command line can print it as one line (exit status 2).
"""

from __future__ import annotations


class MechanismError(Exception):
    """Root of every error this project raises on purpose."""


def did_you_mean(name: object, allowed: "list[str] | tuple[str, ...]") -> str:
    """`` (did you mean 'x'?)`` for a near miss among ``allowed`` (difflib), or ''."""
    import difflib

    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


class UnknownMechanismError(MechanismError, KeyError):
    """A mechanism name that is not in the registry."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class DesignParameterError(MechanismError, ValueError):
    """An unknown design parameter, or a value that is not a number or out of bounds."""


class DeclarationError(MechanismError):
    """A mechanism declaration that is inconsistent (duplicate names, unknown parents...)."""


class MechanismFileError(MechanismError, ValueError):
    """A mechanism file (MJCF) that cannot be read, or that holds what a mechanism here
    cannot be (a floating base, an unsupported joint, an unknown actuated joint...)."""


class InfeasibleDesignError(MechanismError, ValueError):
    """A design inside the parameter bounds whose geometry cannot be assembled."""


class PoseError(MechanismError, ValueError):
    """A pose of the wrong length, not finite, or otherwise malformed."""


class ClosureError(MechanismError):
    """Loop closure failed: the pose is unreachable or Newton did not converge.

    Attributes: ``residual`` [m or rad, max-norm], ``iterations``, ``reason``
    (``"unreachable"``, ``"not converged"``, ``"joint limit"`` or ``"branch change"``: a
    continuation step that left its working mode).
    """

    def __init__(self, message: str, residual: float, iterations: int, reason: str):
        super().__init__(message)
        self.residual = residual
        self.iterations = iterations
        self.reason = reason


class SingularPoseError(MechanismError):
    """A computation that needs a non-singular pose was asked at a singular one."""


class SignatureError(MechanismError, ValueError):
    """A malformed assembly-mode signature, or one a mechanism cannot have."""


class ModeChangeError(InfeasibleDesignError):
    """A design whose home assembly is in another assembly or working mode than the
    reference design's (the base of a map, sweep or optimization)."""


class NonFiniteResultError(MechanismError, ArithmeticError):
    """A result that is not finite because the model's numbers overflow (a mass of 1e308
    kg, say): refused, never written as NaN."""


class IndexSetupError(MechanismError):
    """An unknown performance index, a bad index setting, or a mechanism that lacks what
    an index needs (e.g. the closed-form inverse kinematics of the fast path)."""


class StoreError(MechanismError):
    """An output path with an unsupported extension, or a store that cannot be read or written."""


class OutputWriteError(StoreError):
    """An output that could not be written: the disk is full, a quota or file-size limit
    was hit, or the device failed (exit status 3). What was there before is left as it was."""


class TrajectoryError(MechanismError):
    """An unknown trajectory name or a malformed trajectory file."""


class WorkspaceError(MechanismError):
    """A malformed workspace box or grid."""


class OptimizationError(MechanismError):
    """A malformed optimization problem (unknown parameter, bad bounds or constraint)."""


class ConvexProblemError(MechanismError):
    """A convex design problem that is infeasible or that the solver could not solve."""


class SweepError(MechanismError):
    """A sweep whose store does not match its request, or a bad sweep setting."""


class UsageError(MechanismError):
    """A command-line usage mistake (exit status 2)."""
