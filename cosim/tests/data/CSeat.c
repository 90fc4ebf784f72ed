/* A hand-written FMI 2.0 co-simulation seat (a third exporter beside ours and pythonfmu's): the
 * operator mass m on a cushion k, c over the floor, Eq 2.8 without the suspension, with its own
 * port names. Inputs floor_disp, floor_vel (held over a step as a first-order hold: the floor
 * moves on with the held velocity) and floor_acc; outputs pan_acc (the operator/seat interface,
 * as a seat-pad accelerometer reads it), force_up (on the floor, positive up) and deflection.
 * rigid = 1 makes the seat rigid: the pan moves with the floor (pan_acc = floor_acc) and the
 * mass loads the floor with -m floor_acc. Integration: RK4, 10 substeps per communication step.
 * broken = 1 makes fmi2DoStep fail from t >= 1 s (a candidate that breaks during a run). */
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { VR_M, VR_K, VR_C, VR_RIGID, VR_BROKEN, VR_Z, VR_V, VR_A, VR_PAN, VR_F, VR_DEF, NVR };

typedef struct {
    double r[NVR];
    double x, xv; /* operator displacement and velocity */
    fmi2CallbackFunctions cb;
    char name[64];
} Seat;

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { (void)c; (void)on; (void)n; (void)cat; return fmi2OK; }

static double cushion(const Seat *s, double zb, double vb) { return s->r[VR_K] * (s->x - zb) + s->r[VR_C] * (s->xv - vb); }

static void outputs(Seat *s) {
    if (s->r[VR_RIGID] != 0) {
        s->r[VR_PAN] = s->r[VR_A];
        s->r[VR_F] = -s->r[VR_M] * s->r[VR_A];
        s->r[VR_DEF] = 0;
        return;
    }
    double f = cushion(s, s->r[VR_Z], s->r[VR_V]);
    s->r[VR_PAN] = -f / s->r[VR_M];
    s->r[VR_F] = f;
    s->r[VR_DEF] = s->x - s->r[VR_Z];
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res, const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    (void)guid; (void)res; (void)vis; (void)log;
    if (type != fmi2CoSimulation || cb == NULL) return NULL;
    Seat *s = calloc(1, sizeof(Seat));
    if (!s) return NULL;
    s->cb = *cb;
    strncpy(s->name, name ? name : "?", sizeof s->name - 1);
    s->r[VR_M] = 80.0; s->r[VR_K] = 30000.0; s->r[VR_C] = 800.0;
    return s;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { (void)c; (void)td; (void)tol; (void)t0; (void)sd; (void)t1; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Seat *s = c;
    if (!(s->r[VR_M] > 0)) { s->cb.logger(s->cb.componentEnvironment, s->name, fmi2Error, "logStatusError", "m = %g must be > 0", s->r[VR_M]); return fmi2Error; }
    s->x = s->r[VR_Z]; s->xv = s->r[VR_V]; /* at rest on the floor */
    outputs(s);
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Seat *s = c;
    outputs(s);
    for (size_t i = 0; i < n; i++) { if (vr[i] >= NVR) return fmi2Error; v[i] = s->r[vr[i]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Seat *s = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] >= VR_PAN) return fmi2Error; s->r[vr[i]] = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]) { (void)c; (void)vr; (void)order; (void)v; return n ? fmi2Error : fmi2OK; }

static void rhs(const Seat *s, double zb, double vb, double x, double v, double *dx, double *dv) {
    *dx = v;
    *dv = -(s->r[VR_K] * (x - zb) + s->r[VR_C] * (v - vb)) / s->r[VR_M];
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    (void)noPrior;
    Seat *s = c;
    if (s->r[VR_BROKEN] != 0 && t >= 1.0) {
        s->cb.logger(s->cb.componentEnvironment, s->name, fmi2Error, "logStatusError", "broken on purpose at t = %g s", t);
        return fmi2Error;
    }
    const int n = 10;
    double x = s->x, v = s->xv, dt = h / n, z0 = s->r[VR_Z], vb = s->r[VR_V];
    for (int i = 0; i < n; i++) {
        double tau = i * dt, k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
        rhs(s, z0 + vb * tau, vb, x, v, &k1x, &k1v);
        rhs(s, z0 + vb * (tau + dt / 2), vb, x + dt / 2 * k1x, v + dt / 2 * k1v, &k2x, &k2v);
        rhs(s, z0 + vb * (tau + dt / 2), vb, x + dt / 2 * k2x, v + dt / 2 * k2v, &k3x, &k3v);
        rhs(s, z0 + vb * (tau + dt), vb, x + dt * k3x, v + dt * k3v, &k4x, &k4v);
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    s->x = x; s->xv = v;
    s->r[VR_Z] = z0 + vb * h; /* the held floor at the new communication point */
    outputs(s);
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)c; (void)vr; (void)o; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
