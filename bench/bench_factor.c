/* The cost of one factorization of the default sheet's Hessian under
 * CHOLMOD's orderings and supernodal settings.
 *
 *   bench_factor [STEPS [REPEATS [KEY=VALUE ...]]]
 *
 * computes load steps 0..STEPS of the default experiment (default 20:
 * eps 0 -> 0.1, past the first cone, so the Hessian has its contacts and
 * wrinkles), takes the Hessian of the last equilibrium (the one that
 * certified it) and, for each setting, analyses its pattern and factorizes
 * it REPEATS times (default 5): the factor's nonzeros and flops, the median
 * times of a factorization, of a solve, and of a failed factorization (of
 * H - 2 lambda_min I, indefinite along the lowest mode only, as a Hessian
 * past a fold is: CHOLMOD stops at the first non-positive pivot,
 * quick_return_if_not_posdef) with the fraction of the columns it got
 * through.  One line per setting; figures of
 * merit only (docs/performance.md, "Toward the main job 5× faster",
 * "Cheaper factorizations"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cholmod.h>

#include "bench_args.h"
#include "core/parallel.h"
#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/params.h"
#include "linalg/split.h"
#include "solve/minimize.h"

enum { MAX_REPEATS = 50 };

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
	const double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof *v, cmp_double);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct setting {
	const char *name;
	int ordering;       /* CHOLMOD_AMD, CHOLMOD_METIS, CHOLMOD_NESDIS */
	int dcone_relax;    /* 1: dcone's amalgamation (dc_cholmod_settings) */
	int simplicial;     /* 1: a simplicial factor (LDL') */
};

static const struct setting settings[] = {
	{ "METIS, dcone's supernodes (the default)", CHOLMOD_METIS, 1, 0 },
	{ "METIS, CHOLMOD's supernodes", CHOLMOD_METIS, 0, 0 },
	{ "NESDIS, dcone's supernodes", CHOLMOD_NESDIS, 1, 0 },
	{ "AMD, dcone's supernodes", CHOLMOD_AMD, 1, 0 },
	{ "AMD, CHOLMOD's supernodes", CHOLMOD_AMD, 0, 0 },
	{ "METIS, simplicial", CHOLMOD_METIS, 1, 1 },
};

/* The smallest eigenvalue of the factorized matrix: inverse iteration, 30
 * solves from a fixed start. */
static double lowest(cholmod_factor *L, int n, cholmod_common *cm)
{
	cholmod_dense *v = cholmod_ones((size_t)n, 1, CHOLMOD_REAL, cm);
	if (!v)
		return NAN;
	double *x = v->x, rho = NAN;
	for (int i = 0; i < n; i++)
		x[i] = 1.0 + 0.37 * sin(1.3 * i);
	for (int it = 0; it < 30; it++) {
		double nv = 0.0;
		for (int i = 0; i < n; i++)
			nv += x[i] * x[i];
		nv = sqrt(nv);
		for (int i = 0; i < n; i++)
			x[i] /= nv;
		cholmod_dense *y = cholmod_solve(CHOLMOD_A, L, v, cm);
		if (!y)
			break;
		const double *yx = y->x;
		rho = 0.0;
		for (int i = 0; i < n; i++)
			rho += x[i] * yx[i];
		memcpy(x, yx, (size_t)n * sizeof *x);
		cholmod_free_dense(&y, cm);
	}
	cholmod_free_dense(&v, cm);
	return 1.0 / rho;
}

/* One setting on the matrix A (upper triangle, csc.h): one line. */
static int run(const struct setting *s, const struct dc_csc *A, int repeats)
{
	cholmod_common cm;
	cholmod_start(&cm);
	dc_cholmod_settings(&cm);
	if (!s->dcone_relax) {
		cholmod_common d;
		cholmod_start(&d);
		memcpy(cm.nrelax, d.nrelax, sizeof cm.nrelax);
		memcpy(cm.zrelax, d.zrelax, sizeof cm.zrelax);
		cholmod_finish(&d);
	}
	cm.method[0].ordering = s->ordering;
	if (s->simplicial)
		cm.supernodal = CHOLMOD_SIMPLICIAL;
	cholmod_sparse *M = cholmod_allocate_sparse((size_t)A->ncol, (size_t)A->ncol,
	                                            (size_t)A->nnz, 1, 1, 1, CHOLMOD_REAL, &cm);
	if (!M) {
		cholmod_finish(&cm);
		return 1;
	}
	int *Mp = M->p, *Mi = M->i;
	for (int c = 0; c <= A->ncol; c++)
		Mp[c] = (int)A->colp[c];
	for (long k = 0; k < A->nnz; k++)
		Mi[k] = A->rowi[k];
	memcpy(M->x, A->val, (size_t)A->nnz * sizeof(double));
	struct dc_par_saved lv = dc_par_serial_begin();
	double t0 = now();
	cholmod_factor *L = cholmod_analyze(M, &cm);
	const double t_an = now() - t0;
	int rc = 1;
	if (L) {
		double tf[MAX_REPEATS], ts[MAX_REPEATS], tx[MAX_REPEATS], through = 0.0;
		cholmod_dense *B = cholmod_ones((size_t)A->ncol, 1, CHOLMOD_REAL, &cm), *X = NULL;
		const double ok[2] = { 0.0, 0.0 };
		int pd = 1;
		for (int r = 0; r < repeats && B; r++) {
			t0 = now();
			cholmod_factorize_p(M, (double *)ok, NULL, 0, L, &cm);
			tf[r] = now() - t0;
			pd = pd && cm.status == CHOLMOD_OK && L->minor == L->n;
			t0 = now();
			X = cholmod_solve(CHOLMOD_A, L, B, &cm);
			ts[r] = now() - t0;
			cholmod_free_dense(&X, &cm);
		}
		const double lnz = cm.lnz, fl = cm.fl;
		/* the smallest eigenvalue, by inverse iteration with the factor */
		double lmin = lowest(L, A->ncol, &cm);
		const double bad[2] = { -2.0 * lmin, 0.0 };
		for (int r = 0; r < repeats; r++) {
			t0 = now();
			cholmod_factorize_p(M, (double *)bad, NULL, 0, L, &cm);
			tx[r] = now() - t0;
			through = (double)L->minor / (double)L->n;
		}
		printf("%-42s nnz_L=%.4g gflop=%.4g analyse_s=%.3f factor_ms=%.1f solve_ms=%.2f "
		       "failed_factor_ms=%.1f failed_through=%.2f pd=%d lambda_min=%.3g\n",
		       s->name, lnz, 1e-9 * fl, t_an, 1e3 * median(tf, repeats),
		       1e3 * median(ts, repeats), 1e3 * median(tx, repeats), through, pd, lmin);
		cholmod_free_dense(&B, &cm);
		rc = 0;
	}
	dc_par_serial_end(lv);
	cholmod_free_factor(&L, &cm);
	cholmod_free_sparse(&M, &cm);
	cholmod_finish(&cm);
	return rc;
}

int main(int argc, char **argv)
{
	const int nsteps = argc > 1 ? atoi(argv[1]) : 20;
	int repeats = argc > 2 ? atoi(argv[2]) : 5;
	if (nsteps < 1 || repeats < 1) {
		fprintf(stderr, "usage: bench_factor [STEPS >= 1 [REPEATS >= 1 [KEY=VALUE ...]]]\n");
		return 2;
	}
	if (repeats > MAX_REPEATS)
		repeats = MAX_REPEATS;
	char err[DC_ERRLEN];
	struct dc_params p;
	struct dc_params_prov *prov = malloc(sizeof *prov);
	if (!prov) {
		fprintf(stderr, "bench_factor: out of memory\n");
		return 1;
	}
	dc_params_defaults(&p);
	dc_params_prov_init(prov);
	int rc = bench_set_args(&p, prov, argc, argv, 3, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(&p, prov, err);
	free(prov);
	struct dc_experiment *ex = NULL;
	if (rc == DC_OK)
		rc = dc_experiment_create(&ex, &p, err);
	struct dc_step st = { 0 };
	for (int k = 0; rc == DC_OK && k <= nsteps; k++)
		rc = dc_experiment_next(ex, &st, err);
	if (rc != DC_OK) {
		fprintf(stderr, "bench_factor: %s\n", err);
		dc_experiment_destroy(ex);
		return 1;
	}
	const struct dc_csc *A = dc_newton_matrix(dc_experiment_newton(ex));
	printf("dcone %s: the Hessian at step %d (eps %.4g, %s, stable %d), %d dofs, "
	       "%ld stored entries; medians of %d\n",
	       dc_version(), nsteps, st.eps, st.converged ? "converged" : "NOT converged",
	       st.stable, A->ncol, A->nnz, repeats);
	printf("build: %s\n", DCONE_BUILD_FLAGS);
	int bad = 0;
	for (size_t k = 0; k < sizeof settings / sizeof settings[0]; k++)
		bad |= run(&settings[k], A, settings[k].simplicial ? 1 : repeats);
	dc_experiment_destroy(ex);
	return bad;
}
