"""The exact coupler transforms of the v-maRTHS benchmark (docs/transform.md; the formulas of
fmus/core/src/transform.rs, written here in plain Python).

Two horizontal actuators act on a rigid coupler at joint 7, attached at `xv = 0.2667 m` from
the node horizontally and `yv_i = -/+0.127 m` vertically. With `dv = sqrt(xv^2 + yv^2)` and
`alpha_i = atan2(yv_i, xv)`, node motion `(x [m], theta [rad], counterclockwise)`:

- frame -> actuator: `x_ai = x + dv (cos(theta + alpha_i) - cos alpha_i)`;
- actuator -> frame: `theta = asin((x_a1 - x_a2) / (2 dv sin alpha_2))`,
  `x = x_a1 - dv (cos(alpha_1 + theta) - cos alpha_1)`.

Strokes in mm here (the `_mm` forms), as the actuators and the controller use them.

The module has a name of its own (not `coupler`): PythonFMU and pythonfmu3 import an FMU's
modules by name into the host's one interpreter, so two FMUs that ship different modules of the
same name in one process would share the first one loaded.
"""
import math

XV = 0.2667
YV = (-0.127, 0.127)
DV = math.hypot(XV, YV[1])
ALPHA = (math.atan2(YV[0], XV), math.atan2(YV[1], XV))
COS_ALPHA = (math.cos(ALPHA[0]), math.cos(ALPHA[1]))
# 2 dv sin alpha_2: the stroke difference of a quarter turn [m]
SPAN = 2.0 * DV * math.sin(ALPHA[1])


def frame_to_actuators_mm(x, theta):
    """Exact frame -> actuator strokes [mm]."""
    return tuple(1e3 * (x + DV * (math.cos(theta + ALPHA[i]) - COS_ALPHA[i])) for i in (0, 1))


def actuators_mm_to_frame(s1_mm, s2_mm):
    """Exact actuator strokes [mm] -> `(x [m], theta [rad])`; ValueError when the strokes
    differ by more than the coupler can turn (254 mm)."""
    a1, a2 = s1_mm * 1e-3, s2_mm * 1e-3
    s = (a1 - a2) / SPAN
    if not abs(s) <= 1.0:
        raise ValueError(f"strokes ({s1_mm}, {s2_mm}) mm give no coupler pose (|sin theta| = {abs(s)} > 1)")
    theta = math.asin(s)
    return a1 - DV * (math.cos(ALPHA[0] + theta) - COS_ALPHA[0]), theta
