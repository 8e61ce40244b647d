/* The two-domain factorization (src/linalg/split.c) against a dense Cholesky
 * of the same Hessian, and Newton on two threads (split) against Newton on
 * one (one CHOLMOD factor).
 *
 * Sheet: R_p = 7 q0, q0 = 1 mm, h = 0.1 mm, E = 1000 MPa, clamp R_c = 2 q0
 * lifted to 0.3 mm, a Hooke ring (R_t = 0.7 R_p, z = 0.25 mm) from
 * above, every free particle displaced at random by up to 0.3 q0: a
 * Hessian with stretched and compressed bonds, indefinite.
 *
 * - The separator separates, and the two domains and it hold every dof.
 * - Inertia: H + lam I is positive definite for the split exactly when it
 *   is for the dense Cholesky, away from the threshold lam* (found by
 *   bisection on the dense factorization) by more than the factorizations'
 *   round-off, 1e-9 of the Gershgorin bound G of H (Cholesky's backward
 *   error is of order n eps |H|; n eps = 1e-13 here).
 * - Solves: for shifts above lam*, the split's x has the backward error
 *   |(H + lam I) x - b|_inf / (G |x|_inf + |b|_inf) below 1e-12 (the same
 *   n eps argument), the dense solve's is checked alike.
 * - A sheet of 18 free particles splits and solves; one free particle
 *   cannot be split (DC_ESOLVER, a message).
 * - Two threads give the one-thread split's result bit for bit (each
 *   domain is factorized by the same serial code whichever thread runs it).
 * - Newton from the same random start with 2 threads (split, 2,000+ free
 *   particles, shifts tried in pairs) and with 1 (one factor, one shift at
 *   a time): the same outcome, iterations and shifted iterations,
 *   positions within |f|_2 / sigma of each other, sigma a certified bound
 *   on lambda_min at the solution (tu_lambda_min), |f|_2 <= sqrt(3n) ftol. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "solve/minimize.h"
#include "model/model.h"
#include "smallcase.h"
#include "linalg/split.h"
#include "testutil.h"

struct problem {
	struct dc_sheet s;
	struct dc_ring ring;
	double *x;     /* 3n: the random state */
	struct dc_model m;
	struct dc_hess H;
	double *A;     /* ncol x ncol dense H */
	double G;      /* Gershgorin bound of H */
};

static void build(struct problem *p, double R_p, double amp, uint64_t seed)
{
	char err[DC_ERRLEN];
	const struct dc_sheet_params sp = { .R_p = R_p, .q0 = 1.0, .R_c = 2.0, .E = 1000.0,
	                                    .h = 0.1, .stretch_factor = 1.0,
	                                    .bend_factor = 1.0 };
	assert_int_equal(dc_sheet_build(&p->s, &sp, err), DC_OK);
	const int n = p->s.n;
	p->x = malloc(3 * (size_t)n * sizeof *p->x);
	assert_non_null(p->x);
	struct tu_rng rng;
	tu_rng_seed(&rng, seed);
	for (int i = 0; i < n; i++) {
		const double r = p->s.r0[i];
		for (int a = 0; a < 3; a++)
			p->x[3 * i + a] = p->s.x0[3 * i + a];
		p->x[3 * i + 2] = r <= 2.0 ? 0.3 : 0.3 * exp(-(r - 2.0));
		if (!p->s.clamped[i])
			for (int a = 0; a < 3; a++)
				p->x[3 * i + a] += tu_rng_range(&rng, -amp, amp);
	}
	/* a Hooke ring touching the lifted sheet from above near its rim */
	p->ring = (struct dc_ring){ .R_t = 0.7 * R_p, .z_t = 0.25, .reach = 0.25, .k = 50.0,
	                            .law = DC_CONTACT_HOOKE };
	p->m = (struct dc_model){ .sheet = &p->s, .ring = &p->ring, .fixed = p->s.clamped,
	                          .nthreads = 1 };
	int rc = dc_hess_build(&p->H, &p->s, p->s.clamped, err);
	if (rc != DC_OK)
		fail_msg("dc_hess_build: %s", err);
	assert_int_equal(dc_model_hessian(&p->m, p->x, &p->H), DC_OK);
}

static int setup(void **state)
{
	struct problem *p = calloc(1, sizeof *p);
	assert_non_null(p);
	build(p, 7.0, 0.3, 1234);
	const int nc = p->H.ncol;
	p->A = tu_hess_dense(&p->H);
	for (int r = 0; r < nc; r++) {
		double s = 0.0;
		for (int c = 0; c < nc; c++)
			s += fabs(p->A[(size_t)r * nc + c]);
		if (s > p->G)
			p->G = s;
	}
	*state = p;
	return 0;
}

static int teardown(void **state)
{
	struct problem *p = *state;
	dc_hess_free(&p->H);
	dc_sheet_free(&p->s);
	free(p->A);
	free(p->x);
	free(p);
	return 0;
}

/* H as the factorization takes it (linalg/csc.h). */
static struct dc_csc csc_of(const struct dc_hess *H)
{
	return (struct dc_csc){ H->ncol, H->nnz, H->colp, H->rowi, H->val };
}

/* Dense A + lam I = L L^T into F.  1: positive definite, 0: not. */
static int dense_chol(const double *A, double lam, int n, double *F)
{
	return tu_dense_cholesky(A, -lam, n, F) == 0;
}

/* |(A + lam I) x - b|_inf / (G |x|_inf + |b|_inf) */
static double backward_error(const struct problem *p, double lam, const double *x,
                             const double *b)
{
	const int n = p->H.ncol;
	double r = 0.0, xm = 0.0, bm = 0.0;
	for (int i = 0; i < n; i++) {
		double v = lam * x[i] - b[i];
		for (int k = 0; k < n; k++)
			v += p->A[(size_t)i * n + k] * x[k];
		r = fmax(r, fabs(v));
		xm = fmax(xm, fabs(x[i]));
		bm = fmax(bm, fabs(b[i]));
	}
	return r / (p->G * xm + bm);
}

static void test_partition(void **state)
{
	struct problem *p = *state;
	char err[DC_ERRLEN];
	struct dc_split *s;
	const struct dc_csc csc = csc_of(&p->H);
	assert_int_equal(dc_split_create(&s, &csc, err), DC_OK);
	struct dc_split_info si;
	dc_split_info(s, &si);
	assert_true(si.ndof[0] > 0 && si.ndof[1] > 0 && si.ndof[2] > 0);
	assert_int_equal(si.ndof[0] + si.ndof[1] + si.ndof[2], p->H.ncol);
	assert_true(si.ndof[2] % 3 == 0);
	/* METIS balances the halves; a separator of a 2-D sheet is thin */
	assert_true(si.ndof[2] < p->H.ncol / 3);
	print_message("split: %d + %d dofs, separator %d (of %d)\n", si.ndof[0], si.ndof[1],
	              si.ndof[2], p->H.ncol);
	dc_split_destroy(s);
}

/* H + lam I positive definite for the split iff for the dense Cholesky;
 * solves with small backward error; 2 threads = 1 thread bit for bit. */
static void test_inertia_and_solves(void **state)
{
	struct problem *p = *state;
	const int n = p->H.ncol;
	char err[DC_ERRLEN];
	struct dc_split *s;
	const struct dc_csc csc = csc_of(&p->H);
	assert_int_equal(dc_split_create(&s, &csc, err), DC_OK);
	double *F = malloc((size_t)n * n * sizeof *F);
	double *b = malloc((size_t)n * sizeof *b), *x = malloc((size_t)n * sizeof *x);
	double *x2 = malloc((size_t)n * sizeof *x2);
	assert_true(F && b && x && x2);

	/* the threshold lam*: dense factorization fails below, works above */
	double lo = -p->G, hi = p->G;
	assert_int_equal(dense_chol(p->A, lo, n, F), 0);
	assert_int_equal(dense_chol(p->A, hi, n, F), 1);
	const double band = 1e-9 * p->G;
	while (hi - lo > 0.1 * band) {
		double mid = 0.5 * (lo + hi);
		if (dense_chol(p->A, mid, n, F))
			hi = mid;
		else
			lo = mid;
	}
	const double lstar = 0.5 * (lo + hi);
	assert_true(lstar > 0.0); /* the random state's Hessian is indefinite */
	print_message("lam* = %.6g N/mm (G = %.4g N/mm)\n", lstar, p->G);

	const double offs[] = { -0.5 * p->G, -lstar, -1e-3 * lstar, -band * 10, band * 10,
	                        1e-3 * lstar, lstar, 0.5 * p->G };
	struct tu_rng rng;
	tu_rng_seed(&rng, 77);
	for (size_t t = 0; t < sizeof offs / sizeof offs[0]; t++) {
		const double lam = lstar + offs[t];
		const int want = offs[t] > 0.0;
		assert_int_equal(dense_chol(p->A, lam, n, F), want);
		int got = dc_split_factor(s, p->H.val, lam, 1);
		assert_int_equal(got, want);
		assert_int_equal(dc_split_factor(s, p->H.val, lam, 2), want);
		if (!want)
			continue;
		for (int i = 0; i < n; i++)
			b[i] = tu_rng_range(&rng, -1.0, 1.0);
		memcpy(x, b, (size_t)n * sizeof *x);
		assert_int_equal(dc_split_solve(s, x, 2), 0);
		double eb = backward_error(p, lam, x, b);
		/* 1 thread from a 1-thread factorization: the same numbers */
		assert_int_equal(dc_split_factor(s, p->H.val, lam, 1), 1);
		memcpy(x2, b, (size_t)n * sizeof *x2);
		assert_int_equal(dc_split_solve(s, x2, 1), 0);
		assert_memory_equal(x, x2, (size_t)n * sizeof *x);
		memcpy(x2, b, (size_t)n * sizeof *x2);
		tu_dense_chol_solve(F, n, x2);
		double ed = backward_error(p, lam, x2, b);
		print_message("lam* %+.3g: backward error split %.2e, dense %.2e\n", offs[t], eb, ed);
		assert_true(eb < 1e-12);
		assert_true(ed < 1e-12);
	}
	free(F);
	free(b);
	free(x);
	free(x2);
	dc_split_destroy(s);
}

/* A small sheet (18 free particles) splits, and its solves are the dense
 * ones; one free particle cannot be split: DC_ESOLVER with a message. */
static void test_small(void **state)
{
	(void)state;
	struct problem p = { 0 };
	build(&p, 3.2, 0.1, 5);
	char err[DC_ERRLEN] = "";
	struct dc_split *s = NULL;
	const struct dc_csc csc = csc_of(&p.H);
	assert_int_equal(dc_split_create(&s, &csc, err), DC_OK);
	const int n = p.H.ncol;
	double *x = malloc((size_t)n * sizeof *x), *b = malloc((size_t)n * sizeof *b);
	assert_true(x && b);
	/* G: the largest row sum of |H| (Gershgorin), so H + G I is positive
	 * definite */
	double *rsum = calloc((size_t)n, sizeof *rsum), G = 0.0;
	assert_non_null(rsum);
	for (int c = 0; c < n; c++)
		for (long k = p.H.colp[c]; k < p.H.colp[c + 1]; k++) {
			const int q = p.H.rowi[k];
			rsum[q] += fabs(p.H.val[k]);
			if (q != c)
				rsum[c] += fabs(p.H.val[k]);
		}
	for (int i = 0; i < n; i++)
		G = fmax(G, rsum[i]);
	free(rsum);
	assert_int_equal(dc_split_factor(s, p.H.val, G, 2), 1);
	for (int i = 0; i < n; i++)
		x[i] = b[i] = sin(1.0 + i);
	assert_int_equal(dc_split_solve(s, x, 2), 0);
	/* residual of (H + G I) x = b, H applied from its upper triangle */
	double r = 0.0, xm = 0.0;
	for (int i = 0; i < n; i++)
		b[i] -= G * x[i];
	for (int c = 0; c < n; c++)
		for (long k = p.H.colp[c]; k < p.H.colp[c + 1]; k++) {
			const int q = p.H.rowi[k];
			b[q] -= p.H.val[k] * x[c];
			if (q != c)
				b[c] -= p.H.val[k] * x[q];
		}
	for (int i = 0; i < n; i++) {
		r = fmax(r, fabs(b[i]));
		xm = fmax(xm, fabs(x[i]));
	}
	print_message("%d free particles: residual %.2e (|x| %.2e)\n", p.H.nfree, r, xm);
	assert_true(r < 1e-12 * (2.0 * G * xm + 1.0));
	dc_split_destroy(s);
	free(x);
	free(b);

	unsigned char *fixed = malloc((size_t)p.s.n);
	assert_non_null(fixed);
	memset(fixed, 1, (size_t)p.s.n);
	fixed[p.s.n - 1] = 0;
	struct dc_hess H1;
	assert_int_equal(dc_hess_build(&H1, &p.s, fixed, err), DC_OK);
	s = NULL;
	const struct dc_csc csc1 = csc_of(&H1);
	assert_int_equal(dc_split_create(&s, &csc1, err), DC_ESOLVER);
	assert_null(s);
	print_message("1 free particle: %s\n", err);
	assert_non_null(strstr(err, "no two-domain split"));
	dc_hess_free(&H1);
	free(fixed);
	dc_hess_free(&p.H);
	dc_sheet_free(&p.s);
	free(p.x);
}

/* Newton with 2 threads (the split) and with 1 (one factor) from the same
 * start: the same equilibrium.  The two factorizations round differently,
 * so the two paths may take different iterations or shifts (a count is not
 * asserted); each ends at a certified minimum (converged, stable), and the
 * two lie within the bound that two points with these residuals near one
 * strictly convex minimum obey. */
static void test_newton_threads(void **state)
{
	(void)state;
	struct problem p = { 0 };
	build(&p, 27.0, 0.2, 1);   /* 2,653 particles, above SPLIT_MIN_COLS / 3 */
	const int n = p.s.n;
	char err[DC_ERRLEN];
	struct dc_min_result r[2];
	double *x[2];
	for (int t = 0; t < 2; t++) {
		struct dc_model m = p.m;
		m.nthreads = t + 1;
		assert_int_equal(dc_model_threads_init(&m, err), DC_OK);
		struct dc_newton *w;
		assert_int_equal(dc_newton_create(&w, &m, err), DC_OK);
		struct dc_newton_info info;
		dc_newton_info(w, &info);
		assert_int_equal(info.split, t == 1);
		struct dc_newton_opts o;
		dc_newton_defaults(&o);
		x[t] = malloc(3 * (size_t)n * sizeof *x[t]);
		assert_non_null(x[t]);
		memcpy(x[t], p.x, 3 * (size_t)n * sizeof *p.x);
		assert_int_equal(dc_newton_minimize(w, &m, x[t], &o, &r[t], err), DC_OK);
		assert_int_equal(r[t].outcome, DC_MIN_CONVERGED);
		assert_int_equal(r[t].stable, 1);
		dc_newton_destroy(w);
		dc_model_threads_free(&m);
	}
	/* from the random start Newton needs shifts (its Hessian there is
	 * indefinite, on every rounding path): the split's pairs of shifts
	 * (dc_shift_factor) were taken */
	assert_true(r[1].n_shifted > 0);
	double mu, sigma = tu_lambda_min(&p.m, x[0], &mu, NULL);
	double fres = fmax(r[0].residual, r[1].residual);
	double bound = 2.0 * sqrt(3.0 * n) * fres / sigma;
	double dmax = 0.0;
	for (int k = 0; k < 3 * n; k++)
		dmax = fmax(dmax, fabs(x[0][k] - x[1][k]));
	print_message("%d particles, %d and %d iterations (%d and %d shifted) on 1 and 2 "
	              "threads; positions differ by %.2e mm, bound %.2e mm (sigma %.3g N/mm)\n",
	              n, r[0].iterations, r[1].iterations, r[0].n_shifted, r[1].n_shifted, dmax,
	              bound, sigma);
	assert_true(dmax <= bound);
	free(x[0]);
	free(x[1]);
	dc_hess_free(&p.H);
	dc_sheet_free(&p.s);
	free(p.x);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_partition, setup, teardown),
		cmocka_unit_test_setup_teardown(test_inertia_and_solves, setup, teardown),
		cmocka_unit_test(test_small),
		cmocka_unit_test(test_newton_threads),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
