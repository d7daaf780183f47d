"""A minimal FMI 2.0 co-simulation host in ctypes: independent of our Rust code and of fmpy's
wrappers (which raise on errors), so tests can see every status code and log message.

    fmu = Fmu("target/fmu/oscillator.fmu")       # unzips, reads modelDescription.xml, dlopens
    c = fmu.instantiate("a")                     # returns an Instance (pointer + helpers)
    c.status("fmi2DoStep", 0.0, 1e-3, 1)         # raw status code
    c.messages                                   # log messages the FMU sent
"""
import ctypes
import os
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from ctypes import (CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_int, c_size_t,
                    c_uint, c_void_p, byref)

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)

LOGGER = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)
STEP_FINISHED = CFUNCTYPE(None, c_void_p, c_int)
ALLOC = CFUNCTYPE(c_void_p, c_size_t, c_size_t)
FREE = CFUNCTYPE(None, c_void_p)


class Callbacks(Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", c_void_p)]


FMI2_FUNCTIONS = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
]


class Fmu:
    """An unzipped FMU with its library loaded."""

    def __init__(self, path):
        self.tmp = tempfile.TemporaryDirectory(prefix="fmi_host_")
        with zipfile.ZipFile(path) as z:
            z.extractall(self.tmp.name)
        self.dir = self.tmp.name
        root = ET.parse(os.path.join(self.dir, "modelDescription.xml")).getroot()
        self.guid = root.get("guid")
        self.identifier = root.find("CoSimulation").get("modelIdentifier")
        self.vars = {}
        for sv in root.find("ModelVariables"):
            t = [c for c in sv][0]
            self.vars[sv.get("name")] = (int(sv.get("valueReference")), t.tag, sv.get("causality"))
        self.so_path = os.path.join(self.dir, "binaries", "linux64", self.identifier + ".so")
        self.lib = ctypes.CDLL(self.so_path)
        L = self.lib
        L.fmi2Instantiate.restype = c_void_p
        L.fmi2Instantiate.argtypes = [c_char_p, c_int, c_char_p, c_char_p, POINTER(Callbacks), c_int, c_int]
        L.fmi2GetVersion.restype = c_char_p
        L.fmi2GetTypesPlatform.restype = c_char_p
        L.fmi2FreeInstance.argtypes = [c_void_p]
        L.fmi2FreeInstance.restype = None
        L.fmi2DoStep.argtypes = [c_void_p, c_double, c_double, c_int]
        L.fmi2SetupExperiment.argtypes = [c_void_p, c_int, c_double, c_double, c_int, c_double]
        for f in FMI2_FUNCTIONS:
            fn = getattr(L, f)
            if f not in ("fmi2Instantiate", "fmi2GetVersion", "fmi2GetTypesPlatform", "fmi2FreeInstance",
                         "fmi2DoStep", "fmi2SetupExperiment"):
                fn.restype = c_int
        self.resource_uri = "file://" + os.path.join(self.dir, "resources").replace(" ", "%20")

    def vr(self, name):
        return self.vars[name][0]

    def instantiate(self, name="instance", guid=None, fmu_type=1, logging=True, resource_uri=None):
        inst = Instance(self, name)
        p = self.lib.fmi2Instantiate(name.encode() if name is not None else None, fmu_type,
                                     (guid or self.guid).encode(),
                                     (resource_uri or self.resource_uri).encode(),
                                     byref(inst.callbacks), 0, 1 if logging else 0)
        inst.c = p
        return inst


class Instance:
    def __init__(self, fmu, name):
        self.fmu = fmu
        self.name = name
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

        self._log = LOGGER(log)
        self.callbacks = Callbacks(self._log, ALLOC(), FREE(), STEP_FINISHED(), None)
        self.c = None

    def call(self, f, *args):
        return getattr(self.fmu.lib, f)(c_void_p(self.c), *args)

    def last_message(self):
        return self.messages[-1][2] if self.messages else ""

    def init(self, start=0.0, params=None):
        for k, v in (params or {}).items():
            assert self.set(k, v) == OK, self.messages
        assert self.call("fmi2SetupExperiment", 0, 0.0, start, 0, 0.0) == OK
        assert self.call("fmi2EnterInitializationMode") == OK, self.messages
        assert self.call("fmi2ExitInitializationMode") == OK, self.messages

    def set(self, name, value):
        vr, t, _ = self.fmu.vars[name]
        vrs = (c_uint * 1)(vr)
        if t == "Real":
            return self.call("fmi2SetReal", vrs, 1, (c_double * 1)(value))
        if t in ("Integer", "Boolean"):
            return self.call("fmi2Set" + t, vrs, 1, (c_int * 1)(int(value)))
        return self.call("fmi2SetString", vrs, 1, (c_char_p * 1)(value.encode()))

    def get(self, name):
        vr, t, _ = self.fmu.vars[name]
        vrs = (c_uint * 1)(vr)
        if t == "Real":
            out = (c_double * 1)()
        elif t in ("Integer", "Boolean"):
            out = (c_int * 1)()
        else:
            out = (c_char_p * 1)()
        s = self.call("fmi2Get" + t, vrs, 1, out)
        if s != OK:
            raise RuntimeError(f"fmi2Get{t}({name}) returned {s}: {self.last_message()}")
        v = out[0]
        return v.decode() if isinstance(v, bytes) else (bool(v) if t == "Boolean" else v)

    def get_reals(self, names):
        vrs = (c_uint * len(names))(*[self.fmu.vr(n) for n in names])
        out = (c_double * len(names))()
        assert self.call("fmi2GetReal", vrs, len(names), out) == OK, self.messages
        return list(out)

    def step(self, t, h):
        return self.fmu.lib.fmi2DoStep(self.c, t, h, 1)

    def free(self):
        if self.c:
            self.fmu.lib.fmi2FreeInstance(self.c)
            self.c = None
