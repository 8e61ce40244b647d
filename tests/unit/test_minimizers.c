/* The two minimizers (Newton, FIRE 2.0) against each other on a small
 * sheet whose equilibrium is three-dimensional and unique:
 *
 *   R_p = 8 q0, q0 = 1 mm, h = 0.1 mm, E = 1000 MPa, clamp R_c = 2 q0
 *   lifted to z = d = 0.3 mm; a Hooke ring (R_t = 6 mm, reach 0.25 mm,
 *   k = 50 N/mm) touching the flat sheet from above, so that it pushes the
 *   sheet down where the lifted cone meets it and the outer annulus flares
 *   downwards; a small tangential force on the outer rim, modulated as
 *   2 mN (1 + cos(phi)/2), breaks the rotational symmetry.
 *
 * At d = 0.3 mm Newton reaches the same stable minimum from starts with
 * random displacements of up to 0.4 q0 (larger d, from 0.4 mm on, has
 * several minima: a test of two minimizers must not sit there).
 *
 * Also: a tiny iteration budget gives DC_MIN_MAXITER, a NaN gives
 * DC_MIN_NAN, max_travel gives DC_MIN_TRAVEL at the first iterate beyond
 * it and changes nothing when no iterate goes beyond it, constrained
 * particles never move, FIRE's time-step rule, particles entering the ring
 * stop at its lip, Newton leaves a saddle along negative curvature (a
 * buckling annulus). */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "solve/minimize.h"
#include "annulus.h"
#include "testutil.h"

static const double LIFT = 0.3;   /* clamp lift d [mm] */
static const double FTOL = 1e-9;  /* both minimizers [N] */

struct problem {
	struct dc_sheet s;
	struct dc_ring ring;
	double *f_ext;      /* 3n [N] */
	double *x_start;    /* 3n [mm] */
	struct dc_model m;
};

static int setup(void **state)
{
	struct problem *p = calloc(1, sizeof *p);
	if (!p)
		return -1;
	char err[DC_ERRLEN];
	const struct dc_sheet_params sp = { .R_p = 8.0, .q0 = 1.0, .R_c = 2.0, .E = 1000.0,
	                                    .h = 0.1, .stretch_factor = 1.0,
	                                    .bend_factor = 1.0 };
	if (dc_sheet_build(&p->s, &sp, err) != DC_OK) {
		fprintf(stderr, "%s\n", err);
		free(p);
		return -1;
	}
	const int n = p->s.n;
	p->ring = (struct dc_ring){ .R_t = 6.0, .z_t = 0.25, .reach = 0.25, .k = 50.0,
	                            .law = DC_CONTACT_HOOKE };
	p->f_ext = calloc(3 * (size_t)n, sizeof *p->f_ext);
	p->x_start = malloc(3 * (size_t)n * sizeof *p->x_start);
	if (!p->f_ext || !p->x_start)
		return -1;
	for (int i = 0; i < n; i++) {
		const double r = p->s.r0[i], ph = p->s.phi0[i];
		if (r > 7.0) {
			const double a = 2e-3 * (1.0 + 0.5 * cos(ph));
			p->f_ext[3 * i] = -a * sin(ph);
			p->f_ext[3 * i + 1] = a * cos(ph);
		}
		/* start: the clamp lifted, a straight cone down to the ring */
		double z = r <= 2.0 ? LIFT : r < 6.0 ? LIFT * (6.0 - r) / 4.0 : 0.0;
		p->x_start[3 * i] = p->s.x0[3 * i];
		p->x_start[3 * i + 1] = p->s.x0[3 * i + 1];
		p->x_start[3 * i + 2] = z;
	}
	/* One thread: the problem is far too small to gain from more, and on
	 * a loaded machine oversubscribed barriers cost milliseconds each. */
	p->m = (struct dc_model){ .sheet = &p->s, .ring = &p->ring, .f_ext = p->f_ext,
	                          .fixed = p->s.clamped, .nthreads = 1 };
	*state = p;
	return 0;
}

static int teardown(void **state)
{
	struct problem *p = *state;
	dc_sheet_free(&p->s);
	free(p->f_ext);
	free(p->x_start);
	free(p);
	return 0;
}

static double *copy_start(const struct problem *p)
{
	double *x = malloc(3 * (size_t)p->s.n * sizeof *x);
	assert_non_null(x);
	memcpy(x, p->x_start, 3 * (size_t)p->s.n * sizeof *x);
	return x;
}

/* ---- dense linear algebra on the free dofs (test-sized problems only) -- */

/* Dense copy of the Hessian at x, nc x nc row-major. */
static double *dense_hessian(const struct dc_model *m, const double *x, int *ncp)
{
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, m->sheet, m->fixed, err), DC_OK);
	assert_int_equal(dc_model_hessian(m, x, &H), DC_OK);
	double *A = tu_hess_dense(&H);
	*ncp = H.ncol;
	dc_hess_free(&H);
	return A;
}

static double dot(const double *a, const double *b, int n)
{
	double s = 0.0;
	for (int k = 0; k < n; k++)
		s += a[k] * b[k];
	return s;
}

/* A certified lower bound on the smallest eigenvalue of A (0 if A is not
 * positive definite): inverse iteration with the factor F of A (left in F;
 * G is scratch of the same size) estimates
 * lambda_min (the Rayleigh quotient mu is an upper bound), then a
 * successful Cholesky factorization of A - sigma I, sigma = 0.9 mu (halved
 * until it succeeds), proves lambda_min > sigma (up to the factorization's
 * backward error, ~ n eps |A| = 1e-10 here).  *mu_out gets mu. */
static double lambda_min_bound(const double *A, int n, double *F, double *G,
                               double *mu_out)
{
	double *v = malloc((size_t)n * sizeof *v), *Av = malloc((size_t)n * sizeof *Av);
	assert_non_null(v);
	assert_non_null(Av);
	double mu = 0.0;
	if (tu_dense_cholesky(A, 0.0, n, F) != 0) {
		*mu_out = NAN;
		free(v);
		free(Av);
		return 0.0;
	}
	for (int k = 0; k < n; k++)
		v[k] = 1.0 + 0.5 * sin(1.7 * k);
	for (int it = 0; it < 500; it++) {
		tu_dense_chol_solve(F, n, v);
		const double nv = sqrt(dot(v, v, n));
		for (int k = 0; k < n; k++)
			v[k] /= nv;
		for (int r = 0; r < n; r++)
			Av[r] = dot(A + (size_t)r * n, v, n);
		const double mu_new = dot(v, Av, n);
		const int done = it > 5 && fabs(mu_new - mu) <= 1e-10 * mu_new;
		mu = mu_new;
		if (done)
			break;
	}
	*mu_out = mu;
	double sigma = 0.9 * mu;
	while (sigma > 1e-12 * mu && tu_dense_cholesky(A, sigma, n, G) != 0)
		sigma *= 0.5;
	free(v);
	free(Av);
	return sigma > 1e-12 * mu ? sigma : 0.0;
}

/* ---- helpers on configurations ---------------------------------------- */

static double max_particle_diff(int n, const double *a, const double *b)
{
	double m2 = 0.0;
	for (int i = 0; i < n; i++) {
		double s = 0.0;
		for (int c = 0; c < 3; c++)
			s += (a[3 * i + c] - b[3 * i + c]) * (a[3 * i + c] - b[3 * i + c]);
		if (s > m2)
			m2 = s;
	}
	return sqrt(m2);
}

/* Forces at x gathered on the free dofs (order of dc_hess: free particles
 * by index), and their Euclidean norm. */
static double free_forces(const struct dc_model *m, const double *x, double *g,
                          struct dc_energy *e)
{
	const int n = m->sheet->n;
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_non_null(f);
	dc_model_eval(m, x, f, e);
	int q = 0;
	for (int i = 0; i < n; i++)
		if (!m->fixed[i]) {
			for (int c = 0; c < 3; c++)
				g[3 * q + c] = f[3 * i + c];
			q++;
		}
	free(f);
	return sqrt(dot(g, g, 3 * q));
}

/* The reported residual and energy are those of the returned x. */
static void assert_report_matches(const struct dc_model *m, const double *x,
                                  const struct dc_min_result *r)
{
	double *f = malloc(3 * (size_t)m->sheet->n * sizeof *f);
	assert_non_null(f);
	struct dc_energy e;
	dc_model_eval(m, x, f, &e);
	const double res = dc_model_residual(m, f);
	assert_true(fabs(r->residual - res) <= 1e-12 * res + 1e-300);
	assert_true(fabs(r->energy - e.total) <= 1e-12 * fabs(e.total));
	free(f);
}

/* ---- tests ------------------------------------------------------------ */

/* Both minimizers stop at points x_N, x_F with free forces f_N, f_F.
 * Bound: let x* be the minimum and H >= lambda I (lambda > 0) on the
 * segments from x* to x_N and x_F.  Then f(x) = -int_0^1 H(x* + t (x - x*))
 * dt (x - x*), and an average of symmetric matrices >= lambda I is >= lambda
 * I, so |x - x*|_2 <= |f(x)|_2 / lambda, and
 *   max_i |x_F,i - x_N,i| <= |x_F - x_N|_2 <= (|f_F|_2 + |f_N|_2) / lambda.
 * The stopping rule bounds the largest per-particle force (residual <
 * ftol), not the 2-norm: |f|_2 <= sqrt(n_free) ftol, so a per-particle
 * bound of ftol / lambda would not follow (every particle's error takes
 * contributions from all forces); the test uses the measured |f|_2.
 * Energy: strong convexity gives 0 <= E(x) - E(x*) <= |f(x)|_2^2 / (2
 * lambda), so |E_F - E_N| <= (|f_F|^2 + |f_N|^2) / (2 lambda), plus the
 * rounding of the two energy sums, each <= n_terms eps sum |E_term|.
 * lambda is a certified lower bound on the Hessian's smallest eigenvalue at
 * x_N; over the ~1e-7 mm between the points H changes by ~k/q0 * 1e-7 =
 * 4e-6 N/mm, negligible against lambda.  As a sharper check, to first order
 * x_F - x_N = -H^-1 (f_F - f_N): the measured difference must match it up
 * to the second-order remainder, ~ |E'''| |dx|^2 / lambda with |E'''| ~ 2k/q0
 * = 87 N/mm^2, i.e. ~2 % of |dx| at |dx| ~ 1e-6 mm (allowed: 5 %, plus
 * 1e-11 mm for the rounding of the forces, ~1e-14 N, over lambda). */
static void test_same_equilibrium(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	double *xn = copy_start(p), *xf = copy_start(p);

	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = FTOL;
	struct dc_min_result rn;
	assert_int_equal(dc_newton_minimize(w, m, xn, &no, &rn, err), DC_OK);
	dc_newton_destroy(w);
	assert_int_equal(rn.outcome, DC_MIN_CONVERGED);
	assert_int_equal(rn.stable, 1);
	assert_true(rn.residual < FTOL);

	struct dc_fire_opts fo;
	dc_fire_defaults(&fo);
	fo.ftol = FTOL;
	struct dc_min_result rf;
	assert_int_equal(dc_fire_minimize(m, xf, &fo, &rf, err), DC_OK);
	assert_int_equal(rf.outcome, DC_MIN_CONVERGED);
	assert_int_equal(rf.stable, -1);
	assert_true(rf.residual < FTOL);
	assert_report_matches(m, xn, &rn);
	assert_report_matches(m, xf, &rf);

	/* the equilibrium is 3D and not axisymmetric: the ring presses the
	 * sheet down and the rim's height varies around it */
	struct dc_energy e;
	double *fn = malloc(3 * (size_t)n * sizeof *fn);
	assert_non_null(fn);
	dc_model_eval(m, xn, fn, &e);
	double zlo = INFINITY, rim_lo = INFINITY, rim_hi = -INFINITY;
	for (int i = 0; i < n; i++) {
		zlo = fmin(zlo, xn[3 * i + 2]);
		if (p->s.r0[i] > 7.5) {
			rim_lo = fmin(rim_lo, xn[3 * i + 2]);
			rim_hi = fmax(rim_hi, xn[3 * i + 2]);
		}
	}
	assert_true(e.n_contact >= 6);
	assert_true(zlo < -0.05);
	assert_true(rim_hi - rim_lo > 0.01);
	free(fn);

	/* the bound */
	int nc;
	double *A = dense_hessian(m, xn, &nc);
	double *F = malloc((size_t)nc * nc * sizeof *F);
	double *G = malloc((size_t)nc * nc * sizeof *G);
	double *gn = malloc((size_t)nc * sizeof *gn), *gf = malloc((size_t)nc * sizeof *gf);
	assert_non_null(F);
	assert_non_null(G);
	assert_non_null(gn);
	assert_non_null(gf);
	double mu;
	const double lam = lambda_min_bound(A, nc, F, G, &mu);
	assert_true(lam > 0.0);
	struct dc_energy en, ef;
	const double fn2 = free_forces(m, xn, gn, &en);
	const double ff2 = free_forces(m, xf, gf, &ef);
	const double dx = max_particle_diff(n, xn, xf);
	const double dx_bound = (fn2 + ff2) / lam;
	const double n_terms = p->s.bonds.n + p->s.trip.n + 2.0 * n;
	const double round = 2.0 * n_terms * DBL_EPSILON
	                     * (fabs(en.stretch) + fabs(en.bend) + fabs(en.contact)
	                        + fabs(en.external));
	const double dE = fabs(rf.energy - rn.energy);
	const double dE_bound = (fn2 * fn2 + ff2 * ff2) / (2.0 * lam) + round;

	/* first-order prediction: H (x_F - x_N) = -(f_F - f_N), F = chol(H) */
	for (int k = 0; k < nc; k++)
		gf[k] = gn[k] - gf[k];
	tu_dense_chol_solve(F, nc, gf);
	double pred_err = 0.0, dx2 = 0.0;
	for (int i = 0, q = 0; i < n; i++) {
		if (m->fixed[i])
			continue;
		for (int c = 0; c < 3; c++) {
			const double d = xf[3 * i + c] - xn[3 * i + c];
			dx2 += d * d;
			pred_err += (d - gf[3 * q + c]) * (d - gf[3 * q + c]);
		}
		q++;
	}
	dx2 = sqrt(dx2);
	pred_err = sqrt(pred_err);

	print_message("  Newton: %d iterations (%d shifted), residual %.3g N, E = %.15g mJ\n",
	              rn.iterations, rn.n_shifted, rn.residual, rn.energy);
	print_message("  FIRE:   %d iterations, residual %.3g N, E = %.15g mJ\n",
	              rf.iterations, rf.residual, rf.energy);
	print_message("  lambda_min: estimate %.4g, certified > %.4g N/mm; "
	              "|f_N|_2 = %.3g, |f_F|_2 = %.3g N\n", mu, lam, fn2, ff2);
	print_message("  max particle difference %.3g mm (bound %.3g), |dx|_2 %.3g, "
	              "|dx + H^-1 df|_2 %.3g\n", dx, dx_bound, dx2, pred_err);
	print_message("  |E_F - E_N| = %.3g mJ (bound %.3g, of which rounding %.3g)\n",
	              dE, dE_bound, round);
	assert_true(dx <= dx_bound);
	assert_true(dE <= dE_bound);
	assert_true(pred_err <= 0.05 * dx2 + 1e-11);

	/* constrained particles did not move, not even by rounding */
	for (int i = 0; i < n; i++)
		if (m->fixed[i])
			for (int c = 0; c < 3; c++) {
				assert_true(xn[3 * i + c] == p->x_start[3 * i + c]);
				assert_true(xf[3 * i + c] == p->x_start[3 * i + c]);
			}
	free(A);
	free(F);
	free(G);
	free(gn);
	free(gf);
	free(xn);
	free(xf);
}

/* Newton with its steps by conjugate gradients on an earlier factorization
 * (pcg_max) reaches the same certified equilibrium as with a factorization
 * at every iteration: both converged and stable, the CG path taken, and
 * the positions within the bound (|f_N|_2 + |f_C|_2) / lambda_min that two
 * points with these residuals near one strictly convex minimum obey. */
static void test_pcg_same_equilibrium(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	double *xn = copy_start(p), *xc = copy_start(p);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = FTOL;
	struct dc_min_result rn, rc;
	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	assert_int_equal(dc_newton_minimize(w, m, xn, &no, &rn, err), DC_OK);
	dc_newton_destroy(w);
	no.pcg_max = 50;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	assert_int_equal(dc_newton_minimize(w, m, xc, &no, &rc, err), DC_OK);
	dc_newton_destroy(w);
	assert_int_equal(rn.outcome, DC_MIN_CONVERGED);
	assert_int_equal(rc.outcome, DC_MIN_CONVERGED);
	assert_int_equal(rn.stable, 1);
	assert_int_equal(rc.stable, 1);
	assert_int_equal(rn.n_cg, 0);
	assert_true(rc.n_cg > 0);
	assert_true(rc.n_reused > 0);
	assert_report_matches(m, xc, &rc);

	int nc;
	double *A = dense_hessian(m, xn, &nc);
	double *F = malloc((size_t)nc * nc * sizeof *F);
	double *G = malloc((size_t)nc * nc * sizeof *G);
	double *g = malloc((size_t)nc * sizeof *g);
	assert_non_null(F);
	assert_non_null(G);
	assert_non_null(g);
	double mu;
	const double lam = lambda_min_bound(A, nc, F, G, &mu);
	assert_true(lam > 0.0);
	struct dc_energy e;
	const double fn2 = free_forces(m, xn, g, &e);
	const double fc2 = free_forces(m, xc, g, &e);
	const double dx = max_particle_diff(n, xn, xc);
	print_message("  direct: %d iterations, %d factorizations; CG: %d iterations, "
	              "%d factorizations, %d on an earlier one, %d CG iterations\n",
	              rn.iterations, rn.factorizations, rc.iterations, rc.factorizations,
	              rc.n_reused, rc.n_cg);
	print_message("  max particle difference %.3g mm (bound %.3g)\n", dx, (fn2 + fc2) / lam);
	assert_true(dx <= (fn2 + fc2) / lam);
	free(A);
	free(F);
	free(G);
	free(g);
	free(xn);
	free(xc);
}

/* A particle that a Newton step brings into the Hooke ring from out of
 * reach stops at the lip (newton.c, trial: min(1e-9 reach, 0.1 ftol / k)
 * inside, here 2e-12 mm), where the next iterate's Hessian holds its contact; the
 * straight step of a Hessian that knows nothing of the ring there would
 * sink it as deep as the linear model goes.  One iteration at a time
 * from the start, to the certified minimum: every particle out of reach
 * before an iteration and in reach after it lies within that depth of the
 * lip (to the round-off of dc_ring_place, 1e-15 mm here), and some do (the
 * check is not vacuous). */
static void test_entry_at_lip(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	double *x = copy_start(p);
	int *in = malloc((size_t)n * sizeof *in);
	assert_non_null(in);
	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = FTOL;
	no.max_iter = 1;
	struct dc_min_result r = { .outcome = DC_MIN_MAXITER };
	int entries = 0, calls = 0;
	double deepest = 0.0;
	while (r.outcome == DC_MIN_MAXITER && calls < 200) {
		double dist;
		for (int i = 0; i < n; i++)
			in[i] = dc_ring_normal(&p->ring, x + 3 * i, &dist, NULL);
		assert_int_equal(dc_newton_minimize(w, m, x, &no, &r, err), DC_OK);
		calls++;
		for (int i = 0; i < n; i++)
			if (!in[i] && dc_ring_normal(&p->ring, x + 3 * i, &dist, NULL)) {
				entries++;
				if (p->ring.reach - dist > deepest)
					deepest = p->ring.reach - dist;
			}
	}
	dc_newton_destroy(w);
	print_message("  %d Newton calls of one iteration, %d entries into the ring, "
	              "deepest %.3g mm (reach %.3g mm)\n", calls, entries, deepest,
	              p->ring.reach);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	assert_int_equal(r.stable, 1);
	assert_true(entries > 0);
	assert_true(deepest <= fmin(1e-9 * p->ring.reach, 0.1 * FTOL / p->ring.k) + 1e-15);
	free(in);
	free(x);
}

static void test_tiny_budget(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	char err[DC_ERRLEN];
	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	const int budgets[] = { 0, 1, 3 };
	for (size_t b = 0; b < sizeof budgets / sizeof budgets[0]; b++) {
		double *x = copy_start(p);
		struct dc_newton_opts no;
		dc_newton_defaults(&no);
		no.ftol = FTOL;
		no.max_iter = budgets[b];
		struct dc_min_result r;
		assert_int_equal(dc_newton_minimize(w, m, x, &no, &r, err), DC_OK);
		assert_int_equal(r.outcome, DC_MIN_MAXITER);
		assert_true(r.iterations <= budgets[b]);   /* max_iter: the cap the minimizer enforces */
		assert_true(isfinite(r.residual) && r.residual >= FTOL);
		assert_report_matches(m, x, &r);

		memcpy(x, p->x_start, 3 * (size_t)p->s.n * sizeof *x);
		struct dc_fire_opts fo;
		dc_fire_defaults(&fo);
		fo.ftol = FTOL;
		fo.max_iter = 10 * budgets[b];
		assert_int_equal(dc_fire_minimize(m, x, &fo, &r, err), DC_OK);
		assert_int_equal(r.outcome, DC_MIN_MAXITER);
		assert_int_equal(r.iterations, fo.max_iter);
		assert_true(isfinite(r.residual) && r.residual >= FTOL);
		assert_true(r.stable == -1);
		assert_report_matches(m, x, &r);
		free(x);
	}
	dc_newton_destroy(w);
}

/* max_travel: with a bound no iterate reaches, the minimization is the one
 * without a bound, bit for bit (the same path twice in one process); with
 * half the distance the solution lies from the start, it stops
 * (DC_MIN_TRAVEL) at an iterate beyond that half, the first such iterate of
 * that same path (so after no more iterations than the path without a
 * bound), and reports that iterate. */
static void test_travel(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = FTOL;
	struct dc_min_result r0, r;
	double *x0 = copy_start(p), *x = copy_start(p);
	assert_int_equal(dc_newton_minimize(w, m, x0, &no, &r0, err), DC_OK);
	assert_int_equal(r0.outcome, DC_MIN_CONVERGED);
	const double D = max_particle_diff(n, x0, p->x_start);
	assert_true(D > 0.0);

	no.max_travel = 1e3;   /* mm: the sheet is 16 mm across */
	assert_int_equal(dc_newton_minimize(w, m, x, &no, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	assert_int_equal(r.iterations, r0.iterations);
	assert_memory_equal(x, x0, 3 * (size_t)n * sizeof *x);

	memcpy(x, p->x_start, 3 * (size_t)n * sizeof *x);
	no.max_travel = 0.5 * D;
	assert_int_equal(dc_newton_minimize(w, m, x, &no, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_TRAVEL);
	assert_string_equal(dc_min_outcome_name(r.outcome), "left-the-start");
	/* the same deterministic path as r0's in this process, cut where it
	 * first leaves max_travel (after at least one step): on any CPU */
	assert_true(r.iterations >= 1 && r.iterations <= r0.iterations);
	assert_true(max_particle_diff(n, x, p->x_start) > no.max_travel);
	assert_true(r.stable == -1);
	assert_report_matches(m, x, &r);
	print_message("max_travel: converged in %d iterations %.3g mm from the start; with "
	              "max_travel %.3g mm stopped after %d at %.3g mm\n", r0.iterations, D,
	              no.max_travel, r.iterations, max_particle_diff(n, x, p->x_start));
	free(x0);
	free(x);
	dc_newton_destroy(w);
}

static void test_nan_start(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	int bad = -1;   /* a free particle on the rim */
	for (int i = 0; i < n && bad < 0; i++)
		if (!m->fixed[i] && p->s.r0[i] > 7.5)
			bad = i;
	assert_true(bad >= 0);
	double *x = copy_start(p);
	x[3 * bad + 1] = NAN;

	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, m, x, &no, &r, err), DC_OK);
	dc_newton_destroy(w);
	assert_int_equal(r.outcome, DC_MIN_NAN);
	assert_int_equal(r.iterations, 0);

	struct dc_fire_opts fo;
	dc_fire_defaults(&fo);
	assert_int_equal(dc_fire_minimize(m, x, &fo, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_NAN);
	assert_int_equal(r.iterations, 0);
	assert_true(isnan(r.residual));

	/* neither touched the configuration */
	for (int i = 0; i < 3 * n; i++)
		if (i != 3 * bad + 1)
			assert_true(x[i] == p->x_start[i]);
	free(x);
}

/* A time step far beyond stability and no step cap: the positions overflow
 * within a few steps.  FIRE must say so and leave x at the last finite
 * configuration, with its energy and residual reported. */
static void test_fire_nan_midway(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	char err[DC_ERRLEN];
	double *x = copy_start(p);
	struct dc_fire_opts fo;
	dc_fire_defaults(&fo);
	fo.dt = 1e6;
	fo.dt_max = 1e7;
	fo.max_step = 1e300;
	fo.max_iter = 1000;
	struct dc_min_result r;
	assert_int_equal(dc_fire_minimize(m, x, &fo, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_NAN);
	/* the NaN came before the budget (max_iter = 1000, a cap) ran out */
	assert_true(r.iterations >= 1 && r.iterations < 1000);
	for (int i = 0; i < 3 * p->s.n; i++)
		assert_true(isfinite(x[i]));
	assert_true(isfinite(r.residual) && isfinite(r.energy));
	assert_report_matches(m, x, &r);
	free(x);
}

/* Extra constraints (a rim sector and a few interior particles) hold. */
static void test_constrained_do_not_move(void **state)
{
	struct problem *p = *state;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	unsigned char *fixed = malloc((size_t)n);
	assert_non_null(fixed);
	int n_extra = 0;
	for (int i = 0; i < n; i++) {
		const double r = p->s.r0[i], ph = p->s.phi0[i];
		fixed[i] = p->s.clamped[i] || (r > 7.0 && cos(ph) > 0.8)
		           || (r > 3.5 && r < 4.5 && sin(ph) > 0.9);
		n_extra += fixed[i] && !p->s.clamped[i];
	}
	assert_true(n_extra >= 5);
	struct dc_model m = p->m;
	m.fixed = fixed;
	double *xn = copy_start(p), *xf = copy_start(p);

	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, &m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, &m, xn, &no, &r, err), DC_OK);
	dc_newton_destroy(w);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);

	struct dc_fire_opts fo;
	dc_fire_defaults(&fo);
	fo.max_iter = 500;
	assert_int_equal(dc_fire_minimize(&m, xf, &fo, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_MAXITER);

	double moved = 0.0;
	for (int i = 0; i < n; i++)
		for (int c = 0; c < 3; c++) {
			if (fixed[i]) {
				assert_true(xn[3 * i + c] == p->x_start[3 * i + c]);
				assert_true(xf[3 * i + c] == p->x_start[3 * i + c]);
			} else {
				moved = fmax(moved, fabs(xf[3 * i + c] - p->x_start[3 * i + c]));
			}
		}
	assert_true(moved > 1e-3);   /* the free ones did move */
	free(fixed);
	free(xn);
	free(xf);
}

/* dt <= 0 means dt = 0.1 sqrt(mass / (2k)), dt_max = 4 dt, dt_min = 0.02 dt:
 * the explicit values give the very same trajectory.  A converged start
 * takes no step; bad options are refused with a message. */
static void test_fire_options(void **state)
{
	struct problem *p = *state;
	const struct dc_model *m = &p->m;
	const int n = p->s.n;
	char err[DC_ERRLEN];
	double *xa = copy_start(p), *xb = copy_start(p);
	struct dc_fire_opts fo;
	dc_fire_defaults(&fo);
	assert_true(fo.dt <= 0.0 && fo.dt_max <= 0.0 && fo.dt_min <= 0.0);
	fo.mass = 3.0;
	fo.max_iter = 300;
	struct dc_min_result ra, rb;
	assert_int_equal(dc_fire_minimize(m, xa, &fo, &ra, err), DC_OK);
	fo.dt = 0.1 * sqrt(fo.mass / (2.0 * p->s.bonds.k));
	fo.dt_max = 4.0 * fo.dt;
	fo.dt_min = 0.02 * fo.dt;
	assert_int_equal(dc_fire_minimize(m, xb, &fo, &rb, err), DC_OK);
	assert_int_equal(ra.iterations, rb.iterations);
	assert_true(ra.energy == rb.energy);
	assert_memory_equal(xa, xb, 3 * (size_t)n * sizeof *xa);

	/* already converged: no step */
	dc_fire_defaults(&fo);
	fo.ftol = 1e3;
	memcpy(xa, p->x_start, 3 * (size_t)n * sizeof *xa);
	assert_int_equal(dc_fire_minimize(m, xa, &fo, &ra, err), DC_OK);
	assert_int_equal(ra.outcome, DC_MIN_CONVERGED);
	assert_int_equal(ra.iterations, 0);
	assert_memory_equal(xa, p->x_start, 3 * (size_t)n * sizeof *xa);

	dc_fire_defaults(&fo);
	fo.mass = 0.0;
	err[0] = '\0';
	assert_int_equal(dc_fire_minimize(m, xa, &fo, &ra, err), DC_EINVAL);
	assert_non_null(strstr(err, "mass"));
	dc_fire_defaults(&fo);
	fo.dt_max = 1e-6;
	fo.dt_min = 1e-3;
	err[0] = '\0';
	assert_int_equal(dc_fire_minimize(m, xa, &fo, &ra, err), DC_EINVAL);
	assert_non_null(strstr(err, "dt_max"));
	free(xa);
	free(xb);
}

/* The buckling annulus (annulus.h): its compressed flat state is a saddle.
 * From the rippled flat start the shifted Newton step alone leaves the
 * saddle slowly (its unstable component grows by about 1 + |mu| / lambda
 * an iteration); the negative-curvature step leaves it at once.  How much
 * work that saves is a performance figure that depends on the rounding
 * path (iterations and factorizations differ between OpenBLAS kernels on
 * one machine: 60 to 85 and 79 to 117): bench/bench_escape prints it and
 * docs/performance.md gives it; no count is asserted.  Asserted, the same
 * on every path: a certified minimum (force < ftol, the dense Hessian's
 * smallest eigenvalue bounded away from 0), buckled (max |z| > 0.1 mm
 * against the 1 um ripple; the minimum has 0.34 mm, the flat state 0),
 * reached through at least one negative-curvature step (the feature under
 * test was taken: a path from the flat start to the buckled minimum
 * passes the saddle, where the Hessian is indefinite on every path), and
 * the minimum found on every kernel: its energy E_REF (2.07043763814 mJ
 * under the Prescott, Haswell, SkylakeX and Cooperlake kernels alike, to
 * the 12 digits printed) within |f|_2^2 / (2 lambda_min), the energy above
 * the minimum of a point with these forces near it, plus 1e-11 E_REF for
 * those 12 digits and the sum's rounding: the same minimum on every path,
 * not only a minimum. */
static void test_buckling_escape(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct tu_annulus a;
	assert_int_equal(tu_annulus_build(&a, err), DC_OK);
	const int n = a.s.n;
	double *x = a.x;

	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, &a.m, err), DC_OK);
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = FTOL;
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, &a.m, x, &no, &r, err), DC_OK);
	dc_newton_destroy(w);
	double zmax = 0.0;
	for (int i = 0; i < n; i++)
		zmax = fmax(zmax, fabs(x[3 * i + 2]));
	int nc;
	double *A = dense_hessian(&a.m, x, &nc);
	double *F = malloc((size_t)nc * nc * sizeof *F), *G = malloc((size_t)nc * nc * sizeof *G);
	assert_non_null(F);
	assert_non_null(G);
	double mu;
	const double lmin = lambda_min_bound(A, nc, F, G, &mu);
	const double E_REF = 2.07043763814;   /* mJ */
	double *g = malloc((size_t)nc * sizeof *g);
	assert_non_null(g);
	struct dc_energy e;
	const double fn = free_forces(&a.m, x, g, &e);
	const double dE_bound = fn * fn / (2.0 * lmin) + 1e-11 * E_REF;
	print_message("  buckled annulus: %d iterations (%d shifted, %d along negative "
	              "curvature), %d factorizations, max |z| %.3f mm, lambda_min > %.3g "
	              "(Rayleigh %.3g) N/mm, E - E_REF %.3g mJ (bound %.3g)\n", r.iterations,
	              r.n_shifted, r.n_negcurv, r.factorizations, zmax, lmin, mu,
	              r.energy - E_REF, dE_bound);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	assert_int_equal(r.stable, 1);
	assert_true(r.residual < FTOL);
	assert_report_matches(&a.m, x, &r);
	assert_true(lmin > 0.0);
	assert_true(zmax > 0.1);
	assert_true(r.n_negcurv >= 1);
	assert_true(lmin > 0.0 && fabs(r.energy - E_REF) <= dE_bound);
	free(g);
	free(A);
	free(F);
	free(G);
	tu_annulus_free(&a);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_equilibrium),
		cmocka_unit_test(test_pcg_same_equilibrium),
		cmocka_unit_test(test_entry_at_lip),
		cmocka_unit_test(test_tiny_budget),
		cmocka_unit_test(test_travel),
		cmocka_unit_test(test_nan_start),
		cmocka_unit_test(test_fire_nan_midway),
		cmocka_unit_test(test_constrained_do_not_move),
		cmocka_unit_test(test_fire_options),
		cmocka_unit_test(test_buckling_escape),
	};
	return cmocka_run_group_tests_name("minimizers", tests, setup, teardown);
}
