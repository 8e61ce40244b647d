/* The binding API (dcone/api.h) from C, so that its code also runs under
 * ASan and UBSan (the Python tests that use it are not in that pass):
 * cases, the driver's values against a run directory of the same case,
 * its forces against its record, errors, and dc_case_run's statuses. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/api.h"
#include "dcone/terms.h"
#include "io/steps_csv.h"
#include "dcone/rundir.h"

#include "tmpdir.h"

static const char *const small[][2] = {
	{ "R_p", "6" }, { "R_r", "4" }, { "R_c", "1" }, { "h", "0.05" },
	{ "steps", "3" }, { "eps_max", "0.15" }, { "threads", "1" },
};

static struct dc_case *small_case(void)
{
	struct dc_case *c;
	char err[DC_ERRLEN];
	assert_int_equal(dc_case_new(&c, err), DC_OK);
	for (size_t k = 0; k < sizeof small / sizeof small[0]; k++)
		assert_int_equal(dc_case_set(c, small[k][0], small[k][1], "test_api", err), DC_OK);
	assert_int_equal(dc_case_resolve(c, err), DC_OK);
	return c;
}

static void test_case_errors(void **state)
{
	(void)state;
	struct dc_case *c;
	char err[DC_ERRLEN], buf[64], tiny[2];
	assert_int_equal(dc_case_new(&c, err), DC_OK);
	assert_int_equal(dc_case_set(c, "h", "-1", "test_api", err), DC_EINVAL);
	assert_non_null(strstr(err, "h = -1 must be > 0 (from test_api)"));
	assert_int_equal(dc_case_get(c, "Rp", buf, sizeof buf, err), DC_EINVAL);
	assert_non_null(strstr(err, "unknown parameter 'Rp'"));
	assert_int_equal(dc_case_get(c, "R_p", tiny, sizeof tiny, err), DC_EINVAL);
	assert_int_equal(dc_case_set(c, "R_c", "20", "test_api", err), DC_OK);
	assert_int_equal(dc_case_resolve(c, err), DC_EINVAL);
	assert_non_null(strstr(err, "R_c"));
	dc_case_free(c);
	dc_case_free(NULL);
	dc_driver_destroy(NULL);
}

/* The driver's every value equals the run directory's steps.csv (the same
 * steps), its forces give the record's residual and clamp force. */
static void test_driver_equals_rundir(void **state)
{
	const char *dir = *state;
	char err[DC_ERRLEN], path[TU_PATH_MAX];
	struct dc_case *c = small_case();
	struct dc_driver *d;
	int status;

	tu_path(path, dir, "run");
	assert_int_equal(dc_case_run(c, path, DC_RUNDIR_NEW, "test_api", NULL, &status, err),
	                 DC_OK);
	assert_int_equal(status, 0);
	/* a second new run into it is refused as bad input */
	assert_int_equal(dc_case_run(c, path, DC_RUNDIR_NEW, NULL, NULL, &status, err), DC_EEXIST);
	assert_int_equal(status, 2);
	assert_int_equal(dc_case_run(c, path, 7, NULL, NULL, &status, err), DC_EINVAL);

	struct dc_step *rows;
	struct dc_steps_extra ex = { 0 };
	int nrows;
	tu_path(path, dir, "run/steps.csv");
	assert_int_equal(dc_steps_csv_read(path, -1, &rows, &nrows, &ex, err), DC_OK);
	assert_int_equal(nrows, 4);

	assert_int_equal(dc_driver_create(&d, c, err), DC_OK);
	dc_case_free(c);   /* the driver has its copy */
	double v, *f = malloc(3 * (size_t)dc_driver_n(d) * sizeof *f), e[DC_NTERMS + 1];
	assert_non_null(f);
	assert_int_equal(dc_driver_value(d, "force", &v, err), DC_EINVAL);
	assert_int_equal(dc_driver_step_index(d), -1);
	const unsigned char *clamped = dc_driver_clamped(d);
	for (int k = 0; k < nrows; k++) {
		assert_int_equal(dc_driver_step(d, err), DC_OK);
		assert_int_equal(dc_driver_step_index(d), k);
		assert_int_equal(dc_driver_value(d, "force", &v, err), DC_OK);
		assert_true(v == rows[k].force);
		assert_int_equal(dc_driver_value(d, "iterations", &v, err), DC_OK);
		assert_true(v == rows[k].iterations);
		for (int cc = 0; cc < ex.ncol; cc++) {
			assert_int_equal(dc_driver_value(d, ex.name[cc], &v, err), DC_OK);
			double want = ex.v[cc * nrows + k];
			assert_true(v == want || (isnan(v) && isnan(want)));
		}
		assert_int_equal(dc_driver_forces(d, f, e, err), DC_OK);
		double fmax = 0, fz = 0;
		for (int i = 0; i < dc_driver_n(d); i++) {
			if (clamped[i]) {
				fz -= f[3 * i + 2];
				continue;
			}
			double a = sqrt(f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1] +
			                f[3 * i + 2] * f[3 * i + 2]);
			fmax = a > fmax ? a : fmax;
		}
		assert_true(fabs(fmax - rows[k].residual) <= 1e-9 * rows[k].residual + 1e-15);
		assert_true(fabs(fz - rows[k].force) <= 1e-9 * fabs(rows[k].force) + 1e-12);
		assert_true(fabs(e[1] - rows[k].E_bend) <= 1e-12 * rows[k].E_bend + 1e-300);
		int nc;
		const double *cones = dc_driver_cones(d, &nc);
		int major = 0;
		for (int j = 0; j < nc; j++)
			major += cones[6 * j + 5] == 1.0;
		assert_int_equal(dc_driver_value(d, "n_cones", &v, err), DC_OK);
		assert_int_equal(major, (int)v);
	}
	assert_true(dc_driver_done(d));
	assert_int_equal(dc_driver_step(d, err), DC_EINVAL);
	assert_int_equal(dc_driver_value(d, "nope", &v, err), DC_EINVAL);
	assert_non_null(strstr(err, "'nope' is not a column"));

	/* the columns: steps.csv's header, in order */
	tu_path(path, dir, "run/steps.csv");
	char *text = tu_file_read(path, NULL), header[2048] = "";
	for (int i = 0; dc_driver_column(i); i++) {
		strcat(header, i ? "," : "");
		strcat(header, dc_driver_column(i));
		assert_non_null(dc_driver_column_unit(i));
	}
	assert_int_equal(strncmp(text, header, strlen(header)), 0);
	assert_int_equal(text[strlen(header)], '\n');

	/* every triangle's edges are bonds of length q0 in the reference */
	int nb, nt;
	const int *b = dc_driver_bonds(d, &nb);
	const int *t = dc_driver_triangles(d, &nt, err);
	const double *x0 = dc_driver_reference(d);
	assert_non_null(t);
	assert_true(nt > nb / 2);
	for (int j = 0; j < nt; j++) {
		const double *p = x0 + 3 * t[3 * j], *q = x0 + 3 * t[3 * j + 1], *r = x0 + 3 * t[3 * j + 2];
		double area = 0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
		assert_true(fabs(area - sqrt(3.0) / 4 * 0.25) < 1e-12);
	}
	assert_true(b[0] >= 0 && b[1] < dc_driver_n(d));
	assert_true(dc_driver_triangles(d, &nt, err) == t);   /* made once */

	free(text);
	free(f);
	free(rows);
	dc_steps_extra_free(&ex);
	dc_driver_destroy(d);
}

static double value(const struct dc_driver *d, const char *name)
{
	char err[DC_ERRLEN];
	double v;
	assert_int_equal(dc_driver_value(d, name, &v, err), DC_OK);
	return v;
}

/* dc_driver_step_to: to the clamp heights of the load steps it is the
 * load step itself (the same computation on the same doubles: every
 * value bit-equal); back to d = 0 the sheet is flat again (the flat sheet
 * is the equilibrium there: every free particle's force is below ftol
 * and none touches the ring, so the clamp's force, the sum of the free
 * particles' forces with the sign changed, is at most n_free * ftol);
 * before step 0, a non-finite height, or with |d| > R_p it is refused. */
static void test_driver_step_to(void **state)
{
	(void)state;
	static const char *const same[] = { "d", "force", "E_stretch", "E_bend", "E_contact",
	                                    "n_contact", "residual", "iterations", "n_w",
	                                    "n_cones", "theta_c", "stable" };
	char err[DC_ERRLEN];
	struct dc_case *c = small_case();
	struct dc_driver *a, *b;
	assert_int_equal(dc_driver_create(&a, c, err), DC_OK);
	assert_int_equal(dc_driver_create(&b, c, err), DC_OK);
	assert_int_equal(dc_driver_step_to(b, 0.1, err), DC_EINVAL);
	assert_non_null(strstr(err, "step 0"));
	assert_int_equal(dc_driver_step(a, err), DC_OK);
	assert_int_equal(dc_driver_step(b, err), DC_OK);
	assert_int_equal(dc_driver_step_to(b, NAN, err), DC_EINVAL);
	assert_int_equal(dc_driver_step_to(b, 7.0, err), DC_EINVAL);   /* R_p = 6 */
	assert_non_null(strstr(err, "R_p"));
	while (!dc_driver_done(a)) {
		assert_int_equal(dc_driver_step(a, err), DC_OK);
		assert_int_equal(dc_driver_step_to(b, value(a, "d"), err), DC_OK);
		assert_int_equal(dc_driver_step_index(b), dc_driver_step_index(a));
		for (size_t k = 0; k < sizeof same / sizeof same[0]; k++) {
			double va = value(a, same[k]), vb = value(b, same[k]);
			assert_memory_equal(&va, &vb, sizeof va);
		}
	}
	assert_true(value(a, "n_cones") >= 1);   /* the unloading below starts coned */
	/* unloaded: past the run's last step, flat again */
	assert_int_equal(dc_driver_step_to(b, 0.0, err), DC_OK);
	assert_int_equal(dc_driver_step_index(b), dc_driver_last_step(b) + 1);
	assert_true(value(b, "converged") == 1 && value(b, "stable") == 1);
	assert_true(value(b, "n_contact") == 0 && value(b, "n_cones") == 0);
	int n_free = 0;
	const unsigned char *clamped = dc_driver_clamped(b);
	for (int i = 0; i < dc_driver_n(b); i++)
		n_free += !clamped[i];
	char ftol[64];
	assert_int_equal(dc_case_get(c, "ftol", ftol, sizeof ftol, err), DC_OK);
	assert_true(fabs(value(b, "force")) <= n_free * atof(ftol));
	dc_driver_destroy(a);
	dc_driver_destroy(b);
	dc_case_free(c);
}

/* A stop flag set before the run stops it after its first step: status
 * 130, and the resume completes it. */
static void test_case_run_stop_and_resume(void **state)
{
	const char *dir = *state;
	char err[DC_ERRLEN], path[TU_PATH_MAX];
	struct dc_case *c = small_case();
	int status, stop = 1;

	tu_path(path, dir, "stopped");
	assert_int_equal(dc_case_run(c, path, DC_RUNDIR_NEW, NULL, &stop, &status, err),
	                 DC_EINTR);
	assert_int_equal(status, 130);
	assert_int_equal(dc_case_run(c, path, DC_RUNDIR_RESUME, NULL, NULL, &status, err), DC_OK);
	assert_int_equal(status, 0);
	tu_path(path, dir, "stopped/log.txt");
	char *log = tu_file_read(path, NULL);
	assert_non_null(strstr(log, "stop requested"));
	assert_non_null(strstr(log, "done: exit status 130"));
	assert_non_null(strstr(log, "done: exit status 0"));
	free(log);
	dc_case_free(c);
}

static int setup(void **state)
{
	*state = tu_tmpdir_make("api");
	return 0;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_case_errors),
		cmocka_unit_test(test_driver_step_to),
		cmocka_unit_test_setup_teardown(test_driver_equals_rundir, setup, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_case_run_stop_and_resume, setup,
		                                tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
