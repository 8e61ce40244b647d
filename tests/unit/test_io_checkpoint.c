/* Checkpoints: write -> read restores the state and the step rows bit for
 * bit; the trailer is FNV-1a 64 of everything before it (checked with an
 * implementation of this test's own); every truncation, every flipped byte,
 * a foreign file, another format version, trailing bytes, another particle
 * count and other parameters are refused with a message that says which. */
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
#include "io/steps_csv.h"
#include "testutil.h"
#include "tmpdir.h"

/* ---- scratch directory -------------------------------------------------- */

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_ckpt");
	return 0;
}

/* FNV-1a 64 (Fowler, Noll, Vo), written out again for the test. */
static uint64_t fnv(const unsigned char *b, size_t n)
{
	uint64_t h = 14695981039346656037ull;
	for (size_t i = 0; i < n; i++)
		h = (h ^ b[i]) * 1099511628211ull;
	return h;
}

static void fix_checksum(unsigned char *b, size_t len)
{
	uint64_t h = fnv(b, len - 8);
	memcpy(b + len - 8, &h, 8);
}

/* ---- a state to store --------------------------------------------------- */

enum { N = 37, NROWS = 6 };
static const char FP[] = "{\"R_p\":30,\"R_r\":15,\"R_c\":5,\"h\":0.1,\"E\":3000}";

struct fixture {
	double x[3 * N], x_prev[3 * N];
	struct dc_step rows[NROWS];
	struct dc_exp_state st;
};

static double random_bits(struct tu_rng *r)
{
	uint64_t u = tu_rng_u64(r);
	double v;
	memcpy(&v, &u, sizeof v); /* any bits, NaNs included: raw storage */
	return v;
}

static void make(struct fixture *fx)
{
	struct tu_rng r;
	tu_rng_seed(&r, 42);
	for (int i = 0; i < 3 * N; i++) {
		fx->x[i] = random_bits(&r);
		fx->x_prev[i] = tu_rng_range(&r, -30, 30);
	}
	memset(fx->rows, 0, sizeof fx->rows);
	for (int k = 0; k < NROWS; k++) {
		struct dc_step *s = &fx->rows[k];
		s->step = k;
		s->eps = k * 0.1;
		s->d = tu_rng_uniform(&r);
		s->force = random_bits(&r);
		s->E_stretch = tu_rng_uniform(&r);
		s->E_bend = 1.0 / 3.0;
		s->E_contact = -0.0;
		s->n_contact = 3 * k;
		s->max_penetration = 1e-310;
		s->residual = NAN;
		s->iterations = 100 + k;
		s->converged = k % 2;
		s->stable = k % 3 - 1;
		s->n_shifted = k;
		s->seconds = tu_rng_uniform(&r);
	}
	fx->st.next_step = NROWS;
	fx->st.x = fx->x;
	fx->st.x_prev = fx->x_prev;
	fx->st.d = 0.1 * 10.0 / 3.0;
	fx->st.d_prev = nextafter(fx->st.d, 0.0);
	fx->st.v = NULL;  /* a quasi-static state (no MD velocities) */
	fx->st.f = NULL;
	fx->st.md_step = 0;
}

static void assert_restored(const struct fixture *fx, const struct dc_checkpoint *ck)
{
	assert_int_equal(ck->n, N);
	assert_int_equal(ck->st.next_step, NROWS);
	assert_memory_equal(&ck->st.d, &fx->st.d, sizeof(double));
	assert_memory_equal(&ck->st.d_prev, &fx->st.d_prev, sizeof(double));
	assert_ptr_equal(ck->st.x, ck->x);
	assert_ptr_equal(ck->st.x_prev, ck->x_prev);
	assert_memory_equal(ck->x, fx->x, sizeof fx->x);
	assert_memory_equal(ck->x_prev, fx->x_prev, sizeof fx->x_prev);
	assert_int_equal(ck->nrows, NROWS);
	int ncol;
	const struct dc_step_column *c = dc_step_columns(&ncol);
	for (int r = 0; r < NROWS; r++)
		for (int k = 0; k < ncol; k++)
			assert_memory_equal((const char *)&ck->rows[r] + c[k].offset,
			                    (const char *)&fx->rows[r] + c[k].offset,
			                    c[k].type == DC_COL_INT ? sizeof(int) : sizeof(double));
	assert_string_equal(ck->fingerprint, FP);
}

/* Writes the fixture to DIR/ck.bin and returns its bytes. */
static unsigned char *write_fixture(void **state, struct fixture *fx, char *path,
                                    size_t *len)
{
	make(fx);
	tu_path(path, *state, "ck.bin");
	char err[DC_ERRLEN] = "";
	int rc = dc_checkpoint_write(path, &fx->st, N, fx->rows, NROWS, FP, err);
	if (rc != DC_OK)
		fail_msg("dc_checkpoint_write: %s", err);
	return (unsigned char *)tu_file_read(path, len);
}

/* Reading path must fail with code and a message naming the path and
 * holding want. */
static void expect_refused(const char *path, int n_expected, const char *fp,
                           int code, const char *want)
{
	struct dc_checkpoint ck;
	char err[DC_ERRLEN] = "";
	int rc = dc_checkpoint_read(path, n_expected, NROWS, fp, &ck, err);
	if (rc != code || !strstr(err, path) || !strstr(err, want))
		fail_msg("expected %s with '%s', got %s: %s", dc_strerror(code), want,
		         dc_strerror(rc), err);
	assert_null(ck.x);
	assert_null(ck.rows);
	assert_null(ck.fingerprint);
}

/* ---- tests -------------------------------------------------------------- */

static void test_round_trip(void **state)
{
	struct fixture fx;
	char path[512], tmp[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	assert_int_equal(access(tu_path(tmp, *state, "ck.bin.tmp"), F_OK), -1);

	/* size: header 24, payload, trailer 8 */
	int ncol;
	const struct dc_step_column *c = dc_step_columns(&ncol);
	size_t row_bytes = 0, siglen = 0;
	for (int k = 0; k < ncol; k++) {
		row_bytes += c[k].type == DC_COL_INT ? 4 : 8;
		siglen += strlen(c[k].name) + 2 + (k > 0);
	}
	size_t payload = 4 + 4 + 8 + 8 + 4 + strlen(FP) + 4 + siglen + 4 +
	                 NROWS * row_bytes + 2 * 3 * N * 8 + 8 + 4 + 4;   /* + no copies */
	assert_int_equal(len, 24 + payload + 8);
	assert_memory_equal(b, "DCONECKP", 8);
	uint64_t stored;
	memcpy(&stored, b + len - 8, 8);
	assert_true(stored == fnv(b, len - 8));

	struct dc_checkpoint ck;
	char err[DC_ERRLEN] = "";
	assert_int_equal(dc_checkpoint_read(path, N, NROWS, FP, &ck, err), DC_OK);
	assert_restored(&fx, &ck);
	dc_checkpoint_free(&ck);
	/* no checks asked for */
	assert_int_equal(dc_checkpoint_read(path, -1, -1, NULL, &ck, err), DC_OK);
	assert_restored(&fx, &ck);
	dc_checkpoint_free(&ck);

	/* written again: the same bytes (no padding or stale memory inside) */
	assert_int_equal(dc_checkpoint_write(path, &fx.st, N, fx.rows, NROWS, FP, err),
	                 DC_OK);
	size_t len2;
	unsigned char *b2 = (unsigned char *)tu_file_read(path, &len2);
	assert_int_equal(len, len2);
	assert_memory_equal(b, b2, len);
	free(b2);
	free(b);
}

/* Copies of files come back byte for byte (an empty one too); a copy that
 * runs past the end is refused. */
static void test_copies(void **state)
{
	struct fixture fx;
	char path[512], err[DC_ERRLEN] = "";
	make(&fx);
	tu_path(path, *state, "copies.bin");
	unsigned char text[] = "step,n_w\n0,3\n", none[1] = { 0 };
	const struct dc_checkpoint_copy copy[2] = { { "steps.csv", text, sizeof text - 1 },
	                                            { "cones.csv", none, 0 } };
	assert_int_equal(dc_checkpoint_write_copies(path, &fx.st, N, fx.rows, NROWS, FP, copy, 2,
	                                            err), DC_OK);
	struct dc_checkpoint ck;
	assert_int_equal(dc_checkpoint_read(path, N, NROWS, FP, &ck, err), DC_OK);
	assert_restored(&fx, &ck);
	assert_int_equal(ck.ncopy, 2);
	assert_string_equal(ck.copy[0].name, "steps.csv");
	assert_int_equal(ck.copy[0].len, sizeof text - 1);
	assert_memory_equal(ck.copy[0].data, text, sizeof text - 1);
	assert_string_equal(ck.copy[1].name, "cones.csv");
	assert_int_equal(ck.copy[1].len, 0);
	dc_checkpoint_free(&ck);
	/* the length of the first copy's contents grown past the end */
	size_t len;
	unsigned char *b = (unsigned char *)tu_file_read(path, &len);
	size_t at = len - 8 - (4 + 9 + 8) - (4 + 9 + 8 + (sizeof text - 1)) + 4 + 9;
	uint64_t big = 1u << 20;
	memcpy(b + at, &big, 8);
	fix_checksum(b, len);
	tu_file_write(path, b, len);
	expect_refused(path, N, FP, DC_EIO, "a file copy runs past the end");
	free(b);
}

static void test_empty_state(void **state)
{
	char path[512], err[DC_ERRLEN] = "";
	tu_path(path, *state, "empty.bin");
	struct dc_exp_state st = { .next_step = 0, .x = NULL, .x_prev = NULL,
	                           .d = 0.0, .d_prev = 0.0 };
	assert_int_equal(dc_checkpoint_write(path, &st, 0, NULL, 0, NULL, err), DC_OK);
	struct dc_checkpoint ck;
	assert_int_equal(dc_checkpoint_read(path, 0, -1, "", &ck, err), DC_OK);
	assert_int_equal(ck.n, 0);
	assert_int_equal(ck.nrows, 0);
	assert_string_equal(ck.fingerprint, "");
	dc_checkpoint_free(&ck);
	/* bad arguments */
	assert_int_equal(dc_checkpoint_write(path, &st, 5, NULL, 0, NULL, err), DC_EINVAL);
	assert_non_null(strstr(err, path));
	assert_int_equal(dc_checkpoint_write(path, NULL, 0, NULL, 0, NULL, err), DC_EINVAL);
	assert_int_equal(dc_checkpoint_write(path, &st, 0, NULL, 2, NULL, err), DC_EINVAL);
}

static void test_truncated(void **state)
{
	struct fixture fx;
	char path[512], cut[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	tu_path(cut, *state, "cut.bin");
	for (size_t l = 0; l < len; l++) {
		tu_file_write(cut, b, l);
		expect_refused(cut, N, FP, DC_EIO, "truncated");
	}
	free(b);
}

static void test_flipped_bytes(void **state)
{
	struct fixture fx;
	char path[512], bad[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	tu_path(bad, *state, "flip.bin");
	for (size_t i = 0; i < len; i++) {
		for (int bit = 0; bit < 8; bit += 7) {
			b[i] ^= (unsigned char)(1u << bit);
			tu_file_write(bad, b, len);
			if (i >= 16 && i < 24) {
				/* the payload length announces another size: the file is
				 * then "truncated" or has bytes "after its end" */
				struct dc_checkpoint ck;
				char err[DC_ERRLEN] = "";
				assert_int_equal(dc_checkpoint_read(bad, N, NROWS, FP, &ck, err), DC_EIO);
				assert_true(strstr(err, "truncated") || strstr(err, "after its end"));
			} else {
				expect_refused(bad, N, FP, DC_EIO,
				               i < 8 ? "bad magic" : i < 12 ? "format version"
				               : i < 16 ? "byte order" : "checksum mismatch");
			}
			b[i] ^= (unsigned char)(1u << bit);
		}
	}
	free(b);
}

static void test_foreign_files(void **state)
{
	char path[512];
	tu_path(path, *state, "steps.csv");
	const char *text = "step,eps,d\n0,0,0\n";
	tu_file_write(path, (const unsigned char *)text, strlen(text));
	expect_refused(path, N, FP, DC_EIO, "bad magic");
	expect_refused(path, N, FP, DC_EIO, "not a dcone checkpoint");

	tu_path(path, *state, "none.bin");
	expect_refused(path, N, FP, DC_EIO, "No such file");
}

static void test_version_and_trailing(void **state)
{
	struct fixture fx;
	char path[512], bad[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	tu_path(bad, *state, "bad.bin");

	/* another format version, even with a valid checksum */
	uint32_t v = DC_CHECKPOINT_VERSION + 1;
	memcpy(b + 8, &v, 4);
	fix_checksum(b, len);
	tu_file_write(bad, b, len);
	char msg[128];
	snprintf(msg, sizeof msg, "format version %d", DC_CHECKPOINT_VERSION + 1);
	expect_refused(bad, N, FP, DC_EIO, msg);
	/* an older one (version 1: no MD state) is refused and says what to do */
	v = 1;
	memcpy(b + 8, &v, 4);
	fix_checksum(b, len);
	tu_file_write(bad, b, len);
	snprintf(msg, sizeof msg, "format version 1; this build of dcone reads version %d (it "
	         "was written by an older dcone", DC_CHECKPOINT_VERSION);
	expect_refused(bad, N, FP, DC_EIO, msg);
	v = DC_CHECKPOINT_VERSION;
	memcpy(b + 8, &v, 4);
	fix_checksum(b, len);

	/* bytes after the end */
	unsigned char *longer = malloc(len + 3);
	assert_non_null(longer);
	memcpy(longer, b, len);
	memcpy(longer + len, "xyz", 3);
	tu_file_write(bad, longer, len + 3);
	expect_refused(bad, N, FP, DC_EIO, "3 bytes after its end");
	free(longer);
	free(b);
}

static void test_other_run(void **state)
{
	struct fixture fx;
	char path[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	free(b);
	expect_refused(path, N - 1, FP, DC_EINVAL, "37 particles, this one has 36");
	char other[sizeof FP];
	memcpy(other, FP, sizeof FP);
	char *r = strstr(other, "\"R_r\":15");
	assert_non_null(r);
	r[7] = '6'; /* R_r = 16 */
	struct dc_checkpoint ck;
	char err[DC_ERRLEN] = "";
	assert_int_equal(dc_checkpoint_read(path, N, -1, other, &ck, err), DC_EINVAL);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "other parameters"));
	assert_non_null(strstr(err, "\"R_r\":15"));
	assert_non_null(strstr(err, "\"R_r\":16"));
	/* fingerprints of key=value lines: the message shows the lines */
	char path2[512];
	tu_path(path2, *state, "lines.bin");
	const char *fp1 = "R_p=30\nR_r=15\nR_c=5\n", *fp2 = "R_p=30\nR_r=16.5\nR_c=5\n";
	assert_int_equal(dc_checkpoint_write(path2, &fx.st, N, fx.rows, NROWS, fp1, err),
	                 DC_OK);
	assert_int_equal(dc_checkpoint_read(path2, N, -1, fp2, &ck, err), DC_EINVAL);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, "it has 'R_r=15' where this run has 'R_r=16.5'"));
	/* a fingerprint that is a prefix of the stored one differs too */
	assert_int_equal(dc_checkpoint_read(path, N, -1, "{\"R_p\":30", &ck, err), DC_EINVAL);
	assert_non_null(strstr(err, "<end>"));
}

/* Files whose checksum is right but whose contents are not: a changed row
 * layout (a checkpoint of another build) and a lying row count. */
static void test_consistent_but_wrong(void **state)
{
	struct fixture fx;
	char path[512], bad[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	tu_path(bad, *state, "bad.bin");
	size_t fp_at = 24 + 4 + 4 + 8 + 8;
	uint32_t fplen;
	memcpy(&fplen, b + fp_at, 4);
	assert_int_equal(fplen, strlen(FP));
	size_t sig_at = fp_at + 4 + fplen;
	uint32_t siglen;
	memcpy(&siglen, b + sig_at, 4);
	assert_memory_equal(b + sig_at + 4, "step:i,eps:d,", 13);

	b[sig_at + 4] = 'S'; /* "Step:i,..." */
	fix_checksum(b, len);
	tu_file_write(bad, b, len);
	expect_refused(bad, N, FP, DC_EIO, "stores step rows with columns 'Step:i");
	b[sig_at + 4] = 's';

	int32_t nrows = NROWS - 1;
	memcpy(b + sig_at + 4 + siglen, &nrows, 4);
	fix_checksum(b, len);
	tu_file_write(bad, b, len);
	expect_refused(bad, N, FP, DC_EIO, "corrupt");
	/* more rows than the run has steps: refused before anything is
	 * allocated for them (the run's table has room for steps + 1 rows) */
	nrows = NROWS + 1;
	memcpy(b + sig_at + 4 + siglen, &nrows, 4);
	fix_checksum(b, len);
	tu_file_write(bad, b, len);
	expect_refused(bad, N, FP, DC_EINVAL, "holds 7 step rows; this run has at most 6");
	free(b);
}

/* A device, and a file larger than a checkpoint of the run can be, are
 * refused before they are read (the baseline read /dev/zero until memory
 * ran out). */
static void test_bounds(void **state)
{
	struct fixture fx;
	char path[512], bad[512];
	size_t len;
	unsigned char *b = write_fixture(state, &fx, path, &len);
	tu_path(bad, *state, "zero.bin");
	assert_int_equal(symlink("/dev/zero", bad), 0);
	expect_refused(bad, N, FP, DC_EIO, "is not a regular file (it is a character device)");

	/* a valid header announcing 1 GiB, n = N: a sparse file of that size */
	tu_path(bad, *state, "huge.bin");
	const uint64_t size = 1ull << 30, payload = size - 32;
	memcpy(b + 16, &payload, 8);
	tu_file_write(bad, b, 28);
	assert_int_equal(truncate(bad, (off_t)size), 0);
	expect_refused(bad, N, FP, DC_EIO, "is 1073741824 bytes, more than a checkpoint of 37 "
	               "particles and at most 6 step rows holds");
	/* with a larger n in it: named as a checkpoint of another sheet */
	int32_t n = 1000000;
	memcpy(b + 24, &n, 4);
	tu_file_write(bad, b, 28);
	assert_int_equal(truncate(bad, (off_t)size), 0);
	expect_refused(bad, N, FP, DC_EINVAL, "is for a sheet of 1000000 particles, this one "
	               "has 37");
	free(b);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_round_trip, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_copies, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_empty_state, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_truncated, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_flipped_bytes, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_foreign_files, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_version_and_trailing, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_other_run, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_consistent_but_wrong, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_bounds, setup_dir, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
