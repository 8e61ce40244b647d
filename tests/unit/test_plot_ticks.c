/* The tick labels of the figures' axes (dc_plot_axis_ticks, io.h): a log
 * axis spanning less than a decade, as a sweep's fit does (R_r - R_c from
 * 3.5 to 5.5 mm), gets several labelled ticks inside its range (PLplot's
 * own log axis labels only decades, so it had none); a wide one gets its
 * decades; a linear one a round step. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "plot/plot.h"

enum { CAP = 40 };

/* n ticks, ascending, all within [lo, hi] (to rounding). */
static void assert_inside(const double *t, int n, double lo, double hi)
{
	for (int k = 0; k < n; k++) {
		assert_true(t[k] >= lo * (1 - 1e-9) && t[k] <= hi * (1 + 1e-9));
		if (k > 0)
			assert_true(t[k] > t[k - 1]);
	}
}

static void test_log_under_a_decade(void **state)
{
	(void)state;
	double t[CAP];
	/* 0.2 decade (a fit of R_r - R_c over 3.5..5.5 mm) */
	int n = dc_plot_axis_ticks(3.5, 5.5, 1, t, CAP);
	assert_true(n >= 3);
	assert_inside(t, n, 3.5, 5.5);
	/* 0.8 decade, across a decade boundary: its digits */
	n = dc_plot_axis_ticks(0.007, 0.045, 1, t, CAP);
	assert_true(n >= 5);
	assert_inside(t, n, 0.007, 0.045);
	/* within a factor 1.1 */
	n = dc_plot_axis_ticks(0.50, 0.55, 1, t, CAP);
	assert_true(n >= 3);
	assert_inside(t, n, 0.50, 0.55);
}

static void test_log_wide(void **state)
{
	(void)state;
	double t[CAP];
	int n = dc_plot_axis_ticks(1e-6, 1e2, 1, t, CAP);
	assert_true(n >= 4 && n <= 9);
	for (int k = 0; k < n; k++) {
		double e = log10(t[k]);
		assert_true(fabs(e - round(e)) < 1e-9);   /* decades only */
	}
}

static void test_linear(void **state)
{
	(void)state;
	double t[CAP];
	int n = dc_plot_axis_ticks(0, 0.4, 0, t, CAP);
	assert_true(n >= 4 && n <= 10);
	assert_inside(t, n, 0, 0.4);
	double step = t[1] - t[0];
	for (int k = 2; k < n; k++)
		assert_true(fabs(t[k] - t[k - 1] - step) < 1e-12);
	assert_int_equal(dc_plot_axis_ticks(1, 1, 0, t, CAP), 0);   /* empty range */
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_log_under_a_decade),
		cmocka_unit_test(test_log_wide),
		cmocka_unit_test(test_linear),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
