"""Oracle for fmus/core/tests/identified_plant_scipy.rs: scipy's zpk -> ss -> zoh of each entry.

Reads JSON on stdin: {"ts": Ts, "n": samples, "w": [rad/s, ...],
"entries": {"H11": {"zeros": [[re, im], ...], "poles": [[re, im], ...], "gain": k}, ...}}.
Writes JSON on stdout, per entry: "step" (dlsim of a unit step, y[0..n)), "freq_re"/"freq_im"
(dfreqresp at w * Ts rad/sample), computed as scipy.signal.zpk2ss -> cont2discrete(zoh).
"""
import json
import warnings
import sys

import numpy as np
from scipy import signal


def main():
    # dfreqresp goes through a polynomial form; its conditioning warning is expected here
    warnings.simplefilter("ignore", signal.BadCoefficients)
    req = json.load(sys.stdin)
    ts, n, w = req["ts"], req["n"], np.asarray(req["w"], dtype=float)
    out = {}
    for name, e in req["entries"].items():
        z = np.array([complex(a, b) for a, b in e["zeros"]])
        p = np.array([complex(a, b) for a, b in e["poles"]])
        a, b, c, d = signal.zpk2ss(z, p, e["gain"])
        ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), ts, method="zoh")
        _, y, _ = signal.dlsim((ad, bd, cd, dd, ts), np.ones(n))
        _, h = signal.dfreqresp((ad, bd, cd, dd, ts), w=w * ts)
        out[name] = {"step": y[:, 0].tolist(), "freq_re": h.real.tolist(), "freq_im": h.imag.tolist()}
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
