/* c_loop.c -- the lower bound for the step overhead: the same closed loop as
 * benchmarks/step_overhead.py (u = -K x around an FMI 2.0 FMU), driven from C.
 *
 * usage: c_loop LIBRARY.so GUID STEPS H X0 K1 K2
 * prints: ns_per_step x v
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list ap;
    (void)env; (void)category;
    va_start(ap, message);
    fprintf(stderr, "[%s %d] ", name, status);
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); \
    if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv)
{
    void *lib;
    long steps, n;
    double h, x0, k1, k2;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference vr_in[1] = {2}, vr_out[2] = {0, 1}, vr_x0[1] = {7};
    fmi2Real u[1], y[2];
    struct timespec t0, t1;
    fmi2Component c;

    if (argc != 8) {
        fprintf(stderr, "usage: %s LIBRARY GUID STEPS H X0 K1 K2\n", argv[0]);
        return 2;
    }
    steps = atol(argv[3]);
    h = atof(argv[4]);
    x0 = atof(argv[5]);
    k1 = atof(argv[6]);
    k2 = atof(argv[7]);
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
        LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
        c = fmi2Instantiate("c_loop", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
        if (!c) return 3;
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2SetReal(c, vr_x0, 1, &x0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        fmi2GetReal(c, vr_out, 2, y);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (n = 0; n < steps; n++) {
            u[0] = -(k1 * y[0] + k2 * y[1]);
            if (fmi2SetReal(c, vr_in, 1, u) > fmi2Warning) return 4;
            if (fmi2DoStep(c, (double)n * h, h, fmi2True) > fmi2Warning) return 4;
            if (fmi2GetReal(c, vr_out, 2, y) > fmi2Warning) return 4;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("%.3f %.17g %.17g\n",
               ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)steps, y[0], y[1]);
        fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    return 0;
}
