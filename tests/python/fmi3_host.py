"""A minimal FMI 3.0 co-simulation host in ctypes, after the FMI 3.0 headers that fmpy ships
(fmi3FunctionTypes.h): independent of our Rust code and of fmpy's wrappers (which raise on
errors), so tests can see every status code and log message.

    fmu = Fmu3("target/fmu3/oscillator.fmu")     # unzips, reads modelDescription.xml, dlopens
    c = fmu.instantiate("a")                     # an Instance3 (pointer + helpers)
    c.call("fmi3Terminate")                      # raw status code
    c.messages                                   # (status, category, message) the FMU logged

fmi3Boolean is C `bool` (ctypes c_bool, one byte); fmi3GetBinary returns a size and a pointer
per value; fmi3LogMessageCallback is not variadic.
"""
import ctypes
import os
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from ctypes import (CFUNCTYPE, POINTER, byref, c_bool, c_char_p, c_double, c_int, c_int32,
                    c_size_t, c_uint8, c_uint32, c_void_p)

OK, WARNING, DISCARD, ERROR, FATAL = range(5)

LOG_MESSAGE = CFUNCTYPE(None, c_void_p, c_int, c_char_p, c_char_p)
INTERMEDIATE_UPDATE = CFUNCTYPE(None, c_void_p, c_double, c_bool, c_bool, c_bool, c_bool,
                                POINTER(c_bool), POINTER(c_double))

# every function of fmi3Functions.h (the library must export them all)
FMI3_FUNCTIONS = """
fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange fmi3InstantiateCoSimulation
fmi3InstantiateScheduledExecution fmi3FreeInstance fmi3EnterInitializationMode
fmi3ExitInitializationMode fmi3EnterEventMode fmi3Terminate fmi3Reset fmi3GetFloat32
fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16 fmi3GetInt32 fmi3GetUInt32
fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString fmi3GetBinary fmi3GetClock
fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary
fmi3SetClock fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies fmi3GetFMUState
fmi3SetFMUState fmi3FreeFMUState fmi3SerializedFMUStateSize fmi3SerializeFMUState
fmi3DeserializeFMUState fmi3GetDirectionalDerivative fmi3GetAdjointDerivative
fmi3EnterConfigurationMode fmi3ExitConfigurationMode fmi3GetIntervalDecimal
fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction fmi3SetIntervalDecimal
fmi3SetIntervalFraction fmi3SetShiftDecimal fmi3SetShiftFraction fmi3EvaluateDiscreteStates
fmi3UpdateDiscreteStates fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime
fmi3SetContinuousStates fmi3GetContinuousStateDerivatives fmi3GetEventIndicators
fmi3GetContinuousStates fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators
fmi3GetNumberOfContinuousStates fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep
fmi3ActivateModelPartition
""".split()

PLATFORM = "x86_64-linux"


class Fmu3:
    """An unzipped FMI 3.0 FMU with its library loaded."""

    def __init__(self, path):
        self.tmp = tempfile.TemporaryDirectory(prefix="fmi3_host_")
        with zipfile.ZipFile(path) as z:
            z.extractall(self.tmp.name)
        self.dir = self.tmp.name
        self.root = ET.parse(os.path.join(self.dir, "modelDescription.xml")).getroot()
        assert self.root.get("fmiVersion") == "3.0", self.root.get("fmiVersion")
        self.token = self.root.get("instantiationToken")
        self.cosim = self.root.find("CoSimulation")
        self.identifier = self.cosim.get("modelIdentifier")
        # name -> (value reference, element name, causality, variability)
        self.vars = {}
        for v in self.root.find("ModelVariables"):
            self.vars[v.get("name")] = (int(v.get("valueReference")), v.tag,
                                        v.get("causality", "local"), v.get("variability"))
        self.so_path = os.path.join(self.dir, "binaries", PLATFORM, self.identifier + ".so")
        self.lib = ctypes.CDLL(self.so_path)
        L = self.lib
        for f in FMI3_FUNCTIONS:
            getattr(L, f).restype = c_int
        L.fmi3GetVersion.restype = c_char_p
        L.fmi3InstantiateCoSimulation.restype = c_void_p
        L.fmi3InstantiateCoSimulation.argtypes = [
            c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool, POINTER(c_uint32),
            c_size_t, c_void_p, LOG_MESSAGE, INTERMEDIATE_UPDATE]
        L.fmi3InstantiateModelExchange.restype = c_void_p
        L.fmi3InstantiateModelExchange.argtypes = [c_char_p, c_char_p, c_char_p, c_bool, c_bool,
                                                   c_void_p, LOG_MESSAGE]
        L.fmi3InstantiateScheduledExecution.restype = c_void_p
        L.fmi3InstantiateScheduledExecution.argtypes = [
            c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_void_p, LOG_MESSAGE, c_void_p,
            c_void_p, c_void_p]
        L.fmi3FreeInstance.argtypes = [c_void_p]
        L.fmi3FreeInstance.restype = None
        L.fmi3EnterInitializationMode.argtypes = [c_void_p, c_bool, c_double, c_double, c_bool, c_double]
        L.fmi3DoStep.argtypes = [c_void_p, c_double, c_double, c_bool, POINTER(c_bool),
                                 POINTER(c_bool), POINTER(c_bool), POINTER(c_double)]
        self.resource_path = os.path.join(self.dir, "resources") + os.sep

    def vr(self, name):
        return self.vars[name][0]

    def first(self, tag, causality=None, variability=None):
        """The value reference of the first variable of element `tag` (and causality), or None."""
        for vr, t, c, v in self.vars.values():
            if t == tag and causality in (None, c) and variability in (None, v):
                return vr
        return None

    def instantiate(self, name="instance", token=None, logging=True, event_mode_used=False,
                    resource_path=None, required=()):
        inst = Instance3(self, name)
        req = (c_uint32 * max(1, len(required)))(*required)
        inst.c = self.lib.fmi3InstantiateCoSimulation(
            name.encode() if name is not None else None,
            (token if token is not None else self.token).encode(),
            (resource_path or self.resource_path).encode(),
            False, logging, event_mode_used, False, req, len(required), None, inst._log,
            INTERMEDIATE_UPDATE())
        return inst


class Instance3:
    def __init__(self, fmu, name):
        self.fmu = fmu
        self.name = name
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

        self._log = LOG_MESSAGE(log)
        self.c = None

    def call(self, f, *args):
        return getattr(self.fmu.lib, f)(c_void_p(self.c), *args)

    def last_message(self):
        return self.messages[-1][2] if self.messages else ""

    def enter_init(self, start=0.0, stop=None):
        return self.fmu.lib.fmi3EnterInitializationMode(
            self.c, False, 0.0, start, stop is not None, stop if stop is not None else 0.0)

    def init(self, start=0.0, params=None):
        for k, v in (params or {}).items():
            assert self.set(k, v) == OK, self.messages
        assert self.enter_init(start) == OK, self.messages
        assert self.call("fmi3ExitInitializationMode") == OK, self.messages

    def set(self, name, value):
        vr, t, _, _ = self.fmu.vars[name]
        vrs = (c_uint32 * 1)(vr)
        if t == "Float64":
            return self.call("fmi3SetFloat64", vrs, 1, (c_double * 1)(value), 1)
        if t == "Int32":
            return self.call("fmi3SetInt32", vrs, 1, (c_int32 * 1)(int(value)), 1)
        if t == "Boolean":
            return self.call("fmi3SetBoolean", vrs, 1, (c_bool * 1)(bool(value)), 1)
        if t == "Binary":
            data = bytes(value)
            buf = (c_uint8 * max(1, len(data))).from_buffer_copy(data or b"\0")
            ptrs = (c_void_p * 1)(ctypes.addressof(buf))
            return self.call("fmi3SetBinary", vrs, 1, (c_size_t * 1)(len(data)), ptrs, 1)
        return self.call("fmi3SetString", vrs, 1, (c_char_p * 1)(value.encode()), 1)

    def get(self, name):
        vr, t, _, _ = self.fmu.vars[name]
        vrs = (c_uint32 * 1)(vr)
        if t == "Binary":
            sizes, ptrs = (c_size_t * 1)(), (c_void_p * 1)()
            s = self.call("fmi3GetBinary", vrs, 1, sizes, ptrs, 1)
            if s != OK:
                raise RuntimeError(f"fmi3GetBinary({name}) returned {s}: {self.last_message()}")
            return ctypes.string_at(ptrs[0], sizes[0]) if sizes[0] else b""
        ctype = {"Float64": c_double, "Int32": c_int32, "Boolean": c_bool}.get(t, c_char_p)
        out = (ctype * 1)()
        fn = "fmi3Get" + t
        s = self.call(fn, vrs, 1, out, 1)
        if s != OK:
            raise RuntimeError(f"{fn}({name}) returned {s}: {self.last_message()}")
        v = out[0]
        return v.decode() if isinstance(v, bytes) else v

    def step(self, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        e, term, early, last = c_bool(True), c_bool(True), c_bool(True), c_double(float("nan"))
        s = self.fmu.lib.fmi3DoStep(self.c, t, h, True, byref(e), byref(term), byref(early), byref(last))
        return s, e.value, term.value, early.value, last.value

    def free(self):
        if self.c:
            self.fmu.lib.fmi3FreeInstance(self.c)
            self.c = None
