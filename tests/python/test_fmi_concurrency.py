"""Concurrency and determinism of the FMUs in one host process: 32 instances of each
FMU created, stepped from several threads and freed, with results equal to each instance run
alone; two runs with the same parameters give bit-identical outputs."""
import threading
import traceback
from ctypes import c_double, c_uint

import pytest

from conftest import ALL_FMUS, fmu_path
from fmi_host import OK, Fmu

H = 1.0 / 1024
N_INSTANCES = 32
N_THREADS = 4
N_STEPS = 200


def outputs_of(fmu):
    return [vr for name, (vr, t, c) in fmu.vars.items() if t == "Real" and c == "output"]


def run(fmu, inst, k, n_steps):
    """Step one instance; input k-dependent so instances differ; returns the output history."""
    outs = outputs_of(fmu)
    vrs = (c_uint * len(outs))(*outs)
    buf = (c_double * len(outs))()
    ins = [vr for name, (vr, t, c) in fmu.vars.items() if t == "Real" and c == "input"]
    hist = []
    for s in range(n_steps):
        for j, vr in enumerate(ins):
            # small inputs in range for every FMU (mm commands, N forces, m targets)
            v = 1e-3 * (k + 1) * ((s % 50) / 50.0) * (1 + j)
            assert inst.call("fmi2SetReal", (c_uint * 1)(vr), 1, (c_double * 1)(v)) == OK, inst.messages
        assert inst.step(s * H, H) == OK, inst.messages
        assert inst.call("fmi2GetReal", vrs, len(outs), buf) == OK
        hist.append(tuple(buf))
    return hist


@pytest.mark.parametrize("name", ALL_FMUS)
def test_32_instances_from_4_threads_match_each_alone(name):
    fmu = Fmu(fmu_path(name))
    insts = [fmu.instantiate(f"i{k}") for k in range(N_INSTANCES)]
    for i in insts:
        assert i.c, i.messages
        i.init()
    results = [None] * N_INSTANCES
    # an assertion or exception in a worker thread only reaches pytest as a warning: each worker
    # records its instances' failures here, and the test body asserts them
    failures = {}

    def worker(w):
        for k in range(w, N_INSTANCES, N_THREADS):
            try:
                results[k] = run(fmu, insts[k], k, N_STEPS)
            except BaseException as e:  # noqa: BLE001 - reported below, in the test's thread
                failures[k] = "".join(traceback.format_exception(e))

    threads = [threading.Thread(target=worker, args=(w,)) for w in range(N_THREADS)]
    [t.start() for t in threads]
    [t.join() for t in threads]
    for i in insts:
        i.free()
    assert not failures, "instances that failed in their threads:\n" + "\n".join(
        f"instance {k}: {tb}" for k, tb in sorted(failures.items()))
    assert [k for k, r in enumerate(results) if r is None or len(r) != N_STEPS] == []
    for k in range(N_INSTANCES):  # every instance re-run alone, sequentially
        alone = fmu.instantiate("alone")
        alone.init()
        assert run(fmu, alone, k, N_STEPS) == results[k], f"instance {k} differs when run alone"
        alone.free()
    if any(c == "input" for (_, _, c) in fmu.vars.values()):
        assert results[0] != results[-1], "inputs differ per instance, so must the outputs"
