"""Independent oracle for the structure FMU (docs/MODEL.md "Structure and substructuring").

The reference structure M u'' + C u' + K u = -M iota s a_g(t) (C Rayleigh, 5 % at 13.493 and
165.125 rad/s) in descriptor state-space form E x' = A x + B a_g with x = [u; v],
E = blkdiag(I, M), A = [[0, I], [-K, -C]], B = [0; -M iota s]. M is singular (massless
rotations), so scipy's cont2discrete cannot take the explicit form; the bilinear (Tustin)
discretisation of the descriptor form is

    (E - h/2 A) x[k+1] = (E + h/2 A) x[k] + h/2 B (a_g[k] + a_g[k+1]),

which scipy.signal.dlsim runs as the standard state space z[k+1] = Ad z[k] + Bz a_g[k],
x[k] = z[k] + B0 a_g[k] (Ad = (E - h/2 A)^-1 (E + h/2 A), B0 = (E - h/2 A)^-1 h/2 B,
Bz = Ad B0 + B0). The ground motion is resampled with numpy.interp, zero past the end.
Nothing here is shared with the Rust code.

    python structure_oracle.py [--record elcentro] [--scale 0.8] [--steps N] --out file.csv
"""
import argparse
import os
import sys

import numpy as np
import scipy.linalg
import scipy.signal

HERE = os.path.dirname(os.path.abspath(__file__))
RECORDS = {"elcentro": "ElCentroAccelNoScaling", "kobe": "KobeAccelNoScaling",
           "morgan": "MorganAccelNoScaling"}
# 1-based DOFs of the outputs; rotations are reported counterclockwise (-U of SAP2000)
OUTPUTS = [("x27", 27, 1.0), ("theta21", 21, -1.0), ("theta29", 29, -1.0), ("x26", 26, 1.0),
           ("theta22", 22, -1.0), ("x13", 13, 1.0), ("theta3", 3, -1.0)]
FLOORS = [27, 26, 13]


def benchmark_dir():
    d = os.environ.get("MARTHS_BENCHMARK_DIR")
    if d:
        return d
    return os.path.normpath(os.path.join(HERE, "..", "..", "..", "..", "shared", "benchmark"))


def ground_motion(record, data_dir):
    path = record
    if record in RECORDS:
        path = os.path.join(data_dir, "ground_motions", RECORDS[record] + ".csv")
    ta = np.loadtxt(path, delimiter=",", comments="#")
    return ta[:, 0], ta[:, 1]


def solve(record="elcentro", scale=0.8, steps=None, h=1.0 / 1024.0, data_dir=None):
    data_dir = data_dir or benchmark_dir()
    K = np.loadtxt(os.path.join(data_dir, "reference_structure", "K_matrix.csv"), delimiter=",")
    M = np.loadtxt(os.path.join(data_dir, "reference_structure", "M_matrix.csv"), delimiter=",")
    n = K.shape[0]
    w1, w2, zeta = 13.493, 165.125, 0.05
    # Rayleigh: zeta = a0 / (2 w) + a1 w / 2 at w1 and w2
    a0, a1 = np.linalg.solve([[1 / (2 * w1), w1 / 2], [1 / (2 * w2), w2 / 2]], [zeta, zeta])
    C = a0 * M + a1 * K
    iota = np.zeros(n)
    iota[[f - 1 for f in FLOORS]] = 1.0
    E = scipy.linalg.block_diag(np.eye(n), M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.concatenate([np.zeros(n), -M @ iota * scale])[:, None]
    lhs = E - h / 2 * A
    Ad = scipy.linalg.solve(lhs, E + h / 2 * A)
    B0 = scipy.linalg.solve(lhs, h / 2 * B)
    t_rec, a_rec = ground_motion(record, data_dir)
    if steps is None:
        steps = int(round(t_rec[-1] / h))
    t = np.arange(steps + 1) * h
    ag = np.interp(t, t_rec, a_rec, left=0.0, right=0.0)
    sel = np.zeros((len(OUTPUTS), 2 * n))
    for i, (_, dof, sign) in enumerate(OUTPUTS):
        sel[i, dof - 1] = sign
    # x = z + B0 ag: output y = sel z + sel B0 ag
    sys_d = (Ad, Ad @ B0 + B0, sel, sel @ B0, h)
    _, y, _ = scipy.signal.dlsim(sys_d, ag[:, None], t=t)
    return t, y, ag * scale


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--record", default="elcentro")
    p.add_argument("--scale", type=float, default=0.8)
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    t, y, ag = solve(a.record, a.scale, a.steps)
    cols = np.column_stack([t, y, ag])
    header = ",".join(["time"] + [o[0] for o in OUTPUTS] + ["ag"])
    np.savetxt(a.out, cols, delimiter=",", header=header, comments="", fmt="%.17g")
    return 0


if __name__ == "__main__":
    sys.exit(main())
