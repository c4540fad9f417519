"""Units of profile files and the limits every profile value must respect.

Profiles are SI inside drop-sim (s, rad/s, rad/s^2, m/s^2, rad); files may state other units
per column, converted once here. The limits keep every quantity derived from a profile
finite (w^2 r, w_dot x r, Omega w I_p in Eq. 8, squares in the solver) while staying far
beyond any airframe: they reject typing errors and overflow, not flight physics.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import ParamSpec, TypeVar

from ..errors import ProfileError

P = ParamSpec("P")
R = TypeVar("R")

#: Standard gravity, m/s^2 (exact by definition, 3rd CGPM 1901); also the meaning of "g".
STANDARD_GRAVITY_M_S2 = 9.80665
#: International foot, m (exact, 1959 agreement); JSBSim writes ft and ft/s^2.
FOOT_M = 0.3048
DEG = math.pi / 180.0

#: Column -> kind of quantity.
KIND = {
    "t": "time",
    **{c: "rate" for c in ("wx", "wy", "wz")},
    **{c: "angacc" for c in ("wx_dot", "wy_dot", "wz_dot")},
    **{c: "accel" for c in ("fx", "fy", "fz")},
    **{c: "angle" for c in ("phi", "theta", "psi")},
}
#: Allowed units per kind and their factor to SI; the first of each kind is the SI unit.
UNITS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "rate": {"rad/s": 1.0, "deg/s": DEG},
    "angacc": {"rad/s^2": 1.0, "deg/s^2": DEG},
    "accel": {"m/s^2": 1.0, "ft/s^2": FOOT_M, "g": STANDARD_GRAVITY_M_S2},
    "angle": {"rad": 1.0, "deg": DEG},
}
SI_UNIT = {kind: next(iter(units)) for kind, units in UNITS.items()}

# ------------------------------------------------------------------------------ limits
#: |time| of a record, s (30 000 years: any clock, also an epoch time, fits; differences stay
#: finite).
MAX_TIME_S = 1e12
#: |casing angular velocity|, rad/s (the fastest-rolling aircraft turn at about 10 rad/s,
#: a rotor itself at about 2e3 rad/s).
MAX_RATE_RAD_S = 1e4
#: |casing angular acceleration|, rad/s^2 (a 1e4 rad/s change within 0.1 ms).
MAX_RATE_DERIVATIVE_RAD_S2 = 1e8
#: |specific force|, m/s^2 (about 1e5 g; shocks on a test rig reach 1e3 to 1e4 g).
MAX_SPECIFIC_FORCE_M_S2 = 1e6
#: |attitude angle|, rad (unwrapped angles accumulate: 1.6e5 turns).
MAX_ANGLE_RAD = 1e6
#: |engine reference point from the CG|, m, per component.
MAX_MOUNT_OFFSET_M = 1e3
#: Samples of an idealised profile (float64 columns: about 0.6 GB at this count).
MAX_IDEAL_SAMPLES = 5_000_000

#: Limit of each kind, SI, with its unit for messages.
LIMIT = {
    "time": (MAX_TIME_S, "s"),
    "rate": (MAX_RATE_RAD_S, "rad/s"),
    "angacc": (MAX_RATE_DERIVATIVE_RAD_S2, "rad/s^2"),
    "accel": (MAX_SPECIFIC_FORCE_M_S2, "m/s^2"),
    "angle": (MAX_ANGLE_RAD, "rad"),
}


# ------------------------------------------------------------------------------ messages
_LINE_BREAKS = {c: f"\\x{c:02x}" for c in (*range(32), 0x7F, 0x85)}
_LINE_BREAKS.update({0x2028: "\\u2028", 0x2029: "\\u2029"})


def one_line(text: str) -> str:
    """``text`` with control characters and line breaks escaped (file names and keys from
    files may hold them; an error message stays one line)."""
    return text.translate(_LINE_BREAKS)


def one_line_errors(func: Callable[P, R]) -> Callable[P, R]:
    """Decorator of the public readers: a ``ProfileError`` leaves them on one line."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return func(*args, **kwargs)
        except ProfileError as exc:
            text = str(exc)
            if text == one_line(text):
                raise
            raise type(exc)(one_line(text)) from None

    return wrapper
