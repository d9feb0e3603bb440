/*
 * The URDF import's harness of `cargo xtask bench-peers`: the header that lagrangen
 * generates from the model imported from model/wheeled_biped.urdf, evaluated at states
 * that pinocchio_urdf.py then gives Pinocchio, loaded from the same URDF.
 *
 * Build (bench/urdf/steps.rs does this): gcc -O2 -std=c11 -Wall -Wextra \
 *   -I target/bench-peers/urdf urdf_harness.c -lm
 * where target/bench-peers/urdf/wheeled_biped.h is the imported model's header (the
 * same function names as generated/include/wheeled_biped.h, so only its folder is on
 * the include path).
 *
 * Usage: urdf_harness STATES RESULTS
 * STATES has one state per line, 14 numbers:
 *   th0 th1 th2 th3  th0_dot th1_dot th2_dot th3_dot  th0_ddot th1_ddot th2_ddot th3_ddot  a1 a2
 * (th0 is the prescribed base angle, th1..th3 the generalized coordinates; a1, a2 the
 * field). RESULTS gets, per state, those 14 numbers followed by the header's values at
 * the model's default parameters (29 numbers, %.17g):
 *   M[9]    mass_matrix(q, r), row-major 3 x 3
 *   tau[3]  inverse_dynamics(q, qd, qdd, r, rd, a) with q = (th1, th2, th3),
 *           r = (th0), rd = (th0_dot), a = (a1, a2, th0_ddot)
 *   Ga[3]   gravity(q, r) times a = (a1, a2, 0): the field's part of tau alone
 * Prints `states N` on stdout.
 */
#include <stdio.h>
#include <stdlib.h>

#include "wheeled_biped.h"

#if wheeled_biped_NQ != 3 || wheeled_biped_NR != 1 || wheeled_biped_NA != 3
#error "urdf_harness.c expects the imported biped: 3 coordinates, 1 prescribed, a = (a1, a2, th0_ddot)"
#endif

#define NIN 14

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: urdf_harness STATES RESULTS\n");
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    if (!in) {
        perror(argv[1]);
        return 2;
    }
    FILE *out = fopen(argv[2], "w");
    if (!out) {
        perror(argv[2]);
        fclose(in);
        return 2;
    }
    wheeled_biped_params_t p = wheeled_biped_default_params();
    wheeled_biped_coeffs_t k;
    wheeled_biped_coeffs(&p, &k);

    fprintf(out, "# th0..th3 th0_dot..th3_dot th0_ddot..th3_ddot a1 a2 | M[9] tau[3] Ga[3]\n");
    int n = 0;
    for (;;) {
        double s[NIN];
        int got = 0;
        while (got < NIN && fscanf(in, "%lf", &s[got]) == 1) got++;
        if (got == 0 && feof(in)) break;
        if (got != NIN) {
            fprintf(stderr, "urdf_harness: %s: state %d has %d numbers, not %d\n", argv[1], n + 1, got, NIN);
            return 1;
        }
        const double q[3] = {s[1], s[2], s[3]}, qd[3] = {s[5], s[6], s[7]}, qdd[3] = {s[9], s[10], s[11]};
        const double r[1] = {s[0]}, rd[1] = {s[4]};
        const double a[3] = {s[12], s[13], s[8]};
        double M[9], tau[3], G[9], Ga[3];
        wheeled_biped_mass_matrix(&k, q, r, M);
        wheeled_biped_inverse_dynamics(&k, q, qd, qdd, r, rd, a, tau);
        wheeled_biped_gravity(&k, q, r, G);
        for (int i = 0; i < 3; i++) Ga[i] = G[3 * i] * a[0] + G[3 * i + 1] * a[1];
        for (int i = 0; i < NIN; i++) fprintf(out, "%.17g ", s[i]);
        for (int i = 0; i < 9; i++) fprintf(out, "%.17g ", M[i]);
        for (int i = 0; i < 3; i++) fprintf(out, "%.17g ", tau[i]);
        for (int i = 0; i < 3; i++) fprintf(out, i < 2 ? "%.17g " : "%.17g\n", Ga[i]);
        n++;
    }
    fclose(in);
    if (fclose(out) != 0) {
        perror(argv[2]);
        return 1;
    }
    printf("states %d\n", n);
    return 0;
}
