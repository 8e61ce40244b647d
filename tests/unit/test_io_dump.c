/* Snapshots (LAMMPS text dumps): write -> read gives back positions and
 * columns bit for bit; the reader finds columns by name in any order, sorts
 * atoms by id, converts scaled (also triclinic) coordinates, and names the
 * line of a broken file.  Against real LAMMPS: the dumps in
 * tests/data/lammps (written by lmp from in.dumps there, with values the
 * test knows exactly) are read correctly, and, when lmp is on the PATH, the
 * input is run again here and LAMMPS's read_dump reads a dcone snapshot and
 * writes it back unchanged. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "io/column.h"
#include "io/dump.h"
#include "io/steps_csv.h"
#include "testutil.h"
#include "tmpdir.h"

/* ---- scratch directory and files ---------------------------------------- */

static int setup_dir(void **state)
{
	*state = tu_tmpdir_make("io_dump");
	return 0;
}

static struct dc_dump_frame *read_ok(const char *path, int *nframes)
{
	struct dc_dump_frame *fr;
	char err[DC_ERRLEN] = "";
	int rc = dc_dump_read(path, &fr, nframes, err);
	if (rc != DC_OK)
		fail_msg("dc_dump_read(%s): %s", path, err);
	return fr;
}

static int column(const struct dc_dump_frame *fr, const char *name)
{
	for (int c = 0; c < fr->ncol; c++)
		if (strcmp(fr->name[c], name) == 0)
			return c;
	fail_msg("no column '%s'", name);
	return -1;
}

static void assert_close(double a, double b, double tol)
{
	if (!(fabs(a - b) <= tol))
		fail_msg("%.17g and %.17g differ by more than %g", a, b, tol);
}

/* ---- dcone's own dumps -------------------------------------------------- */

enum { N = 50 };

struct particles {
	double x[3 * N], eb[N], es[N];
	unsigned char clamped[N];
};

static void make(struct particles *p)
{
	struct tu_rng r;
	tu_rng_seed(&r, 9);
	for (int i = 0; i < 3 * N; i++)
		p->x[i] = tu_rng_range(&r, -20, 20) * (i % 3 == 2 ? 0.1 : 1.0);
	for (int i = 0; i < N; i++) {
		p->eb[i] = tu_rng_uniform(&r) * 1e-7;
		p->es[i] = i == 3 ? -0.0 : tu_rng_range(&r, 0, 1);
		p->clamped[i] = i % 7 == 0;
	}
}

static void test_round_trip(void **state)
{
	struct particles p;
	make(&p);
	const double box[6] = { -21, 21, -20.5, 20.25, -3, 3.0000000000000004 };
	const struct dc_column cols[] = { { "e_stretch", p.es }, { "e_bend", p.eb } };
	char path[512], tmp[512], err[DC_ERRLEN] = "";
	tu_path(path, *state, "step_000120.dump");
	assert_int_equal(dc_dump_write(path, 120, N, p.x, p.clamped, box, cols, 2, err),
	                 DC_OK);
	assert_int_equal(access(tu_path(tmp, *state, "step_000120.dump.tmp"), F_OK), -1);

	char *text = tu_file_read(path, NULL);
	const char *head = "ITEM: TIMESTEP\n120\nITEM: NUMBER OF ATOMS\n50\n"
	                   "ITEM: BOX BOUNDS ff ff ff\n-21 21\n-20.5 20.25\n"
	                   "-3 3.0000000000000004\n"
	                   "ITEM: ATOMS id type x y z e_stretch e_bend\n1 2 ";
	assert_int_equal(strncmp(text, head, strlen(head)), 0);
	free(text);

	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	assert_int_equal(nf, 1);
	assert_int_equal(fr->timestep, 120);
	assert_int_equal(fr->n, N);
	assert_memory_equal(fr->box, box, sizeof box);
	assert_int_equal(fr->triclinic, 0);
	assert_string_equal(fr->bounds, "ff ff ff");
	assert_non_null(fr->type);
	for (int i = 0; i < N; i++) {
		assert_int_equal(fr->id[i], i + 1);
		assert_int_equal(fr->type[i], p.clamped[i] ? 2 : 1);
	}
	assert_memory_equal(fr->x, p.x, sizeof p.x);
	assert_int_equal(fr->ncol, 2);
	assert_string_equal(fr->name[0], "e_stretch");
	assert_string_equal(fr->name[1], "e_bend");
	assert_memory_equal(fr->v, p.es, sizeof p.es);
	assert_memory_equal(fr->v + N, p.eb, sizeof p.eb);
	dc_dump_frames_free(fr, nf);
}

static void test_default_box(void **state)
{
	struct particles p;
	make(&p);
	char path[512], err[DC_ERRLEN] = "";
	tu_path(path, *state, "box.dump");
	assert_int_equal(dc_dump_write(path, 0, N, p.x, NULL, NULL, NULL, 0, err), DC_OK);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
	for (int i = 0; i < N; i++)
		for (int a = 0; a < 3; a++) {
			lo[a] = fmin(lo[a], p.x[3 * i + a]);
			hi[a] = fmax(hi[a], p.x[3 * i + a]);
		}
	double L = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
	for (int a = 0; a < 3; a++) {
		assert_close(fr->box[2 * a], lo[a] - 0.05 * L, 1e-12 * L);
		assert_close(fr->box[2 * a + 1], hi[a] + 0.05 * L, 1e-12 * L);
	}
	for (int i = 0; i < N; i++)
		assert_int_equal(fr->type[i], 1);
	assert_int_equal(fr->ncol, 0);
	dc_dump_frames_free(fr, nf);

	/* a flat sheet still gets a box of some thickness; no particles too */
	double flat[6] = { 0, 0, 0, 1, 2, 0 }, box[6];
	dc_dump_bounds(2, flat, 0.5, box);
	assert_true(box[4] == -0.5 && box[5] == 0.5 && box[0] == -0.5 && box[1] == 1.5);
	assert_int_equal(dc_dump_write(path, 0, 0, NULL, NULL, NULL, NULL, 0, err), DC_OK);
	fr = read_ok(path, &nf);
	assert_int_equal(fr->n, 0);
	assert_true(fr->box[0] < fr->box[1]);
	dc_dump_frames_free(fr, nf);
}

static void test_multi_frame(void **state)
{
	struct particles p;
	make(&p);
	char path[512], err[DC_ERRLEN] = "";
	tu_path(path, *state, "movie.dump");
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	const struct dc_column c1[] = { { "e_bend", p.eb } };
	assert_int_equal(dc_dump_fwrite(f, path, 0, N, p.x, p.clamped, NULL, c1, 1, err),
	                 DC_OK);
	assert_int_equal(dc_dump_fwrite(f, path, 7, 10, p.x + 3, NULL, NULL, NULL, 0, err),
	                 DC_OK);
	assert_int_equal(fclose(f), 0);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	assert_int_equal(nf, 2);
	assert_int_equal(fr[0].timestep, 0);
	assert_int_equal(fr[0].n, N);
	assert_int_equal(fr[0].ncol, 1);
	assert_memory_equal(fr[0].v, p.eb, sizeof p.eb);
	assert_int_equal(fr[1].timestep, 7);
	assert_int_equal(fr[1].n, 10);
	assert_int_equal(fr[1].ncol, 0);
	assert_memory_equal(fr[1].x, p.x + 3, 30 * sizeof(double));
	dc_dump_frames_free(fr, nf);
}

static void test_bad_columns(void **state)
{
	struct particles p;
	make(&p);
	char path[512], err[DC_ERRLEN] = "";
	tu_path(path, *state, "bad.dump");
	const struct dc_column bad[][1] = {
		{ { "x", p.eb } }, { { "id", p.eb } }, { { "two words", p.eb } },
		{ { "", p.eb } }, { { "e", NULL } },
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		assert_int_equal(dc_dump_write(path, 0, N, p.x, NULL, NULL, bad[k], 1, err),
		                 DC_EINVAL);
		assert_non_null(strstr(err, path));
		assert_int_equal(access(path, F_OK), -1);
	}
	assert_int_equal(dc_dump_write(path, 0, N, NULL, NULL, NULL, NULL, 0, err),
	                 DC_EINVAL);
}

static void test_snapshot_path(void **state)
{
	(void)state;
	char buf[64], err[DC_ERRLEN] = "";
	assert_int_equal(dc_snapshot_path(buf, sizeof buf, "runs/a", 120, err), DC_OK);
	assert_string_equal(buf, "runs/a/snapshots/step_000120.dump");
	assert_int_equal(dc_snapshot_path(buf, sizeof buf, "r", 1234567, err), DC_OK);
	assert_string_equal(buf, "r/snapshots/step_1234567.dump");
	assert_int_equal(dc_snapshot_path(buf, 20, "runs/a", 1, err), DC_EINVAL);
	assert_non_null(strstr(err, "runs/a"));
	assert_int_equal(dc_snapshot_path(buf, sizeof buf, "r", -1, err), DC_EINVAL);
}

/* ---- hand-written dumps ------------------------------------------------- */

static void test_any_order(void **state)
{
	const char *text =
		"ITEM: UNITS\nlj\nITEM: TIME\n0.5\n"
		"ITEM: TIMESTEP\n42\nITEM: NUMBER OF ATOMS\n3\n"
		"ITEM: BOX BOUNDS pp pp ff\n0 10\n-1 1\n-2 2\n"
		"ITEM: ATOMS vx x id z type y \n"
		"0.5 1.25 9 -1 2 0.5\n"
		"0.25 2.5 2 0 1 0.75\r\n"
		"\t0.125   3.75 5 1 1 -0.5\n";
	char path[512];
	tu_file_write_text(tu_path(path, *state, "order.dump"), text);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	assert_int_equal(nf, 1);
	assert_int_equal(fr->timestep, 42);
	assert_string_equal(fr->bounds, "pp pp ff");
	assert_int_equal(fr->id[0], 2);
	assert_int_equal(fr->id[1], 5);
	assert_int_equal(fr->id[2], 9);
	const double x[9] = { 2.5, 0.75, 0, 3.75, -0.5, 1, 1.25, 0.5, -1 };
	assert_memory_equal(fr->x, x, sizeof x);
	assert_int_equal(fr->type[0], 1);
	assert_int_equal(fr->type[2], 2);
	assert_int_equal(fr->ncol, 1);
	int c = column(fr, "vx");
	assert_true(fr->v[c * 3 + 0] == 0.25 && fr->v[c * 3 + 1] == 0.125 &&
	            fr->v[c * 3 + 2] == 0.5);
	dc_dump_frames_free(fr, nf);

	/* no id, no type: file order, ids 1..n, type NULL; unwrapped coords,
	 * the wrapped x is kept as a column */
	const char *bare =
		"ITEM: TIMESTEP\n1\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS\n"
		"0 1\n0 1\n0 1\nITEM: ATOMS xu yu zu x\n1 2 3 0.5\n4 5 6 0.25\n";
	tu_file_write_text(path, bare);
	fr = read_ok(path, &nf);
	assert_null(fr->type);
	assert_int_equal(fr->id[1], 2);
	assert_true(fr->x[3] == 4 && fr->x[5] == 6);
	assert_int_equal(fr->ncol, 1);
	assert_string_equal(fr->name[0], "x");
	assert_string_equal(fr->bounds, "");
	dc_dump_frames_free(fr, nf);
}

static void test_scaled(void **state)
{
	const char *text =
		"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\n"
		"ITEM: BOX BOUNDS ff ff ff\n-2 2\n0 8\n1 2\n"
		"ITEM: ATOMS id type xs ys zs\n2 1 0.5 0.25 1\n1 1 0 1 0.5\n";
	char path[512];
	tu_file_write_text(tu_path(path, *state, "scaled.dump"), text);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	const double x[6] = { -2, 8, 1.5, 0, 2, 2 };
	assert_memory_equal(fr->x, x, sizeof x);
	dc_dump_frames_free(fr, nf);
}

/* dc_dump_read_limited(path, lim) must fail with DC_EIO and a message
 * naming path and holding want1 (and want2). */
static void expect_limited(const char *path, const struct dc_dump_limits *lim,
                           const char *want1, const char *want2)
{
	char err[DC_ERRLEN] = "";
	struct dc_dump_frame dummy, *fr = &dummy;
	int nf = 7;
	int rc = dc_dump_read_limited(path, lim, &fr, &nf, err);
	print_message("  %s\n", err);
	assert_int_equal(rc, DC_EIO);
	assert_null(fr);
	assert_int_equal(nf, 0);
	assert_non_null(strstr(err, path));
	assert_non_null(strstr(err, want1));
	if (want2)
		assert_non_null(strstr(err, want2));
}

static void expect_broken(void **state, const char *text, const char *want1,
                          const char *want2)
{
	char path[512];
	tu_file_write_text(tu_path(path, *state, "broken.dump"), text);
	expect_limited(path, NULL, want1, want2);
}

static void test_broken(void **state)
{
	const char *head = "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\n"
	                   "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n";
	char t[1024];
	expect_broken(state, "", "no frame", NULL);
	expect_broken(state, "step,eps\n1,2\n", "line 1", "expected ITEM: TIMESTEP");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y\n1 1 0 0\n2 1 0 0\n", head);
	expect_broken(state, t, "line 9", "no complete set of coordinates");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type xs ys\n1 1 0 0\n2 1 0 0\n", head);
	expect_broken(state, t, "line 9", "xs ys zs");
	/* one atom line of the two: the rest of the file (10 bytes) cannot
	 * hold two lines of 5 columns (10 bytes at least each) */
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n", head);
	expect_broken(state, t, "line 4: NUMBER OF ATOMS is 2, more than the 10 bytes left in "
	              "the file hold", "at least 10 bytes");
	/* it could (a long line), but the second line is not there */
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0.0000000000 0 0\n", head);
	expect_broken(state, t, "ends at line 10", "an atom line");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1 0 zero 0\n",
	         head);
	expect_broken(state, t, "line 11", "column 'y' needs a number, found 'zero'");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n1 1 0 1 0\n", head);
	expect_broken(state, t, "two atoms with id 1", NULL);
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1.5 0 1 0\n",
	         head);
	expect_broken(state, t, "line 11", "column 'type' needs an integer");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1 0.0 1.0\n", head);
	expect_broken(state, t, "line 11", "4 values");
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\nITEM: TIMESTEP\n",
	         head);
	expect_broken(state, t, "line 11", "ITEM line after 1 of the 2 atoms");
	snprintf(t, sizeof t, "%sITEM: ATOMS id x y z x\n", head);
	expect_broken(state, t, "line 9", "names a column twice");
	expect_broken(state, "ITEM: TIMESTEP\nfive\n", "line 2", "integer");
	expect_broken(state, "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n-3\n", "line 4",
	              "number of atoms");
	expect_broken(state, "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\n"
	              "ITEM: BOX BOUNDS ff ff ff\n0 1\n0\n", "line 7", "2 numbers");
	/* a good frame followed by a broken one */
	snprintf(t, sizeof t, "%sITEM: ATOMS id x y z\n1 0 0 0\n2 0 0 0\n%s", head, head);
	expect_broken(state, t, "ends at line 19", "ITEM: ATOMS");

	char err[DC_ERRLEN] = "", path[512];
	struct dc_dump_frame *fr;
	int nf;
	tu_path(path, *state, "missing.dump");
	assert_int_equal(dc_dump_read(path, &fr, &nf, err), DC_EIO);
	assert_non_null(strstr(err, path));
}

/* ---- bounded reading ---------------------------------------------------- */

static const char HEAD2[] = "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\n"
                            "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n";

/* Headers that announce more atoms than the file holds are refused before
 * anything is allocated for them; so is another count than the sheet's. */
static void test_atom_count_bounds(void **state)
{
	char path[512], t[1024];
	tu_path(path, *state, "count.dump");
	/* 1e12: more than an int; 6e8: an int, and 29 GB of atoms */
	tu_file_write_text(path, "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1000000000000\n"
	                   "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n"
	                   "1 0 0 0\n");
	expect_limited(path, NULL, "line 4", "1000000000000");
	tu_file_write_text(path, "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n600000000\n"
	                   "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n"
	                   "1 0 0 0\n");
	expect_limited(path, NULL, "line 4: NUMBER OF ATOMS is 600000000, more than the 8 bytes "
	               "left in the file hold", "at least 8 bytes");
	/* the sheet has 3 particles: refused at the header, whatever follows */
	const struct dc_dump_limits three = { 3, 0.0, -1 };
	snprintf(t, sizeof t, "%sITEM: ATOMS id x y z\n1 0 0 0\n2 0 0 0\n", HEAD2);
	tu_file_write_text(path, t);
	expect_limited(path, &three, "line 4: NUMBER OF ATOMS is 2; the sheet has 3 particles",
	               NULL);
	tu_file_write_text(path, "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n600000000\n");
	expect_limited(path, &three, "line 4: NUMBER OF ATOMS is 600000000; the sheet has 3",
	               NULL);
	/* the same file read with the sheet's count of 2 is fine */
	const struct dc_dump_limits two = { 2, 0.0, -1 };
	snprintf(t, sizeof t, "%sITEM: ATOMS id x y z\n1 0 0 0\n2 0 0 0\n", HEAD2);
	tu_file_write_text(path, t);
	struct dc_dump_frame *fr;
	int nf;
	char err[DC_ERRLEN] = "";
	assert_int_equal(dc_dump_read_limited(path, &two, &fr, &nf, err), DC_OK);
	assert_int_equal(fr[0].n, 2);
	dc_dump_frames_free(fr, nf);
}

/* A line longer than its format allows ends the read there: 10 MB of a
 * header value, 10 MB of an atom line. */
static void test_line_bounds(void **state)
{
	char path[512];
	tu_path(path, *state, "long.dump");
	const size_t big = 10u << 20;
	char *t = malloc(big + 1024);
	assert_non_null(t);
	size_t o = (size_t)snprintf(t, 64, "ITEM: TIMESTEP\n");
	memset(t + o, '7', big);
	snprintf(t + o + big, 64, "\nITEM: NUMBER OF ATOMS\n2\n");
	tu_file_write_text(path, t);
	expect_limited(path, NULL, "line 2 is longer than 65536 bytes", NULL);

	o = (size_t)snprintf(t, 1024, "%sITEM: ATOMS id type x y z\n1 1 0 0 ", HEAD2);
	memset(t + o, '0', big);
	snprintf(t + o + big, 64, "\n2 1 0 0 0\n");
	tu_file_write_text(path, t);
	expect_limited(path, NULL, "line 10 is longer than 400 bytes", NULL);
	/* 400 bytes (5 columns of 80) is fine: a padded line */
	o = (size_t)snprintf(t, 1024, "%sITEM: ATOMS id type x y z\n1 1 0 0 ", HEAD2);
	memset(t + o, '0', 400 - 8);
	snprintf(t + o + 400 - 8, 64, "\n2 1 0 0 0\n");
	tu_file_write_text(path, t);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);
	dc_dump_frames_free(fr, nf);
	/* a NUL byte: not a text file */
	static const char nul[] = "ITEM: TIMESTEP\n\0\n";
	tu_file_write(path, nul, sizeof nul - 1);
	expect_limited(path, NULL, "line 2, column 1: a NUL byte", NULL);
	free(t);
}

/* Devices, FIFOs and directories are refused at once (the baseline read
 * /dev/zero until memory ran out; a FIFO without a writer would block). */
static void test_not_regular(void **state)
{
	char path[512];
	tu_path(path, *state, "x.dump");
	assert_int_equal(symlink("/dev/zero", path), 0);
	expect_limited(path, NULL, "is not a regular file (it is a character device)", NULL);
	tu_path(path, *state, "fifo.dump");
	assert_int_equal(mkfifo(path, 0600), 0);
	expect_limited(path, NULL, "is not a regular file (it is a FIFO", NULL);
	expect_limited(*state, NULL, "is not a regular file (it is a directory)", NULL);
	char err[DC_ERRLEN] = "";
	struct dc_step *rows;
	int n;
	assert_int_equal(dc_steps_csv_read(path, -1, &rows, &n, NULL, err), DC_EIO);
	assert_non_null(strstr(err, "is not a regular file"));
}

/* Coordinates must be finite (nan and inf were taken and gave E_bend =
 * -nan), and within the caller's bound (1e300 is finite). */
static void test_coordinates(void **state)
{
	char path[512], t[1024];
	tu_path(path, *state, "nan.dump");
	static const char *const bad[][2] = {
		{ "nan 0 0", "x = nan is not finite" },
		{ "0 inf 0", "y = inf is not finite" },
		{ "0 0 -inf", "z = -inf is not finite" },
		{ "0 0 1e999", "column 'z' needs a number, found '1e999'" },
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1 %s\n", HEAD2,
		         bad[k][0]);
		tu_file_write_text(path, t);
		expect_limited(path, NULL, "line 11", bad[k][1]);
	}
	/* scaled coordinates, converted with a box: also checked */
	snprintf(t, sizeof t, "%sITEM: ATOMS id xs ys zs\n1 0 0 0\n2 0 nan 0\n", HEAD2);
	tu_file_write_text(path, t);
	expect_limited(path, NULL, "line 11", "ys = nan is not finite");
	tu_file_write_text(path, "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\n"
	                   "ITEM: BOX BOUNDS ff ff ff\n0 inf\n0 1\n0 1\nITEM: ATOMS id xs ys zs\n"
	                   "1 0.5 0 0\n");
	expect_limited(path, NULL, "line 6", "box bound is not a finite number: 'inf'");
	/* 1e300: finite, beyond a sheet's bound */
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1 1e300 0 0\n", HEAD2);
	tu_file_write_text(path, t);
	const struct dc_dump_limits sheet = { 2, dc_dump_coord_max(6.0), -1 };
	expect_limited(path, &sheet, "line 11: x = 1e+300 mm is beyond 6e+06 mm", NULL);
	int nf;
	struct dc_dump_frame *fr = read_ok(path, &nf);   /* no bound asked for */
	assert_true(fr[0].x[3] == 1e300);
	dc_dump_frames_free(fr, nf);
	/* just inside the bound */
	snprintf(t, sizeof t, "%sITEM: ATOMS id type x y z\n1 1 0 0 0\n2 1 -6e6 0 0\n", HEAD2);
	tu_file_write_text(path, t);
	char err[DC_ERRLEN] = "";
	assert_int_equal(dc_dump_read_limited(path, &sheet, &fr, &nf, err), DC_OK);
	dc_dump_frames_free(fr, nf);
}

/* A snapshot's ITEM: TIMESTEP must be the step of its file name. */
static void test_snapshot_timestep(void **state)
{
	struct particles p;
	make(&p);
	char dir[512], path[512], err[DC_ERRLEN] = "";
	const char *root = *state;
	tu_path(dir, root, "snapshots");
	assert_int_equal(mkdir(dir, 0777), 0);
	assert_int_equal(dc_snapshot_path(path, sizeof path, root, 3, err), DC_OK);
	assert_int_equal(dc_dump_write(path, 7, N, p.x, NULL, NULL, NULL, 0, err), DC_OK);
	double x[3 * N];
	assert_int_equal(dc_snapshot_read(root, 3, N, 1e3, x, err), DC_EIO);
	print_message("  %s\n", err);
	assert_non_null(strstr(err, path));
	assert_non_null(strstr(err, "line 2: ITEM: TIMESTEP is 7, the file name says step 3"));
	assert_int_equal(dc_dump_write(path, 3, N, p.x, NULL, NULL, NULL, 0, err), DC_OK);
	assert_int_equal(dc_snapshot_read(root, 3, N, 1e3, x, err), DC_OK);
	assert_memory_equal(x, p.x, sizeof x);
	/* the sheet's particle count and coordinate bound hold too */
	assert_int_equal(dc_snapshot_read(root, 3, N + 1, 1e3, x, err), DC_EIO);
	assert_non_null(strstr(err, "NUMBER OF ATOMS is 50; the sheet has 51"));
	assert_int_equal(dc_snapshot_read(root, 3, N, 1.0, x, err), DC_EIO);
	assert_non_null(strstr(err, "is beyond 1 mm"));
}

/* ---- LAMMPS ------------------------------------------------------------- */

/* Checks the dumps in.dumps writes (see tests/data/lammps/in.dumps). */
static void check_lammps_dumps(const char *dir)
{
	char path[512];
	int nf;
	struct dc_dump_frame *fr = read_ok(tu_path(path, dir, "lmp_custom.dump"), &nf);
	assert_int_equal(nf, 3);
	const double box[6] = { -4, 6, -3, 5, -2, 3 };
	for (int k = 0; k < nf; k++) {
		const struct dc_dump_frame *f = &fr[k];
		assert_int_equal(f->timestep, k);
		assert_int_equal(f->n, 24);
		assert_memory_equal(f->box, box, sizeof box);
		assert_string_equal(f->bounds, "pp pp ff");
		assert_int_equal(f->triclinic, 0);
		assert_int_equal(f->ncol, 1);
		assert_string_equal(f->name[0], "vx");
		for (int i = 0; i < f->n; i++) {
			const int id = i + 1;
			assert_int_equal(f->id[i], id);
			assert_int_equal(f->type[i], id >= 3 && id <= 5 ? 2 : 1);
			/* exact: every value is a short binary fraction */
			assert_true(f->x[3 * i] == id / 4.0 - 1.0 + k * id / 128.0);
			assert_true(f->x[3 * i + 1] == (id % 3) * 0.5);
			assert_true(f->x[3 * i + 2] == 1.0 - id / 16.0);
			assert_true(f->v[i] == id / 64.0);
		}
	}

	/* dump atom: scaled coordinates, atoms in LAMMPS's order */
	int na;
	struct dc_dump_frame *fa = read_ok(tu_path(path, dir, "lmp_atom.dump"), &na);
	assert_int_equal(na, 3);
	for (int k = 0; k < na; k++) {
		assert_int_equal(fa[k].n, 24);
		assert_int_equal(fa[k].ncol, 0);
		for (int i = 0; i < 24; i++) {
			assert_int_equal(fa[k].id[i], i + 1);
			assert_int_equal(fa[k].type[i], fr[k].type[i]);
			for (int a = 0; a < 3; a++)
				assert_close(fa[k].x[3 * i + a], fr[k].x[3 * i + a], 1e-14);
		}
	}
	dc_dump_frames_free(fa, na);
	dc_dump_frames_free(fr, nf);

	/* triclinic, with and without scaling */
	struct dc_dump_frame *ft = read_ok(tu_path(path, dir, "lmp_tri.dump"), &nf);
	struct dc_dump_frame *fs = read_ok(tu_path(path, dir, "lmp_tri_scaled.dump"), &na);
	const double tbox[6] = { -1, 3, -2, 2, -1.5, 1.5 }, tilt[3] = { 0.5, -0.25, 0.75 };
	for (int k = 0; k < 2; k++) {
		const struct dc_dump_frame *f = k ? fs : ft;
		assert_int_equal(f->triclinic, 1);
		assert_string_equal(f->bounds, "pp pp pp");
		assert_memory_equal(f->box, tbox, sizeof tbox);
		assert_memory_equal(f->tilt, tilt, sizeof tilt);
		assert_int_equal(f->n, 10);
	}
	for (int i = 0; i < 30; i++)
		assert_close(fs->x[i], ft->x[i], 1e-14);
	/* and the atoms lie in the tilted cell */
	for (int i = 0; i < 10; i++) {
		const double *p = &ft->x[3 * i];
		double sz = (p[2] + 1.5) / 3.0;
		double sy = (p[1] + 2.0 - sz * 0.75) / 4.0;
		double sx = (p[0] + 1.0 - sy * 0.5 + sz * 0.25) / 4.0;
		assert_true(sx >= 0 && sx <= 1 && sy >= 0 && sy <= 1 && sz >= 0 && sz <= 1);
	}
	dc_dump_frames_free(ft, nf);
	dc_dump_frames_free(fs, na);
}

static const char *source_dir(void)
{
	const char *s = getenv("DCONE_SOURCE_DIR");
	if (!s || !*s) {
		print_message("DCONE_SOURCE_DIR is not set (ctest sets it): skipping\n");
		return NULL;
	}
	return s;
}

static void test_lammps_fixtures(void **state)
{
	(void)state;
	const char *src = source_dir();
	if (!src)
		skip();
	char dir[512];
	tu_path(dir, src, "tests/data/lammps");
	check_lammps_dumps(dir);
}

static int have_lmp(void)
{
	const char *path = getenv("PATH");
	if (!path)
		return 0;
	char buf[1024];
	while (*path) {
		size_t l = strcspn(path, ":");
		snprintf(buf, sizeof buf, "%.*s/lmp", (int)l, path);
		if (l > 0 && access(buf, X_OK) == 0)
			return 1;
		path += l + (path[l] == ':');
	}
	return 0;
}

/* Runs lmp on input in directory dir; fails the test with LAMMPS's output
 * if it does not exit with 0. */
static void run_lmp(const char *dir, const char *input)
{
	char cmd[2048], out[512];
	snprintf(cmd, sizeof cmd, "cd '%s' && lmp -in '%s' -log none > lmp.out 2>&1",
	         dir, input);
	int st = system(cmd);
	if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
		char *text = tu_file_read(tu_path(out, dir, "lmp.out"), NULL);
		print_error("%s\n", text);
		free(text);
		fail_msg("lmp failed (status %d): %s", st, cmd);
	}
}

static void test_lammps_live(void **state)
{
	const char *src = source_dir();
	if (!src)
		skip();
	if (!have_lmp()) {
		print_message("lmp (LAMMPS) is not on the PATH: skipping the live checks\n");
		skip();
	}
	/* ctest gives an absolute DCONE_SOURCE_DIR; lmp runs in the scratch dir */
	char input[1024];
	snprintf(input, sizeof input, "%s/tests/data/lammps/in.dumps", src);
	run_lmp(*state, input);
	check_lammps_dumps(*state);
}

static void test_lammps_reads_ours(void **state)
{
	if (!have_lmp()) {
		print_message("lmp (LAMMPS) is not on the PATH: skipping\n");
		skip();
	}
	struct particles p;
	make(&p);
	char path[512], in[512], back[512], err[DC_ERRLEN] = "";
	const struct dc_column cols[] = { { "e_bend", p.eb } };
	assert_int_equal(dc_dump_write(tu_path(path, *state, "ours.dump"), 120, N, p.x,
	                               p.clamped, NULL, cols, 1, err), DC_OK);
	tu_file_write_text(tu_path(in, *state, "in.read"),
	     "units lj\natom_style atomic\nboundary f f f\n"
	     "region box block -100 100 -100 100 -100 100\ncreate_box 2 box\n"
	     "mass * 1.0\nread_dump ours.dump 120 x y z box yes add keep\n"
	     "write_dump all custom back.dump id type x y z "
	     "modify format float %.17g sort id\n");
	run_lmp(*state, "in.read");
	int n1, n2;
	struct dc_dump_frame *a = read_ok(path, &n1);
	struct dc_dump_frame *b = read_ok(tu_path(back, *state, "back.dump"), &n2);
	assert_int_equal(b->timestep, 120);
	assert_int_equal(b->n, N);
	assert_memory_equal(b->box, a->box, sizeof a->box);
	assert_memory_equal(b->id, a->id, N * sizeof(int));
	assert_memory_equal(b->type, a->type, N * sizeof(int));
	assert_memory_equal(b->x, p.x, sizeof p.x);
	dc_dump_frames_free(a, n1);
	dc_dump_frames_free(b, n2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_round_trip, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_default_box, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_multi_frame, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_bad_columns, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test(test_snapshot_path),
		cmocka_unit_test_setup_teardown(test_any_order, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_scaled, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_broken, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_atom_count_bounds, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_line_bounds, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_not_regular, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_coordinates, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_snapshot_timestep, setup_dir,
		                                tu_tmpdir_teardown),
		cmocka_unit_test(test_lammps_fixtures),
		cmocka_unit_test_setup_teardown(test_lammps_live, setup_dir, tu_tmpdir_teardown),
		cmocka_unit_test_setup_teardown(test_lammps_reads_ours, setup_dir,
		                                tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
