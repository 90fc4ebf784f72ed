/* A fault-injection FMI 2.0 co-simulation FMU for the master's failure tests.
 * Output y is the FMU's time at the last communication point plus the input u (so a recorded
 * row shows how far the FMU got); `mode` chooses what happens at the first doStep that starts
 * at t >= `at` (and every call after it):
 *   0 nothing          1 fmi2Discard        2 fmi2Error         3 fmi2Fatal
 *   4 y becomes NaN    5 doStep hangs       6 doStep crashes (SIGSEGV)
 *   7 fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) = true (as the Reference FMUs' Stair)
 *   8 doStep returns the undefined status value 7
 *   9 the doStep succeeds but every fmi2GetReal after it returns fmi2Error
 * Error and Fatal are logged with the time, as a careful FMU would; the master must not rely on it. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "fmi2Functions.h"

enum { VR_AT, VR_U, VR_Y, NREAL };
enum { VR_MODE = 0 };

typedef struct {
    double r[NREAL];
    double time;
    int mode, faulted, terminated;
    fmi2CallbackFunctions cb;
    char name[64];
} Fault;

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { (void)c; (void)on; (void)n; (void)cat; return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res, const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    (void)guid; (void)res; (void)vis; (void)log;
    if (type != fmi2CoSimulation || cb == NULL || cb->logger == NULL) return NULL;
    Fault *f = calloc(1, sizeof(Fault));
    if (!f) return NULL;
    f->cb = *cb;
    strncpy(f->name, name ? name : "?", sizeof f->name - 1);
    f->r[VR_AT] = 1e300;
    return f;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) {
    (void)td; (void)tol; (void)sd; (void)t1;
    ((Fault *)c)->time = t0;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Fault *f = c;
    if (f->faulted && f->mode == 9) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NREAL) return fmi2Error;
        v[i] = vr[i] == VR_Y ? (f->faulted && f->mode == 4 ? strtod("nan", NULL) : f->time + f->r[VR_U]) : f->r[vr[i]];
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Fault *f = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] >= VR_Y) return fmi2Error; f->r[vr[i]] = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != VR_MODE) return fmi2Error; v[i] = ((Fault *)c)->mode; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != VR_MODE) return fmi2Error; ((Fault *)c)->mode = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    (void)noPrior;
    Fault *f = c;
    if (t >= f->r[VR_AT] - 1e-9 * h) f->faulted = 1;
    if (f->faulted) {
        switch (f->mode) {
        case 1: return fmi2Discard;
        case 2: f->cb.logger(f->cb.componentEnvironment, f->name, fmi2Error, "logStatusError", "injected error at t = %g", t); return fmi2Error;
        case 3: f->cb.logger(f->cb.componentEnvironment, f->name, fmi2Fatal, "logStatusFatal", "injected fatal error"); return fmi2Fatal;
        case 5: for (;;) pause();
        case 6: { volatile int *p = NULL; *p = 1; return fmi2Fatal; }
        case 7: f->terminated = 1; return fmi2Discard;
        case 8: return (fmi2Status)7;
        default: break;
        }
    }
    f->time = t + h;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Fault *f = c;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = f->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = ((Fault *)c)->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
