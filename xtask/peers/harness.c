/*
 * Timing harness of `cargo xtask bench-peers`: lagrangen's generated header against the
 * wheeled biped's inverse dynamics generated with sympy and with CasADi.
 *
 * Build (bench/peers.rs does this): gcc -O2 -I generated/include -I target/bench-peers \
 *   harness.c sympy_biped.c casadi_biped.c casadi_biped_f32.c -lm
 * with each .c its own translation unit, so every implementation is one out-of-line
 * call per evaluation: lagrangen's static inline functions are wrapped in noipa
 * functions, sympy's and CasADi's are external functions.
 *
 * Usage: harness [ROUNDS]
 * 1. N random states (fixed seed); parameters are the model's defaults.
 * 2. Checks that the three agree on tau: f64 within 1e-9 * max(1, |ref|), f32 within
 *    1e-3 * max(1, |ref|) of the f64 reference; with the default parameters and again
 *    with parameters scaled randomly per state (the defaults have l1 == l2, which would
 *    hide a swapped parameter). Exits 1 on the first disagreement.
 * 3. Times each implementation over all N states per round, in ROUNDS interleaved rounds
 *    with the order rotated between rounds; prints the median (and minimum) ns per
 *    evaluation over the rounds.
 *
 * Output lines read by bench/peers.rs:
 *   check PRECISION IMPL max_rel_err
 *   time PRECISION IMPL median_ns min_ns
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sympy_biped.h"
#include "wheeled_biped.h"

/* CasADi's two generated headers each define casadi_real, so they cannot share a
 * translation unit; these are their prototypes with casadi_real spelled out (and
 * casadi_int pinned to long long int by casadi_biped.py). main() checks the sizes. */
int casadi_inverse_dynamics(const double **arg, double **res, long long *iw, double *w, int mem);
int casadi_inverse_dynamics_work(long long *sz_arg, long long *sz_res, long long *sz_iw, long long *sz_w);
int casadi_biped_casadi_real_size(void);
int casadi_biped_casadi_int_size(void);
int casadi_inverse_dynamics_f32(const float **arg, float **res, long long *iw, float *w, int mem);
int casadi_inverse_dynamics_f32_work(long long *sz_arg, long long *sz_res, long long *sz_iw, long long *sz_w);
int casadi_biped_f32_casadi_real_size(void);
int casadi_biped_f32_casadi_int_size(void);

#define N 1000
#define NP 11
#define WORK 4096

typedef struct {
    double q[3], qd[3], qdd[3], r[1], rd[1], a[3];
} state_t;

typedef struct {
    float q[3], qd[3], qdd[3], r[1], rd[1], a[3];
} state_f32_t;

static state_t S[N];
static state_f32_t SF[N];
static double P[NP];    /* default parameters, m1 m2 m3 I1 I2 I3 l1 l2 l3 x1c x2c */
static float PF[NP];
static wheeled_biped_params_t PS;
static wheeled_biped_params_f32_t PSF;
static wheeled_biped_coeffs_t K;
static wheeled_biped_coeffs_f32_t KF;
static long long IW[WORK];
static double W[WORK];
static long long IWF[WORK];
static float WF[WORK];
static volatile double sink;

/* ---- the implementations, one call per evaluation each ---- */

__attribute__((noipa)) static void lg_f64(const wheeled_biped_coeffs_t *k, const state_t *s, double tau[3]) {
    wheeled_biped_inverse_dynamics(k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

__attribute__((noipa)) static void lg_coeffs_f64(const wheeled_biped_params_t *p, const state_t *s, double tau[3]) {
    wheeled_biped_coeffs_t k;
    wheeled_biped_coeffs(p, &k);
    wheeled_biped_inverse_dynamics(&k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

__attribute__((noipa)) static void lg_f32(const wheeled_biped_coeffs_f32_t *k, const state_f32_t *s, float tau[3]) {
    wheeled_biped_inverse_dynamics_f32(k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

__attribute__((noipa)) static void lg_coeffs_f32(const wheeled_biped_params_f32_t *p, const state_f32_t *s, float tau[3]) {
    wheeled_biped_coeffs_f32_t k;
    wheeled_biped_coeffs_f32(p, &k);
    wheeled_biped_inverse_dynamics_f32(&k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

static inline void sympy_f64(const double *p, const state_t *s, double tau[3]) {
    sympy_inverse_dynamics(p, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

static inline void sympy_f32(const float *p, const state_f32_t *s, float tau[3]) {
    sympy_inverse_dynamics_f32(p, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

static inline void casadi_f64(const double *p, const state_t *s, double tau[3]) {
    const double *arg[7] = {p, s->q, s->qd, s->qdd, s->r, s->rd, s->a};
    double *res[1] = {tau};
    casadi_inverse_dynamics(arg, res, IW, W, 0);
}

static inline void casadi_f32(const float *p, const state_f32_t *s, float tau[3]) {
    const float *arg[7] = {p, s->q, s->qd, s->qdd, s->r, s->rd, s->a};
    float *res[1] = {tau};
    casadi_inverse_dynamics_f32(arg, res, IWF, WF, 0);
}

/* ---- inputs ---- */

static uint64_t rng_state = 0x6c616772616e6765ULL; /* fixed seed */

static double uniform(double lo, double hi) {
    /* splitmix64 */
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return lo + (hi - lo) * ((double)(z >> 11) * 0x1.0p-53);
}

static void params_to_struct(const double *p, wheeled_biped_params_t *s) {
    s->m1 = p[0], s->m2 = p[1], s->m3 = p[2], s->I1 = p[3], s->I2 = p[4], s->I3 = p[5];
    s->l1 = p[6], s->l2 = p[7], s->l3 = p[8], s->x1c = p[9], s->x2c = p[10];
}

static void params_to_struct_f32(const float *p, wheeled_biped_params_f32_t *s) {
    s->m1 = p[0], s->m2 = p[1], s->m3 = p[2], s->I1 = p[3], s->I2 = p[4], s->I3 = p[5];
    s->l1 = p[6], s->l2 = p[7], s->l3 = p[8], s->x1c = p[9], s->x2c = p[10];
}

static void state_to_f32(const state_t *s, state_f32_t *f) {
    for (int i = 0; i < 3; i++) {
        f->q[i] = (float)s->q[i], f->qd[i] = (float)s->qd[i], f->qdd[i] = (float)s->qdd[i];
        f->a[i] = (float)s->a[i];
    }
    f->r[0] = (float)s->r[0], f->rd[0] = (float)s->rd[0];
}

static void state_from_f32(const state_f32_t *f, state_t *s) {
    for (int i = 0; i < 3; i++) {
        s->q[i] = f->q[i], s->qd[i] = f->qd[i], s->qdd[i] = f->qdd[i], s->a[i] = f->a[i];
    }
    s->r[0] = f->r[0], s->rd[0] = f->rd[0];
}

static void make_inputs(void) {
    wheeled_biped_params_t d = wheeled_biped_default_params();
    const double p[NP] = {d.m1, d.m2, d.m3, d.I1, d.I2, d.I3, d.l1, d.l2, d.l3, d.x1c, d.x2c};
    memcpy(P, p, sizeof P);
    for (int i = 0; i < NP; i++) PF[i] = (float)P[i];
    params_to_struct(P, &PS);
    params_to_struct_f32(PF, &PSF);
    wheeled_biped_coeffs(&PS, &K);
    wheeled_biped_coeffs_f32(&PSF, &KF);
    const double pi = 3.14159265358979323846;
    for (int n = 0; n < N; n++) {
        state_t *s = &S[n];
        for (int i = 0; i < 3; i++) {
            s->q[i] = uniform(-pi, pi);
            s->qd[i] = uniform(-10.0, 10.0);
            s->qdd[i] = uniform(-50.0, 50.0);
        }
        s->r[0] = uniform(-pi, pi);
        s->rd[0] = uniform(-10.0, 10.0);
        s->a[0] = uniform(-10.0, 10.0);        /* x0'' */
        s->a[1] = 9.81 + uniform(-10.0, 10.0); /* y0'' + g */
        s->a[2] = uniform(-50.0, 50.0);        /* th0'' */
        state_to_f32(s, &SF[n]);
    }
}

/* ---- agreement ---- */

static double rel_err(double x, double ref) {
    return fabs(x - ref) / fmax(1.0, fabs(ref));
}

static void expect(const char *prec, const char *impl, const char *params, int n, const double *got,
                   const double *ref, double tol, double *worst) {
    for (int i = 0; i < 3; i++) {
        double e = rel_err(got[i], ref[i]);
        if (!(e <= tol)) { /* also catches NaN */
            fprintf(stderr,
                    "harness: DISAGREEMENT (%s, %s parameters): %s gives tau[%d] = %.17g at state %d, "
                    "lagrangen (f64) gives %.17g; relative error %.3g > %.0e\n",
                    prec, params, impl, i, got[i], n, ref[i], e, tol);
            exit(1);
        }
        if (e > *worst) *worst = e;
    }
}

enum { LG, LG_COEFFS, SYMPY, CASADI, NIMPL };
static const char *const IMPL_NAME[NIMPL] = {"lagrangen", "lagrangen+coeffs", "sympy", "casadi"};

static void check_all(void) {
    double worst64[NIMPL] = {0}, worst32[NIMPL] = {0};
    for (int pass = 0; pass < 2; pass++) {
        const char *which = pass == 0 ? "default" : "random";
        for (int n = 0; n < N; n++) {
            double p[NP];
            float pf[NP];
            for (int i = 0; i < NP; i++) p[i] = pass == 0 ? P[i] : P[i] * uniform(0.5, 1.5);
            for (int i = 0; i < NP; i++) pf[i] = (float)p[i];
            wheeled_biped_params_t ps;
            wheeled_biped_coeffs_t k;
            params_to_struct(p, &ps);
            wheeled_biped_coeffs(&ps, &k);

            double ref[3], got[3];
            lg_f64(&k, &S[n], ref);
            lg_coeffs_f64(&ps, &S[n], got);
            expect("f64", IMPL_NAME[LG_COEFFS], which, n, got, ref, 1e-9, &worst64[LG_COEFFS]);
            sympy_f64(p, &S[n], got);
            expect("f64", IMPL_NAME[SYMPY], which, n, got, ref, 1e-9, &worst64[SYMPY]);
            casadi_f64(p, &S[n], got);
            expect("f64", IMPL_NAME[CASADI], which, n, got, ref, 1e-9, &worst64[CASADI]);

            /* f32 against the f64 reference at the float-rounded inputs. */
            double p_r[NP];
            state_t s_r;
            for (int i = 0; i < NP; i++) p_r[i] = pf[i];
            state_from_f32(&SF[n], &s_r);
            params_to_struct(p_r, &ps);
            wheeled_biped_coeffs(&ps, &k);
            lg_f64(&k, &s_r, ref);

            wheeled_biped_params_f32_t psf;
            wheeled_biped_coeffs_f32_t kf;
            params_to_struct_f32(pf, &psf);
            wheeled_biped_coeffs_f32(&psf, &kf);
            float t[3];
            lg_f32(&kf, &SF[n], t);
            for (int i = 0; i < 3; i++) got[i] = t[i];
            expect("f32", IMPL_NAME[LG], which, n, got, ref, 1e-3, &worst32[LG]);
            lg_coeffs_f32(&psf, &SF[n], t);
            for (int i = 0; i < 3; i++) got[i] = t[i];
            expect("f32", IMPL_NAME[LG_COEFFS], which, n, got, ref, 1e-3, &worst32[LG_COEFFS]);
            sympy_f32(pf, &SF[n], t);
            for (int i = 0; i < 3; i++) got[i] = t[i];
            expect("f32", IMPL_NAME[SYMPY], which, n, got, ref, 1e-3, &worst32[SYMPY]);
            casadi_f32(pf, &SF[n], t);
            for (int i = 0; i < 3; i++) got[i] = t[i];
            expect("f32", IMPL_NAME[CASADI], which, n, got, ref, 1e-3, &worst32[CASADI]);
        }
    }
    for (int i = 0; i < NIMPL; i++) {
        if (i != LG) printf("check f64 %s %.3g\n", IMPL_NAME[i], worst64[i]);
    }
    for (int i = 0; i < NIMPL; i++) printf("check f32 %s %.3g\n", IMPL_NAME[i], worst32[i]);
}

/* ---- timing ---- */

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* One round of one implementation: all N states, ns per evaluation. */
#define BENCH(fname, T, call)                                                                                          \
    static double fname(void) {                                                                                        \
        T acc = 0;                                                                                                     \
        double t0 = now_ns();                                                                                          \
        for (int n = 0; n < N; n++) {                                                                                  \
            T tau[3];                                                                                                  \
            call;                                                                                                      \
            acc += tau[0] + tau[1] + tau[2];                                                                           \
        }                                                                                                              \
        double t1 = now_ns();                                                                                          \
        sink += (double)acc;                                                                                           \
        return (t1 - t0) / N;                                                                                          \
    }

BENCH(bench_lg_f64, double, lg_f64(&K, &S[n], tau))
BENCH(bench_lg_coeffs_f64, double, lg_coeffs_f64(&PS, &S[n], tau))
BENCH(bench_sympy_f64, double, sympy_f64(P, &S[n], tau))
BENCH(bench_casadi_f64, double, casadi_f64(P, &S[n], tau))
BENCH(bench_lg_f32, float, lg_f32(&KF, &SF[n], tau))
BENCH(bench_lg_coeffs_f32, float, lg_coeffs_f32(&PSF, &SF[n], tau))
BENCH(bench_sympy_f32, float, sympy_f32(PF, &SF[n], tau))
BENCH(bench_casadi_f32, float, casadi_f32(PF, &SF[n], tau))

typedef struct {
    const char *prec, *impl;
    double (*run)(void);
} bench_t;

static const bench_t BENCHES[] = {
    {"f64", "lagrangen", bench_lg_f64},          {"f64", "lagrangen+coeffs", bench_lg_coeffs_f64},
    {"f64", "sympy", bench_sympy_f64},           {"f64", "casadi", bench_casadi_f64},
    {"f32", "lagrangen", bench_lg_f32},          {"f32", "lagrangen+coeffs", bench_lg_coeffs_f32},
    {"f32", "sympy", bench_sympy_f32},           {"f32", "casadi", bench_casadi_f32},
};
#define NBENCH ((int)(sizeof BENCHES / sizeof BENCHES[0]))
#define MAX_ROUNDS 1001

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void time_all(int rounds) {
    static double t[NBENCH][MAX_ROUNDS];
    for (int b = 0; b < NBENCH; b++) BENCHES[b].run(); /* warm-up */
    for (int r = 0; r < rounds; r++) {
        for (int j = 0; j < NBENCH; j++) {
            int b = (j + r) % NBENCH;
            t[b][r] = BENCHES[b].run();
        }
    }
    for (int b = 0; b < NBENCH; b++) {
        qsort(t[b], (size_t)rounds, sizeof(double), cmp_double);
        printf("time %s %s %.2f %.2f\n", BENCHES[b].prec, BENCHES[b].impl, t[b][rounds / 2], t[b][0]);
    }
}

static void check_casadi_abi(void) {
    long long sz[4];
    if (casadi_biped_casadi_real_size() != (int)sizeof(double) || casadi_biped_casadi_int_size() != (int)sizeof(long long) ||
        casadi_biped_f32_casadi_real_size() != (int)sizeof(float) ||
        casadi_biped_f32_casadi_int_size() != (int)sizeof(long long)) {
        fprintf(stderr, "harness: the CasADi code was generated with other casadi_real/casadi_int types\n");
        exit(1);
    }
    casadi_inverse_dynamics_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 7 || sz[1] > 1 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "harness: CasADi needs more work memory than the harness has\n");
        exit(1);
    }
    casadi_inverse_dynamics_f32_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 7 || sz[1] > 1 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "harness: CasADi (f32) needs more work memory than the harness has\n");
        exit(1);
    }
}

int main(int argc, char **argv) {
    int rounds = argc > 1 ? atoi(argv[1]) : 31;
    if (rounds < 1 || rounds > MAX_ROUNDS) {
        fprintf(stderr, "harness: ROUNDS must be 1 to %d\n", MAX_ROUNDS);
        return 2;
    }
    check_casadi_abi();
    make_inputs();
    check_all();
    printf("agree %d states x 2 parameter sets\n", N);
    time_all(rounds);
    return 0;
}
