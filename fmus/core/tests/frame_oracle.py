"""Oracle for fmus/core/tests/force_model_numpy.rs: the 5-DOF feedback frame of docs/MODEL.md
"Force model" assembled independently, from 2D frame elements in global coordinates (axial
rigidity as a 1e6 penalty, condensed out; both top joints forced to the same sway), then
condensed to q = [x, theta_a, theta_b, base_a, base_b]. Writes JSON: K (5x5), M diagonal,
undamped frequencies [Hz], lateral stiffness [N/m]."""
import json
import sys

import numpy as np
import scipy.linalg as sl

E, LC, IC, AC = 200e9, 0.64135, 0.7 * 2.520 * 0.0254**4, 1.670 * 0.0254**2
LB, IB, AB, RHO = 0.762, 4.21372e-7, 7.56e-4, 7850.0
PENALTY = 1e6


def element(ea, ei, p1, p2):
    (x1, y1), (x2, y2) = p1, p2
    L = np.hypot(x2 - x1, y2 - y1)
    c, s = (x2 - x1) / L, (y2 - y1) / L
    k = np.zeros((6, 6))
    k[np.ix_([0, 3], [0, 3])] = ea / L * np.array([[1, -1], [-1, 1]])
    b = ei / L**3
    k[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = b * np.array(
        [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
         [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
    r = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    t = np.zeros((6, 6))
    t[:3, :3] = r
    t[3:, 3:] = r
    return t.T @ k @ t


def main():
    # nodes: 0 base of the other column (joint 2), 1 base of the interface column (joint 3),
    # 2 other top joint (joint 6), 3 interface joint (joint 7); dofs per node ux, uy, rz (ccw)
    xy = [(0.0, 0.0), (LB, 0.0), (0.0, LC), (LB, LC)]
    K = np.zeros((12, 12))
    for n1, n2, ea, ei in [(0, 2, E * AC * PENALTY, E * IC), (1, 3, E * AC * PENALTY, E * IC),
                           (2, 3, E * AB * PENALTY, E * IB)]:
        d = [3 * n1, 3 * n1 + 1, 3 * n1 + 2, 3 * n2, 3 * n2 + 1, 3 * n2 + 2]
        K[np.ix_(d, d)] += element(ea, ei, xy[n1], xy[n2])
    free = [2, 5, 6, 7, 8, 9, 10, 11]  # pinned bases: ux, uy of nodes 0 and 1 fixed
    names = ["r0", "r1", "ux2", "uy2", "r2", "ux3", "uy3", "r3"]
    kf = K[np.ix_(free, free)]
    ax = [names.index("uy2"), names.index("uy3")]
    rest = [i for i in range(8) if i not in ax]
    kc = kf[np.ix_(rest, rest)] - kf[np.ix_(rest, ax)] @ np.linalg.solve(kf[np.ix_(ax, ax)], kf[np.ix_(ax, rest)])
    t = np.zeros((8, 5))
    for name, q in [("ux2", 0), ("ux3", 0), ("r3", 1), ("r2", 2), ("r1", 3), ("r0", 4)]:
        t[names.index(name), q] = 1.0
    t = t[rest]
    k5 = t.T @ kc @ t
    mb, mc = RHO * AB * LB, RHO * AC * LC
    top = (mb / 2 * LB**2 + mc / 2 * LC**2) / 3
    base = mc / 2 * LC**2 / 3
    m5 = 1.1 * np.array([(mb + 2 * mc) / 2, top, top, base, base])
    w = np.sqrt(sl.eigh(k5, np.diag(m5), eigvals_only=True))
    klat = k5[0, 0] - k5[0, 1:] @ np.linalg.solve(k5[1:, 1:], k5[1:, 0])
    json.dump({"K": k5.tolist(), "M": m5.tolist(), "freq_hz": (w / 2 / np.pi).tolist(),
               "lateral_stiffness": klat}, sys.stdout)


if __name__ == "__main__":
    main()
