/* A directory dcone writes into (src/io/outdir.c): clearing removes only
 * dcone's names (files, and links as links), keeps and reports everything
 * else, and refuses a subdirectory that is a symbolic link, touching
 * nothing behind it; the lock is exclusive between open descriptors, names
 * its holder's pid, and a waiter stops when asked. */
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

#include "io/outdir.h"
#include "tmpdir.h"

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_outdir");
	return 0;
}

static int exists(const char *path)
{
	struct stat sb;
	return lstat(path, &sb) == 0;
}

struct kept {
	int n;
	char names[512];
};

static void on_kept(void *ctx, const char *path)
{
	struct kept *k = ctx;
	k->n++;
	size_t used = strlen(k->names);
	snprintf(k->names + used, sizeof k->names - used, "%s;", path);
}

static const struct dc_out_name dump = { "step_", ".dump", 1 };

static void test_only_dcone_names(void **state)
{
	const char *dir = *state;
	char p[TU_PATH_MAX], q[TU_PATH_MAX], err[DC_ERRLEN] = "";
	assert_int_equal(mkdir(tu_path(p, dir, "s"), 0777), 0);
	const char *ours[] = { "s/step_000001.dump", "s/step_12.dump.tmp" };
	const char *theirs[] = { "s/step_.dump", "s/step_000001.dumpx", "s/my.txt",
	                         "s/step_7.dump.tmp.old" };
	for (size_t k = 0; k < 2; k++)
		tu_file_write_text(tu_path(p, dir, ours[k]), "x");
	for (size_t k = 0; k < 4; k++)
		tu_file_write_text(tu_path(p, dir, theirs[k]), "x");
	assert_int_equal(mkdir(tu_path(p, dir, "s/step_2.dump"), 0777), 0);
	/* a link of dcone's name goes as a link; what it points to stays */
	tu_file_write_text(tu_path(q, dir, "target.dump"), "user");
	assert_int_equal(symlink("../target.dump", tu_path(p, dir, "s/step_000003.dump")), 0);

	struct kept k = { 0 };
	assert_int_equal(dc_out_clear(dir, "s", &dump, 1, NULL, on_kept, &k, err), DC_OK);
	for (size_t i = 0; i < 2; i++)
		assert_false(exists(tu_path(p, dir, ours[i])));
	for (size_t i = 0; i < 4; i++)
		assert_true(exists(tu_path(p, dir, theirs[i])));
	assert_true(exists(tu_path(p, dir, "s/step_2.dump")));
	assert_false(exists(tu_path(p, dir, "s/step_000003.dump")));
	assert_true(exists(q));
	assert_int_equal(k.n, 5);
	assert_non_null(strstr(k.names, "s/my.txt;"));
	assert_non_null(strstr(k.names, "s/step_2.dump;"));
	assert_true(exists(tu_path(p, dir, "s")));   /* not empty: kept */

	/* skip: neither removed nor reported; a subdirectory left empty goes */
	const char *const skip[] = { "keepme", NULL };
	assert_int_equal(mkdir(tu_path(p, dir, "e"), 0777), 0);
	tu_file_write_text(tu_path(p, dir, "e/step_5.dump"), "x");
	tu_file_write_text(tu_path(p, dir, "e/keepme"), "x");
	k.n = 0;
	assert_int_equal(dc_out_clear(dir, "e", &dump, 1, skip, on_kept, &k, err), DC_OK);
	assert_int_equal(k.n, 0);
	assert_true(exists(tu_path(p, dir, "e/keepme")));
	remove(p);
	assert_int_equal(dc_out_clear(dir, "e", &dump, 1, NULL, on_kept, &k, err), DC_OK);
	assert_false(exists(tu_path(p, dir, "e")));
	/* an absent subdirectory is fine */
	assert_int_equal(dc_out_clear(dir, "none", &dump, 1, NULL, NULL, NULL, err), DC_OK);
}

static void test_symlinked_subdirectory(void **state)
{
	const char *dir = *state;
	char p[TU_PATH_MAX], q[TU_PATH_MAX], err[DC_ERRLEN] = "";
	assert_int_equal(mkdir(tu_path(p, dir, "outside"), 0777), 0);
	tu_file_write_text(tu_path(q, dir, "outside/step_000099.dump"), "user");
	assert_int_equal(symlink("outside", tu_path(p, dir, "snapshots")), 0);
	assert_int_equal(dc_out_clear(dir, "snapshots", &dump, 1, NULL, NULL, NULL, err),
	                 DC_EINVAL);
	assert_non_null(strstr(err, "snapshots is a symbolic link"));
	assert_true(exists(q));
	err[0] = '\0';
	assert_int_equal(dc_out_check_not_link(dir, "snapshots", err), DC_EINVAL);
	assert_non_null(strstr(err, "snapshots is a symbolic link"));
	assert_int_equal(dc_out_check_not_link(dir, "outside", err), DC_OK);
	assert_int_equal(dc_out_check_not_link(dir, "none", err), DC_OK);
}

static void test_is_rundir(void **state)
{
	const char *dir = *state;
	char p[TU_PATH_MAX];
	const char *what = NULL;
	assert_int_equal(mkdir(tu_path(p, dir, "a"), 0777), 0);
	tu_file_write_text(tu_path(p, dir, "a/steps.csv"), "x");   /* an analysis has one */
	assert_int_equal(dc_out_is_rundir(tu_path(p, dir, "a"), &what), 0);
	tu_file_write_text(tu_path(p, dir, "a/checkpoint.bin"), "x");
	assert_int_equal(dc_out_is_rundir(tu_path(p, dir, "a"), &what), 1);
	assert_string_equal(what, "checkpoint.bin");
}

static void test_lock(void **state)
{
	const char *dir = *state;
	char p[TU_PATH_MAX], err[DC_ERRLEN] = "", want[64];
	int a, b;
	assert_int_equal(dc_dirlock_take(dir, dc_run_lock, DC_LOCK_FAIL, NULL, &a, err), DC_OK);
	assert_true(a >= 0);
	char *text = tu_file_read(tu_path(p, dir, dc_run_lock), NULL);
	snprintf(want, sizeof want, "%ld\n", (long)getpid());
	assert_string_equal(text, want);
	free(text);
	/* another open descriptor (as another process has) cannot take it */
	assert_int_equal(dc_dirlock_take(dir, dc_run_lock, DC_LOCK_FAIL, NULL, &b, err), DC_EBUSY);
	assert_int_equal(b, -1);
	snprintf(want, sizeof want, "is in use by another dcone run (pid %ld)", (long)getpid());
	assert_non_null(strstr(err, want));
	assert_non_null(strstr(err, dir));
	atomic_int stop = 1;
	assert_int_equal(dc_dirlock_take(dir, dc_run_lock, DC_LOCK_WAIT, &stop, &b, err), DC_EINTR);
	close(a);
	assert_int_equal(dc_dirlock_take(dir, dc_run_lock, DC_LOCK_WAIT, &stop, &b, err), DC_OK);
	close(b);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_only_dcone_names, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_symlinked_subdirectory, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_is_rundir, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_lock, setup_dir, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
