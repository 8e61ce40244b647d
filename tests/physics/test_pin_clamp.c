/* The pin against the clamp on the small case (R_p 6, R_r 4, R_c 2,
 * h 0.05 mm, q0 0.5 mm), both quasi-static, at the same small load
 * d = h/20 (linear: the ring's penetration is ~1e-5 of d, so the
 * ring is a rigid line support, and d << h keeps stretching out):
 *
 * The clamp holds the disk r <= R_c flat, so the sheet leaves it with zero
 * slope; the pin holds positions on the circle r = R_c and no slope, the
 * sheet inside free.  Plate theory for the annulus R_c..R_r with the ring
 * as a simple support (w = 0, M_r = 0 at R_r) and the edge at R_c raised
 * by d: clamped (w' = 0 at R_c) against pinned with the inner disk
 * attached (w and w' continuous, M_r(R_c) of the annulus = that of the
 * inner disk, D (1 + nu) w'/R_c), nu = 1/3, gives a pinned stiffness 0.37
 * of the clamped one (0.46 at most over the q0/2 by which either edge is
 * placed on the lattice).  So the pinned sheet must be softer: lower force
 * and lower energy at the same d.  The lattice gives 0.79 at this q0 (a
 * pinned particle holds a point, and the sheet must bend between points
 * that do not lie exactly on the circle).  A support that held the slope
 * (a closed ring of neighbours, |r0 - R_c| <= q0/2 all pinned: 1.18 times
 * the clamp's force here) fails this test.
 *
 * Also support = pin converges at every step of a short run (eps 0 to
 * 0.04 in 4 steps). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/experiment.h"
#include "dcone/params.h"

#include "smallcase.h"

static struct dc_experiment *small(int support)
{
	struct dc_params p;
	char err[DC_ERRLEN];
	tu_small_case(&p);
	p.support = support;
	p.steps = 4;
	tu_params_resolve(&p);
	struct dc_experiment *ex;
	if (dc_experiment_create(&ex, &p, err) != DC_OK)
		fail_msg("%s", err);
	return ex;
}

/* The equilibrium at load d from the flat sheet. */
static struct dc_step at(int support, double d)
{
	char err[DC_ERRLEN];
	struct dc_experiment *ex = small(support);
	struct dc_step st;
	if (dc_experiment_next(ex, &st, err) != DC_OK ||
	    dc_experiment_step_to(ex, d, &st, err) != DC_OK)
		fail_msg("%s", err);
	assert_true(st.converged);
	dc_experiment_destroy(ex);
	return st;
}

static double energy(const struct dc_step *st)
{
	double E = 0;
	for (int t = 0; t < DC_NTERMS; t++)
		E += st->E[t];
	return E;
}

static void test_pin_softer(void **state)
{
	(void)state;
	const double d = 0.05 / 20;
	const struct dc_step pin = at(DC_SUPPORT_PIN, d), clamp = at(DC_SUPPORT_CLAMP, d);
	print_message("d = %g mm: pin F %.6g N, E %.6g mJ; clamp F %.6g N, E %.6g mJ; "
	              "F_pin / F_clamp = %.3f (plate theory 0.37)\n", d, pin.force, energy(&pin),
	              clamp.force, energy(&clamp), pin.force / clamp.force);
	assert_true(pin.force > 0 && clamp.force > 0);
	assert_true(pin.force < clamp.force);
	assert_true(energy(&pin) < energy(&clamp));
}

static void test_pin_run_converges(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_experiment *ex = small(DC_SUPPORT_PIN);
	const struct dc_params *p = dc_experiment_params(ex);
	for (int k = 0; k <= p->steps; k++) {
		struct dc_step st;
		if (dc_experiment_next(ex, &st, err) != DC_OK)
			fail_msg("%s", err);
		print_message("step %d: eps %.3f, F %.6g N, %d iterations, residual %.2g N\n", k,
		              st.eps, st.force, st.iterations, st.residual);
		assert_true(st.converged);
		assert_true(st.residual <= p->ftol);
		assert_true(k == 0 || st.force > 0);
	}
	dc_experiment_destroy(ex);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pin_softer),
		cmocka_unit_test(test_pin_run_converges),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
