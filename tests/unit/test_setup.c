/* The set-up (src/setup/setup.c): the fraction of the ring's contact circle
 * (radius R_t = R_r + ring_lip + contact_radius about the ring's centre)
 * that the flat sheet reaches, dc_setup_rest_fraction.
 *  - the small case (R_p = 6, R_r = 4, offset 0.3) overhangs the circle
 *    everywhere: 1;
 *  - a lip so wide that the circle lies beyond the sheet's edge on every
 *    side (R_t > R_p + offset): 0;
 *  - between, the fraction lies between those of two continuous discs
 *    about the offset centre: radius R_p (the lattice holds no point
 *    beyond it) and R_p - q0 (every direction of the lattice's disc has a
 *    point within q0 of the edge), each to one arc of the measure (its
 *    arcs are about q0 long: 1/nbin). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "dcone/params.h"
#include "setup/setup.h"

#include "smallcase.h"
#include "testutil.h"

/* The fraction of directions psi about the ring's centre along which the
 * disc of radius R about the offset point (off, at angle a) reaches R_t. */
static double disc_fraction(double R, double off, double R_t)
{
	enum { M = 100000 };
	int n = 0;
	for (int k = 0; k < M; k++) {
		double psi = 2.0 * M_PI * (k + 0.5) / M, s = off * sin(psi);
		n += s * s < R * R && off * cos(psi) + sqrt(R * R - s * s) >= R_t;
	}
	return (double)n / M;
}

static double fraction_at(double R_p, double ring_lip, double *R_t, double *nbin)
{
	struct dc_params p;
	struct dc_setup su;
	char err[DC_ERRLEN];
	tu_small_case(&p);
	p.R_p = R_p;
	p.ring_lip = ring_lip;
	p.offset = 0.3;
	p.offset_angle = 40;
	tu_params_resolve(&p);
	if (dc_setup_build(&su, &p, err) != DC_OK)
		fail_msg("%s", err);
	const double f = dc_setup_rest_fraction(&su);
	*R_t = su.ring.R_t;
	*nbin = ceil(2.0 * M_PI * su.ring.R_t / p.q0);
	dc_setup_free(&su);
	return f;
}

static void test_rest_fraction(void **state)
{
	(void)state;
	double R_t, nbin;
	assert_true(fraction_at(6.0, 0.25, &R_t, &nbin) == 1.0);
	double f = fraction_at(4.5, 1.0, &R_t, &nbin);
	assert_true(R_t > 4.5 + 0.3);
	assert_true(f == 0.0);
	/* R_t = 4 + 0.5 + q0/2 = 4.75 against R_p = 5 +- 0.3 */
	f = fraction_at(5.0, 0.5, &R_t, &nbin);
	const double q0 = 10 * 0.05;
	const double hi = disc_fraction(5.0, 0.3, R_t), lo = disc_fraction(5.0 - q0, 0.3, R_t);
	print_message("R_t %.4g: fraction %.4f, discs %.4f to %.4f, one arc %.4f\n", R_t, f, lo,
	              hi, 1.0 / nbin);
	assert_true(0.0 < lo && lo < hi && hi < 1.0);
	assert_true(f >= lo - 1.0 / nbin && f <= hi + 1.0 / nbin);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rest_fraction),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
