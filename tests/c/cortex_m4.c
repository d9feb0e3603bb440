/*
 * Non-inline wrappers around every float (_f32) function of wheeled_biped.h (of the biped fixture),
 * as firmware for a Cortex-M4F would define them. tests/c_header.rs compiles it with
 * arm-none-eabi-gcc for -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16 and checks that the
 * object calls no double-precision routine (the FPU is single precision only).
 */
#include "wheeled_biped.h"

wheeled_biped_params_f32_t biped_default_params(void);
void biped_coeffs(const wheeled_biped_params_f32_t *p, wheeled_biped_coeffs_f32_t *k);
void biped_mass_matrix(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                       const float r[wheeled_biped_NR],
                       float M[wheeled_biped_NQ * wheeled_biped_NQ]);
void biped_coriolis(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                    const float qd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                    const float rd[wheeled_biped_NR], float C[wheeled_biped_NQ]);
void biped_gravity(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                   const float r[wheeled_biped_NR],
                   float G[wheeled_biped_NQ * wheeled_biped_NA]);
void biped_dynamics(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                    const float qd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                    const float rd[wheeled_biped_NR],
                    float M[wheeled_biped_NQ * wheeled_biped_NQ], float C[wheeled_biped_NQ],
                    float G[wheeled_biped_NQ * wheeled_biped_NA]);
void biped_inverse_dynamics(const wheeled_biped_coeffs_f32_t *k,
                            const float q[wheeled_biped_NQ], const float qd[wheeled_biped_NQ],
                            const float qdd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                            const float rd[wheeled_biped_NR], const float a[wheeled_biped_NA],
                            float tau[wheeled_biped_NQ]);
void biped_actuation(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                     const float r[wheeled_biped_NR], float B[wheeled_biped_NQ * wheeled_biped_NU]);
void biped_forward_dynamics(const wheeled_biped_coeffs_f32_t *k,
                            const float q[wheeled_biped_NQ], const float qd[wheeled_biped_NQ],
                            const float u[wheeled_biped_NU], const float r[wheeled_biped_NR],
                            const float rd[wheeled_biped_NR], const float a[wheeled_biped_NA],
                            float qdd[wheeled_biped_NQ]);
void biped_linearize(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                     const float qd[wheeled_biped_NQ], const float u[wheeled_biped_NU],
                     const float r[wheeled_biped_NR], const float rd[wheeled_biped_NR],
                     const float a[wheeled_biped_NA], float qdd[wheeled_biped_NQ],
                     float A[4 * wheeled_biped_NQ * wheeled_biped_NQ],
                     float Bx[2 * wheeled_biped_NQ * wheeled_biped_NU]);

wheeled_biped_params_f32_t biped_default_params(void) {
    return wheeled_biped_default_params_f32();
}

void biped_coeffs(const wheeled_biped_params_f32_t *p, wheeled_biped_coeffs_f32_t *k) {
    wheeled_biped_coeffs_f32(p, k);
}

void biped_mass_matrix(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                       const float r[wheeled_biped_NR],
                       float M[wheeled_biped_NQ * wheeled_biped_NQ]) {
    wheeled_biped_mass_matrix_f32(k, q, r, M);
}

void biped_coriolis(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                    const float qd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                    const float rd[wheeled_biped_NR], float C[wheeled_biped_NQ]) {
    wheeled_biped_coriolis_f32(k, q, qd, r, rd, C);
}

void biped_gravity(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                   const float r[wheeled_biped_NR],
                   float G[wheeled_biped_NQ * wheeled_biped_NA]) {
    wheeled_biped_gravity_f32(k, q, r, G);
}

void biped_dynamics(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                    const float qd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                    const float rd[wheeled_biped_NR],
                    float M[wheeled_biped_NQ * wheeled_biped_NQ], float C[wheeled_biped_NQ],
                    float G[wheeled_biped_NQ * wheeled_biped_NA]) {
    wheeled_biped_dynamics_f32(k, q, qd, r, rd, M, C, G);
}

void biped_inverse_dynamics(const wheeled_biped_coeffs_f32_t *k,
                            const float q[wheeled_biped_NQ], const float qd[wheeled_biped_NQ],
                            const float qdd[wheeled_biped_NQ], const float r[wheeled_biped_NR],
                            const float rd[wheeled_biped_NR], const float a[wheeled_biped_NA],
                            float tau[wheeled_biped_NQ]) {
    wheeled_biped_inverse_dynamics_f32(k, q, qd, qdd, r, rd, a, tau);
}

void biped_actuation(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                     const float r[wheeled_biped_NR], float B[wheeled_biped_NQ * wheeled_biped_NU]) {
    wheeled_biped_actuation_f32(k, q, r, B);
}

void biped_forward_dynamics(const wheeled_biped_coeffs_f32_t *k,
                            const float q[wheeled_biped_NQ], const float qd[wheeled_biped_NQ],
                            const float u[wheeled_biped_NU], const float r[wheeled_biped_NR],
                            const float rd[wheeled_biped_NR], const float a[wheeled_biped_NA],
                            float qdd[wheeled_biped_NQ]) {
    wheeled_biped_forward_dynamics_f32(k, q, qd, u, r, rd, a, qdd);
}

void biped_linearize(const wheeled_biped_coeffs_f32_t *k, const float q[wheeled_biped_NQ],
                     const float qd[wheeled_biped_NQ], const float u[wheeled_biped_NU],
                     const float r[wheeled_biped_NR], const float rd[wheeled_biped_NR],
                     const float a[wheeled_biped_NA], float qdd[wheeled_biped_NQ],
                     float A[4 * wheeled_biped_NQ * wheeled_biped_NQ],
                     float Bx[2 * wheeled_biped_NQ * wheeled_biped_NU]) {
    wheeled_biped_linearize_f32(k, q, qd, u, r, rd, a, qdd, A, Bx);
}
