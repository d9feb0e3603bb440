/*
 * lagrangen's wheeled biped with its own branch-free sine and cosine, for
 * forward_harness.c (`cargo xtask bench-peers`): the header that
 *   lagrangen generate model/wheeled_biped.toml --trig inline \
 *     --c target/bench-peers/inline/wheeled_biped.h
 * writes has the same file name, types and function names as the libm header in
 * generated/include, so it lives in this translation unit of its own; it is found as
 * "inline/wheeled_biped.h" under `-I target/bench-peers`. The functions below are external,
 * so each evaluation is one out-of-line call, as the harness's noipa wrappers of the libm
 * header are.
 */
#include "inline/wheeled_biped.h"

#include "forward_harness.h"

void lg_inline_coeffs(const wheeled_biped_params_t *p, wheeled_biped_coeffs_t *k) {
    wheeled_biped_coeffs(p, k);
}

void lg_inline_inverse_dynamics(const wheeled_biped_coeffs_t *k, const state_t *s, double tau[3]) {
    wheeled_biped_inverse_dynamics(k, s->q, s->qd, s->qdd, s->r, s->rd, s->a, tau);
}

void lg_inline_forward_dynamics(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3]) {
    wheeled_biped_forward_dynamics(k, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd);
}

void lg_inline_linearize(const wheeled_biped_coeffs_t *k, const state_t *s, double qdd[3], double A[36],
                         double Bx[18]) {
    wheeled_biped_linearize(k, s->q, s->qd, s->u, s->r, s->rd, s->a, qdd, A, Bx);
}

void lg_inline_trig(const state_t *s, double out[3]) {
    double sn, cs;
    wheeled_biped_sincos(s->r[0] + s->q[0], &sn, &cs);
    out[0] = sn + cs;
    wheeled_biped_sincos(s->q[1], &sn, &cs);
    out[1] = sn + cs;
    wheeled_biped_sincos(s->q[2], &sn, &cs);
    out[2] = sn + cs;
}
