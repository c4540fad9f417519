"""Error hierarchy of drop-sim.

Every error a user can cause or meet is a ``DropSimError``; the CLI prints its message on one
line and exits with ``exit_code``. Numeric kernels never raise: they return a status code and
the step where they stopped, and ``dropsim.solver`` turns that into a ``ConvergenceError``.
"""

from __future__ import annotations


class DropSimError(Exception):
    """Base class: a one-line, user-facing message."""

    exit_code = 1


class ConfigError(DropSimError):
    """Bad parameter file, key, type or value (names file, key path and value)."""

    exit_code = 2


class ProfileError(DropSimError):
    """Bad maneuver profile or recorded flight file (names file and column)."""

    exit_code = 2


class FlightError(DropSimError):
    """JSBSim could not load, trim or fly the script."""

    exit_code = 3


class FlightInputError(FlightError):
    """A script that cannot be found or a failure time outside the flight: bad input."""

    exit_code = 2


class ConvergenceError(DropSimError):
    """The HHT/Newton solver failed: no convergence, non-physical penetration or NaN."""

    exit_code = 4

    def __init__(self, reason: str, t: float, step: int, residual: float) -> None:
        self.reason = reason
        self.t = t
        self.step = step
        self.residual = residual
        super().__init__(
            f"solver failed at t = {t:.6f} s (step {step}): {reason} (residual {residual:.3e})"
        )
