/* The input and output of tests/c/check.c and check.cpp (C and C++ alike). */

#ifndef ASYMBOT_CHECK_IO_H
#define ASYMBOT_CHECK_IO_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "asymbot.h"

/* the inputs of a sample, in the order of IN.bin */
enum { Q, QD, QDD, TAU, X, XD, XDD, SEVEN };

/* the seven input arrays of a set of samples */
typedef struct {
    size_t n;
    const double *a[SEVEN];
} Set;

static FILE *out;

static void put(const double *v, size_t k) {
    if (fwrite(v, sizeof(double), k, out) != k) {
        perror("write");
        exit(2);
    }
}

static void ok(int status, const char *what, size_t i) {
    if (status != 0) {
        fprintf(stderr, "%s, sample %zu: %s: %s\n", what, i, asymbot_status_name(status), asymbot_last_error_message());
        exit(1);
    }
}

/* a batched call's end on the n samples of its set: on a refusal without codes its status and
 * message printed as "raise NAME STATUS MESSAGE" (tab-separated); else its three outputs (w0,
 * w1, w2 values a row) written, then the codes (as float64) unless codes is NULL */
static void batch_done(const char *name, int status, size_t n, const double *const o[3], const size_t w[3],
                       const uint8_t *codes) {
    if (status != 0 && codes == NULL) {
        printf("raise\t%s\t%d\t%s\n", name, status, asymbot_last_error_message());
        return;
    }
    ok(status, name, 0);
    for (int k = 0; k < 3; k++) put(o[k], w[k] * n);
    for (size_t i = 0; codes != NULL && i < n; i++) {
        double c = codes[i];
        put(&c, 1);
    }
}

/* "status CASE STATUS MESSAGE" (tab-separated) */
static void show(const char *what, int status) {
    printf("status\t%s\t%d\t%s\n", what, status, status ? asymbot_last_error_message() : "");
}

/* Reads IN.bin into the good and the mixed samples and opens OUT.bin (argv[2], argv[3]). */
static double *read_inputs(int argc, char **argv, Set *good, Set *mixed) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s PARAMS.toml IN.bin OUT.bin\n", argv[0]);
        exit(2);
    }
    FILE *f = fopen(argv[2], "rb");
    if (!f) {
        perror(argv[2]);
        exit(2);
    }
    fseek(f, 0, SEEK_END);
    size_t count = (size_t)ftell(f) / sizeof(double);
    rewind(f);
    double *in = (double *)malloc(count * sizeof(double));
    if (!in || fread(in, sizeof(double), count, f) != count) {
        perror(argv[2]);
        exit(2);
    }
    fclose(f);
    good->n = (size_t)in[0], mixed->n = (size_t)in[1];
    const double *at = in + 2;
    for (int k = 0; k < SEVEN; k++, at += 3 * good->n) good->a[k] = at;
    for (int k = 0; k < SEVEN; k++, at += 3 * mixed->n) mixed->a[k] = at;
    if ((size_t)(at - in) != count) {
        fprintf(stderr, "%s: %zu values, expected %zu\n", argv[2], count, (size_t)(at - in));
        exit(2);
    }
    out = fopen(argv[3], "wb");
    if (!out) {
        perror(argv[3]);
        exit(2);
    }
    return in;
}

#endif
