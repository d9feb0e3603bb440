/*
 * Forward-dynamics and linearisation harness of `cargo xtask bench-peers`: lagrangen's
 * generated header against the wheeled biped's qdd = M^-1 (u - C - G a) and its exact
 * A = df/dx, Bx = df/du (x = (q, qd), f = (qd, qdd)) generated with CasADi and sympy.
 *
 * Build (bench/forward/steps.rs does this): gcc -O2 -std=c11 -I generated/include \
 *   -I target/bench-peers forward_harness.c lagrangen_inline.c sympy_forward.c \
 *   casadi_forward.c casadi_linearize.c -lm
 * with each .c its own translation unit, so every implementation is one out-of-line
 * call per evaluation: lagrangen's static inline functions are wrapped in noipa
 * functions, sympy's and CasADi's are external functions. sympy_forward.h defines
 * SYMPY_LINEARIZE when sympy's linearisation finished in its time limit.
 * lagrangen_inline.c wraps the header generated with `--trig inline`
 * (target/bench-peers/inline/wheeled_biped.h: the same functions, with the header's own
 * branch-free sin/cos instead of libm's) in external functions, lg_inline_*.
 *
 * Usage: forward_harness [ROUNDS [PINOCCHIO_FILE]]
 * 1. N random states as in harness.c (fixed seed), with random inputs u in [-5, 5]
 *    where harness.c has qdd; parameters are the model's defaults.
 * 2. Checks, with the default parameters and again with parameters scaled randomly per
 *    state, that lagrangen's forward_dynamics gives back u through inverse_dynamics, and
 *    that the others agree with it: qdd within FD_TOL * max(1, |ref|), A and Bx within
 *    LIN_TOL * max(1, |ref|), entry by entry; that the inline-trigonometry header gives
 *    the same k bit for bit, tau and qdd within INLINE_FD_TOL and A, Bx within
 *    INLINE_LIN_TOL of the libm header's, and that the sin/cos-only entries agree within
 *    TRIG_TOL. Exits 1 on the first disagreement.
 * 3. Times each implementation over all N states per round, in ROUNDS interleaved
 *    rounds with the order rotated between rounds; prints the median (and minimum) ns per
 *    evaluation over the rounds. Besides the implementations, "trig" entries do only the
 *    three sin/cos pairs per state: of lagrangen's angles with libm ("libm") and with the
 *    inline header's sincos ("inline"), and of the absolute angles phi1..phi3 that
 *    CasADi's and sympy's code takes them of, with libm ("libm-absolute").
 * 4. With PINOCCHIO_FILE, writes NPIN states that Pinocchio can represent (r = rd = 0,
 *    th0_ddot = 0) with lagrangen's qdd, A and Bx there, for pinocchio_biped.py.
 *
 * Output lines read by bench/forward/steps.rs:
 *   check FUNCTION IMPL max_rel_err
 *   tol FD_TOL LIN_TOL
 *   tol-inline INLINE_FD_TOL INLINE_LIN_TOL TRIG_TOL
 *   cond max_cond1(M) median_cond1(M)
 *   time FUNCTION IMPL median_ns min_ns
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Both CasADi headers define casadi_real and casadi_int only if undefined: both are
 * double and long long int here (casadi_forward.py), and main() checks the sizes. */
#include "casadi_forward.h"
#include "casadi_linearize.h"
#include "sympy_forward.h"
#include "wheeled_biped.h"

#include "forward_harness.h" /* state_t and lagrangen_inline.c's lg_inline_* */

#define N 1000
#define NPIN 200
#define NP 11
#define WORK 4096
#define FD_TOL 1e-9
#define LIN_TOL 1e-7
/* The inline-trigonometry header against the libm one: sin and cos differ by about 1e-16
 * (absolute), the rest of the code is the same. */
#define INLINE_FD_TOL 1e-12
#define INLINE_LIN_TOL 1e-10
#define TRIG_TOL 1e-15

static state_t S[N];
static double P[NP]; /* default parameters, m1 m2 m3 I1 I2 I3 l1 l2 l3 x1c x2c */
static wheeled_biped_coeffs_t K;
static wheeled_biped_coeffs_t KI; /* the same, from lagrangen_inline.c's coeffs */
static long long IW[WORK];
static double W[WORK];
static volatile double sink;

/* ---- the implementations, one call per evaluation each ---- */

__attribute__((noipa)) static void lg_id(const wheeled_biped_coeffs_t *k, const state_t *s, double tau[3]) {
    wheeled_biped_inverse_dynamics(k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

__attribute__((noipa)) static void lg_fd(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3]) {
    wheeled_biped_forward_dynamics(k, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd);
}

/* M x = b by Gaussian elimination; M is symmetric positive definite, so no pivoting. */
static inline void solve3(const double M[9], const double b[3], double x[3]) {
    double m[9], c[3];
    memcpy(m, M, sizeof m);
    memcpy(c, b, sizeof c);
    for (int k = 0; k < 3; k++) {
        double inv = 1.0 / m[k * 3 + k];
        for (int i = k + 1; i < 3; i++) {
            double f = m[i * 3 + k] * inv;
            for (int j = k + 1; j < 3; j++) m[i * 3 + j] -= f * m[k * 3 + j];
            c[i] -= f * c[k];
        }
        m[k * 3 + k] = inv;
    }
    for (int i = 2; i >= 0; i--) {
        double sum = c[i];
        for (int j = i + 1; j < 3; j++) sum -= m[i * 3 + j] * x[j];
        x[i] = sum * m[i * 3 + i];
    }
}

/* The route without forward_dynamics: M, C, G from dynamics, then elimination. */
__attribute__((noipa)) static void lg_gauss(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3]) {
    double M[9], C[3], G[9], b[3];
    wheeled_biped_dynamics(k, s->q, s->qd, s->r, s->rd, M, C, G);
    for (int i = 0; i < 3; i++) b[i] = s->u[i] - C[i] - (G[i * 3] * s->a[0] + G[i * 3 + 1] * s->a[1] + G[i * 3 + 2] * s->a[2]);
    solve3(M, b, qdd);
}

__attribute__((noipa)) static void lg_lin(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3], double A[36],
                                          double Bx[18]) {
    wheeled_biped_linearize(k, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd, A, Bx);
}

/* Only the trigonometry of lagrangen's functions: sin and cos of r[0] + q[0], q[1] and q[2]
 * (the angles wheeled_biped_forward_dynamics, inverse_dynamics and linearize take them of);
 * gcc -O2 fuses each pair into one sincos call, as in those functions. */
__attribute__((noipa)) static void libm_trig(const state_t *s, double out[3]) {
    const double t = s->r[0] + s->q[0];
    out[0] = sin(t) + cos(t);
    out[1] = sin(s->q[1]) + cos(s->q[1]);
    out[2] = sin(s->q[2]) + cos(s->q[2]);
}

/* The same for the absolute angles phi1 = r + q0, phi2 = phi1 + q1, phi3 = phi2 + q2 that
 * CasADi's and sympy's code takes sin and cos of (up to 4 pi in magnitude here). */
__attribute__((noipa)) static void libm_trig_absolute(const state_t *s, double out[3]) {
    const double p1 = s->r[0] + s->q[0], p2 = p1 + s->q[1], p3 = p2 + s->q[2];
    out[0] = sin(p1) + cos(p1);
    out[1] = sin(p2) + cos(p2);
    out[2] = sin(p3) + cos(p3);
}

static inline void casadi_fd(const double *p, const state_t *s, double qdd[3]) {
    const double *arg[7] = {p, s->q, s->qd, s->u, s->r, s->rd, s->a};
    double *res[1] = {qdd};
    casadi_forward_dynamics(arg, res, IW, W, 0);
}

static inline void casadi_lin(const double *p, const state_t *s, double qdd[3], double A[36], double Bx[18]) {
    const double *arg[7] = {p, s->q, s->qd, s->u, s->r, s->rd, s->a};
    double *res[3] = {qdd, A, Bx};
    casadi_linearize(arg, res, IW, W, 0);
}

static inline void sympy_fd(const double *p, const state_t *s, double qdd[3]) {
    sympy_forward_dynamics(p, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd);
}

#ifdef SYMPY_LINEARIZE
static inline void sympy_lin(const double *p, const state_t *s, double qdd[3], double A[36], double Bx[18]) {
    sympy_linearize(p, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd, A, Bx);
}
#endif

/* ---- inputs ---- */

static uint64_t rng_state = 0x6c616772616e6765ULL; /* fixed seed, as in harness.c */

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

static void coeffs_of(const double *p, wheeled_biped_coeffs_t *k) {
    wheeled_biped_params_t ps;
    params_to_struct(p, &ps);
    wheeled_biped_coeffs(&ps, k);
}

/* k from lagrangen_inline.c's header, which must be k of the libm header bit for bit. */
static void inline_coeffs_of(const double *p, const wheeled_biped_coeffs_t *libm, wheeled_biped_coeffs_t *k) {
    wheeled_biped_params_t ps;
    params_to_struct(p, &ps);
    lg_inline_coeffs(&ps, k);
    if (memcmp(k, libm, sizeof *k) != 0) {
        fprintf(stderr, "forward_harness: DISAGREEMENT: the inline header's coeffs differ from the libm header's\n");
        exit(1);
    }
}

static const double PI = 3.14159265358979323846;

/* q, qd, u and a; r and rd when `base` (else zero, with th0_ddot zero too). */
static void random_state(state_t *s, int base) {
    for (int i = 0; i < 3; i++) {
        s->q[i] = uniform(-PI, PI);
        s->qd[i] = uniform(-10.0, 10.0);
        s->qdd[i] = uniform(-50.0, 50.0); /* for inverse_dynamics, the timing reference */
        s->u[i] = uniform(-5.0, 5.0);
    }
    s->r[0] = base ? uniform(-PI, PI) : 0.0;
    s->rd[0] = base ? uniform(-10.0, 10.0) : 0.0;
    s->a[0] = uniform(-10.0, 10.0);        /* x0'' */
    s->a[1] = 9.81 + uniform(-10.0, 10.0); /* y0'' + g */
    s->a[2] = base ? uniform(-50.0, 50.0) : 0.0; /* th0'' */
}

static void make_inputs(void) {
    wheeled_biped_params_t d = wheeled_biped_default_params();
    const double p[NP] = {d.m1, d.m2, d.m3, d.I1, d.I2, d.I3, d.l1, d.l2, d.l3, d.x1c, d.x2c};
    memcpy(P, p, sizeof P);
    coeffs_of(P, &K);
    inline_coeffs_of(P, &K, &KI);
    for (int n = 0; n < N; n++) random_state(&S[n], 1);
}

/* ---- agreement ---- */

static double rel_err(double x, double ref) {
    return fabs(x - ref) / fmax(1.0, fabs(ref));
}

static void expect(const char *what, const char *impl, const char *params, int n, int len, const double *got,
                   const double *ref, double tol, double *worst) {
    for (int i = 0; i < len; i++) {
        double e = rel_err(got[i], ref[i]);
        if (!(e <= tol)) { /* also catches NaN */
            fprintf(stderr,
                    "forward_harness: DISAGREEMENT (%s parameters): %s gives %s[%d] = %.17g at state %d, "
                    "lagrangen gives %.17g; relative error %.3g > %.0e\n",
                    params, impl, what, i, got[i], n, ref[i], e, tol);
            exit(1);
        }
        if (e > *worst) *worst = e;
    }
}

/* The 1-norm condition number of M, with M^-1 by the adjugate. */
static double cond1(const double M[9]) {
    const double a = M[0], b = M[1], c = M[2], d = M[3], e = M[4], f = M[5], g = M[6], h = M[7], i = M[8];
    double adj[9] = {e * i - f * h, c * h - b * i, b * f - c * e, f * g - d * i, a * i - c * g,
                     c * d - a * f, d * h - e * g, b * g - a * h, a * e - b * d};
    double det = a * adj[0] + b * adj[3] + c * adj[6];
    double nm = 0, ninv = 0;
    for (int j = 0; j < 3; j++) {
        double sm = 0, si = 0;
        for (int r = 0; r < 3; r++) sm += fabs(M[r * 3 + j]), si += fabs(adj[r * 3 + j]);
        nm = fmax(nm, sm), ninv = fmax(ninv, si / fabs(det));
    }
    return nm * ninv;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

enum {
    ROUNDTRIP,
    GAUSS,
    CASADI_FD,
    SYMPY_FD,
    LG_LIN_QDD,
    CASADI_LIN,
    SYMPY_LIN,
    INLINE_ID,
    INLINE_FD,
    INLINE_LIN_QDD,
    INLINE_LIN,
    INLINE_TRIG,
    NCHECK
};
static const char *const CHECK_NAME[NCHECK] = {
    "forward_dynamics inverse_dynamics(forward_dynamics)", "forward_dynamics lagrangen-dynamics+gauss",
    "forward_dynamics casadi",                              "forward_dynamics sympy",
    "linearize lagrangen-qdd",                              "linearize casadi",
    "linearize sympy",                                      "inverse_dynamics lagrangen-inline",
    "forward_dynamics lagrangen-inline",                    "linearize lagrangen-inline-qdd",
    "linearize lagrangen-inline",                           "trig inline"};

static void check_all(void) {
    double worst[NCHECK] = {0};
    static double conds[2 * N];
    for (int pass = 0; pass < 2; pass++) {
        const char *which = pass == 0 ? "default" : "random";
        for (int n = 0; n < N; n++) {
            double p[NP];
            for (int i = 0; i < NP; i++) p[i] = pass == 0 ? P[i] : P[i] * uniform(0.5, 1.5);
            wheeled_biped_coeffs_t k, ki;
            coeffs_of(p, &k);
            inline_coeffs_of(p, &k, &ki);
            const state_t *s = &S[n];

            double M[9];
            wheeled_biped_mass_matrix(&k, s->q, s->r, M);
            conds[pass * N + n] = cond1(M);

            double ref[3], got[3], tau[3];
            lg_fd(&k, s, ref);
            state_t back = *s;
            memcpy(back.qdd, ref, sizeof ref);
            lg_id(&k, &back, tau);
            expect("tau", CHECK_NAME[ROUNDTRIP], which, n, 3, tau, s->u, FD_TOL, &worst[ROUNDTRIP]);
            lg_gauss(&k, s, got);
            expect("qdd", CHECK_NAME[GAUSS], which, n, 3, got, ref, FD_TOL, &worst[GAUSS]);
            casadi_fd(p, s, got);
            expect("qdd", CHECK_NAME[CASADI_FD], which, n, 3, got, ref, FD_TOL, &worst[CASADI_FD]);
            sympy_fd(p, s, got);
            expect("qdd", CHECK_NAME[SYMPY_FD], which, n, 3, got, ref, FD_TOL, &worst[SYMPY_FD]);

            double qdd[3], A[36], Bx[18], ga[36], gb[18];
            lg_lin(&k, s, qdd, A, Bx);
            expect("qdd", CHECK_NAME[LG_LIN_QDD], which, n, 3, qdd, ref, FD_TOL, &worst[LG_LIN_QDD]);
            casadi_lin(p, s, got, ga, gb);
            expect("qdd", CHECK_NAME[CASADI_LIN], which, n, 3, got, ref, FD_TOL, &worst[CASADI_LIN]);
            expect("A", CHECK_NAME[CASADI_LIN], which, n, 36, ga, A, LIN_TOL, &worst[CASADI_LIN]);
            expect("Bx", CHECK_NAME[CASADI_LIN], which, n, 18, gb, Bx, LIN_TOL, &worst[CASADI_LIN]);
#ifdef SYMPY_LINEARIZE
            sympy_lin(p, s, got, ga, gb);
            expect("qdd", CHECK_NAME[SYMPY_LIN], which, n, 3, got, ref, FD_TOL, &worst[SYMPY_LIN]);
            expect("A", CHECK_NAME[SYMPY_LIN], which, n, 36, ga, A, LIN_TOL, &worst[SYMPY_LIN]);
            expect("Bx", CHECK_NAME[SYMPY_LIN], which, n, 18, gb, Bx, LIN_TOL, &worst[SYMPY_LIN]);
#endif

            /* The inline-trigonometry header against the libm one. */
            double id_ref[3];
            lg_id(&k, s, id_ref);
            lg_inline_inverse_dynamics(&ki, s, got);
            expect("tau", CHECK_NAME[INLINE_ID], which, n, 3, got, id_ref, INLINE_FD_TOL, &worst[INLINE_ID]);
            lg_inline_forward_dynamics(&ki, s, got);
            expect("qdd", CHECK_NAME[INLINE_FD], which, n, 3, got, ref, INLINE_FD_TOL, &worst[INLINE_FD]);
            lg_inline_linearize(&ki, s, got, ga, gb);
            expect("qdd", CHECK_NAME[INLINE_LIN_QDD], which, n, 3, got, qdd, INLINE_FD_TOL, &worst[INLINE_LIN_QDD]);
            expect("A", CHECK_NAME[INLINE_LIN], which, n, 36, ga, A, INLINE_LIN_TOL, &worst[INLINE_LIN]);
            expect("Bx", CHECK_NAME[INLINE_LIN], which, n, 18, gb, Bx, INLINE_LIN_TOL, &worst[INLINE_LIN]);
            if (pass == 0) {
                double tr[3], ti[3];
                libm_trig(s, tr);
                lg_inline_trig(s, ti);
                expect("sin+cos", CHECK_NAME[INLINE_TRIG], which, n, 3, ti, tr, TRIG_TOL, &worst[INLINE_TRIG]);
            }
        }
    }
    for (int i = 0; i < NCHECK; i++) {
#ifndef SYMPY_LINEARIZE
        if (i == SYMPY_LIN) continue;
#endif
        printf("check %s %.3g\n", CHECK_NAME[i], worst[i]);
    }
    printf("tol %.0e %.0e\n", FD_TOL, LIN_TOL);
    printf("tol-inline %.0e %.0e %.0e\n", INLINE_FD_TOL, INLINE_LIN_TOL, TRIG_TOL);
    qsort(conds, 2 * N, sizeof(double), cmp_double);
    printf("cond %.4g %.4g\n", conds[2 * N - 1], conds[N]);
}

/* ---- states for Pinocchio ---- */

static void write_pinocchio(const char *path) {
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(1);
    }
    fprintf(f, "# forward_harness: p[11] q[3] qd[3] u[3] a1 a2 qdd[3] A[36] Bx[18] (r = rd = th0_ddot = 0)\n");
    for (int n = 0; n < NPIN; n++) {
        double p[NP];
        for (int i = 0; i < NP; i++) p[i] = n < NPIN / 2 ? P[i] : P[i] * uniform(0.5, 1.5);
        wheeled_biped_coeffs_t k;
        coeffs_of(p, &k);
        state_t s;
        random_state(&s, 0);
        double qdd[3], A[36], Bx[18];
        lg_lin(&k, &s, qdd, A, Bx);
        for (int i = 0; i < NP; i++) fprintf(f, "%.17g ", p[i]);
        for (int i = 0; i < 3; i++) fprintf(f, "%.17g ", s.q[i]);
        for (int i = 0; i < 3; i++) fprintf(f, "%.17g ", s.qd[i]);
        for (int i = 0; i < 3; i++) fprintf(f, "%.17g ", s.u[i]);
        fprintf(f, "%.17g %.17g", s.a[0], s.a[1]);
        for (int i = 0; i < 3; i++) fprintf(f, " %.17g", qdd[i]);
        for (int i = 0; i < 36; i++) fprintf(f, " %.17g", A[i]);
        for (int i = 0; i < 18; i++) fprintf(f, " %.17g", Bx[i]);
        fprintf(f, "\n");
    }
    if (fclose(f) != 0) {
        perror(path);
        exit(1);
    }
}

/* ---- timing ---- */

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* One round of one implementation: all N states, ns per evaluation. */
#define BENCH(fname, outputs, call, use)                                                                               \
    static double fname(void) {                                                                                        \
        double acc = 0;                                                                                                \
        double t0 = now_ns();                                                                                          \
        for (int n = 0; n < N; n++) {                                                                                  \
            outputs;                                                                                                   \
            call;                                                                                                      \
            acc += use;                                                                                                \
        }                                                                                                              \
        double t1 = now_ns();                                                                                          \
        sink += acc;                                                                                                   \
        return (t1 - t0) / N;                                                                                          \
    }

#define OUT3 double out[3]
#define USE3 (out[0] + out[1] + out[2])
#define OUT_LIN double out[3], A[36], Bx[18]
#define USE_LIN (out[0] + A[n % 36] + Bx[n % 18])

BENCH(bench_lg_id, OUT3, lg_id(&K, &S[n], out), USE3)
BENCH(bench_lg_fd, OUT3, lg_fd(&K, &S[n], out), USE3)
BENCH(bench_lg_gauss, OUT3, lg_gauss(&K, &S[n], out), USE3)
BENCH(bench_casadi_fd, OUT3, casadi_fd(P, &S[n], out), USE3)
BENCH(bench_sympy_fd, OUT3, sympy_fd(P, &S[n], out), USE3)
BENCH(bench_lg_lin, OUT_LIN, lg_lin(&K, &S[n], out, A, Bx), USE_LIN)
BENCH(bench_casadi_lin, OUT_LIN, casadi_lin(P, &S[n], out, A, Bx), USE_LIN)
#ifdef SYMPY_LINEARIZE
BENCH(bench_sympy_lin, OUT_LIN, sympy_lin(P, &S[n], out, A, Bx), USE_LIN)
#endif
BENCH(bench_libm_trig, OUT3, libm_trig(&S[n], out), USE3)
BENCH(bench_libm_trig_absolute, OUT3, libm_trig_absolute(&S[n], out), USE3)
BENCH(bench_inline_trig, OUT3, lg_inline_trig(&S[n], out), USE3)
BENCH(bench_lgi_id, OUT3, lg_inline_inverse_dynamics(&KI, &S[n], out), USE3)
BENCH(bench_lgi_fd, OUT3, lg_inline_forward_dynamics(&KI, &S[n], out), USE3)
BENCH(bench_lgi_lin, OUT_LIN, lg_inline_linearize(&KI, &S[n], out, A, Bx), USE_LIN)

typedef struct {
    const char *function, *impl;
    double (*run)(void);
} bench_t;

static const bench_t BENCHES[] = {
    {"inverse_dynamics", "lagrangen", bench_lg_id},
    {"forward_dynamics", "lagrangen", bench_lg_fd},
    {"forward_dynamics", "lagrangen-dynamics+gauss", bench_lg_gauss},
    {"forward_dynamics", "casadi", bench_casadi_fd},
    {"forward_dynamics", "sympy", bench_sympy_fd},
    {"linearize", "lagrangen", bench_lg_lin},
    {"linearize", "casadi", bench_casadi_lin},
#ifdef SYMPY_LINEARIZE
    {"linearize", "sympy", bench_sympy_lin},
#endif
    {"trig", "libm", bench_libm_trig},
    {"trig", "libm-absolute", bench_libm_trig_absolute},
    {"trig", "inline", bench_inline_trig},
    {"inverse_dynamics", "lagrangen-inline", bench_lgi_id},
    {"forward_dynamics", "lagrangen-inline", bench_lgi_fd},
    {"linearize", "lagrangen-inline", bench_lgi_lin},
};
#define NBENCH ((int)(sizeof BENCHES / sizeof BENCHES[0]))
#define MAX_ROUNDS 1001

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
        printf("time %s %s %.2f %.2f\n", BENCHES[b].function, BENCHES[b].impl, t[b][rounds / 2], t[b][0]);
    }
}

static void check_casadi_abi(void) {
    long long sz[4];
    if (casadi_forward_casadi_real_size() != (int)sizeof(double) ||
        casadi_forward_casadi_int_size() != (int)sizeof(long long) ||
        casadi_linearize_casadi_real_size() != (int)sizeof(double) ||
        casadi_linearize_casadi_int_size() != (int)sizeof(long long)) {
        fprintf(stderr, "forward_harness: the CasADi code was generated with other casadi_real/casadi_int types\n");
        exit(1);
    }
    casadi_forward_dynamics_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 7 || sz[1] > 1 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "forward_harness: CasADi's forward dynamics needs more work memory than the harness has\n");
        exit(1);
    }
    casadi_linearize_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 7 || sz[1] > 3 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "forward_harness: CasADi's linearisation needs more work memory than the harness has\n");
        exit(1);
    }
}

int main(int argc, char **argv) {
    int rounds = argc > 1 ? atoi(argv[1]) : 31;
    if (rounds < 1 || rounds > MAX_ROUNDS) {
        fprintf(stderr, "forward_harness: ROUNDS must be 1 to %d\n", MAX_ROUNDS);
        return 2;
    }
    check_casadi_abi();
    make_inputs();
    check_all();
    printf("agree %d states x 2 parameter sets\n", N);
    if (argc > 2) write_pinocchio(argv[2]);
    time_all(rounds);
    return 0;
}
