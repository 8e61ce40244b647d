/* cones.csv read back (dc_cones_csv_read, what --resume reads): a written
 * file's rows come back exactly, and a row whose step, index or major is
 * not an integer of int range (1.5, 4580551369, nan: values a cast to int
 * cannot take) is refused with the file, line and column, not converted. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "io/observables.h"
#include "tmpdir.h"

static const char HEADER[] = "step,eps,index,centre,half_angle,major,lift,lo,hi\n";

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_cones");
	return 0;
}

static void test_rows_read_back(void **state)
{
	char path[TU_PATH_MAX], err[DC_ERRLEN];
	tu_path(path, *state, "cones.csv");
	char text[512];
	snprintf(text, sizeof text, "%s%s%s", HEADER,
	         "3,0.015,0,-1.6453776907456225,0.48,1,0.0045,-2.1,-1.2\n",
	         "-7,0.5,2147483647,3.14,0.1,0,1e-300,0,1\n");
	tu_file_write_text(path, text);
	struct dc_cone_row *r;
	int n;
	if (dc_cones_csv_read(path, -1, &r, &n, err) != DC_OK)
		fail_msg("%s", err);
	assert_int_equal(n, 2);
	assert_int_equal(r[0].step, 3);
	assert_int_equal(r[0].index, 0);
	assert_int_equal(r[0].c.major, 1);
	assert_true(r[0].c.centre == -1.6453776907456225);
	assert_int_equal(r[1].step, -7);
	assert_int_equal(r[1].index, 2147483647);
	assert_true(r[1].c.lift == 1e-300);
	free(r);
}

static void test_non_integers_refused(void **state)
{
	static const struct { const char *row, *msg; } bad[] = {
		{ "1.5,0,0,0,0,1,0,0,0", "line 2: step = 1.5 is not an integer" },
		{ "1,0,4580551369,0,0,1,0,0,0", "line 2: index = 4580551369 is not an integer" },
		{ "1,0,0,0,0,4580551369,0,0,0", "line 2: major = 4580551369 is not an integer" },
		{ "1,0,-2147483649,0,0,1,0,0,0", "line 2: index = -2147483649 is not an integer" },
		{ "nan,0,0,0,0,1,0,0,0", "line 2: step = nan is not an integer" },
		{ "1,0,0,0,0,inf,0,0,0", "line 2: major = inf is not an integer" },
	};
	char path[TU_PATH_MAX], err[DC_ERRLEN];
	tu_path(path, *state, "cones.csv");
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char text[256];
		snprintf(text, sizeof text, "%s%s\n", HEADER, bad[i].row);
		tu_file_write_text(path, text);
		struct dc_cone_row *r = NULL;
		int n = -1;
		err[0] = '\0';
		int rc = dc_cones_csv_read(path, -1, &r, &n, err);
		if (rc != DC_EIO || !strstr(err, bad[i].msg) || !strstr(err, path))
			fail_msg("'%s': rc %d, message '%s', not '%s'", bad[i].row, rc, err, bad[i].msg);
		assert_null(r);
		assert_int_equal(n, 0);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_rows_read_back, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_non_integers_refused, setup_dir,
		                                tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
