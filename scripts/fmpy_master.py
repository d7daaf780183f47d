#!/usr/bin/env python3
"""The v-maRTHS closed loop driven from Python through fmpy's FMU2Slave API (FMU3Slave for an
FMI 3.0 FMU; fmpy stands in for Simulink as the host tool): the same options as `marths run`,
the same results.csv and indices.json, computed independently of the Rust master (numpy/scipy
for the indices).

Rules mirrored from the Rust master (master/README.md):
- SSP 1.0 subset: components (source relative to the .ssd), connectors, connections, inline
  ssv parameter values; option -> parameter mapping: --plant -> plant.mode (and the default
  system), --feedback -> controller.feedback, --record/--scale -> structure.* and
  reference.*, --seed -> plant.seed, trial k -> plant.trial; --set last.
- order: strongly connected groups in topological order (first-listed first), inside a group
  depth-first preorder from its first-listed member, then direct-feedthrough connections
  forward; a loop of direct-feedthrough connections is an algebraic loop (error).
- t_n = t0 + n h, h = --step (default 1/1024), N = floor((stop - t0)/h + 1e-9); instantiate in .ssd order,
  setupExperiment(t0, stop), parameters, enter/exit initialization in execution order,
  outputs read at t0; Gauss-Seidel: per instance set inputs, doStep, get outputs (Jacobi:
  set all, step all, get all).
- interlock: after every read of an instance's outputs (initial ones included) a Real output
  that is not finite, or outside the [min, max] its FMU declares narrowed by the user's
  --limit INSTANCE.OUTPUT=MAX (|value| <= MAX) or =MIN:MAX, stops the run; the rows before
  the step are kept (the failing step's row is not).
- results.csv: time, then every Real/Integer/Boolean output of every component in .ssd order,
  named INSTANCE.VARIABLE, one row at t0 and after every step, shortest round-trip floats.
- indices (docs/MODEL.md "Evaluation indices"): delay = lag maximising sum_k a[k] b[k+r] over
  |r| <= 1024 samples, in ms; normalised error std(b-a)/std(a)*100; peak max|b-a|/max|a|*100;
  mean over the uncertain trials (trial > 0), or over all when there are none; the tracker
  (virtual plant) of the nominal trial. The signals (docs/CONTROLLER_INTERFACE.md): the targets
  of J1..J4 are the master's exact frame -> actuator transform (docs/transform.md) of the values
  that reached the controller's x_target, theta_target inputs in each row (row 0: their start
  values; Gauss-Seidel: the structure's x27, theta21 of the same row; --jacobi: of the row
  before), never a controller output; J4 compares them with controller.stroke{1,2}_est, or with
  plant.stroke{1,2}_meas when the controller has no stroke estimates; J5, J6, J7, J9 use
  controller.x_est, theta_est, or the exact actuator -> frame transform of the measured strokes
  when it has none. indices.json's `index_sources` says so in three lines (the targets' source
  columns and row lag, the stroke estimates, the node estimate), as the Rust master's.
- --controller FILE.fmu (FMI 2.0 or 3.0 Co-Simulation) takes the place of the system's
  `controller` component: it must have the interface of docs/CONTROLLER_INTERFACE.md (required
  outputs u1, u2 and inputs x_target, theta_target; optional inputs and outputs; Real/Float64,
  the interface's causality, variability and unit: a missing unit is a warning, anything else
  wrong refuses the run with one message listing every problem). The system's parameter bindings
  of the controller that the FMU does not have (the built-in's mode, feedback) are dropped; its
  connections are kept where the FMU has the controller-side variable and dropped where it lacks
  an optional one; an optional input the FMU declares and the system does not connect is fed from
  its interface source (plant.stroke1_meas, plant.x_camera or tracker.x_camera, plant.load1, ...)
  when the system has it, else it keeps its start value. --map controller.IFACE=VAR (repeatable)
  or --map FILE.toml (a [controller] table of IFACE = "VAR") names the FMU's variable for an
  interface name; results.csv carries the FMU's own names (controller.VAR).
- FMI 3.0 FMUs (any component, run through fmpy's FMU3Slave) take part with their scalar
  Float64, Float32, Int32, Int64, Boolean and String variables; outputs of other types (Binary,
  Clock, the other integers, arrays) are not read or recorded, and cannot be connected or set.

Usage: scripts/fmpy_master.py [the options of marths run] [--controller FILE.fmu [--map ...]] --out DIR
"""

import argparse
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
from scipy import signal

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

STEP = 1.0 / 1024.0
MAX_STEP = 0.01
HERE = os.path.dirname(os.path.abspath(__file__))
RECORDS = {
    "elcentro": "ground_motions/ElCentroAccelNoScaling.csv",
    "kobe": "ground_motions/KobeAccelNoScaling.csv",
    "morgan": "ground_motions/MorganAccelNoScaling.csv",
}


class MasterError(Exception):
    pass


def local(tag):
    return tag.rsplit("}", 1)[-1]


def children(e, name):
    return [c for c in e if local(c.tag) == name]


def child(e, name):
    c = children(e, name)
    return c[0] if c else None


# ---------------------------------------------------------------- SSP
def read_ssd(path):
    root = ET.parse(path).getroot()
    if local(root.tag) != "SystemStructureDescription":
        raise MasterError(f"{path}: not an SSP 1.0 file")
    base = os.path.dirname(os.path.abspath(path))
    system = child(root, "System")
    comps, conns = [], []
    elements = child(system, "Elements")
    for e in (elements if elements is not None else []):
        if local(e.tag) != "Component":
            raise MasterError(f"{path}: only ssd:Component elements are supported")
        params = []
        for bs in children(e, "ParameterBindings"):
            for b in children(bs, "ParameterBinding"):
                prefix = b.get("prefix", "")
                if b.get("source"):
                    sets = [ET.parse(os.path.join(base, b.get("source"))).getroot()]
                else:
                    pv = child(b, "ParameterValues")
                    sets = children(pv, "ParameterSet") if pv is not None else []
                for s in sets:
                    ps = child(s, "Parameters")
                    for p in (ps if ps is not None else []):
                        v = next(c for c in p if local(c.tag) in ("Real", "Integer", "Boolean", "String"))
                        params.append((prefix + p.get("name"), v.get("value")))
        comps.append({"name": e.get("name"), "source": os.path.join(base, e.get("source")), "params": params})
    cs = child(system, "Connections")
    for c in (cs if cs is not None else []):
        conns.append((c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector")))
    de = child(root, "DefaultExperiment")
    stop = float(de.get("stopTime")) if de is not None and de.get("stopTime") else None
    start = float(de.get("startTime")) if de is not None and de.get("startTime") else None
    return comps, conns, start, stop


# ---------------------------------------------------------------- FMUs
class Comp:
    def __init__(self, name, source, fmus):
        self.name = name
        key = os.path.realpath(source)
        if key not in fmus:
            if not os.path.isfile(source):
                raise MasterError(f"FMU {source} does not exist (build the FMUs with scripts/build-fmus)")
            md = read_model_description(source, validate=False)
            if md.coSimulation is None:
                raise MasterError(f"FMU {source} has no Co-Simulation interface; only co-simulation FMUs can be run")
            fmus[key] = (md, extract(source))
        self.md, self.dir = fmus[key]
        self.source = source
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.index = {v.name: i for i, v in enumerate(self.md.modelVariables)}
        self.params = []  # (variable, python value)

    def var(self, name):
        if name not in self.vars:
            raise MasterError(f"{self.name} has no variable {name!r}")
        return self.vars[name]

    def set(self, name, text):
        v = self.var(name)
        if v.causality not in ("parameter", "input"):
            raise MasterError(f"{self.name}.{name} is a {v.causality} variable; only parameters and inputs can be set")
        if kind(v.type) is None:
            raise MasterError(f"{self.name}.{name} is a {v.type}; this master sets Real/Float, Integer, Boolean and String only")
        self.params.append((v, parse(v.type, text)))

    def value(self, name):
        for v, x in reversed(self.params):
            if v.name == name:
                return x
        v = self.vars.get(name)
        return None if v is None else (parse(v.type, v.start) if v.start is not None else None)

    def feedthrough(self, name):
        for u in self.md.outputs:
            if u.variable.name == name and u.dependencies:
                if any(d.causality == "input" for d in u.dependencies):
                    return True
        return False


def parse(ty, text):
    ty = kind(ty)
    if ty == "Real":
        x = float(text)
        if not math.isfinite(x):
            raise MasterError(f"{text!r} is not a finite Real")
        return x
    if ty == "Integer":
        return int(text)
    if ty == "Boolean":
        t = str(text).strip()
        if t in ("true", "1"):
            return True
        if t in ("false", "0"):
            return False
        raise MasterError(f"{text!r} is not a Boolean")
    return str(text)


# FMI 2.0 and FMI 3.0 variable types -> the four kinds the master moves (None: not supported)
KINDS = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean", "String": "String",
         "Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer"}


def kind(ty):
    return KINDS.get(ty)


class Slave3:
    """An FMI 3.0 Co-Simulation FMU (fmpy's FMU3Slave) behind the FMU2Slave calls the master makes:
    setupExperiment's times go to fmi3EnterInitializationMode; get/set by kind dispatch on each
    variable's FMI 3.0 type; a doStep that asks to terminate or returns early is an error."""

    def __init__(self, comp):
        md = comp.md
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=comp.dir, modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=comp.name)
        self.types = {v.valueReference: v.type for v in md.modelVariables}
        self.times = (0.0, None)

    def instantiate(self):
        self.fmu.instantiate()

    def setupExperiment(self, startTime, stopTime=None):
        self.times = (startTime, stopTime)

    def enterInitializationMode(self):
        self.fmu.enterInitializationMode(startTime=self.times[0], stopTime=self.times[1])

    def exitInitializationMode(self):
        self.fmu.exitInitializationMode()

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        _, terminate, early, last = self.fmu.doStep(currentCommunicationPoint, communicationStepSize)
        if terminate:
            raise MasterError(f"fmi3DoStep asked to terminate the simulation (terminateSimulation) at t = {last} s")
        if early:
            raise MasterError(f"fmi3DoStep returned early at t = {last} s (earlyReturn)")

    def _calls(self, vrs, prefix):
        """Runs of consecutive value references of one FMI 3.0 type, with the fmpy method of it."""
        runs = []
        for i, vr in enumerate(vrs):
            ty = self.types[vr]
            if runs and runs[-1][0] == ty:
                runs[-1][1].append(i)
            else:
                runs.append((ty, [i]))
        return [(getattr(self.fmu, prefix + ty), idx) for ty, idx in runs]

    def get(self, vrs):
        out = [None] * len(vrs)
        for f, idx in self._calls(vrs, "get"):
            for i, x in zip(idx, f([vrs[i] for i in idx])):
                out[i] = x
        return out

    def set(self, vrs, values):
        for f, idx in self._calls(vrs, "set"):
            f([vrs[i] for i in idx], [values[i] for i in idx])

    getReal = getInteger = getBoolean = getString = get
    setReal = setInteger = setBoolean = setString = set

    def terminate(self):
        self.fmu.terminate()

    def freeInstance(self):
        self.fmu.freeInstance()


def slave(comp):
    """The comp's FMU instance: FMU2Slave for FMI 2.0, Slave3 for FMI 3.0."""
    md = comp.md
    if md.fmiVersion.startswith("3"):
        return Slave3(comp)
    return FMU2Slave(guid=md.guid, unzipDirectory=comp.dir, modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName=comp.name)


# ---------------------------------------------------------------- order
def order(names, links):
    n = len(names)
    succ = [sorted({b for (a, b, _) in links if a == i and b != i}) for i in range(n)]
    index, low, on, stack, group = [None] * n, [0] * n, [False] * n, [], [None] * n
    counter = [0, 0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on[v] = True
        for w in succ[v]:
            if index[w] is None:
                visit(w)
                low[v] = min(low[v], low[w])
            elif on[w]:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            while True:
                w = stack.pop()
                on[w] = False
                group[w] = counter[1]
                if w == v:
                    break
            counter[1] += 1

    for v in range(n):
        if index[v] is None:
            visit(v)
    groups = {}
    for i in range(n):
        groups.setdefault(group[i], []).append(i)
    gsucc = {g: set() for g in groups}
    indeg = {g: 0 for g in groups}
    for i in range(n):
        for j in succ[i]:
            a, b = group[i], group[j]
            if a != b and b not in gsucc[a]:
                gsucc[a].add(b)
                indeg[b] += 1
    ready = [g for g in groups if indeg[g] == 0]
    result = []
    while ready:
        ready.sort(key=lambda g: groups[g][0])
        g = ready.pop(0)
        members = groups[g]
        if len(members) == 1:
            i = members[0]
            if any(a == i and b == i and d for (a, b, d) in links):
                raise MasterError(f"algebraic loop: {names[i]} feeds its own direct-feedthrough output back")
            result.append(i)
        else:
            pre, st = [], [members[0]]
            while st:
                i = st.pop()
                if i in pre:
                    continue
                pre.append(i)
                for j in reversed(succ[i]):
                    if j in members and j not in pre:
                        st.append(j)
            direct = [(a, b) for (a, b, d) in links if d and a in members and b in members]
            deg = {m: 0 for m in members}
            for _, b in direct:
                deg[b] += 1
            left = list(pre)
            while left:
                pick = next((m for m in left if deg[m] == 0), None)
                if pick is None:
                    raise MasterError("algebraic loop among " + ", ".join(names[i] for i in left))
                left.remove(pick)
                for a, b in direct:
                    if a == pick:
                        deg[b] -= 1
                result.append(pick)
        for h in gsucc[g]:
            indeg[h] -= 1
            if indeg[h] == 0:
                ready.append(h)
    return result


# ---------------------------------------------------------------- indices
def delay_samples(a, b, max_lag=1024):
    """None when either signal is all zero (no delay is defined)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not a.any() or not b.any():
        return None
    c = signal.correlate(b, a, mode="full", method="fft")
    lags = signal.correlation_lags(len(b), len(a), mode="full")
    keep = np.abs(lags) <= min(max_lag, len(a) - 1)
    return int(lags[keep][np.argmax(c[keep])])


def nerr(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.std(b - a) / np.std(a) * 100.0)


def perr(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(b - a)) / np.max(np.abs(a)) * 100.0)


# which index compares what (docs/MODEL.md "Evaluation indices"): D delay, E normalised, P peak error
MEASURES = {"J1": "D", "J2": "E", "J3": "P", "J4": "D", "J5": "E", "J6": "P", "J7": "E", "J8": "E", "J9": "P",
            "J10": "P"}
MEAS = ["plant.stroke1_meas", "plant.stroke2_meas"]
# the node motion of the measured strokes (exact actuator -> frame transform)
NODE_OF_MEAS = ["transform(plant.stroke1_meas,plant.stroke2_meas).x", "transform(plant.stroke1_meas,plant.stroke2_meas).theta"]


def target_columns(names):
    """Names of the target strokes: the transform of the controller's target inputs."""
    return [f"transform(controller.{names['x_target']},controller.{names['theta_target']}).stroke{i}" for i in (1, 2)]


def index_signals(names):
    """Per index, per entry, the [reference, compared] signals (module doc), for the controller
    variables `names` (interface name -> the FMU's variable, those it declares)."""
    t = target_columns(names)
    e = [f"controller.{names[k]}" for k in ("stroke1_est", "stroke2_est")] if "stroke1_est" in names else MEAS
    ne = [f"controller.{names[k]}" for k in ("x_est", "theta_est")] if "x_est" in names else NODE_OF_MEAS
    nn = ["structure.x27", "structure.theta21"]
    nr = ["reference.x27", "reference.theta21"]
    un = ["structure.x26", "structure.theta22", "structure.x13", "structure.theta3"]
    ur = ["reference.x26", "reference.theta22", "reference.x13", "reference.theta3"]
    pairs = lambda a, b: [[x, y] for x, y in zip(a, b)]
    return {"J1": pairs(t, MEAS), "J2": pairs(t, MEAS), "J3": pairs(t, MEAS), "J4": pairs(t, e),
            "J5": pairs(nn, ne), "J6": pairs(nn, ne), "J7": pairs(nr, ne), "J8": pairs(ur, un), "J9": pairs(nr, ne),
            "J10": pairs(ur, un)}


def describe_sources(sim, names, sources, jacobi):
    """indices.json's `index_sources`: one line per signal group, what each index read."""
    idx = {c.name: i for i, c in enumerate(sim.comps)}
    ctl = idx["controller"]
    feeds = []
    for iface in ("x_target", "theta_target"):
        link = next(((a, sv) for a, sv, b, ev in sim.links if b == ctl and ev.name == names[iface]), None)
        feeds.append(link)
    if all(feeds):
        before = all(sim.order.index(a) < sim.order.index(ctl) for a, _ in feeds)
        lag = "same row" if before and not jacobi else "1 row(s) earlier"
        target = " / ".join(f"{sim.comps[a].name}.{sv.name}" for a, sv in feeds) + f" ({lag})"
    else:
        target = f"controller.{names['x_target']} / controller.{names['theta_target']} (as they reached the controller)"
    est = [b for _, b in sources["J4"]]
    node = [b for _, b in sources["J5"]]
    return [
        f"J1-J4 targets: exact transform of {target}",
        f"J4 estimates: {est[0]} / {est[1]}" if est != MEAS else
        f"J4 estimates: none declared; the measured strokes {MEAS[0]} / {MEAS[1]}",
        f"J5-J7, J9 node estimate: {node[0]} / {node[1]}" if node != NODE_OF_MEAS else
        "J5-J7, J9 node estimate: none declared; the exact transform of the measured strokes",
    ]


def indices(col, fs, sources):
    """J1..J10 of the columns `col` (the synthetic ones of index_signals included)."""
    def d(a, b):
        r = delay_samples(a, b, int(round(fs)))
        return float("nan") if r is None else r * 1000.0 / fs

    f = {"D": d, "E": nerr, "P": perr}
    return {j: [f[MEASURES[j]](col[a], col[b]) for a, b in sources[j]] for j in MEASURES}


# ---------------------------------------------------------------- coupler (docs/transform.md)
XV, YV = 0.2667, (-0.127, 0.127)
DV = math.hypot(XV, YV[1])
ALPHA = (math.atan2(YV[0], XV), math.atan2(YV[1], XV))
COS_ALPHA = (math.cos(ALPHA[0]), math.cos(ALPHA[1]))
SPAN = 2.0 * DV * math.sin(ALPHA[1])


def frame_to_strokes_mm(x, theta):
    """Exact frame -> actuator transform, element by element: x_ai = x + dv (cos(theta + alpha_i)
    - cos alpha_i), in mm (x in m, theta in rad)."""
    return [np.array([1e3 * (xk + DV * (math.cos(tk + ALPHA[i]) - COS_ALPHA[i])) for xk, tk in zip(x, theta)])
            for i in (0, 1)]


def strokes_mm_to_frame(s1, s2):
    """Exact actuator -> frame transform: theta = asin((x_a1 - x_a2) / (2 dv sin alpha_2)),
    x = x_a1 - dv (cos(alpha_1 + theta) - cos alpha_1) (strokes in mm; NaN where no pose fits)."""
    x, theta = [], []
    for a, b in zip(s1, s2):
        a1, a2 = a * 1e-3, b * 1e-3
        s = (a1 - a2) / SPAN
        t = math.asin(s) if abs(s) <= 1.0 else math.nan
        theta.append(t)
        x.append(a1 - DV * (math.cos(ALPHA[0] + t) - COS_ALPHA[0]))
    return np.array(x), np.array(theta)


def tracker(col, fs):
    x, th = np.asarray(col["plant.x_node"]), np.asarray(col["plant.theta_node"])
    xc, thc = np.asarray(col["plant.x_camera"]), np.asarray(col["plant.theta_camera"])
    rmse = lambda a, b: float(np.sqrt(np.mean((b - a) ** 2)))
    return {
        "disp_rmse_mm": rmse(x, xc) * 1000.0,
        "disp_nrmse_pct": rmse(x, xc) / (x.max() - x.min()) * 100.0,
        "rot_nrmse_pct": rmse(th, thc) / (th.max() - th.min()) * 100.0,
        "delay_samples": delay_samples(x, xc, int(round(fs))),
    }


# the columns the indices need besides the controller's (index_signals)
BENCH_COLUMNS = [
    "plant.stroke1_meas", "plant.stroke2_meas", "structure.x27", "structure.theta21", "reference.x27",
    "reference.theta21", "structure.x26", "structure.theta22", "structure.x13", "structure.theta3",
    "reference.x26", "reference.theta22", "reference.x13", "reference.theta3",
]


# ---------------------------------------------------------------- the controller interface
# docs/CONTROLLER_INTERFACE.md: name -> (causality, unit, required)
IFACE = {
    "u1": ("output", "mm", True), "u2": ("output", "mm", True),
    "x_target": ("input", "m", True), "theta_target": ("input", "rad", True),
    "stroke1_meas": ("input", "mm", False), "stroke2_meas": ("input", "mm", False),
    "x_camera": ("input", "m", False), "theta_camera": ("input", "rad", False),
    "load1": ("input", "N", False), "load2": ("input", "N", False),
    "stroke1_est": ("output", "mm", False), "stroke2_est": ("output", "mm", False),
    "x_est": ("output", "m", False), "theta_est": ("output", "rad", False),
    "stroke1_target": ("output", "mm", False), "stroke2_target": ("output", "mm", False),
}
# declared both or none
IFACE_PAIRS = (("stroke1_est", "stroke2_est"), ("x_est", "theta_est"))
# where an input comes from when the system does not connect it (first existing instance)
IFACE_SOURCES = {
    "x_target": [("structure", "x27")], "theta_target": [("structure", "theta21")],
    "stroke1_meas": [("plant", "stroke1_meas")], "stroke2_meas": [("plant", "stroke2_meas")],
    "x_camera": [("tracker", "x_camera"), ("plant", "x_camera")],
    "theta_camera": [("tracker", "theta_camera"), ("plant", "theta_camera")],
    "load1": [("plant", "load1")], "load2": [("plant", "load2")],
}


def parse_maps(specs):
    """--map controller.IFACE=VAR or --map FILE.toml ([controller] IFACE = "VAR") -> {IFACE: VAR}."""
    out = {}

    def add(iface, var, where):
        if iface not in IFACE:
            raise MasterError(f"{where}: {iface!r} is not a controller interface variable (one of "
                              f"{', '.join(IFACE)}; docs/CONTROLLER_INTERFACE.md)")
        if not isinstance(var, str) or not var:
            raise MasterError(f"{where}: give the FMU's variable name as a string")
        out[iface] = var

    for spec in specs:
        if os.path.isfile(spec) or (spec.lower().endswith(".toml") and "=" not in spec):
            import tomllib
            try:
                with open(spec, "rb") as f:
                    doc = tomllib.load(f)
            except (OSError, tomllib.TOMLDecodeError) as e:
                raise MasterError(f"--map {spec}: {e}") from None
            for table, entries in doc.items():
                if table != "controller" or not isinstance(entries, dict):
                    raise MasterError(f"--map {spec}: only a [controller] table of IFACE = \"VAR\" lines is understood, "
                                      f"not {table!r}")
                for iface, var in entries.items():
                    add(iface, var, f"--map {spec} [controller] {iface}")
        else:
            lhs, eq, var = spec.partition("=")
            inst, dot, iface = lhs.strip().partition(".")
            if not eq or not dot or inst != "controller":
                raise MasterError(f"--map {spec!r}: write controller.IFACE=VAR (e.g. controller.u1=u[1]) or give a "
                                  ".toml file")
            add(iface, var.strip(), f"--map {spec}")
    taken = {}
    for iface, var in out.items():
        if var in taken:
            raise MasterError(f"--map: {taken[var]} and {iface} both name the FMU's variable {var!r}")
        taken[var] = iface
    return out


def declared_interface(comp):
    """The interface variables a controller FMU has under their own names (the built-in's)."""
    return {k: k for k, (caus, _, _) in IFACE.items() if k in comp.vars and comp.vars[k].causality == caus}


def controller_interface(comp, mapping):
    """Check `comp` against the controller interface (module doc) with the aliases `mapping`;
    returns {interface name: the FMU's variable} of what it declares. Every problem goes into
    one MasterError; a variable without a unit is a warning on stderr."""
    problems, warnings, declared = [], [], {}
    for iface, (caus, unit, required) in IFACE.items():
        name = mapping.get(iface, iface)
        v = comp.vars.get(name)
        if v is None:
            if iface in mapping:
                problems.append(f"--map controller.{iface}={name}: the FMU has no variable {name!r}")
            elif required:
                problems.append(f"{iface} is missing: a required {caus} [{unit}] (or map it: --map controller.{iface}=VAR)")
            continue
        label = iface if name == iface else f"{iface} (the FMU's {name})"
        if kind(v.type) != "Real" or getattr(v, "dimensions", None):
            problems.append(f"{label} is a {v.type}{' array' if getattr(v, 'dimensions', None) else ''}; the interface "
                            "wants a scalar Real (FMI 2.0) or Float64 (FMI 3.0)")
        if v.causality != caus:
            problems.append(f"{label} has causality {v.causality}; the interface wants {caus}")
        elif v.variability not in ("continuous", "discrete"):
            problems.append(f"{label} has variability {v.variability}; the interface wants continuous or discrete")
        u = v.unit or (v.declaredType.unit if getattr(v, "declaredType", None) is not None else None)
        if u is None:
            warnings.append(f"{label} declares no unit; it is taken to be in {unit}")
        elif u != unit:
            problems.append(f"{label} has unit {u!r}; the interface wants {unit!r}")
        declared[iface] = name
    by_var = {}
    for iface, name in declared.items():
        by_var.setdefault(name, []).append(iface)
    for name, ifaces in by_var.items():
        if len(ifaces) > 1:
            problems.append(f"{' and '.join(ifaces)} are {'both' if len(ifaces) == 2 else 'all'} the FMU's {name!r}; "
                            "each interface variable needs its own")
    for a, b in IFACE_PAIRS:
        if (a in declared) != (b in declared):
            has, lacks = (a, b) if a in declared else (b, a)
            problems.append(f"{has} without {lacks}: the interface takes both or none")
    if problems:
        raise MasterError(f"controller FMU {comp.source} does not implement the controller interface "
                          "(docs/CONTROLLER_INTERFACE.md):\n  - " + "\n  - ".join(problems))
    for w in warnings:
        print(f"warning: controller FMU {comp.source}: {w}", file=sys.stderr)
    return declared


def controller_connections(conns, by, declared):
    """The system's connections for a swapped-in controller (module doc): the controller side
    renamed to the FMU's variable, dropped where the FMU lacks it, and the declared inputs the
    system leaves unconnected fed from their interface source when it exists."""
    ctl = by["controller"]
    out, fed = [], set()
    for se, sc, ee, ec in conns:
        if ee == "controller" or se == "controller":
            end = ec if ee == "controller" else sc
            name = declared.get(end) if end in IFACE else (end if end in ctl.vars else None)
            if name is None:
                continue
            if ee == "controller":
                out.append((se, sc, ee, name))
                fed.add(end)
            else:
                out.append((se, name, ee, ec))
        else:
            out.append((se, sc, ee, ec))
    for iface, name in declared.items():
        if IFACE[iface][0] != "input" or iface in fed:
            continue
        for inst, var in IFACE_SOURCES.get(iface, []):
            if inst in by and var in by[inst].vars and by[inst].vars[var].causality == "output":
                out.append((inst, var, "controller", name))
                break
    return out


# ---------------------------------------------------------------- run
def benchmark_dir():
    env = os.environ.get("MARTHS_BENCHMARK_DIR")
    if env:
        return env
    for c in ("../shared/benchmark", os.path.join(HERE, "../../shared/benchmark")):
        if os.path.isdir(c):
            return c
    return None


def record_duration(record):
    key = record.strip()
    if key.lower() in RECORDS:
        d = benchmark_dir()
        if d is None:
            return None
        path = os.path.join(d, RECORDS[key.lower()])
    else:
        path = key
    if not path.lower().endswith((".csv", ".txt")) or not os.path.isfile(path):
        return None
    last = None
    for line in open(path):
        s = line.strip()
        if s and not s.startswith("#"):
            try:
                last = float(s.split(",")[0])
            except ValueError:
                pass
    return last


def step_count(start, stop, h):
    return max(0, int(math.floor((stop - start) / h + 1e-9)))


def fmt(x):
    """Shortest round-trip text of a float in the layout of Rust's ryu crate (what the Rust
    master writes), so that the two results.csv files can be compared byte for byte:
    fixed notation for 1e-5 <= |x| < 1e16, otherwise d.ddde-7 / de21."""
    x = float(x)
    if x != x:
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    sign = "-" if math.copysign(1.0, x) < 0 else ""
    if x == 0:
        return sign + "0.0"
    r = repr(abs(x))
    m, e = (r.split("e") + ["0"])[:2]
    ip, fp = (m.split(".") + [""])[:2]
    raw = ip + fp
    stripped = raw.lstrip("0")
    kk = len(ip) + int(e) - (len(raw) - len(stripped))  # 10^(kk-1) <= |x| < 10^kk
    digits = stripped.rstrip("0")
    k = kk - len(digits)
    if 0 <= k and kk <= 16:
        return sign + digits + "0" * k + ".0"
    if 0 < kk <= 16:
        return sign + digits[:kk] + "." + digits[kk:]
    if -5 < kk <= 0:
        return sign + "0." + "0" * (-kk) + digits
    if len(digits) == 1:
        return f"{sign}{digits}e{kk - 1}"
    return f"{sign}{digits[0]}.{digits[1:]}e{kk - 1}"


def parse_limit(text):
    """`INSTANCE.OUTPUT=MAX` (|value| <= MAX) or `INSTANCE.OUTPUT=MIN:MAX` -> (inst, out, lo, hi)."""
    def bad(why):
        return MasterError(f"--limit {text!r}: {why}; write INSTANCE.OUTPUT=MAX or INSTANCE.OUTPUT=MIN:MAX")
    name, eq, rng = text.partition("=")
    if not eq:
        raise bad("no '='")
    inst, dot, var = name.partition(".")
    if not dot:
        raise bad("no INSTANCE. before the output")

    def num(x):
        try:
            v = float(x)
        except ValueError:
            raise bad("not a number") from None
        if math.isnan(v):
            raise bad("not a number")
        return v
    if ":" in rng:
        a, _, b = rng.partition(":")
        lo, hi = num(a), num(b)
    else:
        m = abs(num(rng))
        lo, hi = -m, m
    if lo > hi:
        raise bad("MIN is above MAX")
    return inst, var, lo, hi


def declared_range(v):
    """The [min, max] a Real variable declares (infinite where it declares none)."""
    return (float(v.min) if v.min is not None else -math.inf, float(v.max) if v.max is not None else math.inf)


class Run:
    def __init__(self, comps, conns, start, limits=(), probe=()):
        """`probe`: (instance, input) pairs whose value as set before each step (the start value
        at t0) is recorded per row in self.probe_rows."""
        self.comps, self.start = comps, start
        names = [c.name for c in comps]
        idx = {n: i for i, n in enumerate(names)}
        self.links = []
        for se, sc, ee, ec in conns:
            a, b = comps[idx[se]], comps[idx[ee]]
            sv, ev = a.var(sc), b.var(ec)
            if sv.causality != "output" or ev.causality != "input":
                raise MasterError(f"connection {se}.{sc} -> {ee}.{ec} must go from an output to an input")
            if kind(sv.type) is None or kind(sv.type) != kind(ev.type):
                raise MasterError(f"connection {se}.{sc} -> {ee}.{ec}: type mismatch {sv.type} -> {ev.type}")
            self.links.append((idx[se], sv, idx[ee], ev))
        self.order = order(names, [(a, b, comps[a].feedthrough(sv.name)) for (a, sv, b, _) in self.links])
        # the outputs read and recorded: an FMI 3.0 output of another type (Binary, Clock, UInt8, an
        # array) is neither (a connection of one is refused above)
        self.outputs = [[v for v in c.md.modelVariables if v.causality == "output" and kind(v.type) is not None
                         and not getattr(v, "dimensions", None)] for c in comps]
        self.columns = ["time"] + [f"{c.name}.{v.name}" for c, vs in zip(comps, self.outputs) for v in vs
                                   if kind(v.type) != "String"]
        self.ranges = [{v.valueReference: declared_range(v) for v in vs if kind(v.type) == "Real"} for vs in self.outputs]
        for inst, var, lo, hi in limits:
            if inst not in idx:
                raise MasterError(f"--limit {inst}.{var}: there is no instance {inst!r} in the system")
            v = next((v for v in self.outputs[idx[inst]] if v.name == var and kind(v.type) == "Real"), None)
            if v is None:
                raise MasterError(f"--limit {inst}.{var}: {inst} has no Real output {var!r}")
            a, b = self.ranges[idx[inst]][v.valueReference]
            self.ranges[idx[inst]][v.valueReference] = (max(a, lo), min(b, hi))
        self.probe = [(idx[inst], comps[idx[inst]].var(var)) for inst, var in probe]
        self.probe_rows = []

    def simulate(self, stop, step=STEP, jacobi=False, realtime=False):
        comps = self.comps
        slaves = []
        try:
            for c in comps:
                s = slave(c)
                s.instantiate()
                slaves.append(s)
                s.setupExperiment(startTime=self.start, stopTime=stop)
                for v, x in c.params:
                    setter(s, kind(v.type))([v.valueReference], [x])
            for i in self.order:
                slaves[i].enterInitializationMode()
            for i in self.order:
                slaves[i].exitInitializationMode()
            values = [dict() for _ in comps]  # vr -> value
            # the probed inputs: start values, then what write() sets
            probe_now = [comps[i].value(v.name) or 0.0 for i, v in self.probe]
            probe_links = {}  # instance -> [(slot, source instance, source variable)]
            for slot, (i, v) in enumerate(self.probe):
                for a, sv, b, ev in self.links:
                    if b == i and ev.valueReference == v.valueReference:
                        probe_links.setdefault(i, []).append((slot, a, sv))
            self.probe_rows = []

            def read(i):
                for ty in ("Real", "Integer", "Boolean", "String"):
                    vs = [v for v in self.outputs[i] if kind(v.type) == ty]
                    if vs:
                        got = getter(slaves[i], ty)([v.valueReference for v in vs])
                        for v, x in zip(vs, got):
                            if ty == "Real" and not math.isfinite(x):
                                raise MasterError(f"output {v.name} is {x}; a non-finite value is not passed on")
                            if ty == "Real":
                                lo, hi = self.ranges[i][v.valueReference]
                                if not lo <= x <= hi:
                                    unit = v.unit or ""
                                    raise MasterError(f"interlock: output {v.name} = {x} {unit} passed its limit "
                                                      f"[{lo}, {hi}] {unit}; the run is stopped as a lab's "
                                                      "interlock would stop the test")
                            values[i][v.valueReference] = x

            def write(i):
                for ty in ("Real", "Integer", "Boolean", "String"):
                    ls = [(sv, ev, a) for (a, sv, b, ev) in self.links if b == i and kind(ev.type) == ty]
                    if ls:
                        setter(slaves[i], ty)([ev.valueReference for _, ev, _ in ls], [values[a][sv.valueReference] for sv, _, a in ls])
                for slot, a, sv in probe_links.get(i, ()):
                    probe_now[slot] = values[a][sv.valueReference]

            def row(t):
                self.probe_rows.append(list(probe_now))
                r = [t]
                for i, vs in enumerate(self.outputs):
                    for v in vs:
                        if kind(v.type) != "String":
                            r.append(float(values[i][v.valueReference]))
                return r

            for i in self.order:
                read(i)
            rows = [row(self.start)]
            n = step_count(self.start, stop, step)
            begin = time.perf_counter()
            overruns = 0
            error = None
            for k in range(n):
                t = self.start + k * step
                current = None
                try:
                    if jacobi:
                        for i in self.order:
                            current = i
                            write(i)
                        for i in self.order:
                            current = i
                            slaves[i].doStep(currentCommunicationPoint=t, communicationStepSize=step)
                        for i in self.order:
                            current = i
                            read(i)
                    else:
                        for i in self.order:
                            current = i
                            write(i)
                            slaves[i].doStep(currentCommunicationPoint=t, communicationStepSize=step)
                            read(i)
                except Exception as e:  # fmpy raises FMICallException
                    error = f"FMU {comps[current].name} at t = {t} s (step {k}): {e}; the run stopped, {len(rows)} rows are kept"
                    break
                rows.append(row(self.start + (k + 1) * step))
                if realtime:
                    late = time.perf_counter() - begin - (k + 1) * step
                    if late < 0:
                        time.sleep(-late)
                    else:
                        overruns += 1
            return rows, error, time.perf_counter() - begin
        finally:
            for s in slaves:
                try:
                    s.terminate()
                except Exception:
                    pass
                try:
                    s.freeInstance()
                except Exception:
                    pass


def setter(s, ty):
    return {"Real": s.setReal, "Integer": s.setInteger, "Boolean": s.setBoolean, "String": s.setString}[kind(ty)]


def getter(s, ty):
    return {"Real": s.getReal, "Integer": s.getInteger, "Boolean": s.getBoolean, "String": s.getString}[kind(ty)]


def write_csv(path, columns, rows):
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n")
        for r in rows:
            f.write(",".join(fmt(x) for x in r) + "\n")


def parser():
    """The command line (also what tests build run()'s options with)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--system")
    p.add_argument("--plant", choices=["state-space", "virtual"])
    p.add_argument("--feedback", choices=["actuators", "camera"])
    p.add_argument("--record")
    p.add_argument("--scale", type=float)
    p.add_argument("--trials", type=int, default=None, help="default: 4, or 1 without a plant.trial parameter")
    p.add_argument("--seed", type=int)
    p.add_argument("--duration", type=float)
    p.add_argument("--step", type=float, default=STEP, help="communication step [s] (default 1/1024)")
    p.add_argument("--realtime", action="store_true")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="INSTANCE.VARIABLE=VALUE")
    p.add_argument("--limit", dest="limits", action="append", default=[], metavar="INSTANCE.OUTPUT=[MIN:]MAX",
                   help="interlock on a Real output, on top of the [min, max] its FMU declares")
    p.add_argument("--out", default="results")
    p.add_argument("--jacobi", action="store_true")
    p.add_argument("--save-trials", action="store_true")
    p.add_argument("--no-plots", action="store_true", help="accepted for compatibility; this script writes no plots")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--controller", metavar="FILE.fmu",
                   help="an FMI 2.0/3.0 Co-Simulation FMU with the controller interface (docs/CONTROLLER_INTERFACE.md) "
                        "in place of the system's controller")
    p.add_argument("--map", dest="maps", action="append", default=[], metavar="controller.IFACE=VAR|FILE.toml",
                   help="the --controller FMU's variable for an interface name (repeatable), or a .toml file of them")
    return p


def main(argv=None):
    p = parser()
    a = p.parse_args(argv)
    if not (math.isfinite(a.step) and 0.0 < a.step <= MAX_STEP):
        p.error(f"--step {a.step} s must be a number in (0, {MAX_STEP}] s (for example 0.001, or the default 1/1024)")
    os.makedirs(a.out, exist_ok=True)
    try:
        report = run(a)
    except MasterError as e:
        open(os.path.join(a.out, "error.txt"), "w").write(f"{e}\n")
        print(f"error: {e}", file=sys.stderr)
        return 1
    if not a.quiet:
        for t in report["trials"]:
            print(f"trial {t['trial']}: " + ", ".join(f"{k}={v}" for k, v in t.items() if k != "trial"))
        print(f"wall {report['wall_s']:.2f} s, {report['realtime_factor']:.1f}x real time")
    return 0


def run(a):
    system = a.system or os.environ.get("MARTHS_SYSTEMS_DIR", os.path.join(HERE, "..", "systems"))
    if not a.system:
        system = os.path.join(system, "vmarths_virtual_camera.ssd" if a.plant == "virtual" else "vmarths_state_space.ssd")
    comps_d, conns, start, stop_default = read_ssd(system)
    if a.maps and not a.controller:
        raise MasterError("--map names the variables of a --controller FMU; give --controller FILE.fmu")
    if a.controller:
        d = next((d for d in comps_d if d["name"] == "controller"), None)
        if d is None:
            raise MasterError(f"system {system} has no component `controller` for --controller to take the place of")
        if not os.path.isfile(a.controller):
            raise MasterError(f"--controller {a.controller}: no such file")
        d["source"] = os.path.abspath(a.controller)
    fmus = {}
    comps = [Comp(c["name"], c["source"], fmus) for c in comps_d]
    by = {c.name: c for c in comps}
    names = None  # the controller's interface variables: interface name -> the FMU's variable
    if a.controller:
        names = controller_interface(by["controller"], parse_maps(a.maps))
        conns = controller_connections(conns, by, names)
        if a.feedback and "feedback" not in by["controller"].vars:
            raise MasterError(f"--feedback sets the built-in controller's parameter `feedback`; the controller FMU "
                              f"{a.controller} has none")
    elif "controller" in by:
        names = declared_interface(by["controller"])
    for c, d in zip(comps, comps_d):
        for name, text in d["params"]:
            # the system binds the built-in controller's mode and feedback; a swapped-in FMU gets
            # only the bindings it has a parameter for
            if a.controller and c.name == "controller" and name not in c.vars:
                continue
            c.set(name, text)

    def setv(inst, var, text):
        if inst not in by:
            raise MasterError(f"system {system} has no instance {inst!r}")
        by[inst].set(var, text)

    if a.plant:
        setv("plant", "mode", a.plant)
    if a.feedback:
        setv("controller", "feedback", a.feedback)
    for inst in ("structure", "reference"):
        if a.record is not None and (inst == "structure" or (inst in by and "record" in by[inst].vars)):
            setv(inst, "record", a.record)
        if a.scale is not None and (inst == "structure" or (inst in by and "scale" in by[inst].vars)):
            setv(inst, "scale", rust_float(a.scale))
    if a.seed is not None:
        setv("plant", "seed", str(a.seed))
    for s in a.sets:
        lhs, _, value = s.partition("=")
        inst, _, var = lhs.strip().partition(".")
        setv(inst, var, value)
    if a.duration is not None:
        stop = a.duration
    else:
        rec = by["structure"].value("record") if "structure" in by else None
        stop = (record_duration(rec) if rec else None) or stop_default
        if stop is None:
            raise MasterError("cannot tell how long the record lasts; give --duration SECONDS")
    t0 = start or 0.0
    has_trial = "plant" in by and "trial" in by["plant"].vars
    trials = max(1, a.trials if a.trials is not None else (4 if has_trial else 1))
    if trials > 1 and not has_trial:
        raise MasterError("--trials > 1 needs an instance `plant` with an Integer parameter `trial`; use --trials 1")
    camera = "plant" in by and by["plant"].value("mode") == "virtual"
    if "controller" in by and by["controller"].value("feedback") == "camera" and not camera:
        raise MasterError("camera feedback needs the virtual plant (the state-space plant has no camera): add --plant virtual")
    targets = names is not None and "x_target" in names and "theta_target" in names
    probe = [("controller", names["x_target"]), ("controller", names["theta_target"])] if targets else []
    sim = Run(comps, conns, t0, [parse_limit(x) for x in a.limits], probe)
    sources = index_signals(names) if targets else None
    out = []
    tr = None
    begin = time.perf_counter()
    simulated = 0.0
    stepping = 0.0
    for k in range(trials):
        plant = by.get("plant")
        saved = list(plant.params) if plant else None
        if plant is not None and "trial" in plant.vars:
            plant.set("trial", str(k))
        rows, error, loop_s = sim.simulate(t0 + stop, step=a.step, jacobi=a.jacobi, realtime=a.realtime)
        stepping += loop_s
        if plant is not None:
            plant.params = saved
        simulated += (len(rows) - 1) * a.step
        if k == 0 or a.save_trials:
            write_csv(os.path.join(a.out, "results.csv" if k == 0 else f"results_trial{k}.csv"), sim.columns, rows)
        if error:
            raise MasterError(f"trial {k}: {error}")
        data = np.array(rows)
        col = {c: data[:, j] for j, c in enumerate(sim.columns)}
        if sources is not None and all(c in col for c in BENCH_COLUMNS):
            reached = np.array(sim.probe_rows)
            for name, stroke in zip(target_columns(names), frame_to_strokes_mm(reached[:, 0], reached[:, 1])):
                col[name] = stroke
            col[NODE_OF_MEAS[0]], col[NODE_OF_MEAS[1]] = strokes_mm_to_frame(col[MEAS[0]], col[MEAS[1]])
            out.append(dict(trial=k, **indices(col, 1.0 / a.step, sources)))
            if k == 0 and camera:
                tr = tracker(col, 1.0 / a.step)
    wall = time.perf_counter() - begin
    unc = [t for t in out if t["trial"] > 0] or out
    mean = {j: (np.mean([t[j] for t in unc], axis=0).tolist() if unc else []) for j in (f"J{i}" for i in range(1, 11))}
    report = {"trials": out, "mean": mean, "tracker": tr, "wall_s": wall, "realtime_factor": simulated / stepping}
    if out:
        report["index_sources"] = describe_sources(sim, names, sources, a.jacobi)
    with open(os.path.join(a.out, "indices.json"), "w") as f:
        json.dump(json_safe(report), f, indent=2)
        f.write("\n")
    return report


def json_safe(x):
    """NaN and infinities as null (what the Rust master's serde_json writes; JSON has no NaN)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    return x


def rust_float(x):
    """Text of a float as Rust's `{}` writes it (what `marths run --scale` passes on)."""
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


if __name__ == "__main__":
    sys.exit(main())
