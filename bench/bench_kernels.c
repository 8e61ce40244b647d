/* Force-evaluation throughput: energy + forces of the stretching and
 * bending terms (the whole of Eq. 1) on the default sheet and on a sheet of
 * about one million particles, on 1 and 2 threads.  Figure of merit:
 * particle-evaluations per second = particles x evaluations / wall time,
 * the median of repeated timings. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <omp.h>

#include "model/model.h"

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Median over `reps` timings of `evals` evaluations; returns seconds per evaluation. */
static double time_eval(const struct dc_model *m, const double *x, double *f,
                        int evals, int reps)
{
	double t[15];
	struct dc_energy e;
	for (int r = 0; r < reps; r++) {
		double t0 = now();
		for (int k = 0; k < evals; k++)
			dc_model_eval(m, x, f, &e);
		t[r] = (now() - t0) / evals;
	}
	qsort(t, (size_t)reps, sizeof *t, cmp_double);
	return t[reps / 2];
}

static int bench_sheet(double R_p, double q0, int evals)
{
	struct dc_sheet_params sp = { .R_p = R_p, .q0 = q0, .R_c = 11.0 * R_p / 30.0,
	                              .E = 3600, .h = q0 / 10.0,
	                              .stretch_factor = 1, .bend_factor = 1 };
	struct dc_sheet s;
	char err[DC_ERRLEN];
	if (dc_sheet_build(&s, &sp, err) != DC_OK) {
		fprintf(stderr, "bench_kernels: %s\n", err);
		return 1;
	}
	double *x = malloc(3 * (size_t)s.n * sizeof *x);
	double *f = malloc(3 * (size_t)s.n * sizeof *f);
	if (!x || !f) {
		fprintf(stderr, "bench_kernels: out of memory\n");
		return 1;
	}
	/* a smoothly deformed sheet, so no branch is trivially skipped */
	for (int i = 0; i < s.n; i++) {
		double r = s.r0[i];
		x[3 * i] = s.x0[3 * i] * (1.0 + 1e-3);
		x[3 * i + 1] = s.x0[3 * i + 1];
		x[3 * i + 2] = 0.1 * r * r / R_p + 0.01 * sin(6.0 * s.phi0[i]);
	}
	struct dc_model m = { .sheet = &s, .fixed = s.clamped };
	double rate[2];
	for (int th = 1; th <= 2; th++) {
		m.nthreads = th;
		omp_set_num_threads(th);
		if (dc_model_threads_init(&m, err) != DC_OK) {
			fprintf(stderr, "bench_kernels: %s\n", err);
			return 1;
		}
		time_eval(&m, x, f, evals / 10 + 1, 1); /* warm-up */
		double sec = time_eval(&m, x, f, evals, 7);
		rate[th - 1] = s.n / sec;
		printf("  %9d particles  %6d bonds/1e3  %d thread%s  %8.3f ms/eval  %10.3e particle-evals/s\n",
		       s.n, s.bonds.n / 1000, th, th > 1 ? "s" : " ", 1e3 * sec, rate[th - 1]);
		dc_model_threads_free(&m);
	}
	printf("  %9d particles  speed-up 2 threads / 1 thread = %.2f\n", s.n, rate[1] / rate[0]);
	free(x);
	free(f);
	dc_sheet_free(&s);
	return 0;
}

int main(void)
{
	printf("dcone %s force-kernel benchmark (energy + forces, stretch + bend)\n",
	       dc_version());
	printf("build: %s\n", DCONE_BUILD_FLAGS);
	printf("medians of 7 timings each\n");
	int rc = bench_sheet(30.0, 0.75, 400);     /* default sheet, ~5,800 particles */
	rc |= bench_sheet(394.0, 0.75, 6);         /* ~1e6 particles */
	return rc;
}
