/* dcone fit's numbers against known answers: Student's t quantiles against
 * the closed forms for 1 and 2 degrees of freedom and against tabulated
 * values; an exact power law gives its exponent to round-off; noisy data
 * give the slope and 95 % interval of the textbook formulas, computed here
 * independently (normal equations, covariance s^2 (X'X)^-1, closed-form t);
 * the expressions; and dc_sweep_fit over a sweep.csv written here (status
 * filter, quoting, held columns, skipped relations, fits.json), and the
 * per-point fits over each done point's steps.csv. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cmocka.h>
#include <cjson/cJSON.h>

#include "dcone/fit.h"
#include "dcone/sweep.h"

#include "testutil.h"
#include "tmpdir.h"

static void assert_close(double got, double want, double rel, const char *what)
{
	if (!(fabs(got - want) <= rel * fabs(want)))
		fail_msg("%s: got %.17g, expected %.17g (relative error %.3g > %.3g)", what, got, want,
		         fabs(got - want) / fabs(want), rel);
}

/* ---- Student's t ------------------------------------------------------------------- */

static void test_t_closed_forms(void **state)
{
	(void)state;
	static const double ps[] = { 0.6, 0.75, 0.9, 0.95, 0.975, 0.995, 0.9995 };
	for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++) {
		double p = ps[i];
		/* dof 1 (Cauchy): t = tan(pi (p - 1/2)) */
		assert_close(dc_student_t_quantile(p, 1), tan(M_PI * (p - 0.5)), 1e-12, "t, dof 1");
		/* dof 2: t = (2p - 1) / sqrt(2 p (1 - p)) */
		assert_close(dc_student_t_quantile(p, 2), (2 * p - 1) / sqrt(2 * p * (1 - p)), 1e-12,
		             "t, dof 2");
		assert_close(dc_student_t_quantile(1 - p, 2), -(2 * p - 1) / sqrt(2 * p * (1 - p)),
		             1e-12, "t, dof 2, lower tail");
		/* the cdf inverts the quantile */
		for (int dof = 1; dof <= 40; dof += 13)
			assert_close(dc_student_t_cdf(dc_student_t_quantile(p, dof), dof), p, 1e-12,
			             "cdf(quantile(p))");
	}
	assert_true(dc_student_t_quantile(0.5, 7) == 0);
	assert_true(isnan(dc_student_t_quantile(1.0, 3)));
	assert_true(isnan(dc_student_t_quantile(0.3, 0)));
}

static void test_t_table(void **state)
{
	(void)state;
	/* t_{0.975, dof}: the two-sided 95 % values of the tables (3.182, 2.776,
	 * 2.571, 2.228, 2.042, 1.980), here to 17 digits as mpmath gives them at
	 * 40-digit precision from its own incomplete beta function */
	static const struct { int dof; double t; } tab[] = {
		{ 3, 3.1824463052837096 }, { 4, 2.7764451051977944 }, { 5, 2.5705818356363155 },
		{ 10, 2.2281388519862747 }, { 30, 2.0422724563012383 }, { 120, 1.9799304050824408 },
	};
	for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++)
		assert_close(dc_student_t_quantile(0.975, tab[i].dof), tab[i].t, 1e-10, "t table");
	/* t_{0.995, 10} = 3.169 */
	assert_close(dc_student_t_quantile(0.995, 10), 3.1692726726169512, 1e-10, "t_{0.995,10}");
}

/* ---- the fit ----------------------------------------------------------------------- */

static void test_exact_power_law(void **state)
{
	(void)state;
	double x[8], y[8];
	struct dc_fit f;
	char err[DC_ERRLEN];
	for (int i = 0; i < 8; i++) {
		x[i] = 1.5 + 2.25 * i;
		y[i] = 2.5 * pow(x[i], -2.0);
	}
	assert_int_equal(dc_fit_loglog(8, x, y, 0.95, &f, err), DC_OK);
	assert_int_equal(f.n, 8);
	assert_close(f.slope, -2.0, 32 * TU_EPS, "exact slope");
	assert_close(f.prefactor, 2.5, 64 * TU_EPS, "exact prefactor");
	assert_true(f.slope_se < 1e-14);
	assert_true(f.slope_hi - f.slope_lo < 1e-13);
	assert_true(f.slope_lo <= f.slope && f.slope <= f.slope_hi);
	assert_close(f.r2, 1.0, 1e-14, "r2");
	/* two points: the slope, no interval */
	assert_int_equal(dc_fit_loglog(2, x, y, 0.95, &f, err), DC_OK);
	assert_close(f.slope, -2.0, 32 * TU_EPS, "slope of two points");
	assert_true(isnan(f.slope_lo) && isnan(f.slope_hi) && isnan(f.t));
}

/* The textbook OLS of Y on X with its interval, computed without the
 * library: normal equations solved by Cramer's rule, covariance s^2 M^-1. */
static void textbook(int n, const double *x, const double *y, double t, double *b,
                     double *lo, double *hi)
{
	double s1 = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
	for (int i = 0; i < n; i++) {
		double X = log(x[i]), Y = log(y[i]);
		s1 += 1;
		sx += X;
		sxx += X * X;
		sy += Y;
		sxy += X * Y;
	}
	double det = s1 * sxx - sx * sx;
	double a = (sy * sxx - sx * sxy) / det;
	*b = (s1 * sxy - sx * sy) / det;
	double rss = 0;
	for (int i = 0; i < n; i++) {
		double r = log(y[i]) - a - *b * log(x[i]);
		rss += r * r;
	}
	double s2 = rss / (n - 2);
	double var_b = s2 * s1 / det;   /* (M^-1)_{bb} = n / det */
	*lo = *b - t * sqrt(var_b);
	*hi = *b + t * sqrt(var_b);
}

static void test_noisy(void **state)
{
	(void)state;
	struct tu_rng rng;
	char err[DC_ERRLEN];
	tu_rng_seed(&rng, 20240607);
	/* n = 4: dof 2, t from its closed form (2p - 1) / sqrt(2 p (1 - p));
	 * n = 12: dof 10, the table's t */
	const struct { int n; double t; } cases[] = {
		{ 4, 0.95 / sqrt(2 * 0.975 * 0.025) }, { 12, 2.2281388519862747 },
	};
	assert_close(cases[0].t, 4.3026527297494639, 1e-12, "t_{0.975,2}");
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int n = cases[c].n;
		double x[12], y[12], b, lo, hi;
		struct dc_fit f;
		for (int i = 0; i < n; i++) {
			x[i] = 0.05 * pow(1.3, i);
			y[i] = 7.0 * pow(x[i], 3.0) * exp(0.2 * tu_rng_range(&rng, -1, 1));
		}
		assert_int_equal(dc_fit_loglog(n, x, y, 0.95, &f, err), DC_OK);
		textbook(n, x, y, cases[c].t, &b, &lo, &hi);
		assert_close(f.slope, b, 1e-12, "noisy slope");
		assert_close(f.slope_lo, lo, 1e-9, "noisy interval, low end");
		assert_close(f.slope_hi, hi, 1e-9, "noisy interval, high end");
		/* the noise is real: an interval of finite width */
		assert_true(hi - lo > 1e-3);
	}
}

static void test_fit_errors(void **state)
{
	(void)state;
	double x[3] = { 1, 2, 3 }, y[3] = { 1, 0, 2 }, same[3] = { 2, 2, 2 };
	struct dc_fit f;
	char err[DC_ERRLEN];
	assert_int_equal(dc_fit_loglog(3, x, y, 0.95, &f, err), DC_EINVAL);
	assert_non_null(strstr(err, "point 1"));
	assert_int_equal(dc_fit_loglog(3, same, x, 0.95, &f, err), DC_EINVAL);
	assert_non_null(strstr(err, "one x"));
	assert_int_equal(dc_fit_loglog(1, x, x, 0.95, &f, err), DC_EINVAL);
	assert_int_equal(dc_fit_loglog(3, x, x, 1.5, &f, err), DC_EINVAL);
}

/* The straight line y = a + b x: exact on points of a line (also with
 * negative x and y, which a log-log fit refuses), and on noisy points the
 * intercept's interval that of the textbook covariance s^2 (X'X)^-1:
 * Var a = s^2 sum x^2 / (n Sxx). */
static void test_linear(void **state)
{
	(void)state;
	struct tu_rng rng;
	char err[DC_ERRLEN];
	struct dc_fit f;
	double x[12], y[12];
	for (int i = 0; i < 6; i++) {
		x[i] = -0.5 + 0.3 * i;
		y[i] = 1.21 - 0.8 * x[i];
	}
	assert_int_equal(dc_fit_linear(6, x, y, 0.95, &f, err), DC_OK);
	assert_true(f.linear);
	assert_close(f.intercept, 1.21, 16 * TU_EPS, "exact intercept");
	assert_close(f.slope, -0.8, 16 * TU_EPS, "exact slope");
	assert_true(f.intercept_hi - f.intercept_lo < 1e-13);
	assert_close(f.prefactor, f.intercept, 0, "a straight line's prefactor is its intercept");
	tu_rng_seed(&rng, 20261222);
	const int n = 12;
	double s1 = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
	for (int i = 0; i < n; i++) {
		x[i] = 0.1 + 0.07 * i;
		y[i] = 0.9 + 2.0 * x[i] + 0.05 * tu_rng_range(&rng, -1, 1);
		s1 += 1;
		sx += x[i];
		sxx += x[i] * x[i];
		sy += y[i];
		sxy += x[i] * y[i];
	}
	double det = s1 * sxx - sx * sx, a = (sy * sxx - sx * sxy) / det, rss = 0;
	double b = (s1 * sxy - sx * sy) / det;
	for (int i = 0; i < n; i++)
		rss += (y[i] - a - b * x[i]) * (y[i] - a - b * x[i]);
	/* (M^-1)_{aa} = sum x^2 / det; t_{0.975,10} from the table */
	double half = 2.2281388519862747 * sqrt(rss / (n - 2) * sxx / det);
	assert_int_equal(dc_fit_linear(n, x, y, 0.95, &f, err), DC_OK);
	assert_close(f.intercept, a, 1e-12, "noisy intercept");
	assert_close(f.slope, b, 1e-12, "noisy slope");
	assert_close(f.intercept_lo, a - half, 1e-9, "intercept interval, low end");
	assert_close(f.intercept_hi, a + half, 1e-9, "intercept interval, high end");
	assert_true(half > 1e-3);   /* the noise is real */
	/* the log-log fit gives its intercept (ln C) an interval too */
	for (int i = 0; i < n; i++)
		y[i] = exp(y[i]);
	assert_int_equal(dc_fit_loglog(n, x, y, 0.95, &f, err), DC_OK);
	assert_false(f.linear);
	assert_true(f.intercept_lo < f.intercept && f.intercept < f.intercept_hi);
	/* errors: a non-finite point, one x */
	x[3] = NAN;
	assert_int_equal(dc_fit_linear(n, x, y, 0.95, &f, err), DC_EINVAL);
	assert_non_null(strstr(err, "point 3"));
	for (int i = 0; i < n; i++)
		x[i] = 2;
	assert_int_equal(dc_fit_linear(n, x, y, 0.95, &f, err), DC_EINVAL);
	assert_non_null(strstr(err, "one x"));
}

/* ---- expressions --------------------------------------------------------------------- */

static int names(void *ctx, const char *name)
{
	(void)ctx;
	static const char *const n[] = { "h", "R_p", "R_r", "R_c", "F_c" };
	for (int i = 0; i < 5; i++)
		if (strcmp(n[i], name) == 0)
			return i;
	return -1;
}

static double ev(const char *text, const double *v)
{
	struct dc_expr *e;
	char err[DC_ERRLEN];
	if (dc_expr_parse(&e, text, names, NULL, err) != DC_OK)
		fail_msg("'%s' does not parse: %s", text, err);
	double r = dc_expr_eval(e, v);
	dc_expr_free(e);
	return r;
}

static void test_expressions(void **state)
{
	(void)state;
	const double v[5] = { 0.127, 63.5, 42.6, 10.2, 0.03 };
	assert_true(ev("h*(R_p - R_c)/(R_r - R_c)^2", v) ==
	            0.127 * (63.5 - 10.2) / pow(42.6 - 10.2, 2));
	assert_true(ev("-2^2", v) == -4);
	assert_true(ev("2^3^2", v) == 512);
	assert_true(ev("2^-1", v) == 0.5);
	assert_true(ev("1 - R_c/R_r", v) == 1 - 10.2 / 42.6);
	assert_true(ev("8 - 3 - 2", v) == 3);
	assert_true(ev("12 / 3 / 2", v) == 2);
	assert_true(ev("sqrt(16) + ln(exp(2)) + log10(1e3) + abs(-1)", v) == 10);
	assert_true(ev("1.5e-3 * 2", v) == 3e-3);
	static const struct { const char *text, *msg; } bad[] = {
		{ "h * nu", "unknown name 'nu' at column 5" },
		{ "h +", "unexpected end" },
		{ "(h", "expected ')'" },
		{ "h h", "unexpected text at column 3" },
		{ "sin(h)", "unknown function 'sin'" },
		{ "", "unexpected end" },
		{ "((", "unexpected end at column 3" },      /* and no read past the end */
		{ "sqrt((", "unexpected end at column 7" },
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		struct dc_expr *e;
		char err[DC_ERRLEN];
		assert_int_equal(dc_expr_parse(&e, bad[i].text, names, NULL, err), DC_EINVAL);
		assert_null(e);
		if (!strstr(err, bad[i].msg) || !strstr(err, bad[i].text))
			fail_msg("'%s': message '%s' does not say '%s'", bad[i].text, err, bad[i].msg);
	}
	/* nesting is bounded, not by the stack: 10^5 parentheses, minus signs or
	 * exponents are an error; 150 levels parse */
	enum { DEEP = 100000 };
	char *deep = malloc(2 * DEEP + 2);
	assert_non_null(deep);
	static const struct { const char *open, *close; } nest[] = {
		{ "(", ")" }, { "-", "" }, { "h^", "" }, { "sqrt(", ")" },
	};
	for (size_t k = 0; k < sizeof nest / sizeof nest[0]; k++)
		for (int levels = 150; levels <= DEEP; levels += DEEP - 150) {
			size_t o = 0, lo = strlen(nest[k].open), lc = strlen(nest[k].close);
			for (int i = 0; i < levels && o + lo + 2 < 2 * DEEP; i++, o += lo)
				memcpy(deep + o, nest[k].open, lo);
			deep[o++] = '2';
			for (int i = 0; i < levels && lc && o + lc + 1 < 2 * DEEP + 2; i++, o += lc)
				memcpy(deep + o, nest[k].close, lc);
			deep[o] = '\0';
			struct dc_expr *e;
			char err[DC_ERRLEN];
			int rc = dc_expr_parse(&e, deep, names, NULL, err);
			if (levels == 150) {
				if (rc != DC_OK)
					fail_msg("%d levels of '%s': %s", levels, nest[k].open, err);
				dc_expr_free(e);
			} else if (rc != DC_EINVAL || !strstr(err, "nested deeper than")) {
				fail_msg("%d levels of '%s': rc %d, '%s'", levels, nest[k].open, rc,
				         rc == DC_OK ? "" : err);
			}
		}
	free(deep);
}

/* ---- over a sweep.csv ---------------------------------------------------------------------- */

static void test_sweep_fit(void **state)
{
	const char *dir = *state;
	char path[TU_PATH_MAX], line[512], err[DC_ERRLEN];
	FILE *f = fopen(tu_path(path, dir, "sweep.csv"), "w");
	assert_non_null(f);
	fputs("point,dir,R_p,R_r,R_c,h,E,status,F_c,n_w,theta_c,message,wall_seconds\n", f);
	/* F_c = 0.5 (R_r - R_c)^-2 exactly, at five gaps; a failed row and a
	 * not-converged one with wild values that must be left out */
	static const double rr[5] = { 20, 24, 30, 36, 42.6 };
	for (int k = 0; k < 5; k++) {
		snprintf(line, sizeof line, "%d,p%04d,63.5,%.17g,10.2,0.127,3600,done,%.17g,%d,nan,,1.5\n",
		         k, k, rr[k], 0.5 * pow(rr[k] - 10.2, -2.0), 5 + k);
		fputs(line, f);
	}
	fputs("5,p0005,63.5,50,10.2,0.127,3600,failed,,,,\"R_r = 50, too big \"\"here\"\"\",\n", f);
	fputs("6,p0006,63.5,55,10.2,0.127,3600,not-converged,99,3,nan,stopped,2\n", f);
	fclose(f);

	int nrel;
	const struct dc_relation *rel = dc_relations(&nrel);
	struct dc_fit_result *res;
	int nres;
	assert_int_equal(dc_sweep_fit(dir, rel, nrel, 0.95, 0, &res, &nres, err), DC_OK);
	/* the per-point relation (thetac_eps) is skipped per point here: the points
	 * have no steps.csv -- an error, said in err */
	int seen = 0;
	for (int k = 0; k < nres; k++) {
		const struct dc_fit_result *r = &res[k];
		if (strcmp(r->rel.name, "fc_gap") == 0) {
			seen++;
			assert_true(r->ok);
			assert_int_equal(r->n, 5);
			assert_close(r->fit.slope, -2.0, 64 * TU_EPS, "fc_gap slope");
			assert_close(r->fit.prefactor, 0.5, 256 * TU_EPS, "fc_gap prefactor");
			assert_int_equal(r->point[4], 4);
		} else if (strcmp(r->rel.name, "fc_h") == 0) {
			seen++;
			assert_false(r->ok);   /* R_r varies; it holds R_r fixed (and h takes one value) */
			assert_non_null(strstr(r->why, "R_r takes more than one value"));
		} else if (strcmp(r->rel.name, "thetac_rc") == 0) {
			seen++;
			assert_false(r->ok);   /* theta_c is nan everywhere */
			assert_int_equal(r->n, 0);
			assert_int_equal(r->dropped, 5);
		}
	}
	assert_int_equal(seen, 3);
	int skipped_points = 0;
	for (int k = 0; k < nres; k++)
		if (strcmp(res[k].rel.name, "thetac_eps") == 0) {
			assert_false(res[k].ok);
			assert_non_null(strstr(res[k].why, "steps.csv"));
			assert_int_equal(res[k].of_point, skipped_points);
			skipped_points++;
		}
	assert_int_equal(skipped_points, 5);   /* the five done points, not the others */
	assert_int_equal(nres, nrel - 1 + 5);
	dc_fit_results_free(res, nres);

	/* fits.json: the numbers, exactly */
	char *text = tu_file_read(tu_path(path, dir, "fits.json"), NULL);
	cJSON *j = cJSON_Parse(text);
	assert_non_null(j);
	const cJSON *fits = cJSON_GetObjectItemCaseSensitive(j, "fits");
	assert_int_equal(cJSON_GetArraySize(fits), nres);
	const cJSON *gap = cJSON_GetArrayItem(fits, 0);
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(gap, "name")->valuestring, "fc_gap");
	assert_close(cJSON_GetObjectItemCaseSensitive(gap, "slope")->valuedouble, -2.0,
	             64 * TU_EPS, "fits.json slope");
	assert_true(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(gap, "expected_in_ci")));
	assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(gap, "figure")));
	assert_non_null(cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(fits, 1), "skipped"));
	cJSON_Delete(j);
	free(text);

	/* a relation of one's own, and one naming no column */
	struct dc_relation mine[2] = {
		{ "nw", "R_r", "n_w", NAN, "", "", 0, NULL, NULL, 0 },
		{ "bad", "R_q", "F_c", NAN, "", "", 0, NULL, NULL, 0 },
	};
	assert_int_equal(dc_sweep_fit(dir, mine, 1, 0.9, 0, &res, &nres, err), DC_OK);
	assert_int_equal(nres, 1);
	assert_true(res[0].ok);
	assert_int_equal(res[0].n, 5);
	dc_fit_results_free(res, nres);
	assert_int_equal(dc_sweep_fit(dir, mine + 1, 1, 0.95, 0, &res, &nres, err), DC_EINVAL);
	assert_non_null(strstr(err, "unknown name 'R_q'"));
	assert_non_null(strstr(err, "bad"));

	/* a straight line through x and y of either sign (F_c (R_r - R_c)^2 - 1
	 * = -0.5 at every row, x = R_r - 30 from -10 to 12.6): slope 0, the
	 * value at x = 0 -0.5, in fits.json with its model, and its figure */
	const struct dc_relation line_rel = { "line", "R_r - 30", "F_c*(R_r - R_c)^2 - 1", NAN, "", "",
	                                      0, NULL, NULL, 1 };
	assert_int_equal(dc_sweep_fit(dir, &line_rel, 1, 0.95, 1, &res, &nres, err), DC_OK);
	assert_int_equal(nres, 1);
	assert_true(res[0].ok);
	assert_int_equal(res[0].n, 5);
	assert_close(res[0].fit.intercept, -0.5, 64 * TU_EPS, "the line's value at x = 0");
	assert_true(fabs(res[0].fit.slope) < 64 * TU_EPS);
	dc_fit_results_free(res, nres);
	text = tu_file_read(tu_path(path, dir, "fits.json"), NULL);
	j = cJSON_Parse(text);
	const cJSON *lf = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "fits"), 0);
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(lf, "model")->valuestring, "linear");
	assert_non_null(cJSON_GetObjectItemCaseSensitive(lf, "intercept_lo"));
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(lf, "figure")->valuestring,
	                    "fits/line.png");
	cJSON_Delete(j);
	free(text);
	struct stat st;
	assert_int_equal(stat(tu_path(path, dir, "fits/line.png"), &st), 0);
	assert_true(st.st_size > 1000);
}

/* Per-point fits: each done point's steps.csv, theta_c = c eps^b on the rows
 * with a cone (nan before, as a run writes it); the slope comes back to
 * round-off, the rows without a cone are left out, a failed point gets no
 * fit, and an unknown column names the table. */
static void test_per_point_fit(void **state)
{
	const char *dir = *state;
	char path[TU_PATH_MAX], sub[TU_PATH_MAX], err[DC_ERRLEN];
	tu_file_write_text(tu_path(path, dir, "sweep.csv"),
	                   "point,dir,R_c,status,message\n0,p0000,2,done,\n1,p0001,8,failed,boom\n"
	                   "2,p0002,16,done,\n");
	static const double c[3] = { 0.9, 0, 0.5 }, b[3] = { 0.25, 0, 0 };
	for (int p = 0; p < 3; p += 2) {
		char name[16];
		snprintf(name, sizeof name, "p%04d", p);
		tu_path(sub, dir, name);
		assert_int_equal(mkdir(sub, 0755), 0);
		FILE *f = fopen(tu_path(path, sub, "steps.csv"), "w");
		assert_non_null(f);
		fputs("step,eps,force,n_cones,theta_c\n", f);
		for (int k = 0; k <= 10; k++) {
			double eps = 0.05 * k;
			if (k < 4)
				fprintf(f, "%d,%.17g,0.1,0,nan\n", k, eps);
			else
				fprintf(f, "%d,%.17g,0.1,1,%.17g\n", k, eps, c[p] * pow(eps, b[p]));
		}
		fclose(f);
	}
	int nrel, nres;
	const struct dc_relation *all = dc_relations(&nrel), *rel = NULL;
	for (int k = 0; k < nrel; k++)
		if (strcmp(all[k].name, "thetac_eps") == 0)
			rel = &all[k];
	assert_non_null(rel);
	assert_true(rel->per_point);
	struct dc_fit_result *res;
	assert_int_equal(dc_sweep_fit(dir, rel, 1, 0.95, 0, &res, &nres, err), DC_OK);
	assert_int_equal(nres, 2);
	for (int m = 0; m < 2; m++) {
		const int p = 2 * m;
		char want[32];
		snprintf(want, sizeof want, "thetac_eps-p%04d", p);
		assert_string_equal(res[m].name, want);
		assert_int_equal(res[m].of_point, p);
		assert_true(res[m].ok);
		assert_int_equal(res[m].n, 7);
		assert_int_equal(res[m].dropped, 4);
		assert_int_equal(res[m].point[0], 4);   /* per point: the steps fitted */
		if (b[p] == 0)
			assert_true(fabs(res[m].fit.slope) <= 64 * TU_EPS);
		else
			assert_close(res[m].fit.slope, b[p], 64 * TU_EPS, "per-point slope");
		assert_close(res[m].fit.prefactor, c[p], 256 * TU_EPS, "per-point prefactor");
	}
	assert_string_equal(res[1].table, "p0002/steps.csv");
	dc_fit_results_free(res, nres);

	const struct dc_relation bad = { "bad", "eps", "F_c", NAN, "", "", 1, NULL, NULL, 0 };
	assert_int_equal(dc_sweep_fit(dir, &bad, 1, 0.95, 0, &res, &nres, err), DC_EINVAL);
	assert_non_null(strstr(err, "unknown name 'F_c'"));
	assert_non_null(strstr(err, "p0000/steps.csv"));
}

static int setup(void **state)
{
	*state = tu_tmpdir_make("fit");
	return 0;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_t_closed_forms),
		cmocka_unit_test(test_t_table),
		cmocka_unit_test(test_exact_power_law),
		cmocka_unit_test(test_noisy),
		cmocka_unit_test(test_fit_errors),
		cmocka_unit_test(test_linear),
		cmocka_unit_test(test_expressions),
		cmocka_unit_test_setup_teardown(test_sweep_fit, setup, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_per_point_fit, setup, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
