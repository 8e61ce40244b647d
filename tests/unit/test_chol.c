/* The shifted factorization's interface (src/linalg/chol.h) and conjugate
 * gradients on it (src/linalg/pcg.h), on a matrix whose spectrum is known:
 * the 7-point Laplacian of an M x M x M grid with d on the diagonal,
 * A = T + T + T (one T = tridiag(-1, 0, -1) along each axis) + d I, with
 * eigenvalues d - 2 (cos(i pi / (M + 1)) + cos(j pi / (M + 1)) +
 * cos(k pi / (M + 1))), i, j, k = 1..M.  Its nested-dissection factor has
 * dense separators, so CHOLMOD factorizes it supernodally (LL'), as it
 * does the sheet's Hessian.
 *
 * - A + lam I is reported positive definite exactly when its smallest
 *   eigenvalue is positive (each shift is at least 1e-3 from an eigenvalue,
 *   far above the factorization's round-off, n eps |A| = 1e-12), and a
 *   factor is held then only.
 * - Inertia: where it is not, the leading columns factorized before the
 *   first non-positive pivot (dc_chol_minor) form a positive definite
 *   leading block of the reordered matrix, so by Cauchy's interlacing
 *   A + lam I has at most ncol - minor eigenvalues <= 0; where it is,
 *   minor = ncol.
 * - Solves: |(A + lam I) x - b|_inf <= 1e-12 |A + lam I| |x|_inf (the
 *   backward error of a Cholesky solve is of order n eps).
 * - Conjugate gradients on a positive definite A, preconditioned by the
 *   factor of A + 0.5 I, report convergence within n iterations (exact
 *   arithmetic needs at most n), and then |A p - g| <= 1e-10 |g|. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include "dcone/dcone.h"
#include "linalg/chol.h"
#include "linalg/pcg.h"

enum { M = 10, N = M * M * M };

struct grid {
	long colp[N + 1];
	int rowi[4 * N];
	double val[4 * N];
	struct dc_csc A;
};

/* The grid Laplacian with d on the diagonal, as its upper triangle, rows
 * sorted: column c = i + M j + M^2 k couples to c - M^2, c - M, c - 1. */
static void grid_build(struct grid *g, double d)
{
	long n = 0;
	for (int c = 0; c < N; c++) {
		const int i = c % M, j = c / M % M, k = c / (M * M);
		g->colp[c] = n;
		const int up[3] = { k > 0 ? c - M * M : -1, j > 0 ? c - M : -1, i > 0 ? c - 1 : -1 };
		for (int a = 0; a < 3; a++)
			if (up[a] >= 0) {
				g->rowi[n] = up[a];
				g->val[n++] = -1.0;
			}
		g->rowi[n] = c;
		g->val[n++] = d;
	}
	g->colp[N] = n;
	g->A = (struct dc_csc){ N, n, g->colp, g->rowi, g->val };
}

/* Eigenvalues of the grid Laplacian + lam I that are <= 0, and in *gap the
 * smallest distance of one from 0. */
static int nonpositive(double d, double lam, double *gap)
{
	int m = 0;
	*gap = INFINITY;
	for (int i = 1; i <= M; i++)
		for (int j = 1; j <= M; j++)
			for (int k = 1; k <= M; k++) {
				const double e = d + lam - 2.0 * (cos(i * M_PI / (M + 1)) +
				                                  cos(j * M_PI / (M + 1)) +
				                                  cos(k * M_PI / (M + 1)));
				m += e <= 0.0;
				*gap = fmin(*gap, fabs(e));
			}
	return m;
}

static void test_inertia_and_solves(void **state)
{
	(void)state;
	const double d = 5.0;   /* eigenvalues from -0.757 to 10.757 */
	static struct grid t;
	grid_build(&t, d);
	char err[DC_ERRLEN];
	struct dc_chol *c;
	assert_int_equal(dc_chol_create(&c, &t.A, 1, err), DC_OK);
	struct dc_chol_info ci;
	dc_chol_info(c, &ci);
	assert_int_equal(ci.supernodal, 1);
	const double shifts[] = { 0.0, 0.3, 0.5, 0.7, 0.8, 1.0, 3.0 };
	for (size_t s = 0; s < sizeof shifts / sizeof *shifts; s++) {
		const double lam = shifts[s];
		double gap;
		const int neg = nonpositive(d, lam, &gap);
		assert_true(gap >= 1e-3);
		const int pd = dc_chol_factor(c, lam);
		const long minor = dc_chol_minor(c);
		print_message("lam %.2f: %d eigenvalues <= 0, pd %d, minor %ld\n", lam, neg, pd,
		              minor);
		assert_int_equal(pd, neg == 0);
		assert_int_equal(dc_chol_held(c), pd);
		assert_true(dc_chol_shift(c) == lam);
		if (!pd) {
			assert_true(minor >= 0 && minor < N);
			assert_true(neg <= N - minor);
			continue;
		}
		assert_int_equal(minor, N);
		static double x[N], b[N], y[N];
		for (int i = 0; i < N; i++)
			x[i] = b[i] = sin(1.0 + i);
		assert_int_equal(dc_chol_solve(c, x), 0);
		dc_csc_mul(&t.A, x, y);
		double r = 0.0, xm = 0.0;
		for (int i = 0; i < N; i++) {
			r = fmax(r, fabs(y[i] + lam * x[i] - b[i]));
			xm = fmax(xm, fabs(x[i]));
		}
		/* |A + lam I|_inf = d + 6 + lam */
		assert_true(r <= 1e-12 * (d + 6.0 + lam) * xm);
	}
	dc_chol_destroy(c);
}

/* A small, sparse matrix, which CHOLMOD factorizes simplicially (LDL'):
 * the tridiagonal T = tridiag(-1, d, -1) of order 60, eigenvalues
 * d - 2 cos(i pi / 61), i = 1..60.  With d = 1.9 its smallest is
 * 1.9 - 2 cos(pi / 61) = -0.0973 < 0 (six are negative: 2 cos(i pi / 61)
 * > 1.9 for i <= 6): not positive definite, although every pivot of LDL'
 * is nonzero; with d = 2.1 the smallest is +0.1027.
 * Each is 0.097 or more from 0, far above round-off. */
static void test_simplicial_indefinite(void **state)
{
	(void)state;
	enum { T = 60 };
	static long colp[T + 1];
	static int rowi[2 * T];
	static double val[2 * T];
	char err[DC_ERRLEN];
	for (int k = 0; k < 2; k++) {
		const double d = k == 0 ? 1.9 : 2.1;
		long n = 0;
		for (int c = 0; c < T; c++) {
			colp[c] = n;
			if (c > 0) {
				rowi[n] = c - 1;
				val[n++] = -1.0;
			}
			rowi[n] = c;
			val[n++] = d;
		}
		colp[T] = n;
		const struct dc_csc A = { T, n, colp, rowi, val };
		struct dc_chol *c;
		assert_int_equal(dc_chol_create(&c, &A, 1, err), DC_OK);
		struct dc_chol_info ci;
		dc_chol_info(c, &ci);
		assert_int_equal(ci.supernodal, 0);   /* the case this test is about */
		assert_int_equal(dc_chol_factor(c, 0.0), k == 0 ? 0 : 1);
		dc_chol_destroy(c);
	}
}

static void test_pcg(void **state)
{
	(void)state;
	static struct grid t;
	grid_build(&t, 6.5);   /* eigenvalues from 0.743 to 12.257 */
	char err[DC_ERRLEN];
	struct dc_chol *c;
	assert_int_equal(dc_chol_create(&c, &t.A, 1, err), DC_OK);
	assert_int_equal(dc_chol_factor(c, 0.5), 1);
	static double g[N], p[N], y[N], work[4 * N];
	for (int i = 0; i < N; i++)
		g[i] = cos(0.3 * i);
	int its = 0;
	assert_int_equal(dc_pcg(c, &t.A, g, p, N, 1e-10, work, &its), 1);
	assert_true(its >= 1 && its <= N);
	dc_csc_mul(&t.A, p, y);
	double r = 0.0, gn = 0.0;
	for (int i = 0; i < N; i++) {
		r += (y[i] - g[i]) * (y[i] - g[i]);
		gn += g[i] * g[i];
	}
	print_message("pcg: %d iterations, |A p - g| / |g| = %.2e\n", its, sqrt(r / gn));
	assert_true(sqrt(r) <= 1e-10 * sqrt(gn));
	dc_chol_destroy(c);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_inertia_and_solves),
		cmocka_unit_test(test_simplicial_indefinite),
		cmocka_unit_test(test_pcg),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
