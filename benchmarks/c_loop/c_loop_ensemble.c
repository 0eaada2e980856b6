/* c_loop_ensemble.c -- the lower bound for the step overhead: N instances of the closed
 * loop of benchmarks/step_overhead.py (u = -K x around an FMI 2.0 FMU), all stepped from
 * one C loop (N = 1: the single-run limit).
 *
 * usage: c_loop_ensemble LIBRARY.so GUID STEPS H X0 K1 K2 N
 * prints: ns_per_member_step x v (of the last member)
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
    long steps, s, n, m;
    double h, x0, k1, k2;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference vr_in[1] = {2}, vr_out[2] = {0, 1}, vr_x0[1] = {7};
    fmi2Real u[1], *y;
    struct timespec t0, t1;
    fmi2Component *c;

    if (argc != 9) {
        fprintf(stderr, "usage: %s LIBRARY GUID STEPS H X0 K1 K2 N\n", argv[0]);
        return 2;
    }
    steps = atol(argv[3]);
    h = atof(argv[4]);
    x0 = atof(argv[5]);
    k1 = atof(argv[6]);
    k2 = atof(argv[7]);
    n = atol(argv[8]);
    c = calloc((size_t)n, sizeof *c);
    y = calloc((size_t)(2 * n), sizeof *y);
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
        LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
        for (m = 0; m < n; m++) {
            c[m] = fmi2Instantiate("c_loop", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
            if (!c[m]) return 3;
            fmi2SetupExperiment(c[m], fmi2False, 0.0, 0.0, fmi2False, 0.0);
            fmi2SetReal(c[m], vr_x0, 1, &x0);
            fmi2EnterInitializationMode(c[m]);
            fmi2ExitInitializationMode(c[m]);
            fmi2GetReal(c[m], vr_out, 2, y + 2 * m);
        }
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (s = 0; s < steps; s++) {
            for (m = 0; m < n; m++) {
                u[0] = -(k1 * y[2 * m] + k2 * y[2 * m + 1]);
                if (fmi2SetReal(c[m], vr_in, 1, u) > fmi2Warning) return 4;
                if (fmi2DoStep(c[m], (double)s * h, h, fmi2True) > fmi2Warning) return 4;
                if (fmi2GetReal(c[m], vr_out, 2, y + 2 * m) > fmi2Warning) return 4;
            }
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("%.3f %.17g %.17g\n",
               ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)(steps * n),
               y[2 * (n - 1)], y[2 * (n - 1) + 1]);
        for (m = 0; m < n; m++) {
            fmi2Terminate(c[m]);
            fmi2FreeInstance(c[m]);
        }
    }
    return 0;
}
