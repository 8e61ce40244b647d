/* Figures drawn from several threads at once (dc_plot_png, io.h): PLplot's
 * state is the process's, so the library draws one figure at a time; each
 * thread's figures come out whole and the same bytes as one thread's.  A
 * PLplot error (its exit) comes back as DC_EIO with PLplot's message to
 * the figure that made it, and the next figure draws as before.  The
 * program's guard (dc_plot_set_guard) is entered and left once around
 * every figure, also one that failed, never two at a time. */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <plplot/plplot.h>

#include "plot/plot.h"

enum { W = 320, H = 240, NTHREAD = 3, NFIG = 4 };

/* A small page: a box and a curve whose shape depends on *ctx. */
static void draw_curve(void *ctx)
{
	const int k = *(const int *)ctx;
	PLFLT x[50], y[50];
	for (int i = 0; i < 50; i++) {
		x[i] = i / 49.0;
		y[i] = x[i] * x[i] * (1 + k);
	}
	pladv(0);
	plvpor(0.1, 0.9, 0.1, 0.9);
	plwind(0, 1, 0, 1 + k);
	plbox("bcnst", 0, 0, "bcnst", 0, 0);
	plline(50, x, y);
}

/* A PLplot call that ends in plexit (pltr1 outside its grid). */
static void draw_bad(void *ctx)
{
	(void)ctx;
	PLFLT xg[2] = { 0, 1 }, yg[2] = { 0, 1 }, tx, ty;
	PLcGrid grid = { xg, yg, NULL, 2, 2, 0 };
	pltr1(-5.0, -5.0, &tx, &ty, &grid);
}

static int has_png_ends(const unsigned char *b, size_t n)
{
	static const unsigned char sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
	static const unsigned char iend[8] = { 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82 };
	return n > 16 && memcmp(b, sig, 8) == 0 && memcmp(b + n - 8, iend, 8) == 0;
}

struct job {
	int k;                     /* the curve */
	const unsigned char *ref;  /* its figure drawn alone */
	size_t nref;
	int ok;                    /* figures equal to ref */
	int failed_ok;             /* failed figures with PLplot's message */
};

static void *draw_many(void *arg)
{
	struct job *j = arg;
	for (int n = 0; n < NFIG; n++) {
		unsigned char *png;
		size_t len;
		char err[DC_ERRLEN];
		if (dc_plot_png("curve", W, H, draw_curve, &j->k, &png, &len, err) == DC_OK &&
		    len == j->nref && memcmp(png, j->ref, len) == 0)
			j->ok++;
		free(png);
		/* every other thread makes an error now and then */
		if (j->k % 2 == 1 && n % 2 == 0 &&
		    dc_plot_png("bad", W, H, draw_bad, NULL, &png, &len, err) == DC_EIO &&
		    strstr(err, "pltr1: Invalid coordinates"))
			j->failed_ok++;
	}
	return NULL;
}

static atomic_int inside, entered, left, overlap;

static void guard_enter(void *ctx)
{
	(void)ctx;
	if (atomic_fetch_add(&inside, 1) != 0)
		atomic_fetch_add(&overlap, 1);
	atomic_fetch_add(&entered, 1);
}

static void guard_leave(void *ctx)
{
	(void)ctx;
	atomic_fetch_sub(&inside, 1);
	atomic_fetch_add(&left, 1);
}

static void test_error_comes_back(void **state)
{
	(void)state;
	unsigned char *png;
	size_t len;
	char err[DC_ERRLEN];
	assert_int_equal(dc_plot_png("bad", W, H, draw_bad, NULL, &png, &len, err), DC_EIO);
	assert_null(png);
	assert_non_null(strstr(err, "cannot draw bad: PLplot: pltr1: Invalid coordinates"));
	int k = 0;
	assert_int_equal(dc_plot_png("curve", W, H, draw_curve, &k, &png, &len, err), DC_OK);
	assert_true(has_png_ends(png, len));
	free(png);
}

static void test_threads(void **state)
{
	(void)state;
	struct job job[NTHREAD];
	unsigned char *ref[NTHREAD];
	const struct dc_plot_guard g = { guard_enter, guard_leave, NULL };
	dc_plot_set_guard(&g);
	for (int t = 0; t < NTHREAD; t++) {
		char err[DC_ERRLEN];
		job[t] = (struct job){ .k = t };
		assert_int_equal(dc_plot_png("curve", W, H, draw_curve, &job[t].k, &ref[t],
		                             &job[t].nref, err), DC_OK);
		assert_true(has_png_ends(ref[t], job[t].nref));
		job[t].ref = ref[t];
	}
	/* the curves differ, so a figure drawn into another's stream would show */
	assert_true(job[0].nref != job[1].nref || memcmp(ref[0], ref[1], job[0].nref) != 0);
	pthread_t th[NTHREAD];
	for (int t = 0; t < NTHREAD; t++)
		assert_int_equal(pthread_create(&th[t], NULL, draw_many, &job[t]), 0);
	for (int t = 0; t < NTHREAD; t++)
		assert_int_equal(pthread_join(th[t], NULL), 0);
	int bad_figs = 0;
	for (int t = 0; t < NTHREAD; t++) {
		assert_int_equal(job[t].ok, NFIG);
		assert_int_equal(job[t].failed_ok, t % 2 == 1 ? NFIG / 2 : 0);
		bad_figs += job[t].failed_ok;
		free(ref[t]);
	}
	dc_plot_set_guard(NULL);
	assert_int_equal(atomic_load(&overlap), 0);
	assert_int_equal(atomic_load(&inside), 0);
	assert_int_equal(atomic_load(&entered), NTHREAD + NTHREAD * NFIG + bad_figs);
	assert_int_equal(atomic_load(&left), atomic_load(&entered));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_comes_back),
		cmocka_unit_test(test_threads),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
