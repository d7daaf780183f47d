"""Run an SSP system in libcosim (the Open Simulation Platform's co-simulation library, through
libcosimpy) with libcosim's own SSP loader and its integer-nanosecond fixed step, and record
every Real output of every instance at every step as a results.csv that `marths indices`
reads (time, then INSTANCE.VARIABLE columns).

libcosim keeps time as int64 nanoseconds: a step of 1/1024 s is 976562 ns. Its fixed-step
algorithm is Jacobi-type: every instance steps from the values of the last communication
point.
"""
import os

from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

NS = 1_000_000_000


def run_ssp(ssd, step_ns, stop_s, initial=None, out_csv=None):
    """Run `ssd` for floor(stop_s / step) steps of `step_ns`; `initial` maps
    (instance, variable) to a start value set before the start (over the .ssd's own binding):
    a str sets a String, a bool a Boolean. Returns (columns, rows) and writes `out_csv` when
    given."""
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(ssd), step_size=step_ns)
    slaves = {s.name.decode(): s.index for s in ex.slave_infos()}
    setters = {str: ex.string_initial_value, bool: ex.boolean_initial_value}
    for (inst, var), value in (initial or {}).items():
        vr = next(v.reference for v in ex.slave_variables(slaves[inst]) if v.name.decode() == var)
        assert setters[type(value)](slaves[inst], vr, value), f"{inst}.{var} = {value}"
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    outputs = []
    for inst, idx in sorted(slaves.items(), key=lambda kv: kv[1]):
        refs = [(v.name.decode(), v.reference) for v in ex.slave_variables(idx)
                if v.causality == CosimVariableCausality.OUTPUT.value and v.type == CosimVariableType.REAL.value]
        outputs.append((inst, idx, refs))
    columns = ["time"] + [f"{inst}.{name}" for inst, _, refs in outputs for name, _ in refs]
    n = int(stop_s * NS) // step_ns

    def row(step):
        r = [step * step_ns / NS]
        for _, idx, refs in outputs:
            r.extend(obs.last_real_values(idx, [vr for _, vr in refs]))
        return r

    assert ex.step(1), "libcosim: the first step failed (see its log)"
    rows = [row(1)]
    for k in range(2, n + 1):
        assert ex.step(1), f"libcosim: step {k} failed (see its log)"
        rows.append(row(k))
    if out_csv:
        os.makedirs(os.path.dirname(out_csv), exist_ok=True)
        with open(out_csv, "w") as f:
            f.write(",".join(columns) + "\n")
            for r in rows:
                f.write(",".join(repr(float(x)) for x in r) + "\n")
    return columns, rows
