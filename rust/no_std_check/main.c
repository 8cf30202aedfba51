/* Links the no_std staticlib and prints its inverse dynamics at one state: the status, then
 * tau as hexadecimal floats (.ci/run compares them with the C library's, tests/c/consumer). */
#include <stdio.h>

int no_std_inverse_dynamics(const double *q, const double *qd, const double *qdd, double *tau);

/* The host's precompiled `core` is built to unwind: its unwind tables name Rust's personality
 * routine, which std would define. With panic = "abort" nothing unwinds and nothing calls it;
 * an embedded target's `core`, built to abort, names none. */
void rust_eh_personality(void);
void rust_eh_personality(void) {}

int main(void) {
    const double q[3] = {0.05, 0.7, 0.9}, qd[3] = {0.2, -0.5, 0.7}, qdd[3] = {-1.0, 3.0, 2.0};
    double tau[3] = {0, 0, 0};
    int status = no_std_inverse_dynamics(q, qd, qdd, tau);
    printf("%d %a %a %a\n", status, tau[0], tau[1], tau[2]);
    return status;
}
