/* The gauge of a support's rigid modes (src/support/gauge.h) on a small
 * free sheet (R_p = 4 q0, no particle held, no ring: six exact zero modes,
 * three translations and three rotations):
 *   - without the gauge the Hessian of the flat sheet is singular: every
 *     rigid mode v has H v = 0 to round-off, |H v| <= 1e-10 max|H| |v|
 *     (a row of H sums at most 3 x 19 entries, whose round-off is below
 *     64 eps max|H| |v| ~ 1e-14: the bound leaves four decades);
 *   - with the gauge of the six modes it is positive definite: a dense
 *     Cholesky factorization has every pivot above 1e-8 of the largest
 *     diagonal entry (the smallest non-rigid mode, the disk's lowest
 *     bending mode, is about kb / R_p^2 = 5e-4 of it here; round-off is
 *     1e-16 of it);
 *   - at an equilibrium Newton finds from a disordered start the gauge's
 *     reactions are within the bound dc_gauge_check derives from the
 *     residual (every mode without stiffness: |R| <= |M^-1| res sum_i |v_i|),
 *     itself below 1e-6 N at ftol = 1e-10 N (61 particles, levers <= 4 mm);
 *   - a force along a held mode (an external force on the centre) makes
 *     the gauge do work: its reaction equals that force (to 1e-9 of it)
 *     and exceeds the bound, which is what the run's warning tests;
 *   - a straight step along a soft rotation's motion, turned by
 *     dc_gauge_turn, is the exact rotation (to 1e-14 mm on 4 mm). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "model/model.h"
#include "solve/minimize.h"
#include "support/gauge.h"
#include "testutil.h"

static const double R_P = 4.0, Q0 = 1.0, E_MOD = 1.0, THICK = 0.3;

static const struct dc_mode MODES[6] = {
	{ DC_MODE_TRANSLATE, { 1, 0, 0 }, { 0, 0, 0 }, "translation along x", 1 },
	{ DC_MODE_TRANSLATE, { 0, 1, 0 }, { 0, 0, 0 }, "translation along y", 1 },
	{ DC_MODE_TRANSLATE, { 0, 0, 1 }, { 0, 0, 0 }, "translation along z", 1 },
	{ DC_MODE_ROTATE, { 0, 0, 1 }, { 0, 0, 0 }, "rotation about z", 1 },
	{ DC_MODE_ROTATE, { 1, 0, 0 }, { 0, 0, 0 }, "rotation about x", 1 },
	{ DC_MODE_ROTATE, { 0, 1, 0 }, { 0, 0, 0 }, "rotation about y", 1 },
};

struct fixture {
	struct dc_sheet s;
	unsigned char *fixed;
	double *x;             /* 3n: the flat sheet */
	struct dc_gauge g;
	struct dc_model m;
};

static void fixture_init(struct fixture *fx)
{
	char err[DC_ERRLEN] = "";
	tu_sheet_build(&fx->s, R_P, Q0, 0.0, E_MOD, THICK);
	const int n = fx->s.n;
	fx->fixed = calloc((size_t)n, 1);
	fx->x = malloc(3 * (size_t)n * sizeof *fx->x);
	assert_non_null(fx->fixed);
	assert_non_null(fx->x);
	memcpy(fx->x, fx->s.x0, 3 * (size_t)n * sizeof *fx->x);
	if (dc_gauge_build(&fx->g, &fx->s, fx->fixed, MODES, 6, fx->x, 2.0 * fx->s.bonds.k, err) !=
	    DC_OK)
		fail_msg("%s", err);
	assert_int_equal(fx->g.n, 6);
	fx->m = (struct dc_model){ .sheet = &fx->s, .fixed = fx->fixed, .nthreads = 1 };
}

static void fixture_free(struct fixture *fx)
{
	dc_sheet_free(&fx->s);
	free(fx->fixed);
	free(fx->x);
}

/* The dense Hessian (ncol^2) of the model at x. */
static double *dense_hessian(const struct fixture *fx, const double *x, int *ncol)
{
	char err[DC_ERRLEN] = "";
	struct dc_hess H;
	if (dc_hess_build(&H, &fx->s, fx->fixed, err) != DC_OK)
		fail_msg("%s", err);
	dc_model_hessian(&fx->m, x, &H);
	const int nc = H.ncol;
	double *A = malloc((size_t)nc * (size_t)nc * sizeof *A);
	assert_non_null(A);
	for (int r = 0; r < nc; r++)
		for (int c = 0; c < nc; c++)
			A[(size_t)r * nc + c] = dc_hess_get(&H, r, c);
	dc_hess_free(&H);
	*ncol = nc;
	return A;
}

static void test_singular_without_positive_with(void **state)
{
	(void)state;
	struct fixture fx;
	fixture_init(&fx);
	int nc;
	double *A = dense_hessian(&fx, fx.x, &nc);
	double amax = 0.0;
	for (size_t k = 0; k < (size_t)nc * nc; k++)
		amax = fmax(amax, fabs(A[k]));
	double *v = malloc((size_t)nc * sizeof *v);
	assert_non_null(v);
	for (int md = 0; md < 6; md++) {
		double vmax = 0.0, hv = 0.0;
		for (int i = 0; i < fx.s.n; i++) {
			dc_mode_motion(&MODES[md], fx.x + 3 * i, v + 3 * i);
			for (int a = 0; a < 3; a++)
				vmax = fmax(vmax, fabs(v[3 * i + a]));
		}
		for (int r = 0; r < nc; r++) {
			double s = 0.0;
			for (int c = 0; c < nc; c++)
				s += A[(size_t)r * nc + c] * v[c];
			hv = fmax(hv, fabs(s));
		}
		print_message("  %s: |H v| %.3g, max|H| |v| %.3g\n", MODES[md].name, hv, amax * vmax);
		assert_true(hv <= 1e-10 * amax * vmax);
	}
	free(A);

	/* with the gauge: a dense Cholesky with every pivot above 1e-8 max diag */
	fx.m.gauge = &fx.g;
	A = dense_hessian(&fx, fx.x, &nc);
	double dmax = 0.0, pmin = INFINITY;
	for (int k = 0; k < nc; k++)
		dmax = fmax(dmax, A[(size_t)k * nc + k]);
	for (int j = 0; j < nc; j++) {
		double d = A[(size_t)j * nc + j];
		for (int k = 0; k < j; k++)
			d -= A[(size_t)j * nc + k] * A[(size_t)j * nc + k];
		pmin = fmin(pmin, d);
		assert_true(d > 1e-8 * dmax);
		const double l = sqrt(d);
		A[(size_t)j * nc + j] = l;
		for (int i = j + 1; i < nc; i++) {
			double s = A[(size_t)i * nc + j];
			for (int k = 0; k < j; k++)
				s -= A[(size_t)i * nc + k] * A[(size_t)j * nc + k];
			A[(size_t)i * nc + j] = s / l;
		}
	}
	print_message("  gauged: smallest pivot %.3g of the largest diagonal %.3g\n", pmin, dmax);
	free(A);
	free(v);
	fixture_free(&fx);
}

/* Newton from x with the gauge (and f_ext) to ftol. */
static struct dc_min_result relax(struct fixture *fx, double *x, double ftol)
{
	char err[DC_ERRLEN] = "";
	struct dc_newton *w;
	if (dc_newton_create(&w, &fx->m, err) != DC_OK)
		fail_msg("%s", err);
	struct dc_newton_opts o;
	dc_newton_defaults(&o);
	o.ftol = ftol;
	o.max_step = 0.2 * Q0;
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, &fx->m, x, &o, &r, err), DC_OK);
	dc_newton_destroy(w);
	return r;
}

static void test_reaction_at_equilibrium(void **state)
{
	(void)state;
	struct fixture fx;
	fixture_init(&fx);
	fx.m.gauge = &fx.g;
	const int n = fx.s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x);
	assert_non_null(x);
	struct tu_rng rng;
	tu_rng_seed(&rng, 5);
	for (int k = 0; k < 3 * n; k++)
		x[k] = fx.x[k] + tu_rng_range(&rng, -0.05, 0.05) * Q0;
	const double ftol = 1e-10;
	struct dc_min_result r = relax(&fx, x, ftol);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	double bound;
	const double R = dc_gauge_check(&fx.g, &fx.s, fx.fixed, x, r.residual, &bound);
	print_message("  reaction %.3g N, bound %.3g N at the residual %.3g N\n", R, bound,
	              r.residual);
	assert_true(R <= bound);
	assert_true(bound <= 1e-6);

	/* a force along a held mode (on the particle the translation along x
	 * holds, at the rotations' axes: no torque): the gauge holds it, and
	 * did work */
	double *fe = calloc(3 * (size_t)n, sizeof *fe);
	assert_non_null(fe);
	const double F = 1e-3;
	fe[3 * fx.g.part[0]] = F;
	fx.m.f_ext = fe;
	r = relax(&fx, x, ftol);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	const double Rw = dc_gauge_check(&fx.g, &fx.s, fx.fixed, x, r.residual, &bound);
	print_message("  with %.3g N along x: reaction %.9g N, bound %.3g N\n", F, Rw, bound);
	assert_true(fabs(Rw - F) <= 1e-9 * F + bound);
	assert_true(Rw > bound);
	free(fe);
	free(x);
	fixture_free(&fx);
}

static void test_turn_is_a_rotation(void **state)
{
	(void)state;
	struct fixture fx;
	fixture_init(&fx);
	const int n = fx.s.n;
	const struct dc_mode soft = { DC_MODE_ROTATE, { 0, 0, 1 }, { 0.3, -0.2, 0 }, "soft", 0 };
	char err[DC_ERRLEN] = "";
	struct dc_gauge g;
	assert_int_equal(dc_gauge_build(&g, &fx.s, fx.fixed, &soft, 1, fx.x, 1.0, err), DC_OK);
	assert_int_equal(g.n, 0);
	assert_int_equal(g.n_soft, 1);
	int *part = malloc((size_t)n * sizeof *part);
	double *p = malloc(3 * (size_t)n * sizeof *p), *xt = malloc(3 * (size_t)n * sizeof *xt);
	assert_non_null(part);
	assert_non_null(p);
	assert_non_null(xt);
	for (int i = 0; i < n; i++) {
		part[i] = i;
		dc_mode_motion(&soft, fx.x + 3 * i, p + 3 * i);
	}
	const double alpha = 0.3;
	for (int k = 0; k < 3 * n; k++)
		xt[k] = fx.x[k] + alpha * p[k];
	dc_gauge_turn(&g, n, part, fx.x, p, alpha, xt);
	double worst = 0.0;
	for (int i = 0; i < n; i++) {
		const double rx = fx.x[3 * i] - 0.3, ry = fx.x[3 * i + 1] + 0.2;
		const double ex = 0.3 + cos(alpha) * rx - sin(alpha) * ry;
		const double ey = -0.2 + sin(alpha) * rx + cos(alpha) * ry;
		worst = fmax(worst, fmax(fabs(xt[3 * i] - ex), fabs(xt[3 * i + 1] - ey)));
		worst = fmax(worst, fabs(xt[3 * i + 2] - fx.x[3 * i + 2]));
	}
	assert_true(worst <= 1e-14 * R_P);
	/* and the distance beyond a free turn of the turned sheet is zero */
	assert_true(dc_gauge_distance(&g, n, fx.fixed, fx.x, xt) <= 1e-14 * R_P);
	free(part);
	free(p);
	free(xt);
	fixture_free(&fx);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_singular_without_positive_with),
		cmocka_unit_test(test_reaction_at_equilibrium),
		cmocka_unit_test(test_turn_is_a_rotation),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
