/* log.txt: every line is "YYYY-MM-DDTHH:MM:SSZ message" with the UTC time
 * of writing, each line of a multi-line message stamped, long messages
 * whole, reopening appends, the echo stream gets the same lines, a NULL log
 * is a no-op and a missing directory an error that names the path. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "io/log.h"
#include "tmpdir.h"

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_log");
	return 0;
}

static void stamp_now(char out[32])
{
	time_t t = time(NULL);
	struct tm tm;
	assert_non_null(gmtime_r(&t, &tm));
	assert_true(strftime(out, 32, "%Y-%m-%dT%H:%M:%SZ", &tm) > 0);
}

/* Reads the lines of f (rewound) into lines[], returns their number. */
static int read_lines(FILE *f, char lines[][2048], int max)
{
	rewind(f);
	int n = 0;
	while (n < max && fgets(lines[n], 2048, f)) {
		size_t l = strlen(lines[n]);
		assert_true(l > 0 && lines[n][l - 1] == '\n');
		lines[n][l - 1] = '\0';
		n++;
	}
	return n;
}

/* "YYYY-MM-DDTHH:MM:SSZ " with the stamp between lo and hi (ISO 8601 UTC
 * stamps of one format sort as text). */
static const char *check_stamp(const char *line, const char *lo, const char *hi)
{
	static const char pat[] = "dddd-dd-ddTdd:dd:ddZ ";
	for (size_t i = 0; i < sizeof pat - 1; i++) {
		if (pat[i] == 'd')
			assert_true(line[i] >= '0' && line[i] <= '9');
		else
			assert_int_equal(line[i], pat[i]);
	}
	assert_true(strncmp(line, lo, 20) >= 0);
	assert_true(strncmp(line, hi, 20) <= 0);
	return line + 21;
}

static void test_lines(void **state)
{
	char lo[32], hi[32], err[DC_ERRLEN] = "", path[512];
	snprintf(path, sizeof path, "%s/log.txt", (const char *)*state);
	char *long_msg = malloc(1500);
	assert_non_null(long_msg);
	for (int i = 0; i < 1499; i++)
		long_msg[i] = (char)('a' + i % 26);
	long_msg[1499] = '\0';

	FILE *echo = tmpfile();
	assert_non_null(echo);
	stamp_now(lo);
	struct dc_log *log;
	assert_int_equal(dc_log_open(&log, *state, err), DC_OK);
	dc_log_echo(log, echo);
	assert_int_equal(dc_log_printf(log, "dcone %s: run started, %d steps", "0.1.0", 40),
	                 DC_OK);
	assert_int_equal(dc_log_printf(log, "step %d did not converge\nresidual %.3g N\n",
	                               7, 1.5e-3), DC_OK);
	assert_int_equal(dc_log_printf(log, "%s", long_msg), DC_OK);
	assert_string_equal(dc_log_errmsg(log), "");
	assert_int_equal(dc_log_close(log, err), DC_OK);
	/* reopened: appends */
	assert_int_equal(dc_log_open(&log, *state, err), DC_OK);
	assert_int_equal(dc_log_printf(log, "resumed"), DC_OK);
	assert_int_equal(dc_log_close(log, err), DC_OK);
	stamp_now(hi);

	static char lines[8][2048];
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	int n = read_lines(f, lines, 8);
	fclose(f);
	assert_int_equal(n, 5);
	assert_string_equal(check_stamp(lines[0], lo, hi), "dcone 0.1.0: run started, 40 steps");
	assert_string_equal(check_stamp(lines[1], lo, hi), "step 7 did not converge");
	assert_string_equal(check_stamp(lines[2], lo, hi), "residual 0.0015 N");
	assert_string_equal(check_stamp(lines[3], lo, hi), long_msg);
	assert_string_equal(check_stamp(lines[4], lo, hi), "resumed");

	/* the echo got the lines written while it was set */
	n = read_lines(echo, lines, 8);
	fclose(echo);
	assert_int_equal(n, 4);
	assert_string_equal(check_stamp(lines[2], lo, hi), "residual 0.0015 N");
	free(long_msg);
}

static void test_null_and_missing(void **state)
{
	assert_int_equal(dc_log_printf(NULL, "nobody listens %d", 1), DC_OK);
	assert_int_equal(dc_log_close(NULL, NULL), DC_OK);
	char dir[512], err[DC_ERRLEN] = "";
	snprintf(dir, sizeof dir, "%s/no-such-dir", (const char *)*state);
	struct dc_log *log = (struct dc_log *)dir;
	assert_int_equal(dc_log_open(&log, dir, err), DC_EIO);
	assert_null(log);
	assert_non_null(strstr(err, dir));
	assert_non_null(strstr(err, "log.txt"));
	assert_non_null(strstr(err, strerror(ENOENT)));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_lines, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_null_and_missing, setup_dir, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
