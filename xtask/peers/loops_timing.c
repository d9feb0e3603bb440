/*
 * Timing harness of `cargo xtask bench-peers loops`: the five-bar leg's forward dynamics
 * from lagrangen's header against CasADi's (xtask/peers/casadi_loops.py), next to the
 * serial wheel-legged robot's and the five-bar wheel-legged robot's from their headers.
 *
 * Build (bench/loops/steps.rs does this): gcc -O2 -std=c11 -I generated/include \
 *   -I target/bench-peers/loops loops_timing.c casadi_loops.c -lm
 * each .c its own translation unit: lagrangen's static inline functions are wrapped in
 * noipa functions, CasADi's are external functions, so every implementation is one
 * out-of-line call per evaluation.
 *
 * Usage: loops_timing FIVE_BAR_LEG FIVE_BAR_WHEEL_LEGGED WHEEL_LEGGED ROUNDS
 * Each file: N states, one per line, q[NQ] qd[NQ] u[NU] a[2] (sympy_loops.py writes them,
 * near each model's picture pose). Parameters are the models' defaults.
 * 1. Checks that CasADi's qdd (both variants) agrees with lagrangen's five_bar_leg
 *    forward_dynamics at every state within TOL * max(1, |lagrangen's|); exits 1 if not.
 * 2. Times each implementation over all N states per round, in ROUNDS interleaved rounds
 *    with the order rotated between rounds; prints the median and fastest round in ns per
 *    call.
 *
 * Output lines read by bench/loops/steps.rs:
 *   check IMPL max_rel_err TOL
 *   time FUNCTION IMPL median_ns min_ns
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "casadi_loops.h"
#include "five_bar_leg.h"
#include "five_bar_wheel_legged.h"
#include "wheel_legged.h"

#define N 1000
#define MAXQ 4
#define TOL 1e-9
#define WORK 1024
#define MAX_ROUNDS 1001

typedef struct {
    double q[MAXQ], qd[MAXQ], u[MAXQ], a[2];
} state_t;

static state_t S5[N], SW5[N], SW[N]; /* five_bar_leg, five_bar_wheel_legged, wheel_legged */
static five_bar_leg_coeffs_t K5;
static five_bar_wheel_legged_coeffs_t KW5;
static wheel_legged_coeffs_t KW;
static double P5[18]; /* five_bar_leg's parameters in the header's order, for CasADi */
static long long IW[WORK];
static double W[WORK];
static volatile double sink;

static void read_states(const char *path, state_t *s, int nq, int nu) {
    FILE *f = fopen(path, "r");
    if (!f) {
        perror(path);
        exit(2);
    }
    for (int n = 0; n < N; n++) {
        int got = 0;
        for (int i = 0; i < nq; i++) got += fscanf(f, "%lf", &s[n].q[i]);
        for (int i = 0; i < nq; i++) got += fscanf(f, "%lf", &s[n].qd[i]);
        for (int i = 0; i < nu; i++) got += fscanf(f, "%lf", &s[n].u[i]);
        for (int i = 0; i < 2; i++) got += fscanf(f, "%lf", &s[n].a[i]);
        if (got != 2 * nq + nu + 2) {
            fprintf(stderr, "loops_timing: %s: state %d is not %d numbers\n", path, n, 2 * nq + nu + 2);
            exit(2);
        }
    }
    fclose(f);
}

/* ---- the implementations, one call per evaluation each ---- */

__attribute__((noipa)) static void lg5_fd(const state_t *s, double qdd[2]) {
    five_bar_leg_forward_dynamics(&K5, s->q, s->qd, s->u, NULL, NULL, s->a, qdd);
}

__attribute__((noipa)) static void lg5_closure(const state_t *s, double qdep[2]) {
    five_bar_leg_closure(&K5, s->q, NULL, qdep);
}

__attribute__((noipa)) static void lgw5_fd(const state_t *s, double qdd[4]) {
    five_bar_wheel_legged_forward_dynamics(&KW5, s->q, s->qd, s->u, NULL, NULL, s->a, qdd);
}

__attribute__((noipa)) static void lgw_fd(const state_t *s, double qdd[4]) {
    wheel_legged_forward_dynamics(&KW, s->q, s->qd, s->u, NULL, NULL, s->a, qdd);
}

static inline void casadi_fd(const state_t *s, double qdd[2]) {
    const double *arg[5] = {P5, s->q, s->qd, s->u, s->a};
    double *res[1] = {qdd};
    casadi_five_bar_fd(arg, res, IW, W, 0);
}

static inline void casadi_fd_const(const state_t *s, double qdd[2]) {
    const double *arg[4] = {s->q, s->qd, s->u, s->a};
    double *res[1] = {qdd};
    casadi_five_bar_fd_const(arg, res, IW, W, 0);
}

/* ---- agreement ---- */

static void check(const char *impl, void (*f)(const state_t *, double *)) {
    double worst = 0;
    for (int n = 0; n < N; n++) {
        double ref[2], got[2];
        lg5_fd(&S5[n], ref);
        f(&S5[n], got);
        for (int i = 0; i < 2; i++) {
            double e = fabs(got[i] - ref[i]) / fmax(1.0, fabs(ref[i]));
            if (!(e <= TOL)) {
                fprintf(stderr,
                        "loops_timing: DISAGREEMENT: %s gives qdd[%d] = %.17g at state %d, lagrangen gives %.17g; "
                        "relative error %.3g > %.0e\n",
                        impl, i, got[i], n, ref[i], e, TOL);
                exit(1);
            }
            if (e > worst) worst = e;
        }
    }
    printf("check %s %.3g %.0e\n", impl, worst, TOL);
}

/* ---- timing ---- */

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

#define BENCH(fname, states, nout, call)                                                                               \
    static double fname(void) {                                                                                        \
        double acc = 0;                                                                                                \
        double t0 = now_ns();                                                                                          \
        for (int n = 0; n < N; n++) {                                                                                  \
            double out[4] = {0, 0, 0, 0};                                                                              \
            call(&states[n], out);                                                                                     \
            for (int i = 0; i < nout; i++) acc += out[i];                                                              \
        }                                                                                                              \
        double t1 = now_ns();                                                                                          \
        sink += acc;                                                                                                   \
        return (t1 - t0) / N;                                                                                          \
    }

BENCH(bench_lg5_fd, S5, 2, lg5_fd)
BENCH(bench_lg5_closure, S5, 2, lg5_closure)
BENCH(bench_casadi_fd, S5, 2, casadi_fd)
BENCH(bench_casadi_fd_const, S5, 2, casadi_fd_const)
BENCH(bench_lgw5_fd, SW5, 4, lgw5_fd)
BENCH(bench_lgw_fd, SW, 4, lgw_fd)

typedef struct {
    const char *function, *impl;
    double (*run)(void);
} bench_t;

static const bench_t BENCHES[] = {
    {"forward_dynamics", "five_bar_leg", bench_lg5_fd},
    {"closure", "five_bar_leg", bench_lg5_closure},
    {"forward_dynamics", "casadi", bench_casadi_fd},
    {"forward_dynamics", "casadi-const", bench_casadi_fd_const},
    {"forward_dynamics", "five_bar_wheel_legged", bench_lgw5_fd},
    {"forward_dynamics", "wheel_legged", bench_lgw_fd},
};
#define NBENCH ((int)(sizeof BENCHES / sizeof BENCHES[0]))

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
        printf("time %s %s %.2f %.2f\n", BENCHES[b].function, BENCHES[b].impl, t[b][rounds / 2], t[b][0]);
    }
}

static void check_casadi_abi(void) {
    long long sz[4];
    if (casadi_loops_casadi_real_size() != (int)sizeof(double) ||
        casadi_loops_casadi_int_size() != (int)sizeof(long long)) {
        fprintf(stderr, "loops_timing: the CasADi code was generated with other casadi_real/casadi_int types\n");
        exit(2);
    }
    casadi_five_bar_fd_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 5 || sz[1] > 1 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "loops_timing: CasADi's forward dynamics needs more work memory than the harness has\n");
        exit(2);
    }
    casadi_five_bar_fd_const_work(&sz[0], &sz[1], &sz[2], &sz[3]);
    if (sz[0] > 4 || sz[1] > 1 || sz[2] > WORK || sz[3] > WORK) {
        fprintf(stderr, "loops_timing: CasADi's forward dynamics needs more work memory than the harness has\n");
        exit(2);
    }
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s FIVE_BAR_LEG FIVE_BAR_WHEEL_LEGGED WHEEL_LEGGED ROUNDS\n", argv[0]);
        return 2;
    }
    int rounds = atoi(argv[4]);
    if (rounds < 1 || rounds > MAX_ROUNDS) {
        fprintf(stderr, "loops_timing: ROUNDS must be 1 to %d\n", MAX_ROUNDS);
        return 2;
    }
    check_casadi_abi();
    read_states(argv[1], S5, five_bar_leg_NQ, five_bar_leg_NU);
    read_states(argv[2], SW5, five_bar_wheel_legged_NQ, five_bar_wheel_legged_NU);
    read_states(argv[3], SW, wheel_legged_NQ, wheel_legged_NU);

    five_bar_leg_params_t p5 = five_bar_leg_default_params();
    five_bar_leg_coeffs(&p5, &K5);
    const double p[18] = {p5.l1,  p5.l2, p5.l3, p5.l4, p5.l5, p5.x1c, p5.x2c, p5.x3c, p5.x4c,
                          p5.m1,  p5.m2, p5.m3, p5.m4, p5.I1, p5.I2,  p5.I3,  p5.I4,  p5.mw};
    memcpy(P5, p, sizeof P5);
    five_bar_wheel_legged_params_t pw5 = five_bar_wheel_legged_default_params();
    five_bar_wheel_legged_coeffs(&pw5, &KW5);
    wheel_legged_params_t pw = wheel_legged_default_params();
    wheel_legged_coeffs(&pw, &KW);

    check("casadi", casadi_fd);
    check("casadi-const", casadi_fd_const);
    time_all(rounds);
    return 0;
}
