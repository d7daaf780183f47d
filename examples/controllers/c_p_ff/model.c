/* CPFF: a proportional stroke controller with feedforward, written in C as an FMI 2.0
 * Co-Simulation FMU that implements the marths controller interface
 * (docs/CONTROLLER_INTERFACE.md). One file: the model first, then its own minimal fmi2 glue,
 * compiled against the FMI 2.0 headers (build.sh takes fmpy's copy).
 *
 * Law, per actuator i, at every sample instant (1024 Hz):
 *
 *     r_i = x + dv (cos(theta + alpha_i) - cos alpha_i)     [m -> mm: x 1000]
 *           (the exact frame -> actuator transform of (x_target, theta_target), docs/transform.md:
 *           xv = 0.2667 m, yv = -/+0.127 m, dv = sqrt(xv^2 + yv^2), alpha_i = atan2(yv_i, xv))
 *     u_i = kff r_i + kp (r_i - stroke_i_meas)               [mm]
 *
 * clamped to +/-u_max. Parameters kff [1], kp [1], u_max [mm] (defaults 1, 1, 50 mm).
 *
 * Sample clock (docs/MODEL.md "Sample clocks and communication steps"): a step from t to t + h
 * executes every instant t0 + k/1024 with k/1024 <= (t + h - t0) + tol,
 * tol = min(1e-9 + 1e-6 (t + h - t0), 1/(8 * 1024)), not executed yet, with the inputs held at
 * their values at t; u1, u2 hold the last instant's values between instants (zero-order hold),
 * so the results do not depend on the host's communication step. t0 is the start time of
 * fmi2SetupExperiment. Before the first instant u1 = u2 = 0.
 *
 * Errors (fmi2Error, with a message through the host's logger): a non-finite input at an
 * instant, parameters out of range at fmi2ExitInitializationMode, a wrong GUID or FMU type. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{5d0b3f4e-6c1a-4e8b-9a57-3f2d1c0b7a91}"
#define SAMPLE_RATE 1024.0

/* ---------------------------------------------------------------- the model */

/* value references, in the order of modelDescription.xml */
enum { VR_KFF, VR_KP, VR_U_MAX, VR_X_TARGET, VR_THETA_TARGET, VR_STROKE1_MEAS, VR_STROKE2_MEAS, VR_U1, VR_U2, NVR };

static const char *const NAMES[NVR] = {"kff", "kp", "u_max", "x_target", "theta_target", "stroke1_meas",
                                       "stroke2_meas", "u1", "u2"};

typedef struct {
    fmi2Real v[NVR];           /* every variable's value, by value reference */
    fmi2Real start_time;       /* t0 */
    unsigned long long done;   /* sample instants executed since t0 */
    int initialized;           /* after fmi2ExitInitializationMode */
    fmi2CallbackFunctions cb;
    char name[256];
} Model;

/* An error message through the host's logger (formatted here, passed on as "%s"). */
static void log_error(Model *m, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    if (!m->cb.logger) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s", msg);
}

/* Exact frame -> actuator strokes [mm] of the node motion (x [m], theta [rad]). */
static void frame_to_actuators_mm(double x, double theta, double r[2]) {
    const double xv = 0.2667, yv[2] = {-0.127, 0.127};
    const double dv = hypot(xv, yv[1]);
    int i;
    for (i = 0; i < 2; i++) {
        double alpha = atan2(yv[i], xv);
        r[i] = 1e3 * (x + dv * (cos(theta + alpha) - cos(alpha)));
    }
}

/* The number of instants due in a step that ends at `end` seconds after t0 (header). */
static unsigned long long instants_due(const Model *m, double end) {
    double tol = 1e-9 + 1e-6 * (end > 0 ? end : 0), cap = 0.125 / SAMPLE_RATE;
    unsigned long long n = 0;
    if (tol > cap) tol = cap;
    while ((double)(m->done + n + 1) / SAMPLE_RATE <= end + tol) n++;
    return n;
}

static double clamp(double u, double limit) { return u > limit ? limit : (u < -limit ? -limit : u); }

/* One step from t to t + h (header): the law has no state, so the instants of one step, all
 * with the same held inputs, give the command of one instant. */
static fmi2Status model_step(Model *m, double t, double h) {
    double r[2], u[2];
    const double meas[2] = {m->v[VR_STROKE1_MEAS], m->v[VR_STROKE2_MEAS]};
    int i, vr;
    unsigned long long n = instants_due(m, t + h - m->start_time);
    if (n == 0) return fmi2OK;
    for (vr = VR_X_TARGET; vr <= VR_STROKE2_MEAS; vr++) {
        if (!isfinite(m->v[vr])) {
            log_error(m, "input %s = %g is not finite at t = %g s", NAMES[vr], m->v[vr], t);
            return fmi2Error;
        }
    }
    frame_to_actuators_mm(m->v[VR_X_TARGET], m->v[VR_THETA_TARGET], r);
    for (i = 0; i < 2; i++) u[i] = clamp(m->v[VR_KFF] * r[i] + m->v[VR_KP] * (r[i] - meas[i]), m->v[VR_U_MAX]);
    m->v[VR_U1] = u[0];
    m->v[VR_U2] = u[1];
    m->done += n;
    return fmi2OK;
}

static fmi2Status model_check_parameters(Model *m) {
    if (!isfinite(m->v[VR_KFF]) || !isfinite(m->v[VR_KP])) {
        log_error(m, "kff = %g and kp = %g must be finite", m->v[VR_KFF], m->v[VR_KP]);
        return fmi2Error;
    }
    if (!(isfinite(m->v[VR_U_MAX]) && m->v[VR_U_MAX] > 0)) {
        log_error(m, "u_max = %g mm must be finite and > 0", m->v[VR_U_MAX]);
        return fmi2Error;
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- fmi2 glue */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Model *m;
    (void)res; (void)visible; (void)logging;
    if (!cb) return NULL;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) {
        if (cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "CPFF is a co-simulation FMU with GUID %s (asked for type %d, GUID %s)", GUID, (int)type,
                       guid ? guid : "(null)");
        return NULL;
    }
    /* modelDescription.xml: canNotUseMemoryManagementFunctions="true" */
    m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    m->v[VR_KFF] = 1.0;
    m->v[VR_KP] = 1.0;
    m->v[VR_U_MAX] = 50.0;
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) {
    Model *m = (Model *)c;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    m->start_time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    fmi2Status s = model_check_parameters(m);
    if (s == fmi2OK) m->initialized = 1;
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    fmi2CallbackFunctions cb = m->cb;
    char name[sizeof m->name];
    memcpy(name, m->name, sizeof name);
    memset(m, 0, sizeof *m);
    m->cb = cb;
    memcpy(m->name, name, sizeof name);
    m->v[VR_KFF] = 1.0;
    m->v[VR_KP] = 1.0;
    m->v[VR_U_MAX] = 50.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *m = (Model *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] >= NVR) {
            log_error(m, "fmi2GetReal: %u is not a value reference", (unsigned)vr[i]);
            return fmi2Error;
        }
        v[i] = m->v[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *m = (Model *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        /* parameters (variability fixed) only before initialization ends; inputs any time */
        int settable = vr[i] <= VR_U_MAX ? !m->initialized : vr[i] <= VR_STROKE2_MEAS;
        if (vr[i] >= NVR) {
            log_error(m, "fmi2SetReal: %u is not a value reference", (unsigned)vr[i]);
            return fmi2Error;
        }
        if (!settable) {
            log_error(m, "fmi2SetReal: %s cannot be set %s", NAMES[vr[i]],
                      vr[i] <= VR_U_MAX ? "after initialization (a fixed parameter)" : "(an output)");
            return fmi2Error;
        }
        m->v[vr[i]] = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    return model_step((Model *)c, t, h);
}

/* Nothing but Reals: the other types have no variables. */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}

/* Declared unsupported in modelDescription.xml (no FMU state, no derivatives, no async step). */
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error;
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
