/* The small sheet of the solver tests (smallcase.h). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "linalg/hessian.h"
#include "dcone/params.h"
#include "protocol/protocol.h"
#include "setup/setup.h"

#include "smallcase.h"

void tu_small_case(struct dc_params *p)
{
	dc_params_defaults(p);
	p->R_p = 6;
	p->R_r = 4;
	p->R_c = 2;
	p->h = 0.05;
	p->eps_max = 0.04;
	p->threads = 1;
}

void tu_params_resolve(struct dc_params *p)
{
	char err[DC_ERRLEN];
	if (dc_params_resolve(p, NULL, err) != DC_OK)
		fail_msg("%s", err);
}

void tu_small_setup(struct dc_setup *su, struct dc_params *p, int support)
{
	char err[DC_ERRLEN];
	tu_small_case(p);
	p->support = support;
	p->offset = 0.3;
	p->offset_angle = 40;
	tu_params_resolve(p);
	if (dc_setup_build(su, p, err) != DC_OK)
		fail_msg("%s", err);
}

struct dc_model tu_model_of(const struct dc_experiment *ex)
{
	const struct dc_sheet *s = dc_experiment_sheet(ex);
	return (struct dc_model){ .sheet = s, .ring = dc_experiment_ring(ex),
	                          .fixed = dc_experiment_setup(ex)->support.fixed, .nthreads = 1 };
}

/* ---- banded Cholesky on the free dofs ----------------------------------
 * The lattice numbers particles row by row, so the Hessian is banded
 * (half-bandwidth b: three dofs times the index span of a bending triplet,
 * two rows; b = 137 for the 1368 free dofs of tu_small_case): a band factorization costs N b^2,
 * not N^3/3.  Entry (i, k), i - b <= k <= i, at B[i (b+1) + k - i + b]. */

struct band {
	int n, b;
	double *a;   /* the matrix, lower band */
	double *l;   /* its factor */
};

static double *band_at(double *B, int b, int i, int k)
{
	return B + (size_t)i * (size_t)(b + 1) + (size_t)(k - i + b);
}

/* The Hessian of m at x on the free dofs, as a band. */
static void band_hessian(const struct dc_model *m, const double *x, struct band *A)
{
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, m->sheet, m->fixed, err), DC_OK);
	assert_int_equal(dc_model_hessian(m, x, &H), DC_OK);
	int b = 0;
	for (int c = 0; c < H.ncol; c++)
		for (long q = H.colp[c]; q < H.colp[c + 1]; q++)
			b = c - H.rowi[q] > b ? c - H.rowi[q] : b;
	A->n = H.ncol;
	A->b = b;
	const size_t len = (size_t)A->n * (size_t)(b + 1);
	A->a = calloc(len, sizeof *A->a);
	A->l = calloc(len, sizeof *A->l);
	assert_non_null(A->a);
	assert_non_null(A->l);
	for (int c = 0; c < H.ncol; c++)   /* upper (r, c), r <= c: lower (c, r) */
		for (long q = H.colp[c]; q < H.colp[c + 1]; q++)
			*band_at(A->a, b, c, H.rowi[q]) = H.val[q];
	dc_hess_free(&H);
}

static void band_free(struct band *A)
{
	free(A->a);
	free(A->l);
}

/* A - shift I = L L^T into A->l; 0, or -1 if not positive definite. */
static int band_cholesky(struct band *A, double shift)
{
	const int n = A->n, b = A->b;
	memcpy(A->l, A->a, (size_t)n * (size_t)(b + 1) * sizeof *A->l);
	for (int j = 0; j < n; j++) {
		const int lo = j - b > 0 ? j - b : 0;
		double d = *band_at(A->l, b, j, j) - shift;
		for (int k = lo; k < j; k++)
			d -= *band_at(A->l, b, j, k) * *band_at(A->l, b, j, k);
		if (!(d > 0.0))
			return -1;
		d = sqrt(d);
		*band_at(A->l, b, j, j) = d;
		const int hi = j + b < n - 1 ? j + b : n - 1;
		for (int i = j + 1; i <= hi; i++) {
			double s = *band_at(A->l, b, i, j);
			for (int k = i - b > lo ? i - b : lo; k < j; k++)
				s -= *band_at(A->l, b, i, k) * *band_at(A->l, b, j, k);
			*band_at(A->l, b, i, j) = s / d;
		}
	}
	return 0;
}

/* v = (L L^T)^-1 v */
static void band_solve(struct band *A, double *v)
{
	const int n = A->n, b = A->b;
	for (int i = 0; i < n; i++) {
		double s = v[i];
		for (int k = i - b > 0 ? i - b : 0; k < i; k++)
			s -= *band_at(A->l, b, i, k) * v[k];
		v[i] = s / *band_at(A->l, b, i, i);
	}
	for (int i = n - 1; i >= 0; i--) {
		double s = v[i];
		for (int k = i + 1; k <= (i + b < n - 1 ? i + b : n - 1); k++)
			s -= *band_at(A->l, b, k, i) * v[k];
		v[i] = s / *band_at(A->l, b, i, i);
	}
}

double tu_lambda_min(const struct dc_model *m, const double *x, double *mu_out, double *u)
{
	struct band A;
	band_hessian(m, x, &A);
	const int n = A.n, b = A.b;
	assert_int_equal(band_cholesky(&A, 0.0), 0);   /* positive definite */
	double *v = malloc((size_t)n * sizeof *v);
	assert_non_null(v);
	for (int i = 0; i < n; i++)
		v[i] = 1.0 + 0.5 * sin(1.7 * i);
	double mu = 0.0;
	for (int it = 0; it < 5000; it++) {
		band_solve(&A, v);
		double nv = 0.0;
		for (int i = 0; i < n; i++)
			nv += v[i] * v[i];
		nv = sqrt(nv);
		for (int i = 0; i < n; i++)
			v[i] /= nv;
		double vav = 0.0;   /* v^T A v, A symmetric from its lower band */
		for (int i = 0; i < n; i++) {
			double s = *band_at(A.a, b, i, i) * v[i];
			for (int k = i - b > 0 ? i - b : 0; k < i; k++)
				s += 2.0 * *band_at(A.a, b, i, k) * v[k];
			vav += v[i] * s;
		}
		const int done = it > 5 && fabs(vav - mu) <= 1e-10 * vav;
		mu = vav;
		if (done)
			break;
	}
	if (mu_out)
		*mu_out = mu;
	if (u)
		band_solve(&A, u);
	double sigma = 0.9 * mu;
	while (sigma > 1e-12 * mu && band_cholesky(&A, sigma) != 0)
		sigma *= 0.5;
	free(v);
	band_free(&A);
	assert_true(sigma > 1e-12 * mu);
	return sigma;
}
