/* The C API against the Python package, bit for bit (tests/test_c_api.py compiles this
 * against the static and the shared library, runs it and compares).
 *
 *   check PARAMS.toml IN.bin OUT.bin
 *
 * IN.bin (float64): n, nb, then the n good samples' q, qd, qdd, tau, x, xd, xdd (3n each),
 * then the nb mixed samples' seven arrays (3nb each, some of them bad). OUT.bin: every scalar
 * call on each good sample, every batched call on the good samples, every batched call on
 * the mixed ones with codes (outputs, then the codes as float64), in the order of
 * tests/test_c_api.py (CALLS). Stdout: the SIMD level, a line per batched call on the mixed
 * samples without codes, and a line per documented refusal. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "asymbot.h"
#include "check_io.h"

static double *buf; /* scratch outputs: 3 outputs of 27 values a sample at most */

#define IN(s, k, i) ((s)->a[k] + 3 * (i))

/* one scalar call on every sample of s: `call` writes to o0, o1, o2 (widths w0, w1, w2) */
#define SCALAR(name, s, w0, w1, w2, call)                                      \
    for (size_t i = 0; i < (s)->n; i++) {                                      \
        double *o0 = buf, *o1 = buf + 27, *o2 = buf + 54;                      \
        ok(call, name, i);                                                     \
        put(o0, w0), put(o1, w1), put(o2, w2);                                 \
        (void)o1, (void)o2;                                                    \
    }

static void scalars(const AsymbotMechanism *m, const AsymbotComputedTorque *const ctrl[2], const Set *s) {
    SCALAR("fk", s, 3, 0, 0, asymbot_forward_kinematics(m, IN(s, Q, i), o0));
    SCALAR("fk motion", s, 9, 0, 0,
           asymbot_forward_kinematics_motion(m, IN(s, Q, i), IN(s, QD, i), IN(s, QDD, i), o0, o0 + 3, o0 + 6));
    SCALAR("ik", s, 3, 0, 0, asymbot_inverse_kinematics(m, IN(s, X, i), o0));
    SCALAR("jacobians", s, 9, 9, 0, asymbot_jacobians(m, IN(s, Q, i), o0, o1));
    SCALAR("margins", s, 4, 0, 0, asymbot_margins(m, IN(s, Q, i), o0));
    SCALAR("constraint residuals", s, 3, 0, 0, asymbot_constraint_residuals(m, IN(s, Q, i), IN(s, X, i), o0));
    SCALAR("task jacobian", s, 9, 0, 0, asymbot_task_jacobian(m, IN(s, Q, i), o0));
    SCALAR("joint rates", s, 3, 0, 0, asymbot_joint_rates(m, IN(s, Q, i), IN(s, XD, i), o0));
    SCALAR("joint accelerations", s, 3, 0, 0,
           asymbot_joint_accelerations(m, IN(s, Q, i), IN(s, QD, i), IN(s, XDD, i), o0));
    for (int model = ASYMBOT_LUMPED; model <= ASYMBOT_DISTRIBUTED; model++) {
        SCALAR("id", s, 3, 0, 0, asymbot_inverse_dynamics(m, model, IN(s, Q, i), IN(s, QD, i), IN(s, QDD, i), o0));
        SCALAR("fd", s, 3, 0, 0, asymbot_forward_dynamics(m, model, IN(s, Q, i), IN(s, QD, i), IN(s, TAU, i), o0));
        SCALAR("M", s, 9, 0, 0, asymbot_mass_matrix(m, model, IN(s, Q, i), o0));
        SCALAR("h", s, 3, 0, 0, asymbot_bias_forces(m, model, IN(s, Q, i), IN(s, QD, i), o0));
        SCALAR("G", s, 3, 0, 0, asymbot_gravity_forces(m, model, IN(s, Q, i), o0));
        SCALAR("terms", s, 9, 3, 0, asymbot_dynamics_terms(m, model, IN(s, Q, i), IN(s, QD, i), o0, o1));
        SCALAR("id derivatives", s, 9, 9, 9,
               asymbot_inverse_dynamics_derivatives(m, model, IN(s, Q, i), IN(s, QD, i), IN(s, QDD, i), o0, o1, o2));
        SCALAR("fd derivatives", s, 9, 9, 9,
               asymbot_forward_dynamics_derivatives(m, model, IN(s, Q, i), IN(s, QD, i), IN(s, TAU, i), o0, o1, o2));
        /* measured: sample i; desired: sample i + 1 */
        SCALAR("computed torque", s, 3, 0, 0,
               asymbot_computed_torque_step(ctrl[model], IN(s, Q, i), IN(s, QD, i), IN(s, Q, (i + 1) % s->n),
                                            IN(s, QD, (i + 1) % s->n), IN(s, QDD, (i + 1) % s->n), o0));
    }
}

/* every batched call on s: `call` writes to o0, o1, o2 (widths w0, w1, w2) */
#define BATCH(name, w0, w1, w2, call)                                            \
    do {                                                                         \
        size_t n = s->n;                                                         \
        double *o0 = buf, *o1 = buf + 27 * n, *o2 = buf + 54 * n;                \
        const double *o[3] = {o0, o1, o2};                                       \
        const size_t w[3] = {w0, w1, w2};                                        \
        batch_done(name, (call), n, o, w, codes);                                \
    } while (0)

#define A(k) (s->a[k])

static void batches(const AsymbotMechanism *m, const Set *s, uint8_t *codes) {
    BATCH("fk", 3, 0, 0, asymbot_forward_kinematics_batch(m, n, A(Q), o0, codes));
    BATCH("fk motion", 3, 3, 3,
          asymbot_forward_kinematics_motion_batch(m, n, A(Q), A(QD), A(QDD), o0, o1, o2, codes));
    BATCH("ik", 3, 0, 0, asymbot_inverse_kinematics_batch(m, n, A(X), o0, codes));
    BATCH("jacobians", 9, 9, 0, asymbot_jacobians_batch(m, n, A(Q), o0, o1, codes));
    BATCH("margins", 4, 0, 0, asymbot_margins_batch(m, n, A(Q), o0, codes));
    BATCH("constraint residuals", 3, 0, 0, asymbot_constraint_residuals_batch(m, n, A(Q), A(X), o0, codes));
    BATCH("task jacobian", 9, 0, 0, asymbot_task_jacobian_batch(m, n, A(Q), o0, codes));
    BATCH("joint rates", 3, 0, 0, asymbot_joint_rates_batch(m, n, A(Q), A(XD), o0, codes));
    BATCH("joint accelerations", 3, 0, 0, asymbot_joint_accelerations_batch(m, n, A(Q), A(QD), A(XDD), o0, codes));
    for (int model = ASYMBOT_LUMPED; model <= ASYMBOT_DISTRIBUTED; model++) {
        BATCH("id", 3, 0, 0, asymbot_inverse_dynamics_batch(m, model, n, A(Q), A(QD), A(QDD), o0, codes));
        BATCH("fd", 3, 0, 0, asymbot_forward_dynamics_batch(m, model, n, A(Q), A(QD), A(TAU), o0, codes));
        BATCH("M", 9, 0, 0, asymbot_mass_matrix_batch(m, model, n, A(Q), o0, codes));
        BATCH("h", 3, 0, 0, asymbot_bias_forces_batch(m, model, n, A(Q), A(QD), o0, codes));
        BATCH("G", 3, 0, 0, asymbot_gravity_forces_batch(m, model, n, A(Q), o0, codes));
        BATCH("terms", 9, 3, 0, asymbot_dynamics_terms_batch(m, model, n, A(Q), A(QD), o0, o1, codes));
        BATCH("id derivatives", 9, 9, 9,
              asymbot_inverse_dynamics_derivatives_batch(m, model, n, A(Q), A(QD), A(QDD), o0, o1, o2, codes));
        BATCH("fd derivatives", 9, 9, 9,
              asymbot_forward_dynamics_derivatives_batch(m, model, n, A(Q), A(QD), A(TAU), o0, o1, o2, codes));
    }
}

static void refusals(const AsymbotMechanism *m, const char *params_path) {
    const double zero[3] = {0, 0, 0};
    const double unreachable[3] = {0.29, 0.0, 0.0}, singular[3] = {0.0, 2e-7, 2e-7};
    const double nan_q[3] = {0.0, NAN, 0.8}, home[3] = {0.0, 0.78539816339744828, 0.78539816339744828};
    double out[3], big[9];
    show("unreachable", asymbot_forward_kinematics(m, unreachable, out));
    show("singular", asymbot_inverse_dynamics(m, ASYMBOT_LUMPED, singular, zero, zero, out));
    show("nan", asymbot_inverse_dynamics(m, ASYMBOT_DISTRIBUTED, nan_q, zero, zero, out));
    show("null_input", asymbot_inverse_dynamics(m, ASYMBOT_LUMPED, NULL, zero, zero, out));
    show("null_output", asymbot_mass_matrix(m, ASYMBOT_LUMPED, home, NULL));
    show("null_mechanism", asymbot_forward_kinematics(NULL, home, out));
    show("unknown_model", asymbot_mass_matrix(m, 7, home, big));
    /* an output overlapping an input */
    double rows[6] = {0.0, 0.8, 0.8, 0.0, 0.7, 0.9};
    show("overlap", asymbot_forward_kinematics_batch(m, 2, rows, rows + 3, NULL));
    show("null_batch", asymbot_inverse_dynamics_batch(m, ASYMBOT_LUMPED, 1, home, zero, NULL, out, NULL));
    /* parameters */
    AsymbotParams *p = asymbot_params_paper();
    show("unknown_parameter", asymbot_params_set(p, "m9", 1.0));
    show("invalid_parameter", asymbot_params_set(p, "a2", -0.3));
    printf("get\t%.17g\t%d\n", asymbot_params_get(p, "a2"), isnan(asymbot_params_get(p, "m9")));
    asymbot_params_free(p);
    int status = -1;
    AsymbotParams *none = asymbot_params_from_toml("no/such/file.toml", &status);
    show("missing_file", none == NULL ? status : -1);
    /* the file read again: the same parameters */
    AsymbotParams *again = asymbot_params_from_toml(params_path, &status);
    show("file", status);
    asymbot_params_free(again);
    int gains_status = -1;
    AsymbotComputedTorque *c = asymbot_computed_torque_new(m, ASYMBOT_LUMPED, zero, NULL, &gains_status);
    show("null_gain", c == NULL ? gains_status : -1);
}

int main(int argc, char **argv) {
    Set good, mixed;
    double *in = read_inputs(argc, argv, &good, &mixed);
    int status;
    AsymbotParams *p = asymbot_params_from_toml(argv[1], &status);
    ok(p == NULL ? status : 0, "params", 0);
    AsymbotMechanism *m = asymbot_mechanism_new(p, &status);
    ok(m == NULL ? status : 0, "mechanism", 0);
    asymbot_params_free(p);
    printf("simd\t%s\n", asymbot_mechanism_simd_level(m));
    const double kp[3] = {400.0, 900.0, 1600.0}, kd[3] = {40.0, 60.0, 80.0};
    AsymbotComputedTorque *ctrl[2];
    for (int model = ASYMBOT_LUMPED; model <= ASYMBOT_DISTRIBUTED; model++) {
        ctrl[model] = asymbot_computed_torque_new(m, model, kp, kd, &status);
        ok(ctrl[model] == NULL ? status : 0, "controller", 0);
    }
    size_t most = good.n > mixed.n ? good.n : mixed.n;
    buf = malloc(81 * most * sizeof(double));
    uint8_t *codes = malloc(most);
    if (!buf || !codes) return 2;
    scalars(m, (const AsymbotComputedTorque *const *)ctrl, &good);
    batches(m, &good, NULL);
    batches(m, &mixed, codes);
    batches(m, &mixed, NULL);
    refusals(m, argv[1]);
    fclose(out);
    for (int model = ASYMBOT_LUMPED; model <= ASYMBOT_DISTRIBUTED; model++) asymbot_computed_torque_free(ctrl[model]);
    asymbot_mechanism_free(m);
    free(buf), free(codes), free(in);
    return 0;
}
