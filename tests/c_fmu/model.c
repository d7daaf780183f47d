/* lag: a small FMI 2.0 co-simulation FMU written directly against the FMI 2.0 headers that
 * fmpy ships (fmpy/c-code), so that the marths master is tested on an FMU it did not build.
 *
 * Model: tau dy/dt = k u - y, integrated exactly over each communication step h with u held:
 *     y(t+h) = k u + (y(t) - k u) exp(-h / tau).
 * Outputs: y (no direct feedthrough), ft = k u (direct feedthrough, declared in
 * ModelStructure), steps (Integer, steps taken), positive (Boolean, y > 0).
 * Parameters: k, tau, y0, fail_time (fmi2DoStep returns fmi2Error, or fmi2Fatal when `fatal`
 * is true, once t >= fail_time >= 0), label (String, echoed in the log).
 * Every message goes through the host's variadic logger with printf arguments. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{8c4e810f-3df3-4a00-8276-176fa3c9d40f}"

enum { VR_K, VR_TAU, VR_Y0, VR_FAIL_TIME, VR_U, VR_Y, VR_FT, VR_STEPS, VR_POSITIVE, VR_FATAL, VR_LABEL, NVR };

typedef struct {
    fmi2Real k, tau, y0, fail_time, u, y;
    fmi2Integer steps;
    fmi2Boolean fatal;
    char *label;
    fmi2Real time;
    int initialized;
    fmi2CallbackFunctions cb;
    char name[256];
} Lag;

#define LOG(m, status, cat, ...) (m)->cb.logger((m)->cb.componentEnvironment, (m)->name, status, cat, __VA_ARGS__)

static char *dup_str(Lag *m, const char *s) {
    size_t n = strlen(s) + 1;
    char *p = (char *)m->cb.allocateMemory(n, 1);
    if (p) memcpy(p, s, n);
    return p;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Lag *m;
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "lag supports co-simulation only (asked for type %d)", (int)type);
        return NULL;
    }
    if (!guid || strcmp(guid, GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "GUID %s does not match this binary's %s", guid ? guid : "(null)", GUID);
        return NULL;
    }
    m = (Lag *)cb->allocateMemory(1, sizeof(Lag));
    if (!m) return NULL;
    m->cb = *cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    m->k = 2.0; m->tau = 0.1; m->y0 = 0.0; m->fail_time = -1.0; m->u = 0.0;
    m->steps = 0; m->fatal = fmi2False; m->time = 0.0;
    m->label = dup_str(m, "lag");
    LOG(m, fmi2OK, "logEvents", "instantiated %s (%s)", m->name, GUID);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Lag *m = (Lag *)c;
    if (!m) return;
    m->cb.freeMemory(m->label);
    m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) {
    Lag *m = (Lag *)c;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    m->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Lag *m = (Lag *)c;
    if (!(m->tau > 0)) {
        LOG(m, fmi2Error, "logStatusError", "tau = %g must be > 0", m->tau);
        return fmi2Error;
    }
    m->y = m->y0;
    m->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Lag *m = (Lag *)c;
    m->steps = 0; m->y = m->y0; m->initialized = 0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_K: v[i] = m->k; break;
        case VR_TAU: v[i] = m->tau; break;
        case VR_Y0: v[i] = m->y0; break;
        case VR_FAIL_TIME: v[i] = m->fail_time; break;
        case VR_U: v[i] = m->u; break;
        case VR_Y: v[i] = m->initialized ? m->y : m->y0; break;
        case VR_FT: v[i] = m->k * m->u; break;
        default:
            LOG(m, fmi2Error, "logStatusError", "fmi2GetReal: %u is not a Real value reference", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_STEPS) {
            LOG(m, fmi2Error, "logStatusError", "fmi2GetInteger: %u is not an Integer value reference", vr[i]);
            return fmi2Error;
        }
        v[i] = m->steps;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] == VR_POSITIVE) v[i] = (m->initialized ? m->y : m->y0) > 0 ? fmi2True : fmi2False;
        else if (vr[i] == VR_FATAL) v[i] = m->fatal;
        else {
            LOG(m, fmi2Error, "logStatusError", "fmi2GetBoolean: %u is not a Boolean value reference", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_LABEL) {
            LOG(m, fmi2Error, "logStatusError", "fmi2GetString: %u is not a String value reference", vr[i]);
            return fmi2Error;
        }
        v[i] = m->label;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_K: m->k = v[i]; break;
        case VR_TAU: m->tau = v[i]; break;
        case VR_Y0: m->y0 = v[i]; break;
        case VR_FAIL_TIME: m->fail_time = v[i]; break;
        case VR_U: m->u = v[i]; break;
        default:
            LOG(m, fmi2Error, "logStatusError", "fmi2SetReal: %u is not a settable Real", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Lag *m = (Lag *)c;
    (void)v;
    if (n > 0) {
        LOG(m, fmi2Error, "logStatusError", "fmi2SetInteger: %u is not a settable Integer", vr[0]);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_FATAL) {
            LOG(m, fmi2Error, "logStatusError", "fmi2SetBoolean: %u is not a settable Boolean", vr[i]);
            return fmi2Error;
        }
        m->fatal = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Lag *m = (Lag *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_LABEL) {
            LOG(m, fmi2Error, "logStatusError", "fmi2SetString: %u is not a settable String", vr[i]);
            return fmi2Error;
        }
        m->cb.freeMemory(m->label);
        m->label = dup_str(m, v[i] ? v[i] : "");
        LOG(m, fmi2OK, "logEvents", "label set to \"%s\"", m->label);
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Lag *m = (Lag *)c;
    fmi2Real target;
    (void)noSetPrior;
    if (m->fail_time >= 0 && t >= m->fail_time) {
        LOG(m, m->fatal ? fmi2Fatal : fmi2Error, "logStatusError",
            "%s: failing at t = %.6f as asked (fail_time = %g, step %d)", m->label, t, m->fail_time, (int)m->steps);
        return m->fatal ? fmi2Fatal : fmi2Error;
    }
    if (!(h > 0)) {
        LOG(m, fmi2Error, "logStatusError", "step size %g must be > 0", h);
        return fmi2Error;
    }
    target = m->k * m->u;
    m->y = target + (m->y - target) * exp(-h / m->tau);
    m->steps += 1;
    m->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }

/* State and derivative functions: declared unsupported in modelDescription.xml. */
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
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Lag *m = (Lag *)c;
    if (s == fmi2LastSuccessfulTime) { *v = m->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
