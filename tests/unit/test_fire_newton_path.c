/* Equal physics (issue #6, item 4): the quasi-static experiment run once
 * with solver = newton and once with solver = fire follows the same branch,
 * load step by load step, to within what the two residuals allow.
 *
 * The sheet is tu_small_case's, as in test_damped.c (R_p = 6, R_r = 4, R_c = 2,
 * h = 0.05 mm, q0 = 0.5 mm, 517 particles, 456 free), eps 0 -> 0.04 in 4
 * steps: the clamp climbs 0.08 mm, the sheet touches the ring with 11-16
 * particles and has neither wrinkles nor cones, so the branch is smooth and
 * the equilibria are strict minima (positive definite Hessians, asserted).
 * Each run starts every step from its own previous equilibria (the
 * predictor), so the two paths are independent.
 *
 * Tolerances.  ftol = 1e-8 N, the default of `dcone run`: FIRE reaches it
 * here in 3700-5400 steps per load step (about a second for all four), so
 * the test checks FIRE at the tolerance runs use; fire_max_iter = 20000
 * leaves a factor of almost 4 and bounds the test's time should FIRE stop
 * converging.  Contact law Hertz, whose stiffness is continuous at first
 * contact.  With Hooke (the default), FIRE does not converge on this sheet:
 * without a ramp a particle at the edge of the contact makes it chatter
 * (docs/model.md, "Contact law"; residual 1.2e-5 to 1.7e-5 N after 1e5
 * steps in three of the four load steps), and with the damped protocol's
 * ramp (1e-5 h = 5e-7 mm, below the largest penetration, 1.2e-6 mm) the
 * residual still stays at 3e-6 to 2e-5 N after 5e4 steps per load step.
 *
 * Bound on the positions.  Let x* be the exact minimum near x_N (Newton)
 * and x_F (FIRE), and f(x) the free forces.  f(x) = -Hbar (x - x*), Hbar =
 * int_0^1 H(x* + t (x - x*)) dt, so |x - x*|_2 <= |f(x)|_2 / lambda_min(Hbar)
 * and
 *   |x_F - x_N|_2 <= (|f_N|_2 + |f_F|_2) / lambda_min(Hbar).
 * lambda_min is concave in the matrix, so if H varied linearly between the
 * two endpoints, lambda_min(Hbar) >= lambda := min(lambda_N, lambda_F), the
 * certified lower bounds on the smallest eigenvalues of the Hessians at x_N
 * and x_F (x* lies within |f_N|_2 / lambda <= 0.07 |x_F - x_N| of x_N).
 * What that neglects is the curvature of H(t) along the segment, of second
 * order in |x_F - x_N| (the fourth derivatives of E; the Hertz stiffness,
 * concave in delta, bends H(t) upwards, the safe way); the factor 2
 * allows it to lower lambda by up to half:
 *   |x_F - x_N|_2 <= 2 (|f_N|_2 + |f_F|_2) / lambda.
 * It is generous: lambda_N and lambda_F agree to 2e-5 (H barely changes
 * between the endpoints), and the measured ratio stays below 1/2.
 *
 * Bound on the clamp force F = -sum_c f_z,c (c over the clamped particles,
 * at the same place in both runs).  Its gradient with respect to the free
 * dofs is w = sum_c H[z_c, free], the rows of the full Hessian that couple
 * the clamp's z to the free dofs, and
 *   F_F - F_N = int_0^1 w(t) . dx dt = wbar . dx + O(|dx|^3),
 * dx = x_F - x_N, wbar = (w_N + w_F)/2 (trapezoid).  Two bounds follow:
 *   |F_F - F_N| <= |wbar|_2 |dx|_2 <= |wbar|_2 2 (|f_N|_2 + |f_F|_2) / lambda
 * (Cauchy-Schwarz and the bound above), and, since dx = -Hbar^-1 (f_F - f_N)
 * exactly for the mean Hessian Hbar over the segment, with Hbar ~ H_N,
 *   |F_F - F_N| = |(Hbar^-1 wbar) . (f_F - f_N)| <= 2 |H_N^-1 wbar|_2 |f_F - f_N|_2,
 * H_N^-1 wbar being minus the sensitivity dx/dd of the equilibrium to the
 * clamp's height; the factor 2 again for the change of H and w along the
 * segment.
 * Both are asserted, and so is F_F - F_N = wbar . dx to 1e-3 (measured: to
 * 1e-7), which shows that w is right and the bounds not vacuous.
 *
 * Contacts.  A particle's penetration delta = reach - dist moves by at most
 * its displacement, so the contact sets are the same when every particle's
 * |delta| exceeds its |x_F,i - x_N,i|; the test prints that margin and
 * asserts the same n_contact.
 *
 * Each run's quantities are taken in its own experiment's model, so that
 * the test also checks that both build the same one: with bend_factor
 * 1.001 for the FIRE run only, the second force bound fails (ratio 3.1 at
 * eps = 0.01), with 1.02 the position bound (ratio 1.27). */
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

#include "dcone/experiment.h"
#include "solve/minimize.h"
#include "dcone/params.h"

#include "smallcase.h"

static const double FTOL = 1e-8;        /* [N] both solvers */
static const long FIRE_MAX_ITER = 20000;

static void small_params(struct dc_params *p, int solver)
{
	tu_small_case(p);
	p->steps = 4;
	p->contact_law = DC_CONTACT_HERTZ;
	p->solver = solver;
	p->ftol = FTOL;
	p->fire_max_iter = FIRE_MAX_ITER;
	tu_params_resolve(p);
}

/* The forces at x on the free dofs into g (free particles by index, the
 * order of dc_hess); returns |g|_2. */
static double free_forces(const struct dc_model *m, const double *x, double *g)
{
	const int n = m->sheet->n;
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_non_null(f);
	struct dc_energy e;
	assert_int_equal(dc_model_eval(m, x, f, &e), DC_OK);
	double s = 0.0;
	for (int i = 0, q = 0; i < n; i++)
		if (!m->fixed[i]) {
			for (int c = 0; c < 3; c++) {
				g[3 * q + c] = f[3 * i + c];
				s += f[3 * i + c] * f[3 * i + c];
			}
			q++;
		}
	free(f);
	return sqrt(s);
}

/* w (3n, zero on the clamp) += dF/dx_free at x: the sum of the clamped
 * particles' z rows of the full Hessian (no particle constrained), over
 * the free columns. */
static void add_clamp_gradient(const struct dc_model *m, const double *x, double *w)
{
	const int n = m->sheet->n;
	const unsigned char *clamped = m->fixed;
	char err[DC_ERRLEN];
	unsigned char *none = calloc((size_t)n, 1);
	assert_non_null(none);
	struct dc_model full = *m;
	full.fixed = none;
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, m->sheet, none, err), DC_OK);
	assert_int_equal(dc_model_hessian(&full, x, &H), DC_OK);
	for (int c = 0; c < H.ncol; c++)   /* no constraint: dof k is coordinate k */
		for (long q = H.colp[c]; q < H.colp[c + 1]; q++) {
			const int r = H.rowi[q];
			if (clamped[r / 3] && r % 3 == 2 && !clamped[c / 3])
				w[c] += H.val[q];
			if (clamped[c / 3] && c % 3 == 2 && !clamped[r / 3])
				w[r] += H.val[q];
		}
	dc_hess_free(&H);
	free(none);
}

static double norm2(const double *a, size_t n)
{
	double s = 0.0;
	for (size_t k = 0; k < n; k++)
		s += a[k] * a[k];
	return sqrt(s);
}

/* Smallest |delta_i| - |x_F,i - x_N,i| over the particles near the ring:
 * > 0 means the two contact sets are provably equal. */
static double contact_margin(const struct dc_ring *r, int n, const double *xn,
                             const double *xf)
{
	double margin = INFINITY;
	for (int i = 0; i < n; i++) {
		const double *p = xn + 3 * i;
		const double s = sqrt(p[0] * p[0] + p[1] * p[1]);
		const double dist = hypot(s - r->R_t, p[2] - r->z_t);
		double d2 = 0.0;
		for (int c = 0; c < 3; c++)
			d2 += (xf[3 * i + c] - p[c]) * (xf[3 * i + c] - p[c]);
		margin = fmin(margin, fabs(r->reach - dist) - sqrt(d2));
	}
	return margin;
}

static void test_same_path(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_params pn, pf;
	small_params(&pn, DC_SOLVER_NEWTON);
	small_params(&pf, DC_SOLVER_FIRE);
	struct dc_experiment *exn = NULL, *exf = NULL;
	if (dc_experiment_create(&exn, &pn, err) != DC_OK ||
	    dc_experiment_create(&exf, &pf, err) != DC_OK)
		fail_msg("%s", err);
	/* each run's quantities in its own model (see the top) */
	const struct dc_model m = tu_model_of(exn), mf = tu_model_of(exf);
	const int n = m.sheet->n;
	const size_t n3 = 3 * (size_t)n;
	int nfree = 0;
	for (int i = 0; i < n; i++)
		nfree += !m.fixed[i];
	const size_t nf3 = 3 * (size_t)nfree;
	double *dx = malloc(n3 * sizeof *dx), *w = malloc(n3 * sizeof *w);
	double *gn = malloc(nf3 * sizeof *gn), *gf = malloc(nf3 * sizeof *gf);
	double *u = malloc(nf3 * sizeof *u);
	assert_non_null(dx);
	assert_non_null(w);
	assert_non_null(gn);
	assert_non_null(gf);
	assert_non_null(u);
	print_message("hertz contact, %d particles (%d free), ftol %.0e N, "
	              "fire_max_iter %ld\n", n, nfree, FTOL, FIRE_MAX_ITER);
	double worst_x = 0.0, worst_F = 0.0, worst_Fs = 0.0;
	for (int k = 0; k <= pn.steps; k++) {
		struct dc_step sn, sf;
		if (dc_experiment_next(exn, &sn, err) != DC_OK ||
		    dc_experiment_next(exf, &sf, err) != DC_OK)
			fail_msg("step %d: %s", k, err);
		assert_int_equal(sn.converged, 1);
		assert_int_equal(sf.converged, 1);
		if (k == 0)   /* the flat sheet, exact in both */
			continue;
		assert_int_equal(sn.stable, 1);
		const double *xn = dc_experiment_positions(exn);
		const double *xf = dc_experiment_positions(exf);
		for (size_t q = 0; q < n3; q++)
			dx[q] = xf[q] - xn[q];
		for (int i = 0; i < n; i++)   /* the clamp is at the same place */
			if (m.fixed[i])
				for (int c = 0; c < 3; c++)
					assert_true(dx[3 * i + c] == 0.0);

		/* positions */
		const double fn = free_forces(&m, xn, gn), ff = free_forces(&mf, xf, gf);
		const double lam_f = tu_lambda_min(&mf, xf, NULL, NULL);
		memset(w, 0, n3 * sizeof *w);
		add_clamp_gradient(&m, xn, w);
		add_clamp_gradient(&mf, xf, w);
		double wdx = 0.0;
		for (int i = 0, q = 0; i < n; i++) {
			for (int c = 0; c < 3; c++) {
				w[3 * i + c] *= 0.5;   /* wbar */
				wdx += w[3 * i + c] * dx[3 * i + c];
			}
			if (!m.fixed[i]) {
				for (int c = 0; c < 3; c++)
					u[3 * q + c] = w[3 * i + c];
				q++;
			}
		}
		const double lam_n = tu_lambda_min(&m, xn, NULL, u);   /* u = H_N^-1 wbar */
		const double lam = fmin(lam_n, lam_f);
		const double ex = norm2(dx, n3);
		const double bx = 2.0 * (fn + ff) / lam;

		/* clamp force */
		for (size_t q = 0; q < nf3; q++)
			gf[q] -= gn[q];
		const double df = norm2(gf, nf3), wn = norm2(w, n3), hw = norm2(u, nf3);
		const double eF = sf.force - sn.force;
		const double bF = wn * bx, bFs = 2.0 * hw * df;
		const double margin = contact_margin(dc_experiment_ring(exn), n, xn, xf);

		print_message("  eps %.3f: iterations N %d F %d; |f|_2 N %.2e F %.2e N; "
		              "lambda_min > N %.5g F %.5g N/mm\n", sn.eps, sn.iterations, sf.iterations,
		              fn, ff, lam_n, lam_f);
		print_message("    |dx|_2 %.3e mm, bound %.3e (ratio %.3g)\n", ex, bx, ex / bx);
		print_message("    F %.10f N, |dF| %.3e N, bounds |wbar| 2(|f_N|+|f_F|)/lambda "
		              "%.3e (ratio %.3g), 2 |H^-1 wbar| |df| %.3e (ratio %.3g); "
		              "dF / wbar.dx = %.8f\n", sn.force, fabs(eF), bF, fabs(eF) / bF, bFs,
		              fabs(eF) / bFs, eF / wdx);
		print_message("    n_contact %d %d, contact margin %.3e mm\n", sn.n_contact,
		              sf.n_contact, margin);
		assert_true(ex <= bx);
		assert_true(fabs(eF) <= bF);
		assert_true(fabs(eF) <= bFs);
		/* plus the rounding of the two clamp sums (~60 forces of ~10 terms) */
		assert_true(fabs(eF - wdx) <= 1e-3 * fabs(eF) + 1e3 * DBL_EPSILON * fabs(sn.force));
		assert_int_equal(sn.n_contact, sf.n_contact);
		worst_x = fmax(worst_x, ex / bx);
		worst_F = fmax(worst_F, fabs(eF) / bF);
		worst_Fs = fmax(worst_Fs, fabs(eF) / bFs);
	}
	print_message("  largest error / bound: positions %.3g; clamp force %.3g "
	              "(|wbar| bound), %.3g (|H^-1 wbar| bound)\n", worst_x, worst_F, worst_Fs);
	free(dx);
	free(w);
	free(gn);
	free(gf);
	free(u);
	dc_experiment_destroy(exn);
	dc_experiment_destroy(exf);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_path),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
