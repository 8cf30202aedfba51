/* A 10 kHz computed-torque loop through the C API, against a simulated plant: the paper's
 * simulation 2 (eq. 16-18, k = 10, 25, 35 rad/s, 1 s) tracked by a controller on the lumped
 * and on the distributed model (critically damped, 20 Hz), the plant the distributed model
 * integrated by RK4 on asymbot_forward_dynamics (zero-order hold). Prints each call's p50, p99
 * and maximum time in ns and the tracking error.
 *
 *   cc -O2 -Iinclude examples/c/control_loop.c target/release/libasymbot_c.a \
 *      -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o control_loop && ./control_loop
 *
 * Built with -DASYMBOT_COUNT_ALLOCATIONS and -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,
 * --wrap=free,--wrap=posix_memalign,--wrap=aligned_alloc,--wrap=memalign against the static
 * library, it also counts the heap allocations made inside the loops (and inside one batch of
 * 8192 samples) and exits with status 1 if there is any. */

#define _POSIX_C_SOURCE 199309L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "asymbot.h"

#ifdef ASYMBOT_COUNT_ALLOCATIONS
/* every allocation of the process while `counting` is set goes through these wrappers */
/* volatile: the compiler knows that malloc itself reads no variable of this file */
static volatile int counting;
static volatile size_t allocations;
void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
int __real_posix_memalign(void **p, size_t align, size_t n);
void *__real_aligned_alloc(size_t align, size_t n);
void *__real_memalign(size_t align, size_t n);
void *__wrap_malloc(size_t n) { return allocations += counting, __real_malloc(n); }
void *__wrap_calloc(size_t k, size_t n) { return allocations += counting, __real_calloc(k, n); }
void *__wrap_realloc(void *p, size_t n) { return allocations += counting, __real_realloc(p, n); }
void __wrap_free(void *p) { allocations += counting && p != NULL, __real_free(p); }
int __wrap_posix_memalign(void **p, size_t a, size_t n) { return allocations += counting, __real_posix_memalign(p, a, n); }
void *__wrap_aligned_alloc(size_t a, size_t n) { return allocations += counting, __real_aligned_alloc(a, n); }
void *__wrap_memalign(size_t a, size_t n) { return allocations += counting, __real_memalign(a, n); }
#define COUNT(on) (counting = (on))
#else
#define COUNT(on) ((void)0)
#endif

enum { RATE = 10000, STEPS = RATE /* 1 s */ };
static const double PI = 3.14159265358979323846;

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

/* the reference of simulation 2 at time t: q, qd, qdd */
static void reference(double t, double q[3], double qd[3], double qdd[3]) {
    const double K[3] = {0.1, PI / 12, PI / 12}, k[3] = {10.0, 25.0, 35.0}, offset[3] = {0.0, PI / 4, PI / 4};
    for (int j = 0; j < 3; j++) {
        q[j] = offset[j] + K[j] * sin(k[j] * t);
        qd[j] = K[j] * k[j] * cos(k[j] * t);
        qdd[j] = -K[j] * k[j] * k[j] * sin(k[j] * t);
    }
}

/* a call's times (ns) */
typedef struct {
    const char *name;
    double *ns;
    size_t n;
} Times;

static void timed(Times *t, double start) { t->ns[t->n++] = now_ns() - start; }

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void report(Times *t, const char *model) {
    qsort(t->ns, t->n, sizeof(double), by_value);
    printf("| %s | %s | %zu | %.0f | %.0f | %.0f |\n", t->name, model, t->n, t->ns[t->n / 2], t->ns[t->n * 99 / 100],
           t->ns[t->n - 1]);
}

static void check(int status, const char *what) {
    if (status != 0) {
        fprintf(stderr, "%s: %s\n", what, asymbot_last_error_message());
        exit(2);
    }
}

/* one RK4 step of the plant (q, qd) under tau, dt: four forward-dynamics calls, timed */
static void rk4(const AsymbotMechanism *plant, double q[3], double qd[3], const double tau[3], double dt, Times *fd) {
    double k_q[4][3], k_qd[4][3], qs[3], qds[3];
    const double c[4] = {0.0, 0.5, 0.5, 1.0}, w[4] = {1.0, 2.0, 2.0, 1.0};
    for (int s = 0; s < 4; s++) {
        for (int j = 0; j < 3; j++) {
            qs[j] = q[j] + (s ? c[s] * dt * k_q[s - 1][j] : 0.0);
            qds[j] = qd[j] + (s ? c[s] * dt * k_qd[s - 1][j] : 0.0);
            k_q[s][j] = qds[j];
        }
        double start = now_ns();
        int status = asymbot_forward_dynamics(plant, ASYMBOT_DISTRIBUTED, qs, qds, tau, k_qd[s]);
        timed(fd, start);
        check(status, "plant");
    }
    for (int j = 0; j < 3; j++) {
        for (int s = 0; s < 4; s++) {
            q[j] += dt / 6.0 * w[s] * k_q[s][j];
            qd[j] += dt / 6.0 * w[s] * k_qd[s][j];
        }
    }
}

int main(int argc, char **argv) {
    int status;
    AsymbotParams *p = argc > 1 ? asymbot_params_from_toml(argv[1], &status) : asymbot_params_paper();
    check(p == NULL ? status : 0, "parameters");
    AsymbotMechanism *m = asymbot_mechanism_new(p, &status);
    check(m == NULL ? status : 0, "mechanism");
    asymbot_params_free(p);
    const double dt = 1.0 / RATE, omega = 2.0 * PI * 20.0;
    const double kp[3] = {omega * omega, omega * omega, omega * omega}, kd[3] = {2 * omega, 2 * omega, 2 * omega};
    double *buffer = malloc(5 * STEPS * sizeof(double));
    if (buffer == NULL) return 2;
    printf("computed-torque loop at %d Hz over simulation 2 (1 s) through the C API (SIMD level %s); plant: the "
           "distributed model, RK4\n\n",
           RATE, asymbot_mechanism_simd_level(m));
    printf("| call | controller model | calls | p50 [ns] | p99 [ns] | max [ns] |\n|---|---|---|---|---|---|\n");
    double worst[2][3] = {{0}};
    for (int model = ASYMBOT_LUMPED; model <= ASYMBOT_DISTRIBUTED; model++) {
        AsymbotComputedTorque *ctrl = asymbot_computed_torque_new(m, model, kp, kd, &status);
        check(ctrl == NULL ? status : 0, "controller");
        Times step = {"asymbot_computed_torque_step", buffer, 0};
        Times fd = {"asymbot_forward_dynamics (plant)", buffer + STEPS, 0};
        double q[3], qd[3], qdd[3], q_des[3], qd_des[3], tau[3];
        reference(0.0, q, qd, qdd);
        COUNT(1);
        for (int i = 0; i < STEPS; i++) {
            reference(i * dt, q_des, qd_des, qdd);
            for (int j = 0; j < 3; j++) worst[model][j] = fmax(worst[model][j], fabs(q[j] - q_des[j]));
            double start = now_ns();
            status = asymbot_computed_torque_step(ctrl, q, qd, q_des, qd_des, qdd, tau);
            timed(&step, start);
            check(status, "controller step");
            rk4(m, q, qd, tau, dt, &fd);
        }
        COUNT(0);
        const char *name = model == ASYMBOT_LUMPED ? "lumped" : "distributed";
        report(&step, name);
        report(&fd, name);
        asymbot_computed_torque_free(ctrl);
    }
    printf("\nmax |q - q_des| (m, rad, rad): lumped controller %.3e %.3e %.3e; distributed %.3e %.3e %.3e\n",
           worst[0][0], worst[0][1], worst[0][2], worst[1][0], worst[1][1], worst[1][2]);
#ifdef ASYMBOT_COUNT_ALLOCATIONS
    size_t in_loops = allocations;
    /* a batch above the library's parallel threshold, on the calling thread: nothing either */
    enum { N = 8192 };
    double *qs = malloc(3 * N * sizeof(double)), *xs = malloc(3 * N * sizeof(double));
    if (qs == NULL || xs == NULL) return 2;
    for (int i = 0; i < N; i++) reference(i * 1e-4, qs + 3 * i, xs + 3 * i, xs + 3 * i);
    COUNT(1);
    check(asymbot_forward_kinematics_batch(m, N, qs, xs, NULL), "batch");
    COUNT(0);
    size_t in_batch = allocations - in_loops;
    /* the wrappers do see the library's allocations: a copy of the mechanism is one, and its free */
    COUNT(1);
    asymbot_mechanism_free(asymbot_mechanism_with_threads(m, 0, NULL));
    COUNT(0);
    size_t probe_count = allocations - in_loops - in_batch;
    printf("heap allocations: %zu inside the loops (%d controller steps, %d forward-dynamics calls), %zu inside a "
           "batch of %d samples (making and freeing a mechanism: %zu)\n",
           in_loops, 2 * STEPS, 8 * STEPS, in_batch, N, probe_count);
    free(qs), free(xs);
    if (probe_count != 2 || in_loops != 0 || in_batch != 0) return 1;
#endif
    free(buffer);
    asymbot_mechanism_free(m);
    return 0;
}
