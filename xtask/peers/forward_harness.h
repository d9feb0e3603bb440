/*
 * Shared by forward_harness.c and lagrangen_inline.c (`cargo xtask bench-peers`): the
 * harness's state and the functions of lagrangen_inline.c. Include it after a
 * wheeled_biped.h: the libm one (generated/include) in forward_harness.c, the one
 * generated with `--trig inline` (target/bench-peers/inline) in lagrangen_inline.c. Both
 * headers define wheeled_biped_params_t and wheeled_biped_coeffs_t alike (untagged structs
 * with the same members, so compatible types across the two translation units).
 */
#ifndef FORWARD_HARNESS_H
#define FORWARD_HARNESS_H

typedef struct {
    double q[3], qd[3], qdd[3], u[3], r[1], rd[1], a[3];
} state_t;

/* lagrangen_inline.c: the inline-trigonometry header's functions, one external call each. */
void lg_inline_coeffs(const wheeled_biped_params_t *p, wheeled_biped_coeffs_t *k);
void lg_inline_inverse_dynamics(const wheeled_biped_coeffs_t *k, const state_t *s, double tau[3]);
void lg_inline_forward_dynamics(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3]);
void lg_inline_linearize(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3], double A[36],
                         double Bx[18]);
/* sin + cos of r[0] + q[0], q[1] and q[2], with the header's inline wheeled_biped_sincos. */
void lg_inline_trig(const state_t *s, double out[3]);

#endif
