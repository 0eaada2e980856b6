/* plant.c -- fixed-step integration, time index and counter-based noise.
 *
 * Communication steps of any length are supported.  A step is cut at the
 * internal grid t0 + j*dt: full substeps in between and partial substeps at
 * either end.  Positions within 1e-8 substeps of a grid point snap to it, so
 * steps that are multiples of dt up to round-off stay on the grid.
 *
 * Noise (Euler-Maruyama): the Wiener increment of full substep j, stream k is
 * W = sqrt(dt) * N1(seed, j, k).  A partial substep from fraction a to b of
 * substep j uses the Brownian-bridge interpolation
 *     B(f) = f * W + sqrt(dt * f * (1 - f)) * N2(seed, j, k),
 * increment B(b) - B(a), so the pieces of a split substep sum exactly to W
 * (B(0) = 0, B(1) = W) and a rolled-back, repeated step replays the same
 * increments.  For one split point B(f) has the exact bridge law; for several
 * split points inside the same substep the pieces are consistent but share
 * N2, so they are not independent bridge increments (an O(dt) approximation
 * that only matters inside a single internal substep).
 *
 * State events (MODEL_NZ > 0, deterministic plants only): after each RK4
 * piece the event indicators are compared with those at its start; a crossing
 * is bracketed by bisection on the substep fraction (PLANT_EVENT_TOL), the
 * state is integrated to the right end of the bracket (where the indicator has
 * crossed), model_event runs there, and the piece goes on from that point.
 * Plants without event indicators take exactly the same path as before.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plant.h"

#define PLANT_SNAP 1e-8 /* substeps */
#define PLANT_EVENT_TOL 1e-12 /* substeps: width of the bracket of a located event */
#define PLANT_EVENTS_PER_PIECE 1000 /* guards against a Zeno plant looping forever */

#ifdef MODEL_DETERMINISTIC
/* A plant without noise defines MODEL_DETERMINISTIC in model.h instead of writing
 * model_diffusion: no diffusion, so the runtime integrates with RK4. */
int model_diffusion(const PlantState *s, double t, const double *x, double *g)
{
    int k;
    (void)s;
    (void)t;
    (void)x;
    for (k = 0; k < MODEL_NX; k++) g[k] = 0.0;
    return 0;
}
#endif

double plant_time(const PlantState *s)
{
    return s->t0 + ((double)s->j + s->frac) * MODEL_DT(s);
}

void plant_start(PlantState *s, double t0)
{
    s->t0 = t0;
    s->j = 0;
    s->frac = 0.0;
}

static uint64_t splitmix64(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

void plant_normal_pair(uint64_t seed, uint64_t j, uint32_t stream, double *n1, double *n2)
{
    const double two_pi = 6.283185307179586476925286766559;
    uint64_t key = splitmix64(splitmix64(splitmix64(seed) ^ j) ^ (uint64_t)stream);
    uint64_t a = splitmix64(key);
    uint64_t b = splitmix64(key ^ 0xD1B54A32D192ED03ULL);
    double u1 = (double)((a >> 11) + 1) * 0x1.0p-53; /* (0, 1]: log is finite */
    double u2 = (double)(b >> 11) * 0x1.0p-53;       /* [0, 1) */
    double rad = sqrt(-2.0 * log(u1));
    *n1 = rad * cos(two_pi * u2);
    *n2 = rad * sin(two_pi * u2);
}

static void rk4(PlantState *s, double t, double h)
{
    double k1[MODEL_NX], k2[MODEL_NX], k3[MODEL_NX], k4[MODEL_NX], y[MODEL_NX];
    int n;
    model_derivatives(s, t, s->x, k1);
    for (n = 0; n < MODEL_NX; n++) y[n] = s->x[n] + 0.5 * h * k1[n];
    model_derivatives(s, t + 0.5 * h, y, k2);
    for (n = 0; n < MODEL_NX; n++) y[n] = s->x[n] + 0.5 * h * k2[n];
    model_derivatives(s, t + 0.5 * h, y, k3);
    for (n = 0; n < MODEL_NX; n++) y[n] = s->x[n] + h * k3[n];
    model_derivatives(s, t + h, y, k4);
    for (n = 0; n < MODEL_NX; n++)
        s->x[n] += h / 6.0 * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]);
}

#if MODEL_NZ > 0
static int crossed(const double *z0, const double *z1)
{
    int k;
    for (k = 0; k < MODEL_NZ; k++)
        if ((z0[k] > 0.0 && z1[k] <= 0.0) || (z0[k] < 0.0 && z1[k] >= 0.0)) return 1;
    return 0;
}

/* RK4 over fractions [a, b] of substep s->j with the crossings inside located. */
static void rk4_with_events(PlantState *s, double a, double b)
{
    const double dt = MODEL_DT(s);
    const double base = s->t0 + (double)s->j * dt;
    double x0[MODEL_NX], z0[MODEL_NZ], z[MODEL_NZ];
    int events = 0;
    while (b > a && events < PLANT_EVENTS_PER_PIECE) {
        const double ta = base + a * dt;
        double lo = a, hi = b;
        memcpy(x0, s->x, sizeof x0);
        model_event_indicators(s, ta, x0, z0);
        rk4(s, ta, (b - a) * dt);
        model_event_indicators(s, base + b * dt, s->x, z);
        if (!crossed(z0, z)) return;
        while (hi - lo > PLANT_EVENT_TOL) {
            const double mid = 0.5 * (lo + hi);
            memcpy(s->x, x0, sizeof x0);
            rk4(s, ta, (mid - a) * dt);
            model_event_indicators(s, base + mid * dt, s->x, z);
            if (crossed(z0, z))
                hi = mid;
            else
                lo = mid;
        }
        memcpy(s->x, x0, sizeof x0);
        rk4(s, ta, (hi - a) * dt);
        model_event(s, base + hi * dt);
        events++;
        a = hi;
    }
}
#endif

static double bridge(double f, double w, double z, double dt)
{
    if (f <= 0.0) return 0.0;
    if (f >= 1.0) return w;
    return f * w + sqrt(dt * f * (1.0 - f)) * z;
}

/* Integrate substep s->j from fraction a to fraction b (0 <= a < b <= 1). */
static void advance_piece(PlantState *s, double a, double b)
{
    const double dt = MODEL_DT(s);
    const double h = (b - a) * dt;
    const double t = s->t0 + ((double)s->j + a) * dt;
    double g[MODEL_NX], f[MODEL_NX];
    int n;
    if (!model_diffusion(s, t, s->x, g)) {
#if MODEL_NZ > 0
        (void)h;
        rk4_with_events(s, a, b);
#else
        rk4(s, t, h);
#endif
        return;
    }
    model_derivatives(s, t, s->x, f);
    for (n = 0; n < MODEL_NX; n++) {
        double db = 0.0;
        if (g[n] != 0.0) {
            double n1, n2, w;
            plant_normal_pair((uint64_t)MODEL_SEED(s), (uint64_t)s->j, (uint32_t)n, &n1, &n2);
            w = sqrt(dt) * n1;
            db = bridge(b, w, n2, dt) - bridge(a, w, n2, dt);
        }
        s->x[n] += f[n] * h + g[n] * db;
    }
}

int plant_do_step(PlantState *s, double tc, double h, char *msg, size_t msg_size)
{
    const double dt = MODEL_DT(s);
    const double t = plant_time(s);
    const double tol = PLANT_SNAP * dt + 1e-12 * fabs(t);
    double end, left, nfull;
    int64_t n;

    if (fabs(tc - t) > tol) {
        snprintf(msg, msg_size,
                 "doStep at currentCommunicationPoint=%.17g s but the FMU is at t=%.17g s",
                 tc, t);
        return 1;
    }
    if (!(h >= 0.0) || !isfinite(h)) {
        snprintf(msg, msg_size, "communicationStepSize=%.17g s must be >= 0", h);
        return 1;
    }
    end = s->frac + h / dt;
    nfull = floor(end + PLANT_SNAP);
    left = end - nfull;
    if (left < PLANT_SNAP) left = 0.0;

    if (nfull < 1.0) {
        if (left > s->frac) advance_piece(s, s->frac, left);
        s->frac = left;
    } else {
        if (s->frac < 1.0) advance_piece(s, s->frac, 1.0);
        s->j++;
        for (n = 1; n < (int64_t)nfull; n++) {
            advance_piece(s, 0.0, 1.0);
            s->j++;
        }
        if (left > 0.0) advance_piece(s, 0.0, left);
        s->frac = left;
    }
    model_outputs(s);
    return 0;
}

int plant_stop_requested(const PlantState *s, double t)
{
#ifdef MODEL_STOP_TIME
    return t >= MODEL_STOP_TIME(s) - (PLANT_SNAP * MODEL_DT(s) + 1e-12 * fabs(t));
#else
    (void)s;
    (void)t;
    return 0;
#endif
}

void plant_defaults(PlantState *s)
{
    s->magic = PLANT_STATE_MAGIC;
    s->size = sizeof(PlantState);
    model_defaults(s);
    plant_start(s, 0.0);
}

int plant_get_real(const PlantState *s, uint32_t vr, double *value)
{
    if (vr >= PLANT_VR_DERIVATIVE && vr < PLANT_VR_DERIVATIVE + MODEL_NX) {
        double dxdt[MODEL_NX];
        model_derivatives(s, plant_time(s), s->x, dxdt);
        *value = dxdt[vr - PLANT_VR_DERIVATIVE];
        return 0;
    }
#if MODEL_NZ > 0
    if (vr >= PLANT_VR_EVENT_INDICATOR && vr < PLANT_VR_EVENT_INDICATOR + MODEL_NZ) {
        double z[MODEL_NZ];
        model_event_indicators(s, plant_time(s), s->x, z);
        *value = z[vr - PLANT_VR_EVENT_INDICATOR];
        return 0;
    }
#endif
    if (vr >= MODEL_NR) return 1;
    *value = s->r[vr];
    return 0;
}

int plant_set_real(PlantState *s, uint32_t vr, double value)
{
    if (vr >= MODEL_NR) return 1;
    s->r[vr] = value;
    return 0;
}

int plant_get_int(const PlantState *s, uint32_t vr, int32_t *value)
{
    if (vr < MODEL_NR || vr >= MODEL_NR + MODEL_NI) return 1;
    *value = s->i[vr - MODEL_NR];
    return 0;
}

int plant_set_int(PlantState *s, uint32_t vr, int32_t value)
{
    if (vr < MODEL_NR || vr >= MODEL_NR + MODEL_NI) return 1;
    s->i[vr - MODEL_NR] = value;
    return 0;
}

int plant_get_bool(const PlantState *s, uint32_t vr, int *value)
{
    if (vr < PLANT_VR_B || vr >= PLANT_VR_B + MODEL_NB) return 1;
    *value = s->b[vr - PLANT_VR_B];
    return 0;
}

int plant_set_bool(PlantState *s, uint32_t vr, int value)
{
    if (vr < PLANT_VR_B || vr >= PLANT_VR_B + MODEL_NB) return 1;
    s->b[vr - PLANT_VR_B] = value != 0;
    return 0;
}

int plant_get_string(const PlantState *s, uint32_t vr, const char **value)
{
    if (vr < PLANT_VR_S || vr >= PLANT_VR_S + MODEL_NS) return 1;
    *value = s->str[vr - PLANT_VR_S];
    return 0;
}

int plant_set_string(PlantState *s, uint32_t vr, const char *value)
{
    size_t n;
    if (vr < PLANT_VR_S || vr >= PLANT_VR_S + MODEL_NS) return 1;
    if (!value) value = "";
    n = strlen(value);
    if (n >= PLANT_STRING_SIZE) return 2;
    memcpy(s->str[vr - PLANT_VR_S], value, n + 1);
    return 0;
}

#define PLANT_TYPED_DEF(name, ctype, first, count)                          \
    int plant_get_##name(const PlantState *s, uint32_t vr, ctype *value)   \
    {                                                                       \
        if (vr < (first) || vr >= (first) + (count)) return 1;             \
        *value = s->name[vr - (first)];                                     \
        return 0;                                                           \
    }                                                                       \
    int plant_set_##name(PlantState *s, uint32_t vr, ctype value)          \
    {                                                                       \
        if (vr < (first) || vr >= (first) + (count)) return 1;             \
        s->name[vr - (first)] = value;                                      \
        return 0;                                                           \
    }
PLANT_TYPED_DEF(f32, float, PLANT_VR_F32, MODEL_NF32)
PLANT_TYPED_DEF(i8, int8_t, PLANT_VR_I8, MODEL_NI8)
PLANT_TYPED_DEF(u8, uint8_t, PLANT_VR_U8, MODEL_NU8)
PLANT_TYPED_DEF(i16, int16_t, PLANT_VR_I16, MODEL_NI16)
PLANT_TYPED_DEF(u16, uint16_t, PLANT_VR_U16, MODEL_NU16)
PLANT_TYPED_DEF(u32, uint32_t, PLANT_VR_U32, MODEL_NU32)
PLANT_TYPED_DEF(i64, int64_t, PLANT_VR_I64, MODEL_NI64)
PLANT_TYPED_DEF(u64, uint64_t, PLANT_VR_U64, MODEL_NU64)
