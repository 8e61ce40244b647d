/* steps.csv: write -> read gives back every field bit for bit (%.17g),
 * write -> read -> write gives the same bytes, the header is the documented
 * one with seconds last and extra columns before it, and the reader names
 * file, line and column for every kind of broken file. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "io/checkpoint.h"
#include "io/column.h"
#include "io/observables.h"
#include "io/steps_csv.h"
#include "testutil.h"
#include "tmpdir.h"

/* the header this build writes */
static const char HEADER_NOW[] =
	"step,eps,d,force,E_stretch,E_bend,E_contact,E_self,E_indenter,n_contact,"
	"max_penetration,residual,iterations,converged,stable,n_shifted,eps_unstable,E_kin,time,"
	"self_close,self_cross,seconds";
/* the header before E_self, E_indenter, self_close and self_cross (optional columns:
 * such a file still reads) */
static const char HEADER[] =
	"step,eps,d,force,E_stretch,E_bend,E_contact,n_contact,max_penetration,"
	"residual,iterations,converged,stable,n_shifted,eps_unstable,E_kin,time,seconds";

/* ---- scratch directory -------------------------------------------------- */

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_csv");
	return 0;
}

/* ---- rows with awkward values ------------------------------------------- */

/* A finite double with random bits (all exponents, subnormals included). */
static double random_bits(struct tu_rng *r)
{
	for (;;) {
		uint64_t u = tu_rng_u64(r);
		double v;
		memcpy(&v, &u, sizeof v);
		if (isfinite(v))
			return v;
	}
}

static const double SPECIAL[] = {
	0.0, -0.0, 0.1, 1.0 / 3.0, -2.0 / 3.0, 1e-310, 4.9406564584124654e-324,
	DBL_MIN, DBL_MAX, -DBL_MAX, DBL_EPSILON, 1.0 + DBL_EPSILON, 123456789.0,
	INFINITY, -INFINITY,
};
enum { NSPECIAL = sizeof SPECIAL / sizeof SPECIAL[0] };

static void fill_rows(struct dc_step *rows, int n, uint64_t seed)
{
	struct tu_rng r;
	tu_rng_seed(&r, seed);
	int ncol, s = 0;
	const struct dc_step_column *c = dc_step_columns(&ncol);
	memset(rows, 0, (size_t)n * sizeof *rows);
	for (int i = 0; i < n; i++) {
		for (int k = 0; k < ncol; k++) {
			char *p = (char *)&rows[i] + c[k].offset;
			if (c[k].type == DC_COL_INT) {
				int v = (int)(tu_rng_u64(&r) >> 33) - (1 << 30);
				if (i == 0)
					v = k % 2 ? -1 : 0;
				memcpy(p, &v, sizeof v);
			} else {
				double v = (i + k) % 3 ? random_bits(&r) : SPECIAL[s++ % NSPECIAL];
				memcpy(p, &v, sizeof v);
			}
		}
	}
}

static void assert_rows_equal(const struct dc_step *a, const struct dc_step *b,
                              int n)
{
	int ncol;
	const struct dc_step_column *c = dc_step_columns(&ncol);
	for (int i = 0; i < n; i++)
		for (int k = 0; k < ncol; k++) {
			size_t sz = c[k].type == DC_COL_INT ? sizeof(int) : sizeof(double);
			if (memcmp((const char *)&a[i] + c[k].offset,
			           (const char *)&b[i] + c[k].offset, sz) != 0)
				fail_msg("row %d column %s differs after the round trip", i,
				         c[k].name);
		}
}

/* ---- tests -------------------------------------------------------------- */

static void test_table(void **state)
{
	(void)state;
	int ncol;
	const struct dc_step_column *c = dc_step_columns(&ncol);
	char h[1024] = "";
	for (int k = 0; k < ncol; k++) {
		strcat(h, k ? "," : "");
		strcat(h, c[k].name);
		assert_non_null(c[k].unit);
		assert_non_null(c[k].doc);
		/* the trailing columns come last in the table */
		if (k > 0)
			assert_true(c[k].trailing >= c[k - 1].trailing);
	}
	assert_string_equal(h, HEADER_NOW);
	assert_string_equal(c[ncol - 1].name, "seconds");
	assert_int_equal(c[ncol - 1].trailing, 1);
}

static void test_round_trip(void **state)
{
	enum { N = 200 };
	struct dc_step *rows = malloc(N * sizeof *rows);
	assert_non_null(rows);
	fill_rows(rows, N, 7);
	char err[DC_ERRLEN] = "";
	char pb[512], qb[512], tb[512];
	char *p = tu_path(pb, *state, "steps.csv"), *q = tu_path(qb, *state, "again.csv");
	assert_int_equal(dc_steps_csv_write(p, rows, N, NULL, 0, err), DC_OK);
	assert_int_equal(access(tu_path(tb, *state, "steps.csv.tmp"), F_OK), -1);

	struct dc_step *back;
	int nback;
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &nback, NULL, err), DC_OK);
	assert_int_equal(nback, N);
	assert_rows_equal(rows, back, N);

	/* and the same bytes once more */
	assert_int_equal(dc_steps_csv_write(q, back, nback, NULL, 0, err), DC_OK);
	size_t l1, l2;
	char *t1 = tu_file_read(p, &l1), *t2 = tu_file_read(q, &l2);
	assert_int_equal(l1, l2);
	assert_memory_equal(t1, t2, l1);
	/* first line is the header */
	assert_int_equal(strncmp(t1, HEADER_NOW, strlen(HEADER_NOW)), 0);
	assert_int_equal(t1[strlen(HEADER_NOW)], '\n');
	free(t1);
	free(t2);
	free(back);
	free(rows);
}

static void test_nan(void **state)
{
	struct dc_step row;
	fill_rows(&row, 1, 3);
	row.residual = NAN;
	row.force = -NAN;
	char err[DC_ERRLEN] = "";
	char pb[512];
	char *p = tu_path(pb, *state, "nan.csv");
	assert_int_equal(dc_steps_csv_write(p, &row, 1, NULL, 0, err), DC_OK);
	struct dc_step *back;
	int n;
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &n, NULL, err), DC_OK);
	assert_int_equal(n, 1);
	assert_true(isnan(back[0].residual));
	assert_true(isnan(back[0].force));
	free(back);
}

static void test_empty_table(void **state)
{
	char err[DC_ERRLEN] = "";
	char pb[512];
	char *p = tu_path(pb, *state, "none.csv");
	assert_int_equal(dc_steps_csv_write(p, NULL, 0, NULL, 0, err), DC_OK);
	size_t len;
	char *t = tu_file_read(p, &len);
	assert_int_equal(len, strlen(HEADER_NOW) + 1);
	free(t);
	struct dc_step *back = NULL;
	int n = -1;
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &n, NULL, err), DC_OK);
	assert_int_equal(n, 0);
	free(back);
}

static void test_extra_columns(void **state)
{
	enum { N = 13 };
	struct dc_step rows[N];
	fill_rows(rows, N, 11);
	double nw[N], theta[N];
	struct tu_rng r;
	tu_rng_seed(&r, 5);
	for (int i = 0; i < N; i++) {
		nw[i] = (double)(i % 7);
		theta[i] = random_bits(&r);
	}
	const struct dc_column extra[] = { { "n_w", nw }, { "theta_c", theta } };
	char err[DC_ERRLEN] = "";
	char pb[512];
	char *p = tu_path(pb, *state, "extra.csv");
	assert_int_equal(dc_steps_csv_write(p, rows, N, extra, 2, err), DC_OK);

	/* header: the extras come just before seconds, and seconds is the last
	 * field of every line */
	size_t len;
	char *t = tu_file_read(p, &len);
	const char *want = "self_cross,n_w,theta_c,seconds\n";
	char *nl = strchr(t, '\n');
	assert_non_null(nl);
	assert_int_equal(strncmp(nl + 1 - strlen(want), want, strlen(want)), 0);
	int line = 0;
	for (char *s = t; *s; line++) {
		char *e = strchr(s, '\n');
		assert_non_null(e);
		*e = '\0';
		char *last = strrchr(s, ',');
		assert_non_null(last);
		if (line > 0) {
			double sec = strtod(last + 1, NULL);
			assert_memory_equal(&sec, &rows[line - 1].seconds, sizeof sec);
		}
		s = e + 1;
	}
	assert_int_equal(line, N + 1);
	free(t);

	struct dc_step *back;
	int n;
	struct dc_steps_extra ex;
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &n, &ex, err), DC_OK);
	assert_int_equal(n, N);
	assert_rows_equal(rows, back, N);
	assert_int_equal(ex.ncol, 2);
	assert_string_equal(ex.name[0], "n_w");
	assert_string_equal(ex.name[1], "theta_c");
	assert_memory_equal(ex.v, nw, sizeof nw);
	assert_memory_equal(ex.v + N, theta, sizeof theta);
	dc_steps_extra_free(&ex);
	free(back);

	/* without a place for the extras they are skipped */
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &n, NULL, err), DC_OK);
	assert_rows_equal(rows, back, N);
	free(back);
	/* a file without extras gives none */
	assert_int_equal(dc_steps_csv_write(p, rows, N, NULL, 0, err), DC_OK);
	assert_int_equal(dc_steps_csv_read(p, -1, &back, &n, &ex, err), DC_OK);
	assert_int_equal(ex.ncol, 0);
	dc_steps_extra_free(&ex);
	free(back);
}

static void test_bad_extra_names(void **state)
{
	struct dc_step row;
	fill_rows(&row, 1, 1);
	double v = 1.0;
	char err[DC_ERRLEN] = "";
	char pb[512];
	char *p = tu_path(pb, *state, "bad.csv");
	const struct dc_column bad[][2] = {
		{ { "a,b", &v }, { "c", &v } },
		{ { "", &v }, { "c", &v } },
		{ { "with space", &v }, { "c", &v } },
		{ { "force", &v }, { "c", &v } },   /* a table column */
		{ { "c", &v }, { "c", &v } },       /* twice */
		{ { "c", NULL }, { "d", &v } },     /* no values */
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		err[0] = '\0';
		assert_int_equal(dc_steps_csv_write(p, &row, 1, bad[k], 2, err), DC_EINVAL);
		assert_non_null(strstr(err, p));
		assert_int_equal(access(p, F_OK), -1);
	}
}

/* A broken file must fail with DC_EIO and a message holding every piece of
 * `want`. */
static void expect_error(void **state, const char *text, const char *want1,
                         const char *want2)
{
	char pb[512];
	char *p = tu_path(pb, *state, "broken.csv");
	tu_file_write_text(p, text);
	char err[DC_ERRLEN] = "";
	struct dc_step dummy, *rows = &dummy; /* must be reset */
	int n = 99;
	int rc = dc_steps_csv_read(p, -1, &rows, &n, NULL, err);
	print_message("  %s\n", err);
	assert_int_equal(rc, DC_EIO);
	assert_null(rows);
	assert_int_equal(n, 0);
	assert_non_null(strstr(err, p));
	assert_non_null(strstr(err, want1));
	if (want2)
		assert_non_null(strstr(err, want2));
}

static void test_broken_files(void **state)
{
	char good[2048];
	const char *row = "3,0.5,1.5,2,3,4,5,6,0.25,1e-9,7,1,1,0,nan,0,0,0.125";
	snprintf(good, sizeof good, "%s\n%s\n", HEADER, row);
	{ /* the good one is good */
		char pb[512];
	char *p = tu_path(pb, *state, "good.csv");
		tu_file_write_text(p, good);
		char err[DC_ERRLEN] = "";
		struct dc_step *rows;
		int n;
		assert_int_equal(dc_steps_csv_read(p, -1, &rows, &n, NULL, err), DC_OK);
		assert_int_equal(n, 1);
		assert_int_equal(rows[0].step, 3);
		assert_true(rows[0].residual == 1e-9);
		assert_int_equal(rows[0].stable, 1);
		free(rows);
	}
	char t[4096];
	expect_error(state, "", "empty", NULL);
	/* header without residual */
	expect_error(state,
	             "step,eps,d,force,E_stretch,E_bend,E_contact,n_contact,"
	             "max_penetration,iterations,converged,stable,n_shifted,E_kin,time,seconds\n",
	             "line 1", "'residual'");
	snprintf(t, sizeof t, "%s,eps\n", HEADER);
	expect_error(state, t, "line 1", "'eps' appears twice");
	snprintf(t, sizeof t, "%s,\n", HEADER);
	expect_error(state, t, "line 1", "no name");
	snprintf(t, sizeof t, "%s%s\n", good, "4,0.5,1.5,2,3,4,5,6,0.25,1e-9,7,1,1,0");
	expect_error(state, t, "line 3 has 14 fields", "18 columns");
	snprintf(t, sizeof t, "%s%s\n", good, "4,0.5,1.5,abc,3,4,5,6,0.25,1e-9,7,1,1,0,nan,0,0,1");
	expect_error(state, t, "line 3, column 'force'", "'abc' is not a number");
	snprintf(t, sizeof t, "%s%s\n", good, "4,0.5,1.5,2,3,4,5,6.5,0.25,1e-9,7,1,1,0,nan,0,0,1");
	expect_error(state, t, "line 3, column 'n_contact'", "not an integer");
	snprintf(t, sizeof t, "%s%s\n", good, "4,0.5,1.5,2,3,4,5,6,0.25,,7,1,1,0,nan,0,0,1");
	expect_error(state, t, "line 3, column 'residual'", "not a number");
	snprintf(t, sizeof t, "%s\n%s\n", good, row);
	expect_error(state, t, "line 3 is empty", NULL);
	snprintf(t, sizeof t, "%s%s\n", good, "4,0.5,1.5,2 x,3,4,5,6,0.25,1,7,1,1,0,nan,0,0,1");
	expect_error(state, t, "line 3, column 'force'", "not a number");

	/* missing file */
	char err[DC_ERRLEN] = "";
	struct dc_step *rows;
	int n;
	char pb[512];
	char *p = tu_path(pb, *state, "no-such.csv");
	assert_int_equal(dc_steps_csv_read(p, -1, &rows, &n, NULL, err), DC_EIO);
	assert_non_null(strstr(err, p));
	assert_non_null(strstr(err, "No such file"));
}

static void test_columns_any_order_crlf(void **state)
{
	/* columns found by name; CRLF line ends are fine; a file without the
	 * optional column eps_unstable (written before it existed) reads it
	 * as NAN */
	const char *text =
		"seconds,step,eps,d,force,E_stretch,E_bend,E_contact,n_contact,"
		"max_penetration,residual,iterations,converged,stable,n_shifted,E_kin,time\r\n"
		"9.5,2,0.5,1.5,2,3,4,5,6,0.25,1e-9,7,1,-1,0,0,0\r\n";
	char pb[512];
	char *p = tu_path(pb, *state, "order.csv");
	tu_file_write_text(p, text);
	char err[DC_ERRLEN] = "";
	struct dc_step *rows;
	int n;
	assert_int_equal(dc_steps_csv_read(p, -1, &rows, &n, NULL, err), DC_OK);
	assert_int_equal(n, 1);
	assert_true(rows[0].seconds == 9.5);   /* the file's text read back, not a time taken */
	assert_int_equal(rows[0].step, 2);
	assert_int_equal(rows[0].stable, -1);
	assert_int_equal(rows[0].n_shifted, 0);
	assert_true(isnan(rows[0].eps_unstable));
	free(rows);
}

/* ---- bounds --------------------------------------------------------------- */

static const char ROW[] = "4,0.5,1.5,2,3,4,5,6,0.25,1e-9,7,1,1,0,nan,0,0,1";

/* steps.csv: at most max_rows rows (a run's steps + 1), lines within
 * their column count's width, a regular file. */
static void test_steps_bounds(void **state)
{
	char pb[512], err[DC_ERRLEN] = "", t[4096];
	char *p = tu_path(pb, *state, "steps.csv");
	struct dc_step *rows;
	int n;
	snprintf(t, sizeof t, "%s\n%s\n%s\n%s\n", HEADER, ROW, ROW, ROW);
	tu_file_write_text(p, t);
	assert_int_equal(dc_steps_csv_read(p, 3, &rows, &n, NULL, err), DC_OK);
	assert_int_equal(n, 3);
	free(rows);
	assert_int_equal(dc_steps_csv_read(p, 2, &rows, &n, NULL, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, p));
	assert_non_null(strstr(err, "line 4: more than 2 rows, the steps 0 to 1 of the run"));
	assert_null(rows);

	/* 10 MB lines: the header, a data line (18 columns of 32 bytes) */
	const size_t big = 10u << 20;
	char *L = malloc(big + 8192);
	assert_non_null(L);
	memset(L, 'a', big);
	snprintf(L + big, 64, "\n%s\n", ROW);
	tu_file_write_text(p, L);
	assert_int_equal(dc_steps_csv_read(p, -1, &rows, &n, NULL, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "line 1 is longer than 65536 bytes"));
	size_t o = (size_t)snprintf(L, 8192, "%s\n%s\n4", HEADER, ROW);
	memset(L + o, '0', big);
	snprintf(L + o + big, 64, ",0.5,1.5,2,3,4,5,6,0.25,1e-9,7,1,1,0,nan,0,0,1\n");
	tu_file_write_text(p, L);
	assert_int_equal(dc_steps_csv_read(p, -1, &rows, &n, NULL, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "line 3 is longer than 576 bytes"));
	free(L);

	/* /dev/zero through a symlink */
	char zb[512];
	char *z = tu_path(zb, *state, "zero.csv");
	assert_int_equal(symlink("/dev/zero", z), 0);
	assert_int_equal(dc_steps_csv_read(z, -1, &rows, &n, NULL, err), DC_EIO);
	assert_non_null(strstr(err, "zero.csv is not a regular file (it is a character device)"));
}

/* cones.csv: at most max_rows rows, 9 fields of 32 bytes, a regular file. */
static void test_cones_bounds(void **state)
{
	static const char head[] = "step,eps,index,centre,half_angle,major,lift,lo,hi\n";
	static const char row[] = "3,0.5,0,1,0.25,1,0.1,0.5,1.5\n";
	char pb[512], err[DC_ERRLEN] = "", t[1024];
	char *p = tu_path(pb, *state, "cones.csv");
	struct dc_cone_row *rows;
	int n;
	snprintf(t, sizeof t, "%s%s%s", head, row, row);
	tu_file_write_text(p, t);
	assert_int_equal(dc_cones_csv_read(p, 2, &rows, &n, err), DC_OK);
	assert_int_equal(n, 2);
	assert_true(rows[1].c.half_angle == 0.25);
	free(rows);
	assert_int_equal(dc_cones_csv_read(p, 1, &rows, &n, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "cones.csv line 3: more than 1 rows"));

	const size_t big = 10u << 20;
	char *L = malloc(big + 1024);
	assert_non_null(L);
	size_t o = (size_t)snprintf(L, 1024, "%s3", head);
	memset(L + o, '0', big);
	snprintf(L + o + big, 64, ",0.5,0,1,0.25,1,0.1,0.5,1.5\n");
	tu_file_write_text(p, L);
	assert_int_equal(dc_cones_csv_read(p, -1, &rows, &n, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "line 2 is longer than 288 bytes"));
	free(L);

	char zb[512];
	char *z = tu_path(zb, *state, "zero.csv");
	assert_int_equal(symlink("/dev/zero", z), 0);
	assert_int_equal(dc_cones_csv_read(z, -1, &rows, &n, err), DC_EIO);
	assert_non_null(strstr(err, "zero.csv is not a regular file"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table),
		cmocka_unit_test_setup_teardown(test_round_trip, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_nan, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_empty_table, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_extra_columns, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_bad_extra_names, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_broken_files, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_columns_any_order_crlf, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_steps_bounds, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_cones_bounds, setup_dir, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
