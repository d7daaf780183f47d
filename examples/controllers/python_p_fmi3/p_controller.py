"""A proportional stroke controller as a pythonfmu3 0.3.4 (FMI 3.0 Co-Simulation) FMU that
implements the marths controller interface (docs/CONTROLLER_INTERFACE.md): the smallest
controller that closes the v-maRTHS loop, to copy and grow.

Law, per actuator `i`, at every sample instant:

    r_i = exact frame -> actuator transform of (x_target, theta_target)   [mm]  (p_coupler.py)
    u_i = r_i + kp (r_i - stroke_i_meas)                                  [mm]

clamped to `+/-u_max`. `kp` [1] and `u_max` [mm] are parameters (defaults 1 and 50 mm).

Sample clock (docs/MODEL.md "Sample clocks and communication steps"): the law runs at 1024 Hz;
a step from `t` to `t + h` executes every instant `t0 + k/1024` with
`k/1024 <= (t + h - t0) + tol`, `tol = min(1e-9 + 1e-6 (t + h - t0), 1/(8 * 1024))`, not
executed yet, with the inputs held at their values at `t`; `u1`, `u2` hold the last instant's
values between instants (zero-order hold), so the results do not depend on the host's step.
pythonfmu3 0.3.4 does not pass the start time of fmi3EnterInitializationMode on to Python, so
`t0` is the time of the first doStep (where an FMI 3.0 co-simulation starts).

pythonfmu3 imports this module by the name in resources/slavemodule.txt and finds the FMU's
class with a regular expression on the first source line that declares a class with Fmi3Slave
among its bases: keep that declaration on one line, and write no such line in a comment or
docstring above it.
"""
import math

from pythonfmu3 import Fmi3Causality, Fmi3Slave, Fmi3Variability, Float64
from pythonfmu3.unit import Unit

from p_coupler import frame_to_actuators_mm

SAMPLE_RATE = 1024.0


class PythonPFmi3(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author = "marths controller template"
        self.description = "Proportional stroke controller u = r + kp (r - y) at 1024 Hz (pythonfmu3, FMI 3.0)"
        self.time = 0.0
        self.kp, self.u_max = 1.0, 50.0
        self.x_target = self.theta_target = self.stroke1_meas = self.stroke2_meas = 0.0
        self.u1 = self.u2 = 0.0
        self.t0, self.done = None, 0
        self.register_units([Unit("m", m=1), Unit("mm", m=1, factor=0.001), Unit("rad", rad=1), Unit("s", s=1)])
        # FMI 3.0 wants exactly one independent variable
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, unit="s"))
        self.register_variable(Float64("kp", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       description="proportional gain on the stroke error [1]"))
        self.register_variable(Float64("u_max", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       unit="mm", description="command limit"))
        for name, unit, what in (("x_target", "m", "target node displacement (structure x27)"),
                                 ("theta_target", "rad", "target node rotation, counterclockwise (structure theta21)"),
                                 ("stroke1_meas", "mm", "measured stroke of actuator 1"),
                                 ("stroke2_meas", "mm", "measured stroke of actuator 2")):
            self.register_variable(Float64(name, causality=Fmi3Causality.input, unit=unit, description=what))
        for name in ("u1", "u2"):
            self.register_variable(Float64(name, causality=Fmi3Causality.output, variability=Fmi3Variability.discrete,
                                           unit="mm", description=f"command of actuator {name[1]}"))

    def to_xml(self, model_options=dict()):
        """pythonfmu3's model description with the output dependencies it does not write (none:
        an output changes only in doStep, so no output depends on an input directly)."""
        root = super().to_xml(model_options)
        for unknown in root.find("ModelStructure"):
            if unknown.tag in ("Output", "InitialUnknown"):
                unknown.set("dependencies", "")
        return root

    def exit_initialization_mode(self):
        if not (math.isfinite(self.kp) and self.kp >= 0.0):
            raise ValueError(f"kp = {self.kp} must be finite and >= 0")
        if not (math.isfinite(self.u_max) and self.u_max > 0.0):
            raise ValueError(f"u_max = {self.u_max} mm must be finite and > 0")

    def due(self, end):
        """Instants not yet executed with `k / 1024 <= end + tol(end)` [end: s after t0]."""
        tol = min(1e-9 + 1e-6 * max(end, 0.0), 0.125 / SAMPLE_RATE)
        n = 0
        while (self.done + n + 1) / SAMPLE_RATE <= end + tol:
            n += 1
        return n

    def do_step(self, current_time, step_size):
        if self.t0 is None:
            self.t0 = current_time
        self.time = current_time + step_size
        n = self.due(current_time + step_size - self.t0)
        if n == 0:
            return True
        for name in ("x_target", "theta_target", "stroke1_meas", "stroke2_meas"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"input {name} = {v} is not finite at t = {current_time} s")
        r = frame_to_actuators_mm(self.x_target, self.theta_target)
        y = (self.stroke1_meas, self.stroke2_meas)
        # the law has no state: the instants of one step, with the inputs held, all give this
        u = [min(max(r[i] + self.kp * (r[i] - y[i]), -self.u_max), self.u_max) for i in (0, 1)]
        self.u1, self.u2 = u
        self.done += n
        return True
