/* faulty: a controller FMU (FMI 2.0 CS, docs/CONTROLLER_INTERFACE.md's minimal interface) that
 * misbehaves on purpose, to test how a host reports a foreign FMU that fails. Not a template.
 *
 * Law: u_i = the small-angle actuator target of (x_target, theta_target) in mm,
 *     u1 = 1000 (x + 0.127 theta), u2 = 1000 (x - 0.127 theta),
 * until t >= fault_time, then by `fault`: 0 none, 1 crash (a write through a null pointer),
 * 2 hang (fmi2DoStep never returns), 3 u1 = NaN, 4 fmi2DoStep returns fmi2Error. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{5f0c1d2e-8a47-4b4e-9c1e-3d9a7b6f0a11}"

enum { VR_X, VR_THETA, VR_U1, VR_U2, VR_FAULT_TIME, VR_FAULT, NVR };

typedef struct {
    fmi2Real x, theta, u1, u2, fault_time;
    fmi2Integer fault;
    fmi2CallbackFunctions cb;
    char name[256];
} Faulty;

#define LOG(m, status, ...) (m)->cb.logger((m)->cb.componentEnvironment, (m)->name, status, "logStatusError", __VA_ARGS__)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Faulty *m;
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    m = (Faulty *)cb->allocateMemory(1, sizeof(Faulty));
    if (!m) return NULL;
    m->cb = *cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    m->fault_time = 0.5;
    return m;
}

void fmi2FreeInstance(fmi2Component c) { Faulty *m = (Faulty *)c; if (m) m->cb.freeMemory(m); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real s, fmi2Boolean d, fmi2Real e) {
    (void)c; (void)a; (void)b; (void)s; (void)d; (void)e; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2OK; }

static fmi2Real *real_of(Faulty *m, fmi2ValueReference vr) {
    switch (vr) {
    case VR_X: return &m->x;
    case VR_THETA: return &m->theta;
    case VR_U1: return &m->u1;
    case VR_U2: return &m->u2;
    case VR_FAULT_TIME: return &m->fault_time;
    default: return NULL;
    }
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Faulty *m = (Faulty *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        fmi2Real *p = real_of(m, vr[i]);
        if (!p) { LOG(m, fmi2Error, "fmi2GetReal: %u is not a Real", vr[i]); return fmi2Error; }
        v[i] = *p;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Faulty *m = (Faulty *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        fmi2Real *p = real_of(m, vr[i]);
        if (!p || vr[i] == VR_U1 || vr[i] == VR_U2) { LOG(m, fmi2Error, "fmi2SetReal: %u is not settable", vr[i]); return fmi2Error; }
        *p = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Faulty *m = (Faulty *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_FAULT) return fmi2Error;
        v[i] = m->fault;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Faulty *m = (Faulty *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_FAULT) return fmi2Error;
        m->fault = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Faulty *m = (Faulty *)c;
    (void)h; (void)noSetPrior;
    m->u1 = 1000.0 * (m->x + 0.127 * m->theta);
    m->u2 = 1000.0 * (m->x - 0.127 * m->theta);
    if (t < m->fault_time) return fmi2OK;
    switch (m->fault) {
    case 1: { volatile int *p = NULL; *p = 1; return fmi2OK; }
    case 2: for (;;) { volatile int spin = 0; (void)spin; }
    case 3: m->u1 = NAN; return fmi2OK;
    case 4: LOG(m, fmi2Error, "failing at t = %g as asked (fault = 4)", t); return fmi2Error;
    default: return fmi2OK;
    }
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
