/* A hand-written FMI 2.0 co-simulation FMU (a different "exporter" from ours and pythonfmu's):
 * a mass m on a spring k and damper c whose base follows the inputs u (displacement) and du
 * (velocity). It declares canInterpolateInputs: with fmi2SetRealInputDerivatives the base moves
 * as u + der(u) (t - t0) and du + der(du) (t - t0) over the step, otherwise they are held.
 * Outputs: x, v and the force the mass exerts on the base, f = k (x - u) + c (v - du).
 * Integration: classical RK4 with 10 substeps per communication step.
 * -DOMIT_DOSTEP leaves out fmi2DoStep (for the missing-function test).
 * -DSTATUS_FROM_C: fmi2SetReal and fmi2DoStep return the status whose number is the value of c
 * (for the importer's status tests; set c to pick what the next calls return). */
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { VR_M, VR_K, VR_C, VR_U, VR_DU, VR_X, VR_V, VR_F, NVR };

typedef struct {
    double r[NVR];
    double der_u, der_du; /* input derivatives (order 1) */
    fmi2CallbackFunctions cb;
    char name[64];
} Osc;

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { (void)c; (void)on; (void)n; (void)cat; return fmi2OK; }

static void outputs(Osc *o) { o->r[VR_F] = o->r[VR_K] * (o->r[VR_X] - o->r[VR_U]) + o->r[VR_C] * (o->r[VR_V] - o->r[VR_DU]); }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res, const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    (void)guid; (void)vis; (void)log;
    if (type != fmi2CoSimulation || cb == NULL || res == NULL || strncmp(res, "file:///", 8) != 0) return NULL;
    Osc *o = calloc(1, sizeof(Osc));
    if (!o) return NULL;
    o->cb = *cb;
    strncpy(o->name, name ? name : "?", sizeof o->name - 1);
    o->r[VR_M] = 1.0; o->r[VR_K] = 100.0; o->r[VR_C] = 2.0;
    o->cb.logger(o->cb.componentEnvironment, o->name, fmi2OK, "logAll", "instantiated with resources at %s", res);
    return o;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { (void)c; (void)td; (void)tol; (void)t0; (void)sd; (void)t1; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Osc *o = c;
    if (o->r[VR_M] <= 0) { o->cb.logger(o->cb.componentEnvironment, o->name, fmi2Error, "logStatusError", "m = %g must be > 0", o->r[VR_M]); return fmi2Error; }
    outputs(o);
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Osc *o = c;
    outputs(o);
    for (size_t i = 0; i < n; i++) { if (vr[i] >= NVR) return fmi2Error; v[i] = o->r[vr[i]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Osc *o = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NVR || vr[i] >= VR_X) return fmi2Error;
        o->r[vr[i]] = v[i];
        if (vr[i] == VR_U) o->der_u = 0; /* a new value without derivative is held */
        if (vr[i] == VR_DU) o->der_du = 0;
    }
#ifdef STATUS_FROM_C
    return (fmi2Status)(int)o->r[VR_C];
#else
    return fmi2OK;
#endif
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]) {
    Osc *o = c;
    for (size_t i = 0; i < n; i++) {
        if (order[i] != 1) return fmi2Error;
        if (vr[i] == VR_U) o->der_u = v[i]; else if (vr[i] == VR_DU) o->der_du = v[i]; else return fmi2Error;
    }
    return fmi2OK;
}

static void rhs(const Osc *o, double tau, double x, double v, double *dx, double *dv) {
    double u = o->r[VR_U] + o->der_u * tau, du = o->r[VR_DU] + o->der_du * tau;
    *dx = v;
    *dv = -(o->r[VR_K] * (x - u) + o->r[VR_C] * (v - du)) / o->r[VR_M];
}

#ifndef OMIT_DOSTEP
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    (void)t; (void)noPrior;
    Osc *o = c;
    const int n = 10;
    double x = o->r[VR_X], v = o->r[VR_V], dt = h / n;
    for (int i = 0; i < n; i++) {
        double tau = i * dt, k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
        rhs(o, tau, x, v, &k1x, &k1v);
        rhs(o, tau + dt / 2, x + dt / 2 * k1x, v + dt / 2 * k1v, &k2x, &k2v);
        rhs(o, tau + dt / 2, x + dt / 2 * k2x, v + dt / 2 * k2v, &k3x, &k3v);
        rhs(o, tau + dt, x + dt * k3x, v + dt * k3v, &k4x, &k4v);
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    o->r[VR_X] = x; o->r[VR_V] = v;
    /* The inputs move on over the step; keep them consistent at the new communication point. */
    o->r[VR_U] += o->der_u * h; o->r[VR_DU] += o->der_du * h;
    outputs(o);
#ifdef STATUS_FROM_C
    return (fmi2Status)(int)o->r[VR_C];
#else
    return fmi2OK;
#endif
}
#endif
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)c; (void)vr; (void)o; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
