/*
 * Calls every function of wheeled_biped.h (the header of the biped fixture, tests/fixtures/wheeled_biped.toml), double and float, from
 * functions with external linkage, so the bodies of its static inline functions are really
 * compiled (and warned about). tests/c_header.rs compiles it with -c as C99 and as C++17.
 */
#include "wheeled_biped.h"

double call_every_function(const double x[14]);
float call_every_function_f32(const float x[14]);

/* x = (q[3], qd[3], qdd[3], r[1], rd[1], a[3]), qdd doubling as u for the forward
 * dynamics; returns the sum of every output. */
double call_every_function(const double x[14]) {
    const double *q = x, *qd = x + 3, *qdd = x + 6, *r = x + 9, *rd = x + 10, *a = x + 11;
    wheeled_biped_params_t p = wheeled_biped_default_params();
    wheeled_biped_coeffs_t k;
    double M[wheeled_biped_NQ * wheeled_biped_NQ], C[wheeled_biped_NQ];
    double G[wheeled_biped_NQ * wheeled_biped_NA];
    double M2[wheeled_biped_NQ * wheeled_biped_NQ], C2[wheeled_biped_NQ];
    double G2[wheeled_biped_NQ * wheeled_biped_NA], tau[wheeled_biped_NQ];
    double B[wheeled_biped_NQ * wheeled_biped_NU], fd[wheeled_biped_NQ], lin[wheeled_biped_NQ];
    double A[4 * wheeled_biped_NQ * wheeled_biped_NQ], Bx[2 * wheeled_biped_NQ * wheeled_biped_NU];
    double sum = 0.0;
    int i;
    wheeled_biped_coeffs(&p, &k);
    wheeled_biped_mass_matrix(&k, q, r, M);
    wheeled_biped_coriolis(&k, q, qd, r, rd, C);
    wheeled_biped_gravity(&k, q, r, G);
    wheeled_biped_dynamics(&k, q, qd, r, rd, M2, C2, G2);
    wheeled_biped_inverse_dynamics(&k, q, qd, qdd, r, rd, a, tau);
    wheeled_biped_actuation(&k, q, r, B);
    wheeled_biped_forward_dynamics(&k, q, qd, qdd, r, rd, a, fd);
    wheeled_biped_linearize(&k, q, qd, qdd, r, rd, a, lin, A, Bx);
    for (i = 0; i < wheeled_biped_NK; i++) sum += k.k[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NQ; i++) sum += M[i] + M2[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NA; i++) sum += G[i] + G2[i];
    for (i = 0; i < wheeled_biped_NQ; i++) sum += C[i] + C2[i] + tau[i] + fd[i] + lin[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NU; i++) sum += B[i];
    for (i = 0; i < 4 * wheeled_biped_NQ * wheeled_biped_NQ; i++) sum += A[i];
    for (i = 0; i < 2 * wheeled_biped_NQ * wheeled_biped_NU; i++) sum += Bx[i];
    return sum;
}

float call_every_function_f32(const float x[14]) {
    const float *q = x, *qd = x + 3, *qdd = x + 6, *r = x + 9, *rd = x + 10, *a = x + 11;
    wheeled_biped_params_f32_t p = wheeled_biped_default_params_f32();
    wheeled_biped_coeffs_f32_t k;
    float M[wheeled_biped_NQ * wheeled_biped_NQ], C[wheeled_biped_NQ];
    float G[wheeled_biped_NQ * wheeled_biped_NA];
    float M2[wheeled_biped_NQ * wheeled_biped_NQ], C2[wheeled_biped_NQ];
    float G2[wheeled_biped_NQ * wheeled_biped_NA], tau[wheeled_biped_NQ];
    float B[wheeled_biped_NQ * wheeled_biped_NU], fd[wheeled_biped_NQ], lin[wheeled_biped_NQ];
    float A[4 * wheeled_biped_NQ * wheeled_biped_NQ], Bx[2 * wheeled_biped_NQ * wheeled_biped_NU];
    float sum = 0.0f;
    int i;
    wheeled_biped_coeffs_f32(&p, &k);
    wheeled_biped_mass_matrix_f32(&k, q, r, M);
    wheeled_biped_coriolis_f32(&k, q, qd, r, rd, C);
    wheeled_biped_gravity_f32(&k, q, r, G);
    wheeled_biped_dynamics_f32(&k, q, qd, r, rd, M2, C2, G2);
    wheeled_biped_inverse_dynamics_f32(&k, q, qd, qdd, r, rd, a, tau);
    wheeled_biped_actuation_f32(&k, q, r, B);
    wheeled_biped_forward_dynamics_f32(&k, q, qd, qdd, r, rd, a, fd);
    wheeled_biped_linearize_f32(&k, q, qd, qdd, r, rd, a, lin, A, Bx);
    for (i = 0; i < wheeled_biped_NK; i++) sum += k.k[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NQ; i++) sum += M[i] + M2[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NA; i++) sum += G[i] + G2[i];
    for (i = 0; i < wheeled_biped_NQ; i++) sum += C[i] + C2[i] + tau[i] + fd[i] + lin[i];
    for (i = 0; i < wheeled_biped_NQ * wheeled_biped_NU; i++) sum += B[i];
    for (i = 0; i < 4 * wheeled_biped_NQ * wheeled_biped_NQ; i++) sum += A[i];
    for (i = 0; i < 2 * wheeled_biped_NQ * wheeled_biped_NU; i++) sum += Bx[i];
    return sum;
}
