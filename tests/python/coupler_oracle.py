"""The coupler transforms (docs/transform.md) in numpy, for the tests: nothing shared with the
Rust code. Strokes in mm, x in m, theta in rad (counterclockwise)."""
import numpy as np

XV, YV = 0.2667, np.array([-0.127, 0.127])
DV, ALPHA = np.hypot(XV, YV[1]), np.arctan2(YV, XV)


def strokes_of_frame(x, theta):
    """Exact frame -> actuator: x_ai = x + dv (cos(theta + alpha_i) - cos alpha_i), in mm."""
    return [(x + DV * (np.cos(theta + a) - np.cos(a))) * 1e3 for a in ALPHA]


def frame_of_strokes(s1, s2):
    """Exact actuator -> frame: theta = asin((x_a1 - x_a2) / (2 dv sin alpha2)),
    x = x_a1 - dv (cos(alpha1 + theta) - cos alpha1)."""
    theta = np.arcsin((s1 - s2) * 1e-3 / (2 * DV * np.sin(ALPHA[1])))
    return s1 * 1e-3 - DV * (np.cos(ALPHA[0] + theta) - np.cos(ALPHA[0])), theta
