"""Load and unload each FMU's library 1000 times in one process (dlopen, instantiate, step,
free, dlclose): the process must not grow. Memory is read from /proc/self/statm."""
import ctypes
import os
import _ctypes

import pytest

from conftest import ALL_FMUS, fmu_path
from fmi_host import Callbacks, Fmu, LOGGER

CYCLES = 1000


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


@pytest.mark.parametrize("name", ALL_FMUS)
def test_load_unload_1000_times_does_not_grow(name):
    fmu = Fmu(fmu_path(name))
    so, guid = fmu.so_path, fmu.guid.encode()
    res = fmu.resource_uri.encode()
    log = LOGGER(lambda *a: None)
    cb = Callbacks(log, ctypes.cast(None, type(Callbacks().allocateMemory)),
                   ctypes.cast(None, type(Callbacks().freeMemory)),
                   ctypes.cast(None, type(Callbacks().stepFinished)), None)
    baseline = None
    for k in range(CYCLES):
        handle = _ctypes.dlopen(so, os.RTLD_NOW | os.RTLD_LOCAL)
        lib = ctypes.CDLL(so, handle=handle)
        lib.fmi2Instantiate.restype = ctypes.c_void_p
        lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.POINTER(Callbacks), ctypes.c_int, ctypes.c_int]
        lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
        c = lib.fmi2Instantiate(b"cycle", 1, guid, res, ctypes.byref(cb), 0, 0)
        assert c, f"cycle {k}: instantiate failed"
        for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode"):
            assert getattr(lib, f)(ctypes.c_void_p(c)) == 0
        assert lib.fmi2DoStep(c, 0.0, 1.0 / 1024, 1) == 0
        lib.fmi2FreeInstance(c)
        del lib
        _ctypes.dlclose(handle)
        if k == 100:
            baseline = rss_kib()
    growth = rss_kib() - baseline
    print(f"{name}: RSS growth over {CYCLES - 100} load/unload cycles: {growth} KiB")
    assert growth < 2048, f"{name}: the process grew by {growth} KiB"
