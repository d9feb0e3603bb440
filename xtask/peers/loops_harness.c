/*
 * Values harness of `cargo xtask bench-peers loops`: a loop model's generated C header
 * evaluated at the states that xtask/peers/sympy_loops.py wrote, for comparison with its
 * sympy reference (bench/loops/ compares the two files).
 *
 * Build (bench/loops/steps.rs does this), once per header:
 *   gcc -O2 -std=c11 -Wall -Wextra -I DIR -include MODEL.h -DMODEL=MODEL \
 *       xtask/peers/loops_harness.c -lm -o loops_harness_MODEL
 * where MODEL is the model's name (five_bar_leg, five_bar_leg_other, …), the prefix of
 * every name in its header.
 *
 * Usage: loops_harness_MODEL STATES OUT
 * STATES: one state per line, q[NQ] qd[NQ] qdd[NQ] u[NU] a[NA]. For each, at the model's
 * default parameters (MODEL_default_params, MODEL_coeffs), writes to OUT one line per
 * function, `value STATE FUNCTION V...` (%.17g, the header's row-major layouts):
 *   closure qdep[NDEP]; mass_matrix M; coriolis C; gravity G; actuation B;
 *   inverse_dynamics tau at qdd; forward_dynamics qdd at u; energy T V;
 *   points pos[2 NP]; leg (L, phi)[2 NL]; leg_jacobian J[2 NL x NQ].
 * Prints `states N`.
 */
#include <stdio.h>
#include <stdlib.h>

#ifndef MODEL
#error "compile with -DMODEL=<model name> -include <model name>.h"
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define F(name) CAT(MODEL, CAT(_, name))

#define NQ F(NQ)
#define NU F(NU)
#define NA F(NA)
#define NDEP F(NDEP)
#define NP F(NP)
#define NL F(NL)
#define MAXV 64

static void put(FILE *out, int state, const char *name, int n, const double *v) {
    fprintf(out, "value %d %s", state, name);
    for (int i = 0; i < n; i++) fprintf(out, " %.17g", v[i]);
    fprintf(out, "\n");
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s STATES OUT\n", argv[0]);
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    FILE *out = fopen(argv[2], "w");
    if (!in || !out) {
        perror(!in ? argv[1] : argv[2]);
        return 2;
    }
    F(params_t) p = F(default_params)();
    F(coeffs_t) k;
    F(coeffs)(&p, &k);
    int n = 0;
    for (;;) {
        double q[NQ], qd[NQ], qdd[NQ], u[NU], a[NA];
        int got = 0;
        for (int i = 0; i < NQ; i++) got += fscanf(in, "%lf", &q[i]);
        if (got == 0 || feof(in)) break;
        for (int i = 0; i < NQ; i++) got += fscanf(in, "%lf", &qd[i]);
        for (int i = 0; i < NQ; i++) got += fscanf(in, "%lf", &qdd[i]);
        for (int i = 0; i < NU; i++) got += fscanf(in, "%lf", &u[i]);
        for (int i = 0; i < NA; i++) got += fscanf(in, "%lf", &a[i]);
        if (got != 3 * NQ + NU + NA) {
            fprintf(stderr, "loops_harness: %s: state %d has %d numbers, not %d\n", argv[1], n, got,
                    3 * NQ + NU + NA);
            return 1;
        }
        double v[MAXV], T, V;
        F(closure)(&k, q, NULL, v);
        put(out, n, "closure", NDEP, v);
        F(mass_matrix)(&k, q, NULL, v);
        put(out, n, "mass_matrix", NQ * NQ, v);
        F(coriolis)(&k, q, qd, NULL, NULL, v);
        put(out, n, "coriolis", NQ, v);
        F(gravity)(&k, q, NULL, v);
        put(out, n, "gravity", NQ * NA, v);
        F(actuation)(&k, q, NULL, v);
        put(out, n, "actuation", NQ * NU, v);
        F(inverse_dynamics)(&k, q, qd, qdd, NULL, NULL, a, v);
        put(out, n, "inverse_dynamics", NQ, v);
        F(forward_dynamics)(&k, q, qd, u, NULL, NULL, a, v);
        put(out, n, "forward_dynamics", NQ, v);
        F(energy)(&k, q, qd, NULL, NULL, a, &T, &V);
        v[0] = T, v[1] = V;
        put(out, n, "energy", 2, v);
        F(points)(&k, q, NULL, v);
        put(out, n, "points", 2 * NP, v);
        F(leg)(&k, q, NULL, v);
        put(out, n, "leg", 2 * NL, v);
        F(leg_jacobian)(&k, q, NULL, v);
        put(out, n, "leg_jacobian", 2 * NL * NQ, v);
        n++;
    }
    if (fclose(out) != 0) {
        perror(argv[2]);
        return 2;
    }
    fclose(in);
    printf("states %d\n", n);
    return 0;
}
