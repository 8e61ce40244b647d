/* Atomic writes: after success the target holds the new contents and no
 * .tmp is left; a writer that fails, or a target in a directory that does
 * not exist, returns an error naming the path, leaves the old target as it
 * was (or none) and no .tmp.  Every writer of the run directory (steps.csv,
 * snapshots, checkpoint) behaves so. */
#include <dirent.h>
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "io/atomic.h"
#include "io/checkpoint.h"
#include "io/dump.h"
#include "io/steps_csv.h"
#include "tmpdir.h"

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_atomic");
	return 0;
}

static int exists(const char *path)
{
	return access(path, F_OK) == 0;
}

/* Number of entries in dir besides . and .. */
static int entries(const char *dir)
{
	DIR *d = opendir(dir);
	assert_non_null(d);
	int n = 0;
	struct dirent *e;
	while ((e = readdir(d)))
		n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
	closedir(d);
	return n;
}

static void test_write_and_replace(void **state)
{
	char p[512], tmp[512], err[DC_ERRLEN] = "";
	tu_path(p, *state, "params.json");
	tu_path(tmp, *state, "params.json.tmp");
	assert_int_equal(dc_atomic_write_data(p, "{\"a\":1}\n", 8, err), DC_OK);
	assert_false(exists(tmp));
	char *t = tu_file_read(p, NULL);
	assert_string_equal(t, "{\"a\":1}\n");
	free(t);
	/* replaced whole, also by something shorter; a stale .tmp is no trouble */
	tu_file_write_text(tmp, "stale leftover of a killed run");
	assert_int_equal(dc_atomic_write_data(p, "{}", 2, err), DC_OK);
	assert_false(exists(tmp));
	t = tu_file_read(p, NULL);
	assert_string_equal(t, "{}");
	free(t);
	/* an empty file */
	assert_int_equal(dc_atomic_write_data(p, NULL, 0, err), DC_OK);
	t = tu_file_read(p, NULL);
	assert_string_equal(t, "");
	free(t);
	assert_int_equal(entries(*state), 1);
}

struct half {
	int calls;
};

/* Writes half a file, then fails. */
static int write_half(FILE *f, const char *path, void *ctx, char *err)
{
	struct half *h = ctx;
	h->calls++;
	if (fputs("step,eps\n0,0.", f) < 0)
		return dc_io_errno(err, "cannot write", path);
	snprintf(err, DC_ERRLEN, "cannot write %s: the experiment blew up", path);
	return DC_ENAN;
}

static void test_failing_writer(void **state)
{
	char p[512], err[DC_ERRLEN] = "";
	tu_path(p, *state, "steps.csv");
	assert_int_equal(dc_atomic_write_data(p, "old\n", 4, err), DC_OK);
	struct half h = { 0 };
	assert_int_equal(dc_atomic_write(p, write_half, &h, err), DC_ENAN);
	assert_int_equal(h.calls, 1);
	/* the writer's own code and message come back */
	assert_non_null(strstr(err, "the experiment blew up"));
	assert_non_null(strstr(err, p));
	/* the old file is untouched and the half-written .tmp gone */
	char *t = tu_file_read(p, NULL);
	assert_string_equal(t, "old\n");
	free(t);
	assert_int_equal(entries(*state), 1);

	/* the same without an old file: nothing is left at all */
	tu_path(p, *state, "fresh.csv");
	assert_int_equal(dc_atomic_write(p, write_half, &h, err), DC_ENAN);
	assert_false(exists(p));
	assert_int_equal(entries(*state), 1);
}

static void test_no_directory(void **state)
{
	char dir[512], p[512], err[DC_ERRLEN] = "";
	tu_path(dir, *state, "no-such-dir");
	tu_path(p, dir, "steps.csv");
	const char *why = strerror(ENOENT);

	err[0] = '\0';
	assert_int_equal(dc_atomic_write_data(p, "x", 1, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, p));
	assert_non_null(strstr(err, why));
	assert_false(exists(p));

	struct dc_step row = { 0 };
	err[0] = '\0';
	assert_int_equal(dc_steps_csv_write(p, &row, 1, NULL, 0, err), DC_EIO);
	assert_non_null(strstr(err, p));
	assert_non_null(strstr(err, why));
	assert_false(exists(p));

	double x[6] = { 0, 0, 0, 1, 0, 0 };
	tu_path(p, dir, "step_000000.dump");
	err[0] = '\0';
	assert_int_equal(dc_dump_write(p, 0, 2, x, NULL, NULL, NULL, 0, err), DC_EIO);
	assert_non_null(strstr(err, p));
	assert_false(exists(p));

	struct dc_exp_state st = { .next_step = 1, .x = x, .x_prev = x, .d = 0, .d_prev = 0 };
	tu_path(p, dir, "checkpoint.bin");
	err[0] = '\0';
	assert_int_equal(dc_checkpoint_write(p, &st, 2, &row, 1, "fp", err), DC_EIO);
	assert_non_null(strstr(err, p));
	assert_false(exists(p));
	assert_int_equal(entries(*state), 0);
}

static void test_mkdir(void **state)
{
	char d[512], f[512], err[DC_ERRLEN] = "";
	tu_path(d, *state, "snapshots");
	assert_int_equal(dc_io_mkdir(d, err), DC_OK);
	struct stat sb;
	assert_int_equal(stat(d, &sb), 0);
	assert_true(S_ISDIR(sb.st_mode));
	assert_int_equal(dc_io_mkdir(d, err), DC_OK); /* already there */
	tu_path(f, *state, "file");
	assert_int_equal(dc_atomic_write_data(f, "x", 1, err), DC_OK);
	assert_int_equal(dc_io_mkdir(f, err), DC_EIO);
	assert_non_null(strstr(err, f));
	tu_path(f, *state, "a/b");
	assert_int_equal(dc_io_mkdir(f, err), DC_EIO); /* no parents */
	assert_non_null(strstr(err, f));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_write_and_replace, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_failing_writer, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_no_directory, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_mkdir, setup_dir, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
