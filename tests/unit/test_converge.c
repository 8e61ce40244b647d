/* The grid-convergence estimator (src/fit/converge.h) on manufactured data
 * f(q) = f0 + C q^p: the order and the continuum value are recovered to a
 * tolerance derived from the round-off of the data, on constant and
 * non-constant spacing ratios; Roache's band holds f0 under bounded noise;
 * oscillatory, divergent, flat, missing and two-level sequences are flagged
 * as converge.h says. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "fit/converge.h"

static void manufacture(int n, const double *q, double f0, double C, double p, double *f)
{
	for (int i = 0; i < n; i++)
		f[i] = f0 + C * pow(q[i], p);
}

/* p and f0 from exact data: each f carries a rounding of eps |f|, so each
 * difference e of two levels an error of 2 eps max|f|, ln|e32/e21| one of
 * 4 eps max|f| / min|e| and p that over ln r21 (times 2 for the iteration's
 * dependence on p through the ratio term, and 2 for slack).  f0 = f1 + (f1 -
 * f2)/(r^p - 1) moves by |f1 - f2| ln r r^p/(r^p - 1)^2 per unit of p, and
 * carries its own roundings (4 eps max|f| (1 + 1/(r^p - 1))). */
static void check_exact(int n, const double *q, double f0, double C, double p)
{
	double f[8], maxf = 0, mine = INFINITY;
	manufacture(n, q, f0, C, p, f);
	for (int i = 0; i < n; i++)
		maxf = fmax(maxf, fabs(f[i]));
	for (int i = n - 3; i + 1 < n; i++)
		mine = fmin(mine, fabs(f[i + 1] - f[i]));
	const double r21 = q[n - 2] / q[n - 1], rp = pow(r21, p);
	const double tol_p = 16 * DBL_EPSILON * maxf / (mine * log(r21));
	const double tol_f0 = 4 * DBL_EPSILON * maxf * (1 + 1 / (rp - 1)) +
	                      fabs(f[n - 1] - f[n - 2]) * log(r21) * rp / ((rp - 1) * (rp - 1)) * tol_p;
	struct dc_conv_opts o = dc_conv_opts_default();
	struct dc_conv r;
	char err[DC_ERRLEN];
	assert_int_equal(dc_conv_estimate(n, q, f, &o, &r, err), DC_OK);
	if (r.flags != 0)
		fail_msg("flags %d on exact data: %s", r.flags, r.message);
	if (!(fabs(r.p - p) <= tol_p))
		fail_msg("p = %.17g, expected %g (tolerance %.3g)", r.p, p, tol_p);
	if (!(fabs(r.f0 - f0) <= tol_f0))
		fail_msg("f0 = %.17g, expected %g (tolerance %.3g)", r.f0, f0, tol_f0);
	/* the GCI is Fs times the distance from the finest level to f0 */
	assert_true(fabs(r.gci - 1.25 * fabs(f[n - 1] - f0)) <= 1.25 * tol_f0 + 1e-15);
	if (n >= 4) {   /* exact data: every subset agrees, the spread is round-off */
		assert_true(r.nsubsets >= 2);
		assert_true(r.spread <= tol_f0 * 4);
	}
}

static void test_constant_ratio(void **state)
{
	(void)state;
	const double q[] = { 2.0, 1.0, 0.5, 0.25 };
	check_exact(3, q, 1.5, 0.2, 2.0);
	check_exact(4, q, 1.5, 0.2, 2.0);
	check_exact(4, q, -3.0, 1.0, 1.5);
	/* the constant-ratio formula of the three finest: p = ln((f1-f2)/(f2-f3))/ln r */
	double f[4];
	manufacture(4, q, 1.5, 0.2, 1.5, f);
	double pc = log((f[1] - f[2]) / (f[2] - f[3])) / log(2.0);
	struct dc_conv r;
	struct dc_conv_opts o = dc_conv_opts_default();
	char err[DC_ERRLEN];
	assert_int_equal(dc_conv_estimate(4, q, f, &o, &r, err), DC_OK);
	assert_true(fabs(r.p - pc) <= 1e-12);
}

static void test_nonconstant_ratio(void **state)
{
	(void)state;
	const double q[] = { 10.0, 7.0, 5.0, 3.5 };      /* the 10h, 7h, 5h, 3.5h */
	check_exact(4, q, 0.0125, -2e-5, 2.0);
	check_exact(4, q, 0.0125, 3e-4, 1.5);
	const double q2[] = { 3.0, 2.2, 1.3, 1.0, 0.61 }; /* ratios 1.36, 1.69, 1.3, 1.64 */
	check_exact(5, q2, 4.0, 1.0, 2.0);
	check_exact(5, q2, 4.0, -0.3, 1.5);
	check_exact(3, q2 + 2, 4.0, 1.0, 1.5);
}

/* Noise of at most delta on each level (every sign pattern of +-delta on
 * four levels), delta = 1/100 of the finest difference |f1 - f2| = 0.1275:
 * Roache's band f1 -+ GCI holds f0, and so does f0 -+ u. */
static void test_noise_band(void **state)
{
	(void)state;
	const double q[] = { 1.0, 0.7, 0.5, 0.35 }, f0 = 1.0;
	const double ps[] = { 2.0, 1.5 };
	for (int ip = 0; ip < 2; ip++) {
		double g[4];
		manufacture(4, q, f0, 1.0, ps[ip], g);
		const double delta = 0.01 * fabs(g[3] - g[2]);
		for (int pat = 0; pat < 16; pat++) {
			double f[4];
			for (int i = 0; i < 4; i++)
				f[i] = g[i] + ((pat >> i) & 1 ? delta : -delta);
			struct dc_conv r;
			struct dc_conv_opts o = dc_conv_opts_default();
			char err[DC_ERRLEN];
			assert_int_equal(dc_conv_estimate(4, q, f, &o, &r, err), DC_OK);
			assert_int_equal(r.flags, 0);
			if (!(fabs(r.f_fine - f0) <= r.gci) || !(fabs(r.f0 - f0) <= r.u))
				fail_msg("p %g pattern %d: f1 = %.6g, GCI %.3g, f0 = %.6g +- %.3g do not hold "
				         "f0 = 1", ps[ip], pat, r.f_fine, r.gci, r.f0, r.u);
			assert_true(r.u >= r.gci && (r.u == r.gci || r.u == r.spread));
		}
	}
}

static void test_flags(void **state)
{
	(void)state;
	struct dc_conv_opts o = dc_conv_opts_default();
	struct dc_conv r;
	char err[DC_ERRLEN], txt[128];
	const double q[] = { 1.0, 0.7, 0.5, 0.35 };

	const double osc[] = { 1.0, 1.1, 0.95, 1.02 };
	assert_int_equal(dc_conv_estimate(4, q, osc, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_OSCILLATORY);
	assert_non_null(strstr(r.message, "oscillatory"));
	dc_conv_flags_text(r.flags, txt, sizeof txt);
	assert_non_null(strstr(txt, "oscillatory"));

	double div[4];   /* differences growing as q falls: p = -1 */
	manufacture(4, q, 1.0, 0.1, -1.0, div);
	assert_int_equal(dc_conv_estimate(4, q, div, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_ORDER_RANGE);
	assert_true(fabs(r.p + 1.0) < 1e-10);
	assert_true(isnan(r.f0));

	double fast[4];  /* p = 8 > 6 */
	manufacture(4, q, 1.0, 1.0, 8.0, fast);
	assert_int_equal(dc_conv_estimate(4, q, fast, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_ORDER_RANGE);

	/* equal differences (an integer n_w falling by one a level): p near 0,
	 * out of range, not a failure of the iteration */
	const double qn[] = { 0.45, 0.35, 0.27 }, nw[] = { 6, 5, 4 };
	assert_int_equal(dc_conv_estimate(3, qn, nw, &o, &r, err), DC_OK);
	assert_int_equal(r.flags, DC_CONV_ORDER_RANGE);
	assert_true(r.p >= 0 && r.p < 0.5);

	const double flat[] = { 12, 12, 12, 12 };
	assert_int_equal(dc_conv_estimate(4, q, flat, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_FLAT);
	assert_true(r.f0 == 12 && r.gci == 0);

	double miss[4];  /* a failed level: left out, named, the rest estimated exactly */
	manufacture(4, q, 2.0, 1.0, 2.0, miss);
	miss[1] = NAN;
	assert_int_equal(dc_conv_estimate(4, q, miss, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_MISSING);
	assert_int_equal(r.used, 3);
	assert_non_null(strstr(r.message, "0.7"));
	assert_true(fabs(r.p - 2.0) < 1e-10 && fabs(r.f0 - 2.0) < 1e-12);

	/* two levels: no estimate without an assumed order; with it, Fs = 3 */
	assert_int_equal(dc_conv_estimate(2, q + 2, miss + 2, &o, &r, err), DC_OK);
	assert_true(r.flags & DC_CONV_TOO_FEW);
	assert_true(isnan(r.f0));
	o.p_assumed = 2.0;
	assert_int_equal(dc_conv_estimate(2, q + 2, miss + 2, &o, &r, err), DC_OK);
	assert_int_equal(r.flags, DC_CONV_ASSUMED);
	assert_true(fabs(r.f0 - 2.0) < 1e-12);
	assert_true(fabs(r.gci - 3.0 * fabs(miss[3] - 2.0)) < 1e-12);

	const double one[] = { NAN, NAN, 1.0, NAN };
	assert_int_equal(dc_conv_estimate(4, q, one, &o, &r, err), DC_OK);
	assert_true((r.flags & DC_CONV_TOO_FEW) && (r.flags & DC_CONV_MISSING));

	const double up[] = { 0.5, 0.7, 1.0 };
	assert_int_equal(dc_conv_estimate(3, up, osc, &o, &r, err), DC_EINVAL);
	assert_non_null(strstr(err, "strictly decreasing"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_constant_ratio),
		cmocka_unit_test(test_nonconstant_ratio),
		cmocka_unit_test(test_noise_band),
		cmocka_unit_test(test_flags),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
