/* A program using an installed libasymbot_c: the inverse dynamics of rust/no_std_check/main.c
 * (the same state, printed the same way: status, then tau as hexadecimal floats), so that
 * .ci/run can compare the two builds of the core bit for bit. */
#include <asymbot.h>
#include <stdio.h>

int main(void) {
    AsymbotParams *p = asymbot_params_paper();
    AsymbotMechanism *m = asymbot_mechanism_new(p, NULL);
    asymbot_params_free(p);
    const double q[3] = {0.05, 0.7, 0.9}, qd[3] = {0.2, -0.5, 0.7}, qdd[3] = {-1.0, 3.0, 2.0};
    double tau[3] = {0, 0, 0};
    int status = asymbot_inverse_dynamics(m, ASYMBOT_DISTRIBUTED, q, qd, qdd, tau);
    printf("%d %a %a %a\n", status, tau[0], tau[1], tau[2]);
    asymbot_mechanism_free(m);
    return status;
}
