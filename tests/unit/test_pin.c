/* The pin (src/support/pin.c) through the support interface:
 *  - its mask on several lattices (R_c at, between and off lattice radii,
 *    the band's ties at exactly q0/2 included): every pinned particle lies
 *    within q0/2 of the circle r = R_c, the centre is free, no bond and no
 *    bending triplet holds two pinned particles (so the pin imposes
 *    positions and no slope), every particle of the band |r0 - R_c| <=
 *    q0/2 is pinned or shares a bond or triplet with a pinned one, the band
 *    is closed (no bond jumps across it), and the pinned particles go all
 *    round: neighbours along the circle at most 5 q0 apart (pin.c derives
 *    the bound: 2 q0 + q0 + 2 q0);
 *  - place, load and force on the small case with an offset: place(d)
 *    moves the pinned particles alone, to their reference position in
 *    plane and z = d; load(place(d)) = d to rounding; force = -sum of f_z
 *    over the pinned particles of any f, and of the model's forces it is
 *    dE/dd (central difference of the model's energy);
 *  - support = pin with R_c <= q0/2 is refused naming R_c and its value. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/params.h"
#include "model/model.h"
#include "setup/setup.h"
#include "support/support.h"

#include "smallcase.h"
#include "testutil.h"

/* A pinned particle and its reference polar angle, sorted by angle. */
struct at_angle {
	double phi;
	int i;
};

static int by_angle(const void *a, const void *b)
{
	double pa = ((const struct at_angle *)a)->phi, pb = ((const struct at_angle *)b)->phi;
	return (pa > pb) - (pa < pb);
}

static void check_ring(double R_p, double q0, double R_c)
{
	struct dc_sheet s;
	struct dc_support sup;
	char err[DC_ERRLEN] = "";
	tu_sheet_build(&s, R_p, q0, R_c, 3600.0, 0.075);
	if (dc_support_init(&sup, "pin", &s, (const double[2]){ 0.1, -0.2 }, NULL, err) != DC_OK)
		fail_msg("R_p %g q0 %g R_c %g: %s", R_p, q0, R_c, err);
	const unsigned char *fx = sup.fixed;
	const int n = s.n;
	const double half = 0.5 * q0 + 1e-9 * q0;
	int *near = calloc((size_t)n, sizeof *near);   /* shares a term with a pinned one */
	struct at_angle *ring = malloc((size_t)n * sizeof *ring);
	assert_non_null(near);
	assert_non_null(ring);

	int m = 0;
	for (int i = 0; i < n; i++)
		if (fx[i]) {
			assert_true(fabs(s.r0[i] - R_c) <= half);
			ring[m++] = (struct at_angle){ s.phi0[i], i };
		}
	assert_int_equal(m, sup.n_fixed);
	assert_false(fx[s.centre]);
	for (int b = 0; b < s.bonds.n; b++) {
		const int i = s.bonds.ij[2 * b], j = s.bonds.ij[2 * b + 1];
		assert_false(fx[i] && fx[j]);
		near[i] |= fx[j];
		near[j] |= fx[i];
		/* the band is closed: no bond from inside it to outside it */
		const double lo = fmin(s.r0[i], s.r0[j]), hi = fmax(s.r0[i], s.r0[j]);
		assert_false(lo < R_c - half && hi > R_c + half);
	}
	for (int t = 0; t < s.trip.n; t++) {
		const int *v = s.trip.ijk + 3 * t;
		assert_true(fx[v[0]] + fx[v[1]] + fx[v[2]] <= 1);
		near[v[0]] |= fx[v[2]];   /* the pair two apart; the others are bonds */
		near[v[2]] |= fx[v[0]];
	}
	for (int i = 0; i < n; i++)
		if (fabs(s.r0[i] - R_c) <= half)
			assert_true(fx[i] || near[i]);
	/* all round: consecutive pinned particles along the circle */
	qsort(ring, (size_t)m, sizeof *ring, by_angle);
	double gap = 0;
	for (int k = 0; k < m; k++) {
		const int i = ring[k].i, j = ring[(k + 1) % m].i;
		gap = fmax(gap, hypot(s.x0[3 * i] - s.x0[3 * j], s.x0[3 * i + 1] - s.x0[3 * j + 1]));
	}
	print_message("R_p %g, q0 %g, R_c %g: %d pinned, largest gap %.3f q0\n", R_p, q0, R_c, m,
	              gap / q0);
	assert_true(m >= 3);
	assert_true(gap <= 5.0 * q0 * (1 + 1e-12));
	free(near);
	free(ring);
	dc_support_free(&sup);
	dc_sheet_free(&s);
}

static void test_ring(void **state)
{
	(void)state;
	check_ring(6, 0.5, 2);        /* the small case: R_c on a lattice radius (4 q0) */
	check_ring(6, 0.5, 2.25);     /* 4.5 q0: the sites at 4 q0 and 5 q0 tie at q0/2 */
	check_ring(30, 0.75, 11);     /* the default case */
	check_ring(10, 1, 1.5);       /* two ties (1 and 2 q0) around a small circle */
	check_ring(8, 1, 0.6);        /* just above q0/2: the first hexagon */
	check_ring(20, 0.3, 7.77);
}

static void test_place_force_load(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_setup su;
	tu_small_setup(&su, &p, DC_SUPPORT_PIN);
	const struct dc_sheet *s = &su.sheet;
	const struct dc_support *c = &su.support;
	assert_string_equal(c->ops->name, "pin");
	const size_t n3 = 3 * (size_t)s->n;
	double *x = malloc(n3 * sizeof *x), *f = malloc(n3 * sizeof *f);
	assert_non_null(x);
	assert_non_null(f);

	/* a lifted sheet: a cone from the circle down to the ring, the inside
	 * raised and tilted a little (the pin holds no slope) */
	const double d = 0.07;
	for (int i = 0; i < s->n; i++) {
		double r = s->r0[i], t = (p.R_r - r) / (p.R_r - p.R_c);
		t = t < 0 ? 0 : (t > 1 ? 1 : t);
		dc_setup_place(&su, i, d * t + 0.01 * s->x0[3 * i] * (r < p.R_c), x + 3 * i);
	}
	double *x0 = malloc(n3 * sizeof *x0);
	assert_non_null(x0);
	memcpy(x0, x, n3 * sizeof *x);
	dc_support_place(c, d, x);
	double F = 0;
	for (int i = 0; i < s->n; i++) {
		double ref[3];
		dc_setup_place(&su, i, d, ref);
		for (int k = 0; k < 3; k++)
			assert_true(x[3 * i + k] == (c->fixed[i] ? ref[k] : x0[3 * i + k]));
		f[3 * i] = f[3 * i + 1] = 0.5;
		f[3 * i + 2] = 1e-3 * (i % 7) - 2e-3;
		if (c->fixed[i])
			F -= f[3 * i + 2];
	}
	assert_true(fabs(dc_support_load(c, x) - d) <= 1e-12 * d);
	assert_true(fabs(dc_support_force(c, d, x, f) - F) <= 1e-12 * (fabs(F) + 1e-3));

	/* the model's forces: the support's force is dE/dd.  Central
	 * difference at delta = 1e-6 mm: truncation ~ (delta / l)^2 of F, l
	 * the shortest length the energy varies on (the lattice's q0 = 0.5 mm,
	 * the ring contact's penetration, here ~1e-3 mm: 1e-6), rounding ~
	 * 1e-16 E / delta ~ 1e-13 N; the tolerance 1e-6 of F covers both, and a
	 * particle missed or counted twice moves F by about 1/n_fixed of it. */
	struct dc_model m = { .sheet = s, .ring = &su.ring, .params = &su.p, .fixed = c->fixed,
	                      .nthreads = 1 };
	struct dc_energy e;
	assert_int_equal(dc_model_eval(&m, x, f, &e), DC_OK);
	const double Fm = dc_support_force(c, d, x, f);
	double Fz = 0;
	for (int i = 0; i < s->n; i++)
		if (c->fixed[i])
			Fz -= f[3 * i + 2];
	assert_true(Fm == Fz);
	const double delta = 1e-6;
	struct dc_energy ep, em;
	dc_support_place(c, d + delta, x);
	assert_int_equal(dc_model_eval(&m, x, NULL, &ep), DC_OK);
	dc_support_place(c, d - delta, x);
	assert_int_equal(dc_model_eval(&m, x, NULL, &em), DC_OK);
	const double dEdd = (ep.total - em.total) / (2 * delta);
	print_message("pin: %d pinned, F = %.9g N, dE/dd = %.9g N (central difference)\n",
	              c->n_fixed, Fm, dEdd);
	assert_true(Fm > 0);
	assert_true(fabs(Fm - dEdd) <= 1e-6 * fabs(Fm));
	free(x);
	free(x0);
	free(f);
	dc_setup_free(&su);
}

static void test_refused(void **state)
{
	(void)state;
	struct dc_params p;
	char err[DC_ERRLEN] = "";
	static const double bad[] = { 0.0, 0.25 };   /* q0 = 0.5 in the small case */
	for (int k = 0; k < 2; k++) {
		tu_small_case(&p);
		p.support = DC_SUPPORT_PIN;
		p.R_c = bad[k];
		assert_int_equal(dc_params_resolve(&p, NULL, err), DC_EINVAL);
		char want[32];
		snprintf(want, sizeof want, "R_c = %g ", bad[k]);
		assert_non_null(strstr(err, want));
		assert_non_null(strstr(err, "support = pin"));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ring),
		cmocka_unit_test(test_place_force_load),
		cmocka_unit_test(test_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
