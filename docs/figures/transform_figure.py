"""Figure of docs/transform.md: what the small-angle (linearised) coupler transform changes
against the exact one, over +/-50 mm and
+/-0.05 rad. An independent numpy implementation of the formulas of
fmus/core/src/transform.rs.

Run: .venv/bin/python docs/figures/transform_figure.py  (writes transform_small_angle.png here)
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

XV, YV = 0.2667, np.array([-0.127, 0.127])
DV = np.hypot(XV, YV[1])
ALPHA = np.arctan2(YV, XV)


def exact(x, th):
    return [x + DV * (np.cos(th + a) - np.cos(a)) for a in ALPHA]


def linear(x, th):
    return [x - y * th for y in YV]


def exact_inverse(s1, s2):
    th = np.arcsin((s1 - s2) / (2 * DV * np.sin(ALPHA[1])))
    return s1 - DV * (np.cos(ALPHA[0] + th) - np.cos(ALPHA[0])), th


def linear_inverse(s1, s2):
    return 0.5 * (s1 + s2), (s1 - s2) / (YV[1] - YV[0])


x = np.linspace(-0.05, 0.05, 201)
th = np.linspace(-0.05, 0.05, 201)
X, TH = np.meshgrid(x, th)
e = exact(X, TH)
l = linear(X, TH)
d1 = (l[0] - e[0]) * 1e3  # mm
d2 = (l[1] - e[1]) * 1e3
# linearised inverse applied to the exact strokes of (x, theta)
xl, thl = linear_inverse(*e)
xe, the = exact_inverse(*e)
assert np.abs(xe - X).max() < 1e-12 and np.abs(the - TH).max() < 1e-12

fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))
for a, d, name in [(ax[0, 0], d1, "actuator 1"), (ax[0, 1], d2, "actuator 2")]:
    c = a.contourf(X * 1e3, TH, d, 21, cmap="viridis")
    fig.colorbar(c, ax=a, label="linear - exact stroke [mm]")
    a.set_xlabel("node displacement x [mm]")
    a.set_ylabel("node rotation theta [rad]")
    a.set_title(f"frame -> actuator, {name}")
a = ax[1, 0]
t1 = th
a.plot(t1, (linear(0.0, t1)[0] - exact(0.0, t1)[0]) * 1e3, label="actuator 1")
a.plot(t1, (linear(0.0, t1)[1] - exact(0.0, t1)[1]) * 1e3, "--", label="actuator 2")
a.plot(t1, XV * t1**2 / 2 * 1e3, ":", color="k", label="x_v theta^2 / 2")
a.set_xlabel("node rotation theta [rad] (any x: x does not enter)")
a.set_ylabel("linear - exact stroke [mm]")
a.set_title("frame -> actuator along theta")
a.legend()
a.grid(True)
a = ax[1, 1]
a.plot(t1, (linear_inverse(*exact(0.0, t1))[0]) * 1e3, label="x error [mm]")
a2 = a.twinx()
a2.plot(t1, (linear_inverse(*exact(0.0, t1))[1] - t1) * 1e6, "r--", label="theta error [urad]")
a.set_xlabel("node rotation theta [rad]")
a.set_ylabel("x error [mm]")
a2.set_ylabel("theta error [urad]", color="r")
a.set_title("linear actuator -> frame on exact strokes")
a.grid(True)
fig.suptitle("Small-angle coupler transform minus the exact one (docs/transform.md)")
fig.tight_layout()
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "transform_small_angle.png")
fig.savefig(out, dpi=110)
print(f"max |stroke difference| over the range: {max(abs(d1).max(), abs(d2).max()):.4f} mm")
print(f"at theta = 0.02 rad: {abs(linear(0.0, 0.02)[0] - exact(0.0, 0.02)[0]) * 1e3:.4f} mm")
print(f"linear inverse: max |x error| {abs(xl - X).max() * 1e3:.4f} mm, max |theta error| {abs(thl - TH).max() * 1e6:.3f} urad")
print("wrote", out)
