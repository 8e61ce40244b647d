/* Pseudo-arclength continuation (src/protocol/continuation.c) and its
 * linear algebra (src/linalg/bordered.h, whole.h's LDL').
 *
 * - The bordered solve (two solves with one LDL' factor of an indefinite
 *   H) against LAPACK's dense LU (dgesv) of the whole bordered matrix M:
 *   both leave residuals at round-off, |M z + r|_inf <= 1e3 n eps
 *   (|M|_inf |z|_inf + |r|_inf), so they differ by at most |M^-1|_inf
 *   times the sum of their residuals.
 * - The inertia of the LDL' factor (its negative pivots, Sylvester's law)
 *   equals the number of negative eigenvalues from LAPACK's dsyev, for
 *   shifts half-way between consecutive eigenvalues; inverse iteration
 *   with the factor gives the eigenvalue nearest zero to round-off when
 *   the shift puts one 1e-3 of the gap from zero (the iterate's error
 *   shrinks by 1e-3 an iteration).
 * - The load derivative G_d against the clamp's analytic mixed block of
 *   the Hessian (test_load_derivative_clamp says the bound).
 * - On the small sheet pulled through the ring (smallcase.h) to
 *   eps 0.135, past the first snap of the load-stepped run: every row an
 *   equilibrium (residual < ftol); a fold located where the branch turns
 *   smoothly, |dd/ds| < cont_fold_tol, the number of negative eigenvalues
 *   of the rows either side of it differing by one and their loads on
 *   one side of the fold's (a turning point); s never decreasing and
 *   growing from row to row by at least the load's change (it is the
 *   measured distance, d one of its components); and the stable
 *   branch reached from the first fold of the stable path (the jump row)
 *   is the one the quasi-static run reaches at the same load: their
 *   positions within (|g_c|_2 + |g_q|_2) / lambda_min, the distance of
 *   two points with these forces from one minimum whose Hessian's
 *   smallest eigenvalue is lambda_min (a certified lower bound there).
 * - The branches of the path (analysis/branches.h): the critical point of
 *   the first cone on a sheet whose first cone comes from a snap, and the
 *   energy barrier along the unstable segment of the first fold (the
 *   tests' own comments give the bounds). */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/observe.h"
#include "dcone/params.h"
#include "analysis/branches.h"
#include "linalg/bordered.h"
#include "linalg/hessian.h"
#include "linalg/whole.h"
#include "model/model.h"
#include "protocol/protocol.h"
#include "setup/setup.h"

#include "smallcase.h"

/* LAPACK (linked with libdcone) */
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b,
            const int *ldb, int *info);
void dsyev_(const char *jobz, const char *uplo, const int *n, double *a, const int *lda,
            double *w, double *work, const int *lwork, int *info);

enum { N = 40 };

/* A symmetric indefinite N x N matrix: a tridiagonal with diagonal from
 * -3 to 4, couplings 0.7, and one coupling 0.3 seven apart; dense
 * (column-major, full) and as its upper triangle in compressed columns. */
struct mat {
	double dense[N * N];
	long colp[N + 1];
	int rowi[3 * N];
	double val[3 * N];
	struct dc_csc A;
};

static void mat_build(struct mat *m, double shift)
{
	memset(m->dense, 0, sizeof m->dense);
	for (int i = 0; i < N; i++) {
		m->dense[i * N + i] = -3.0 + 7.0 * (double)((i * 17) % N) / N - shift;
		if (i + 1 < N)
			m->dense[i * N + i + 1] = m->dense[(i + 1) * N + i] = 0.7;
		if (i + 7 < N && i % 5 == 0)
			m->dense[i * N + i + 7] = m->dense[(i + 7) * N + i] = 0.3;
	}
	long k = 0;
	for (int c = 0; c < N; c++) {
		m->colp[c] = k;
		for (int r = 0; r <= c; r++)
			if (m->dense[c * N + r] != 0.0) {
				m->rowi[k] = r;
				m->val[k++] = m->dense[c * N + r];
			}
	}
	m->colp[N] = k;
	m->A = (struct dc_csc){ N, k, m->colp, m->rowi, m->val };
}

static double inf_norm_rows(const double *a, int n)   /* column-major n x n */
{
	double best = 0.0;
	for (int r = 0; r < n; r++) {
		double s = 0.0;
		for (int c = 0; c < n; c++)
			s += fabs(a[c * n + r]);
		best = fmax(best, s);
	}
	return best;
}

static double inf_norm(const double *v, int n)
{
	double m = 0.0;
	for (int k = 0; k < n; k++)
		m = fmax(m, fabs(v[k]));
	return m;
}

/* |M z + rhs|_inf (column-major M of order n). */
static double residual_of(const double *M, int n, const double *z, const double *rhs)
{
	double m = 0.0;
	for (int r = 0; r < n; r++) {
		double s = rhs[r];
		for (int c = 0; c < n; c++)
			s += M[c * n + r] * z[c];
		m = fmax(m, fabs(s));
	}
	return m;
}

static void test_bordered_dense(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	static struct mat m;
	mat_build(&m, 0.05);
	struct dc_whole F;
	assert_int_equal(dc_whole_init_ldl(&F, &m.A, err), DC_OK);
	assert_true(dc_whole_factor_ldl(&F, &m.A) > 0);   /* indefinite */
	double g[N], gd[N], tx[N], dx[N], b[N];
	for (int k = 0; k < N; k++) {
		g[k] = sin(1.0 + k);
		gd[k] = cos(0.5 * k);
		tx[k] = 0.1 * sin(0.3 * k);
	}
	const double td = 0.6, w = 0.8, r = 0.25;
	double dd;
	assert_int_equal(dc_bordered_solve(&F, N, g, gd, tx, td, w, r, dx, &dd, b), 0);

	/* the dense bordered matrix and its LU solve */
	enum { M1 = N + 1 };
	static double M[M1 * M1], Mlu[M1 * M1], Minv[M1 * M1];
	double rhs[M1], z[M1], zref[M1];
	for (int c = 0; c < N; c++)
		for (int rr = 0; rr < N; rr++)
			M[c * M1 + rr] = m.dense[c * N + rr];
	for (int k = 0; k < N; k++) {
		M[N * M1 + k] = gd[k];       /* last column */
		M[k * M1 + N] = w * tx[k];   /* last row */
		rhs[k] = g[k];
		zref[k] = -g[k];
		z[k] = dx[k];
	}
	M[N * M1 + N] = td;
	rhs[N] = r;
	zref[N] = -r;
	z[N] = dd;
	memcpy(Mlu, M, sizeof M);
	int n = M1, one = 1, info, ipiv[M1];
	dgesv_(&n, &one, Mlu, &n, ipiv, zref, &n, &info);
	assert_int_equal(info, 0);
	memset(Minv, 0, sizeof Minv);
	for (int k = 0; k < M1; k++)
		Minv[k * M1 + k] = 1.0;
	memcpy(Mlu, M, sizeof M);
	dgesv_(&n, &n, Mlu, &n, ipiv, Minv, &n, &info);
	assert_int_equal(info, 0);

	const double normM = inf_norm_rows(M, M1), normMinv = inf_norm_rows(Minv, M1);
	const double tol_z = 1e3 * M1 * DBL_EPSILON * (normM * inf_norm(z, M1) + inf_norm(rhs, M1));
	const double tol_r = 1e3 * M1 * DBL_EPSILON * (normM * inf_norm(zref, M1) + inf_norm(rhs, M1));
	const double res_z = residual_of(M, M1, z, rhs), res_r = residual_of(M, M1, zref, rhs);
	double diff = 0.0;
	for (int k = 0; k < M1; k++)
		diff = fmax(diff, fabs(z[k] - zref[k]));
	print_message("  bordered solve: residual %.3g (dense LU %.3g), |z - z_LU| %.3g, bound "
	              "%.3g\n", res_z, res_r, diff, normMinv * (res_z + res_r));
	assert_true(res_z <= tol_z);
	assert_true(res_r <= tol_r);
	assert_true(diff <= normMinv * (res_z + res_r) + DBL_MIN);
	dc_whole_free(&F);
}

/* The eigenvalues of the matrix (ascending). */
static void eigenvalues(const struct mat *m, double *lam)
{
	static double a[N * N];
	memcpy(a, m->dense, sizeof a);
	int n = N, lwork = 64 * N, info;
	double *work = malloc((size_t)lwork * sizeof *work);
	assert_non_null(work);
	dsyev_("N", "U", &n, a, &n, lam, work, &lwork, &info);
	free(work);
	assert_int_equal(info, 0);
}

static void test_inertia_dense(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	static struct mat m;
	double lam[N], u[N], v[N];
	mat_build(&m, 0.0);
	eigenvalues(&m, lam);
	struct dc_whole F;
	assert_int_equal(dc_whole_init_ldl(&F, &m.A, err), DC_OK);
	/* shifts half-way between consecutive eigenvalues: every count */
	for (int j = 0; j <= N; j++) {
		const double sigma = j == 0 ? lam[0] - 1.0
		                            : j == N ? lam[N - 1] + 1.0 : 0.5 * (lam[j - 1] + lam[j]);
		mat_build(&m, sigma);
		/* the pattern is the same, its values shifted */
		assert_int_equal(dc_whole_factor_ldl(&F, &m.A), j);
	}
	/* the eigenvalue nearest zero, one 1e-3 of the gap from it */
	const int j = N / 2;
	const double gap = fmin(lam[j] - lam[j - 1], lam[j + 1] - lam[j]);
	const double sigma = lam[j] - 1e-3 * gap;
	mat_build(&m, sigma);
	assert_int_equal(dc_whole_factor_ldl(&F, &m.A), j);
	memset(u, 0, sizeof u);
	const double mu = dc_bordered_nearest_eig(&F, &m.A, 8, u, v);
	const double want = lam[j] - sigma;
	const double tol = 1e3 * N * DBL_EPSILON * (fabs(lam[0]) + fabs(lam[N - 1]) + fabs(sigma));
	print_message("  nearest eigenvalue %.15g, dsyev %.15g (|diff| %.3g, tol %.3g)\n", mu, want,
	              fabs(mu - want), tol);
	assert_true(fabs(mu - want) <= tol);
	dc_whole_free(&F);
}

/* ---- the small sheet ----------------------------------------------------- */

/* The load derivative G_d of the continuation (a central difference over
 * d +- delta, delta = 1e-5 q0) against the clamp's analytic mixed block:
 * the clamp lifts its particles rigidly in z, so G_d = sum over the
 * clamped j of d2E / dx dz_j, read off the Hessian of the sheet with no
 * particle held.  The difference's truncation, (delta/q0)^2 / 6 |G_d|
 * (its third derivative varies on the scale q0), and its rounding: each
 * force a sum of at most 18 terms (6 bonds, 12 triplets of a particle),
 * each off by eps R_p k_max from its positions' rounding (|x| <= R_p,
 * k_max the Hessian's largest diagonal entry), divided by 2 delta, twice:
 * within 18 eps R_p k_max / delta + (delta/q0)^2 |G_d|_inf. */
static void test_load_derivative_clamp(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_params p;
	tu_small_case(&p);
	p.steps = 4;
	tu_params_resolve(&p);
	struct dc_experiment *ex;
	assert_int_equal(dc_experiment_create(&ex, &p, err), DC_OK);
	struct dc_step st;
	for (int k = 0; k <= 2; k++)
		assert_int_equal(dc_experiment_next(ex, &st, err), DC_OK);
	assert_true(st.converged && st.d > 0);
	const struct dc_setup *su = dc_experiment_setup(ex);
	struct dc_model m = *dc_experiment_model(ex);
	const int n = su->sheet.n;
	const size_t n3 = 3 * (size_t)n;
	struct dc_hess H, Hf;
	assert_int_equal(dc_hess_build(&H, &su->sheet, m.fixed, err), DC_OK);
	unsigned char *none = calloc((size_t)n, 1);
	double *x = malloc(n3 * sizeof *x), *xt = malloc(n3 * sizeof *xt);
	double *f = malloc(n3 * sizeof *f), *gd = malloc((size_t)H.ncol * sizeof *gd);
	double *g = malloc((size_t)H.ncol * sizeof *g);
	assert_true(none && x && xt && f && gd && g);
	memcpy(x, dc_experiment_positions(ex), n3 * sizeof *x);
	dc_cont_load_derivative(&su->support, &m, &H, x, st.d, 1e-5 * p.q0, gd, xt, f, g);
	struct dc_model mf = m;
	mf.fixed = none;
	assert_int_equal(dc_hess_build(&Hf, &su->sheet, none, err), DC_OK);
	assert_int_equal(dc_model_hessian(&mf, x, &Hf), DC_OK);
	double emax = 0.0, gmax = 0.0, kmax = 0.0;
	for (int r = 0; r < Hf.ncol; r++)
		kmax = fmax(kmax, fabs(dc_hess_get(&Hf, r, r)));
	for (int k = 0; k < H.ncol; k++) {
		const int i = H.part[k / 3], a = k % 3;
		double an = 0.0;
		for (int j = 0; j < n; j++)
			if (m.fixed[j])
				an += dc_hess_get(&Hf, 3 * Hf.dof[i] + a, 3 * Hf.dof[j] + 2);
		emax = fmax(emax, fabs(gd[k] - an));
		gmax = fmax(gmax, fabs(an));
	}
	const double delta = 1e-5 * p.q0;
	const double tol = 18.0 * DBL_EPSILON * p.R_p * kmax / delta + 1e-10 * gmax;
	print_message("  G_d: |central difference - analytic|_inf %.3g of |G_d|_inf %.3g N/mm "
	              "(bound %.3g)\n", emax, gmax, tol);
	assert_true(gmax > 0.0);
	assert_true(emax <= tol);
	dc_hess_free(&H);
	dc_hess_free(&Hf);
	free(none);
	free(x);
	free(xt);
	free(f);
	free(gd);
	free(g);
	dc_experiment_destroy(ex);
}

/* |g|_2 over the free dofs of m at x. */
static double force_norm(const struct dc_model *m, const double *x)
{
	const int n = m->sheet->n;
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_non_null(f);
	struct dc_energy e;
	dc_model_eval(m, x, f, &e);
	double s = 0.0;
	for (int i = 0; i < n; i++)
		if (!m->fixed[i])
			s += f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1] + f[3 * i + 2] * f[3 * i + 2];
	free(f);
	return sqrt(s);
}

static void test_fold_small_sheet(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_params p;
	tu_small_case(&p);
	p.eps_max = 0.135;
	p.steps = 27;
	p.protocol = DC_PROTOCOL_CONTINUATION;
	tu_params_resolve(&p);
	struct dc_experiment *ex;
	assert_int_equal(dc_experiment_create(&ex, &p, err), DC_OK);
	const int n = dc_experiment_sheet(ex)->n, last = dc_experiment_last_step(&p);
	struct dc_step *rows = calloc((size_t)last + 1, sizeof *rows);
	double *xj = malloc(3 * (size_t)n * sizeof *xj);
	assert_non_null(rows);
	assert_non_null(xj);
	int nrows = 0, jump = -1;
	double lmin = NAN, g_j = NAN;
	while (dc_experiment_next_index(ex) <= last) {
		assert_int_equal(dc_experiment_next(ex, &rows[nrows], err), DC_OK);
		const struct dc_step *st = &rows[nrows];
		if (!st->converged)
			fail_msg("row %d (d %.9g) did not converge: residual %.3g", nrows, st->d,
			         st->residual);
		assert_true(st->residual < p.ftol);
		if (st->point == DC_CONT_JUMP && jump < 0) {
			jump = nrows;
			memcpy(xj, dc_experiment_positions(ex), 3 * (size_t)n * sizeof *xj);
			const struct dc_model *m = dc_experiment_model(ex);
			lmin = tu_lambda_min(m, xj, NULL, NULL);
			g_j = force_norm(m, xj);
		}
		nrows++;
	}
	/* a fold located where the branch turns smoothly */
	int smooth = -1;
	for (int k = 1; k + 1 < nrows; k++)
		if (rows[k].point == DC_CONT_FOLD && fabs(rows[k].dd_ds) < p.cont_fold_tol) {
			smooth = k;
			break;
		}
	assert_true(smooth > 0);
	const struct dc_step *fo = &rows[smooth];
	print_message("  fold at d %.9g mm (eps %.6g): F %.6g N, dd/ds %.3g, residual %.3g N, "
	              "negative eigenvalues %d | %d | %d; %d rows\n", fo->d, fo->eps, fo->force,
	              fo->dd_ds, fo->residual, rows[smooth - 1].n_neg, fo->n_neg,
	              rows[smooth + 1].n_neg, nrows);
	assert_int_equal(abs(rows[smooth - 1].n_neg - rows[smooth + 1].n_neg), 1);
	/* a turning point of the load: the rows either side lie below (or
	 * both above) the fold's d */
	assert_true((rows[smooth - 1].d - fo->d) * (rows[smooth + 1].d - fo->d) > 0.0);
	/* s is measured: it never decreases (a jump included), and from row
	 * to row it grows by at least the load's change (s's norm has d^2
	 * in it), to round-off */
	for (int k = 1; k < nrows; k++) {
		const double ds_k = rows[k].s - rows[k - 1].s, dd_k = fabs(rows[k].d - rows[k - 1].d);
		if (!(ds_k >= dd_k * (1.0 - 1e-12)))
			fail_msg("row %d: s grows by %.9g mm, the load by %.9g mm", k, ds_k, dd_k);
	}
	/* the jump from the first fold of the stable path against the
	 * quasi-static run at its load */
	assert_true(jump > 0);
	assert_int_equal(rows[jump].n_neg, 0);
	struct dc_params q = p;
	q.protocol = DC_PROTOCOL_QUASISTATIC;
	tu_params_resolve(&q);
	struct dc_experiment *eq;
	assert_int_equal(dc_experiment_create(&eq, &q, err), DC_OK);
	struct dc_step sq;
	assert_int_equal(dc_experiment_next(eq, &sq, err), DC_OK);
	assert_int_equal(dc_experiment_step_to(eq, rows[jump].d, &sq, err), DC_OK);
	assert_true(sq.converged);
	const double *xq = dc_experiment_positions(eq);
	const double bound = (g_j + force_norm(dc_experiment_model(eq), xq)) / lmin;
	double dist2 = 0.0, dmax = 0.0;
	for (int i = 0; i < 3 * n; i++) {
		dist2 += (xj[i] - xq[i]) * (xj[i] - xq[i]);
		dmax = fmax(dmax, fabs(xj[i] - xq[i]));
	}
	print_message("  jump to d %.9g mm: |x - x_quasistatic| %.3g mm (largest %.3g), bound "
	              "%.3g; F %.9g vs %.9g N\n", rows[jump].d, sqrt(dist2), dmax, bound,
	              rows[jump].force, sq.force);
	assert_true(sqrt(dist2) <= bound);
	dc_experiment_destroy(eq);
	dc_experiment_destroy(ex);
	free(rows);
	free(xj);
}

/* The rows of a continuation of the small case with R_c, bend_factor,
 * eps_max and steps (its parameters into p; every row converged), and
 * (n_cones not NULL) each row's count of major cones as the run's
 * observer reads it; *nrows their count, rows malloc'd. */
static struct dc_step *run_path(struct dc_params *p, double R_c, double bend, double eps_max,
                                int steps, int **n_cones, int *nrows)
{
	char err[DC_ERRLEN];
	tu_small_case(p);
	p->R_c = R_c;
	p->bend_factor = bend;
	p->eps_max = eps_max;
	p->steps = steps;
	p->protocol = DC_PROTOCOL_CONTINUATION;
	tu_params_resolve(p);
	struct dc_experiment *ex;
	assert_int_equal(dc_experiment_create(&ex, p, err), DC_OK);
	const int last = dc_experiment_last_step(p);
	struct dc_step *rows = calloc((size_t)last + 1, sizeof *rows);
	assert_non_null(rows);
	const struct dc_setup *su = dc_experiment_setup(ex);
	struct dc_observer ob;
	static struct dc_cone cone[DC_OBS_CONE_CAP];
	if (n_cones) {
		const struct dc_observe_opts oo = { p->cone_touch, p->cone_angle };
		assert_int_equal(dc_observer_init(&ob, &su->sheet, &su->ring, &oo, err), DC_OK);
		*n_cones = calloc((size_t)last + 1, sizeof **n_cones);
		assert_non_null(*n_cones);
	}
	int n = 0;
	while (dc_experiment_next_index(ex) <= last) {
		assert_int_equal(dc_experiment_next(ex, &rows[n], err), DC_OK);
		assert_true(rows[n].converged);
		if (n_cones) {
			struct dc_step_obs so;
			assert_int_equal(dc_observe(&ob, dc_experiment_positions(ex), &so, cone, err),
			                 DC_OK);
			(*n_cones)[n] = so.n_cones;
		}
		n++;
	}
	if (n_cones)
		dc_observer_free(&ob);
	dc_experiment_destroy(ex);
	*nrows = n;
	return rows;
}

/* The critical point of the first cone (analysis/branches.h) on a small
 * sheet whose first cone comes from a snap: the small case with R_c = 2.5
 * and bend_factor = 0.15 (a thinner sheet's ratio of bending to
 * stretching on the same lattice), whose stable path folds at eps 0.0797
 * and jumps onto a branch with one cone.  The fold lies at a fold row of
 * the stable path (n_neg 0 before it), the first row with a cone after
 * it, within the snap (the unstable segment or the jump), and the
 * point's F, eps and d are the fold row's. */
static void test_first_cone_fold(void **state)
{
	(void)state;
	struct dc_params p;
	int nrows, *nc;
	struct dc_step *rows = run_path(&p, 2.5, 0.15, 0.085, 17, &nc, &nrows);
	struct dc_cone_fold cf;
	dc_branch_first_cone(rows, nrows, nc, &cf);
	assert_true(cf.cone_row > 0);
	assert_true(cf.row > 0);
	const struct dc_step *fo = &rows[cf.row], *co = &rows[cf.cone_row];
	print_message("  first cone: row %d (eps %.6g, %d cones, n_neg %d) after the fold at row "
	              "%d: eps %.6g, F %.6g N, dd/ds %.3g\n", cf.cone_row, co->eps, cf.n_cones,
	              co->n_neg, cf.row, fo->eps, fo->force, fo->dd_ds);
	assert_true(dc_branch_is_fold(fo));
	assert_int_equal(rows[cf.row - 1].n_neg, 0);
	assert_true(cf.cone_row > cf.row);
	assert_true(cf.cone_row <= dc_branch_rejoin(rows, nrows, cf.row));
	for (int k = 0; k < cf.cone_row; k++)
		assert_int_equal(nc[k], 0);
	assert_int_equal(cf.n_cones, nc[cf.cone_row]);
	/* the event at the first cone takes the fold's eps and force */
	assert_int_equal(dc_branch_critical_of(rows, nrows, cf.cone_row), cf.row);
	free(rows);
	free(nc);
}

/* The energy barrier along the unstable segment S that follows the first
 * fold of the stable path on the small sheet of test_fold_small_sheet
 * (to eps 0.08, past its jump).  Every row's energy is a sum of ne
 * positive contributions (bonds, triplets, contacts), rounded within
 * ne DBL_EPSILON |E| (rnd).
 * - Energy and force agree along S: dE/dd = F (the support's force), so
 *   E_{k+1} - E_k is the trapezoid (F_k + F_{k+1}) (d_{k+1} - d_k) / 2
 *   within its error |dd|^3 |F''| / 12, F'' |dd| estimated by the change
 *   of F's secant slope from the neighbouring interval (tolerance
 *   |dd|^2 w / 4, three times that), and rounding.
 * - barrier_form >= 0 within E_A's interpolation bound err_A and rnd;
 *   it vanishes at the fold: |barrier_form(d)| <= (d_f - d) (F_max -
 *   F_min) + err_A, F_max and F_min the extremes of the force over the
 *   rows of A and S between d and d_f (the barrier is the integral of
 *   F_A - F_S from d to d_f); and it grows as d decreases away from
 *   the fold, within both rows' bounds. */
static void test_barriers_small_sheet(void **state)
{
	(void)state;
	struct dc_params p;
	int nrows;
	struct dc_step *rows = run_path(&p, 2.0, 1.0, 0.08, 16, NULL, &nrows);
	struct dc_barrier *b = malloc((size_t)nrows * sizeof *b);
	assert_non_null(b);
	const int nb = dc_branch_barriers(rows, nrows, b);
	assert_true(nb > 3);
	const int f = b[0].fold;
	assert_true(dc_branch_is_critical(rows, f));
	char err[DC_ERRLEN];
	struct dc_setup su;
	assert_int_equal(dc_setup_build(&su, &p, err), DC_OK);
	const double ne = su.sheet.bonds.n + su.sheet.trip.n + su.sheet.n;
	dc_setup_free(&su);
	const double df = rows[f].d, Ff = rows[f].force;
	int a0 = f;
	while (a0 > 0 && rows[a0 - 1].n_neg == 0)
		a0--;
	int checked = 0, grown = 0;
	double prev = NAN, prev_tol = NAN, prev_d = NAN, bmax = 0.0;
	for (int q = 0; q < nb && b[q].fold == f; q++) {
		const struct dc_barrier *r = &b[q];
		const int k = r->row;
		assert_true(rows[k].n_neg >= 1);
		/* dE/dd = F from row k to k + 1 along S */
		if (q + 1 < nb && b[q + 1].fold == f) {
			const int k1 = b[q + 1].row;
			const double dd = rows[k1].d - rows[k].d;
			const double dE = dc_branch_energy(&rows[k1]) - dc_branch_energy(&rows[k]);
			const double trap = 0.5 * (rows[k].force + rows[k1].force) * dd;
			const double s0 = (rows[k1].force - rows[k].force) / dd;
			double w = 0.0;
			if (q > 0 && b[q - 1].fold == f) {
				const int km = b[q - 1].row;
				w = fmax(w, fabs(s0 - (rows[k].force - rows[km].force) / (rows[k].d - rows[km].d)));
			}
			if (q + 2 < nb && b[q + 2].fold == f) {
				const int k2 = b[q + 2].row;
				w = fmax(w, fabs((rows[k2].force - rows[k1].force) / (rows[k2].d - rows[k1].d) - s0));
			}
			const double rnd = ne * DBL_EPSILON * (dc_branch_energy(&rows[k]) +
			                                       dc_branch_energy(&rows[k1]));
			const double tol = dd * dd * w / 4.0 + rnd;
			if (!(fabs(dE - trap) <= tol))
				fail_msg("rows %d-%d: dE %.6g mJ, trapezoid of F %.6g mJ (diff %.3g, tol %.3g)",
				         k, k1, dE, trap, dE - trap, tol);
		}
		if (!isfinite(r->form))
			continue;
		checked++;
		const double tol = r->err_A + ne * DBL_EPSILON * (r->E_S + r->E_A);
		assert_true(r->form >= -tol);
		double Fmin = Ff, Fmax = Ff;
		for (int i = a0; i <= f; i++)
			if (rows[i].d >= r->d || (i + 1 <= f && rows[i + 1].d >= r->d)) {
				Fmin = fmin(Fmin, rows[i].force);
				Fmax = fmax(Fmax, rows[i].force);
			}
		for (int i = f + 1; i <= k; i++) {
			Fmin = fmin(Fmin, rows[i].force);
			Fmax = fmax(Fmax, rows[i].force);
		}
		if (!(fabs(r->form) <= (df - r->d) * (Fmax - Fmin) + tol))
			fail_msg("row %d (d_f - d = %.3g mm): barrier %.3g mJ above (d_f - d) (F_max - "
			         "F_min) = %.3g mJ", k, df - r->d, r->form, (df - r->d) * (Fmax - Fmin));
		if (isfinite(prev) && r->d < prev_d) {
			assert_true(r->form >= prev - tol - prev_tol);
			grown++;
		}
		prev = r->form;
		prev_tol = tol;
		prev_d = r->d;
		bmax = fmax(bmax, r->form);
	}
	print_message("  fold at row %d (d %.9g mm): %d rows of S with a barrier, largest %.3g mJ "
	              "at d %.9g mm\n", f, df, checked, bmax, prev_d);
	assert_true(checked > 3 && grown > 2);
	assert_true(bmax > 0.0);
	free(b);
	free(rows);
}

/* What the protocol does not support it refuses, naming the key. */
static void test_refusals(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_params p;
	struct dc_experiment *ex;
	static const struct { const char *key, *value, *says; } bad[] = {
		{ "solver", "fire", "solver = newton" },
		{ "threads", "2", "threads = 2" },
		{ "self_contact", "on", "self_contact = off" },
		{ "threads", "0", "threads = 0" },
		{ "support", "indent", "support = indent" },
		{ "cont_fold_tol", "1", "cont_fold_tol = 1 must be below 1" },
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		tu_small_case(&p);
		p.protocol = DC_PROTOCOL_CONTINUATION;
		assert_int_equal(dc_params_set(&p, NULL, bad[k].key, bad[k].value, "the test", err),
		                 DC_OK);
		tu_params_resolve(&p);
		err[0] = '\0';
		assert_int_equal(dc_experiment_create(&ex, &p, err), DC_EINVAL);
		assert_non_null(strstr(err, bad[k].says));
	}
	/* contradictory steps, each message naming both keys */
	static const struct { const char *k1, *v1, *k2, *v2, *says; } pair[] = {
		{ "cont_ds_min", "0.01", "cont_ds_max", "0.001",
		  "cont_ds_min = 0.01 must not exceed cont_ds_max = 0.001" },
		{ "cont_ds", "0.001", "cont_ds_min", "0.01",
		  "cont_ds = 0.001 must not be below cont_ds_min = 0.01" },
	};
	for (size_t k = 0; k < sizeof pair / sizeof pair[0]; k++) {
		struct dc_params_prov *prov = malloc(sizeof *prov);
		assert_non_null(prov);
		dc_params_prov_init(prov);
		tu_small_case(&p);
		p.protocol = DC_PROTOCOL_CONTINUATION;
		assert_int_equal(dc_params_set(&p, prov, pair[k].k1, pair[k].v1, "the test", err),
		                 DC_OK);
		assert_int_equal(dc_params_set(&p, prov, pair[k].k2, pair[k].v2, "case.ini line 3",
		                               err), DC_OK);
		tu_params_resolve(&p);
		err[0] = '\0';
		assert_int_equal(dc_params_check_continuation(&p, prov, err), DC_EINVAL);
		assert_non_null(strstr(err, pair[k].says));
		assert_non_null(strstr(err, "from the test"));
		assert_non_null(strstr(err, "from case.ini line 3"));
		assert_int_equal(dc_experiment_create(&ex, &p, err), DC_EINVAL);
		free(prov);
	}
	tu_small_case(&p);
	p.protocol = DC_PROTOCOL_CONTINUATION;
	tu_params_resolve(&p);
	assert_int_equal(dc_experiment_create(&ex, &p, err), DC_OK);
	struct dc_step st;
	assert_int_equal(dc_experiment_next(ex, &st, err), DC_OK);
	assert_int_equal(dc_experiment_step_to(ex, 0.01, &st, err), DC_EINVAL);
	assert_non_null(strstr(err, "protocol = quasistatic"));
	struct dc_exp_state es;
	dc_experiment_get_state(ex, &es);
	assert_int_equal(dc_experiment_set_state(ex, &es, err), DC_EINVAL);
	assert_non_null(strstr(err, "does not resume"));
	dc_experiment_destroy(ex);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bordered_dense),
		cmocka_unit_test(test_inertia_dense),
		cmocka_unit_test(test_refusals),
		cmocka_unit_test(test_load_derivative_clamp),
		cmocka_unit_test(test_fold_small_sheet),
		cmocka_unit_test(test_first_cone_fold),
		cmocka_unit_test(test_barriers_small_sheet),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
