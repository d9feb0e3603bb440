/*
 * Test harness for wheeled_biped.h (the header of the biped fixture, tests/fixtures/wheeled_biped.toml), driven by tests/c_header.rs: reads
 * parameter sets and states from stdin, calls every function in double and in float, and
 * prints every output with %.17g (exact for double, and for float via its exact promotion).
 *
 * Input (whitespace-separated numbers): a count N, then N records of 25 numbers,
 *   m1 m2 m3 I1 I2 I3 l1 l2 l3 x1c x2c  q[3] qd[3] qdd[3] r[1] rd[1] a[3]
 * The float run converts the same numbers with (float).
 *
 * Output, one line each, a label then the values (matrices row-major):
 *   default, default_f32: the 11 default parameters;
 *   then per record: k M C G dyn_M dyn_C dyn_G tau, and the same labels suffixed _f32.
 * (M, C, G from mass_matrix, coriolis, gravity; dyn_M, dyn_C, dyn_G from dynamics.)
 */
#include <stdio.h>

#include "wheeled_biped.h"

#define NP 11
#define NIN (NP + 3 * wheeled_biped_NQ + 2 * wheeled_biped_NR + wheeled_biped_NA)
#define NQQ (wheeled_biped_NQ * wheeled_biped_NQ)
#define NQA (wheeled_biped_NQ * wheeled_biped_NA)

static void print(const char *label, const double *v, int n) {
    int i;
    fputs(label, stdout);
    for (i = 0; i < n; i++) printf(" %.17g", v[i]);
    putchar('\n');
}

static void print_f32(const char *label, const float *v, int n) {
    int i;
    fputs(label, stdout);
    for (i = 0; i < n; i++) printf(" %.17g", (double)v[i]);
    putchar('\n');
}

static void print_params(const char *label, const wheeled_biped_params_t *p) {
    const double v[NP] = {p->m1, p->m2, p->m3, p->I1, p->I2, p->I3,
                          p->l1, p->l2, p->l3, p->x1c, p->x2c};
    print(label, v, NP);
}

static void print_params_f32(const char *label, const wheeled_biped_params_f32_t *p) {
    const float v[NP] = {p->m1, p->m2, p->m3, p->I1, p->I2, p->I3,
                         p->l1, p->l2, p->l3, p->x1c, p->x2c};
    print_f32(label, v, NP);
}

static void run_f64(const double in[NIN]) {
    const double *q = in + NP, *qd = q + wheeled_biped_NQ, *qdd = qd + wheeled_biped_NQ;
    const double *r = qdd + wheeled_biped_NQ, *rd = r + wheeled_biped_NR;
    const double *a = rd + wheeled_biped_NR;
    wheeled_biped_params_t p;
    wheeled_biped_coeffs_t k;
    double M[NQQ], C[wheeled_biped_NQ], G[NQA], tau[wheeled_biped_NQ];
    double dM[NQQ], dC[wheeled_biped_NQ], dG[NQA];
    p.m1 = in[0];
    p.m2 = in[1];
    p.m3 = in[2];
    p.I1 = in[3];
    p.I2 = in[4];
    p.I3 = in[5];
    p.l1 = in[6];
    p.l2 = in[7];
    p.l3 = in[8];
    p.x1c = in[9];
    p.x2c = in[10];
    wheeled_biped_coeffs(&p, &k);
    wheeled_biped_mass_matrix(&k, q, r, M);
    wheeled_biped_coriolis(&k, q, qd, r, rd, C);
    wheeled_biped_gravity(&k, q, r, G);
    wheeled_biped_dynamics(&k, q, qd, r, rd, dM, dC, dG);
    wheeled_biped_inverse_dynamics(&k, q, qd, qdd, r, rd, a, tau);
    print("k", k.k, wheeled_biped_NK);
    print("M", M, NQQ);
    print("C", C, wheeled_biped_NQ);
    print("G", G, NQA);
    print("dyn_M", dM, NQQ);
    print("dyn_C", dC, wheeled_biped_NQ);
    print("dyn_G", dG, NQA);
    print("tau", tau, wheeled_biped_NQ);
}

static void run_f32(const double in64[NIN]) {
    float in[NIN];
    const float *q = in + NP, *qd = q + wheeled_biped_NQ, *qdd = qd + wheeled_biped_NQ;
    const float *r = qdd + wheeled_biped_NQ, *rd = r + wheeled_biped_NR;
    const float *a = rd + wheeled_biped_NR;
    wheeled_biped_params_f32_t p;
    wheeled_biped_coeffs_f32_t k;
    float M[NQQ], C[wheeled_biped_NQ], G[NQA], tau[wheeled_biped_NQ];
    float dM[NQQ], dC[wheeled_biped_NQ], dG[NQA];
    int i;
    for (i = 0; i < NIN; i++) in[i] = (float)in64[i];
    p.m1 = in[0];
    p.m2 = in[1];
    p.m3 = in[2];
    p.I1 = in[3];
    p.I2 = in[4];
    p.I3 = in[5];
    p.l1 = in[6];
    p.l2 = in[7];
    p.l3 = in[8];
    p.x1c = in[9];
    p.x2c = in[10];
    wheeled_biped_coeffs_f32(&p, &k);
    wheeled_biped_mass_matrix_f32(&k, q, r, M);
    wheeled_biped_coriolis_f32(&k, q, qd, r, rd, C);
    wheeled_biped_gravity_f32(&k, q, r, G);
    wheeled_biped_dynamics_f32(&k, q, qd, r, rd, dM, dC, dG);
    wheeled_biped_inverse_dynamics_f32(&k, q, qd, qdd, r, rd, a, tau);
    print_f32("k_f32", k.k, wheeled_biped_NK);
    print_f32("M_f32", M, NQQ);
    print_f32("C_f32", C, wheeled_biped_NQ);
    print_f32("G_f32", G, NQA);
    print_f32("dyn_M_f32", dM, NQQ);
    print_f32("dyn_C_f32", dC, wheeled_biped_NQ);
    print_f32("dyn_G_f32", dG, NQA);
    print_f32("tau_f32", tau, wheeled_biped_NQ);
}

int main(void) {
    const wheeled_biped_params_t p = wheeled_biped_default_params();
    const wheeled_biped_params_f32_t p32 = wheeled_biped_default_params_f32();
    double in[NIN];
    long n, s;
    int i;
    print_params("default", &p);
    print_params_f32("default_f32", &p32);
    if (scanf("%ld", &n) != 1 || n < 0) {
        fputs("harness: expected a record count on stdin\n", stderr);
        return 2;
    }
    for (s = 0; s < n; s++) {
        for (i = 0; i < NIN; i++) {
            if (scanf("%lf", &in[i]) != 1) {
                fprintf(stderr, "harness: record %ld: number %d is missing or malformed\n", s, i);
                return 2;
            }
        }
        run_f64(in);
        run_f32(in);
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fputs("harness: writing stdout failed\n", stderr);
        return 2;
    }
    return 0;
}
