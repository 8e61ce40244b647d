/* Finite-difference checks of every energy term (stretch, bend, ring
 * contact with the Hooke and the Hertz law) on a small sheet at several
 * strongly deformed configurations:
 *   (a) the forces are -grad E (central differences of the energy),
 *   (b) the assembled sparse Hessian is grad(-F) (central differences of
 *       the forces), entry by entry over the free dofs, and the differences
 *       vanish outside the pattern; with 2 and with 1 OpenMP threads, and
 *       the two Hessians are bitwise identical,
 *   (c) the *_single functions and the per-particle energies agree with the
 *       bulk *_compute.
 * Every tolerance is an a priori bound on round-off and truncation error
 * computed from the configuration (tests/support/fdbound.h), never a number
 * tuned to the errors observed. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/parallel.h"
#include "model/model.h"
#include "fdbound.h"
#include "testutil.h"

/* Sheet: R_p = 6 q0 (127 particles), clamp R_c = q0 (7 particles fixed in
 * the Hessian).  E and h deliberately not 1, so that a misplaced factor
 * between an energy and its derivatives cannot hide. */
static const double R_P = 6.0, Q0 = 1.0, R_C = 1.0, E_MOD = 1.7, THICK = 0.6;
/* Step: 1e-6 q0.  Round-off enters as eps*S/h ~ 1e-10 S and truncation as
 * h^2 M/6 ~ 2e-13 M, so with the scales S, M of these configurations the
 * bound is dominated by round-off by two to three orders of magnitude. */
static const double STEP = 1e-6;
static const double AMP = 0.2; /* random displacement amplitude [q0] */
static const uint64_t SEEDS[] = { 11, 22, 33 };
enum { NCONF = sizeof SEEDS / sizeof SEEDS[0] };

/* ring/Hooke-ramp: Hooke with contact_ramp = 0.3 reach, so that the
 * penetrations (0 to about 0.7 reach, place_ring) fall on both pieces */
enum term_kind { T_STRETCH, T_BEND, T_RING_HOOKE, T_RING_HERTZ, T_RING_RAMP };
static const char *const term_name[] = { "stretch", "bend", "ring/Hooke", "ring/Hertz",
                                         "ring/Hooke-ramp" };

struct fixture {
	struct dc_sheet s;
	double *x[NCONF];          /* configurations */
	struct dc_ring ring[NCONF]; /* placed for each configuration */
};
static struct fixture fx;

struct term {
	enum term_kind kind;
	const struct dc_ring *ring; /* for the ring terms */
};

/* ---- the term as a callback ------------------------------------------- */

static double term_energy(void *ctx, const double *x, double *f)
{
	const struct term *T = ctx;
	memset(f, 0, 3 * (size_t)fx.s.n * sizeof *f);
	switch (T->kind) {
	case T_STRETCH: return dc_stretch_compute(&fx.s.bonds, x, f);
	case T_BEND: return dc_bend_compute(&fx.s.trip, x, f);
	default: return dc_ring_compute(T->ring, fx.s.n, x, f, NULL, NULL);
	}
}

static void term_hessian(const struct term *T, const double *x, struct dc_hess *H)
{
	dc_hess_zero(H);
	switch (T->kind) {
	case T_STRETCH: dc_stretch_hessian(&fx.s.bonds, x, H, 0); break;
	case T_BEND: dc_bend_hessian(&fx.s.trip, x, H, 0); break;
	default: dc_ring_hessian(T->ring, fx.s.n, x, H, 0); break;
	}
}

static void term_bounds(const struct term *T, const double *x, struct fdb *b)
{
	fdb_init(b, fx.s.n);
	switch (T->kind) {
	case T_STRETCH: fdb_stretch(b, &fx.s.bonds, x, STEP); break;
	case T_BEND: fdb_bend(b, &fx.s.trip, x, STEP); break;
	default: fdb_ring(b, T->ring, x, STEP); break;
	}
}

static struct term make_term(enum term_kind kind, int conf)
{
	struct term T = { .kind = kind, .ring = NULL };
	if (kind == T_RING_HOOKE || kind == T_RING_HERTZ || kind == T_RING_RAMP) {
		fx.ring[conf].law = kind == T_RING_HERTZ ? DC_CONTACT_HERTZ : DC_CONTACT_HOOKE;
		fx.ring[conf].ramp = kind == T_RING_RAMP ? 0.3 * fx.ring[conf].reach : 0.0;
		T.ring = &fx.ring[conf];
	}
	return T;
}

/* ---- fixture ------------------------------------------------------------ */

/* The ring: R_t = 0.8 R_p, reach q0, its centre-line half a reach above the
 * mean height of the deformed sheet at s = R_t, so the particles of an
 * annulus about 1.7 q0 wide are in reach, with penetrations from 0 up to
 * about 0.7 reach (the b2 bending term tilts the sheet under the ring by
 * about +-0.4 q0 around it, and the noise adds +-0.2 q0). */
static void place_ring(struct dc_ring *r, const double *x, int n, double R_p)
{
	r->R_t = 0.8 * R_p;
	r->reach = 1.0 * Q0;
	r->k = 3.0;
	double zs = 0.0;
	int m = 0;
	for (int i = 0; i < n; i++)
		if (fabs(hypot(x[3 * i], x[3 * i + 1]) - r->R_t) < 0.5 * Q0) {
			zs += x[3 * i + 2];
			m++;
		}
	r->z_t = zs / m + 0.5 * r->reach;
}

static int setup(void **state)
{
	(void)state;
	tu_sheet_build(&fx.s, R_P, Q0, R_C, E_MOD, THICK);
	for (int c = 0; c < NCONF; c++) {
		struct tu_rng rng;
		tu_rng_seed(&rng, SEEDS[c]);
		fx.x[c] = malloc(3 * (size_t)fx.s.n * sizeof(double));
		if (!fx.x[c])
			return -1;
		tu_random_deform(fx.s.x0, fx.s.n, AMP * Q0, &rng, fx.x[c]);
		place_ring(&fx.ring[c], fx.x[c], fx.s.n, R_P);
	}
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	for (int c = 0; c < NCONF; c++)
		free(fx.x[c]);
	dc_sheet_free(&fx.s);
	return 0;
}

/* ---- the configurations are what the tests claim ------------------------ */

static void test_configurations(void **state)
{
	(void)state;
	const int n = fx.s.n;
	assert_int_equal(n, 127);
	for (int c = 0; c < NCONF; c++) {
		const double *x = fx.x[c];
		double qmin = 1e300, qmax = 0.0;
		for (int t = 0; t < fx.s.bonds.n; t++) {
			const int i = fx.s.bonds.ij[2 * t], j = fx.s.bonds.ij[2 * t + 1];
			double q = sqrt(pow(x[3 * i] - x[3 * j], 2) + pow(x[3 * i + 1] - x[3 * j + 1], 2)
			                + pow(x[3 * i + 2] - x[3 * j + 2], 2));
			qmin = fmin(qmin, q);
			qmax = fmax(qmax, q);
		}
		double cmax = -1.0;
		for (int t = 0; t < fx.s.trip.n; t++) {
			const int *q = fx.s.trip.ijk + 3 * t;
			double a[3], b[3];
			for (int m = 0; m < 3; m++) {
				a[m] = x[3 * q[0] + m] - x[3 * q[1] + m];
				b[m] = x[3 * q[2] + m] - x[3 * q[1] + m];
			}
			double cth = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
			             / sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
			                    * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
			cmax = fmax(cmax, cth);
		}
		/* contact: count, largest and smallest penetration */
		const struct dc_ring *r = &fx.ring[c];
		int nc = 0, nsmall = 0, nlarge = 0;
		double pmax = 0.0, pmin = 1e300;
		for (int i = 0; i < n; i++) {
			double s = hypot(x[3 * i], x[3 * i + 1]);
			double d = r->reach - hypot(s - r->R_t, x[3 * i + 2] - r->z_t);
			if (d > 0) {
				nc++;
				pmax = fmax(pmax, d);
				pmin = fmin(pmin, d);
				nsmall += d < 0.2 * r->reach;
				nlarge += d > 0.4 * r->reach;
			}
		}
		print_message("conf %d: bond lengths [%.3f, %.3f] q0, largest cos(theta) %.3f, "
		              "%d contacts, penetration [%.3g, %.3g] reach (%d below 0.2, %d above 0.4)\n",
		              c, qmin, qmax, cmax, nc, pmin, pmax, nsmall, nlarge);
		/* strongly deformed, but no degenerate bond or folded triplet */
		assert_true(qmin > 0.3 && qmax > 1.3);
		assert_true(cmax > -0.9 && cmax < 0.5);
		/* a good number of contacts, with penetrations of various sizes */
		assert_true(nc >= 20);
		assert_true(nsmall >= 3 && nlarge >= 3);
	}
}

/* ---- (a) forces = -grad E ---------------------------------------------- */

static void check_forces(const struct term *T, int conf, double *maxerr, double *maxratio)
{
	const int n = fx.s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *f = malloc(3 * (size_t)n * sizeof *f);
	double *scr = malloc(3 * (size_t)n * sizeof *scr);
	assert_non_null(x);
	assert_non_null(f);
	assert_non_null(scr);
	memcpy(x, fx.x[conf], 3 * (size_t)n * sizeof *x);
	term_energy((void *)T, x, f);
	struct fdb b;
	term_bounds(T, x, &b);
	int checked = 0;
	for (int i = 0; i < n; i++) {
		if (b.skip[i])
			continue;
		for (int a = 0; a < 3; a++) {
			int k = 3 * i + a;
			double fd = tu_fd_energy(term_energy, (void *)T, x, k, STEP, scr);
			double err = fabs(-fd - f[k]);
			double tol = fdb_tol_force(&b, i, STEP);
			if (err > *maxerr)
				*maxerr = err;
			if (err / tol > *maxratio)
				*maxratio = err / tol;
			if (!(err <= tol))
				fail_msg("%s, conf %d: particle %d coordinate %d: F = %.17g, "
				         "-dE/dx by central differences = %.17g, |difference| "
				         "%.3g exceeds the bound %.3g", term_name[T->kind], conf,
				         i, a, f[k], -fd, err, tol);
			checked++;
		}
	}
	/* x restored bitwise by tu_fd_energy */
	assert_memory_equal(x, fx.x[conf], 3 * (size_t)n * sizeof *x);
	assert_true(checked >= 3 * n - 3 * 2); /* at most a couple skipped */
	fdb_free(&b);
	free(x);
	free(f);
	free(scr);
}

/* One thread: the forces on 2 threads equal those on 1 to the summation
 * bound (test_model_threads), and this test's kernels are the *_compute
 * functions, which run on the calling thread. */
static void test_forces(void **state)
{
	const enum term_kind kind = (enum term_kind)(intptr_t)*state;
	double maxerr = 0.0, maxratio = 0.0, fbig = 0.0;
#ifdef _OPENMP
	const int saved = omp_get_max_threads();
	omp_set_num_threads(1);
#endif
	for (int c = 0; c < NCONF; c++) {
		struct term T = make_term(kind, c);
		check_forces(&T, c, &maxerr, &maxratio);
		double *f = calloc(3 * (size_t)fx.s.n, sizeof *f);
		assert_non_null(f);
		term_energy(&T, fx.x[c], f);
		fbig = fmax(fbig, tu_max_abs(f, 3 * fx.s.n));
		free(f);
	}
	print_message("%s forces vs -dE/dx: max |F| %.3g, max error %.3g, "
	              "max error/bound %.3g\n", term_name[kind], fbig, maxerr, maxratio);
#ifdef _OPENMP
	omp_set_num_threads(saved);
#endif
	/* the check is not vacuous: forces of order one */
	assert_true(fbig > 1e-2);
}

/* ---- (b) Hessian = grad(-F) -------------------------------------------- */

struct hess_stats {
	double maxerr, maxratio, maxabs;
	long compared, outside;
};

static void check_hessian(const struct term *T, int conf, struct dc_hess *H,
                          struct hess_stats *st)
{
	const int n = fx.s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *fp = malloc(3 * (size_t)n * sizeof *fp);
	double *fm = malloc(3 * (size_t)n * sizeof *fm);
	double *dF = malloc(3 * (size_t)n * sizeof *dF);
	assert_non_null(x);
	assert_non_null(fp);
	assert_non_null(fm);
	assert_non_null(dF);
	memcpy(x, fx.x[conf], 3 * (size_t)n * sizeof *x);
	term_hessian(T, x, H);
	struct fdb b;
	term_bounds(T, x, &b);
	for (int c = 0; c < H->ncol; c++) {
		const int pc = H->part[c / 3];
		tu_fd_force(term_energy, (void *)T, x, 3 * pc + c % 3, STEP, 3 * n, fp, fm, dF);
		for (int r = 0; r < H->ncol; r++) {
			const int pr = H->part[r / 3];
			const double fd = -dF[3 * pr + r % 3];
			if (!tu_hess_has(H, r, c)) {
				/* Outside the pattern the two forces are computed from
				 * bitwise the same inputs in the same order (no term
				 * couples pr and pc), so the difference is exactly 0. */
				if (fd != 0.0)
					fail_msg("%s, conf %d: entry (%d, %d) (particles %d, %d) is "
					         "outside the pattern but d2E = %.3g by differences",
					         term_name[T->kind], conf, r, c, pr, pc, fd);
				st->outside++;
				continue;
			}
			if (b.skip[pr] || b.skip[pc])
				continue;
			const double an = dc_hess_get(H, r, c);
			const double err = fabs(fd - an);
			const double tol = fdb_tol_hess(&b, pr, pc, STEP);
			st->maxerr = fmax(st->maxerr, err);
			st->maxratio = fmax(st->maxratio, err / tol);
			st->maxabs = fmax(st->maxabs, fabs(an));
			st->compared++;
			if (!(err <= tol))
				fail_msg("%s, conf %d: Hessian entry (%d, %d) (particles %d, %d, "
				         "coordinates %d, %d) = %.17g, by differences of the "
				         "forces %.17g: |difference| %.3g exceeds the bound %.3g",
				         term_name[T->kind], conf, r, c, pr, pc, r % 3, c % 3,
				         an, fd, err, tol);
		}
	}
	assert_memory_equal(x, fx.x[conf], 3 * (size_t)n * sizeof *x);
	fdb_free(&b);
	free(x);
	free(fp);
	free(fm);
	free(dF);
}

static void set_threads(int nt)
{
#ifdef _OPENMP
	omp_set_num_threads(nt);
	assert_int_equal(omp_get_max_threads(), nt);
#else
	(void)nt;
#endif
}

static void test_hessian(void **state)
{
	const enum term_kind kind = (enum term_kind)(intptr_t)*state;
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, &fx.s, fx.s.clamped, err), DC_OK);
	assert_int_equal(H.nfree, fx.s.n - 7);
	double *val2 = malloc((size_t)H.nnz * sizeof *val2);
	assert_non_null(val2);
#ifdef _OPENMP
	const int saved = omp_get_max_threads();
#endif
	for (int c = 0; c < NCONF; c++) {
		struct term T = make_term(kind, c);
		/* Threads.  Each kernel walks the colours in order and, within a
		 * colour, no two terms share a particle, so no two terms of one
		 * colour write the same Hessian block (a block needs both its
		 * particles in the term).  Each entry therefore receives the same
		 * contributions in the same order (colour by colour) whatever the
		 * number of threads, each contribution computed by the same code
		 * from the same inputs (ISO C mode: no FMA contraction), so the two
		 * Hessians must be bitwise equal.  The ring kernel writes only the
		 * diagonal block of its own particle.  (On this 127-particle sheet
		 * every colour is below DC_PAR_MIN, so both runs are serial;
		 * test_model_threads checks on a sheet where the colour loops run
		 * in parallel that they give this same, finite-difference checked,
		 * Hessian bit for bit.) */
		struct hess_stats st2 = { 0 }, st1 = { 0 };
		set_threads(2);
		check_hessian(&T, c, &H, &st2);
		memcpy(val2, H.val, (size_t)H.nnz * sizeof *val2);
		set_threads(1);
		check_hessian(&T, c, &H, &st1);
		assert_memory_equal(val2, H.val, (size_t)H.nnz * sizeof *val2);
		print_message("%s Hessian, conf %d: %ld entries compared, %ld outside the "
		              "pattern (all exactly 0); max |H| %.3g, max error %.3g, max "
		              "error/bound %.3g (2 threads) %.3g (1 thread); 1 and 2 "
		              "threads bitwise equal\n", term_name[kind], c, st2.compared,
		              st2.outside, st2.maxabs, fmax(st2.maxerr, st1.maxerr),
		              st2.maxratio, st1.maxratio);
		assert_true(st2.maxabs > 1e-2);
		assert_true(st2.compared > 0);
	}
#ifdef _OPENMP
	omp_set_num_threads(saved);
#endif
	free(val2);
	dc_hess_free(&H);
}

/* Sum over the terms of |contribution| to each force component (the scale
 * of its round-off), from the single-term functions. */
static void abs_contributions(const struct dc_sheet *s, const struct dc_ring *r,
                              const double *x, double *fa)
{
	memset(fa, 0, 3 * (size_t)s->n * sizeof *fa);
	for (int t = 0; t < s->bonds.n; t++) {
		const int i = s->bonds.ij[2 * t], j = s->bonds.ij[2 * t + 1];
		double d[3], g[3];
		for (int a = 0; a < 3; a++)
			d[a] = x[3 * i + a] - x[3 * j + a];
		dc_stretch_single(s->bonds.k, s->bonds.q0, d, g);
		for (int a = 0; a < 3; a++) {
			fa[3 * i + a] += fabs(g[a]);
			fa[3 * j + a] += fabs(g[a]);
		}
	}
	for (int t = 0; t < s->trip.n; t++) {
		const int *q = s->trip.ijk + 3 * t;
		double a[3], b[3], ga[3], gb[3];
		for (int m = 0; m < 3; m++) {
			a[m] = x[3 * q[0] + m] - x[3 * q[1] + m];
			b[m] = x[3 * q[2] + m] - x[3 * q[1] + m];
		}
		dc_bend_single(s->trip.k, a, b, ga, gb);
		for (int m = 0; m < 3; m++) {
			fa[3 * q[0] + m] += fabs(ga[m]);
			fa[3 * q[2] + m] += fabs(gb[m]);
			fa[3 * q[1] + m] += fabs(ga[m]) + fabs(gb[m]);
		}
	}
	for (int i = 0; i < s->n; i++) {
		double fp[3] = { 0, 0, 0 };
		dc_ring_single(r, x + 3 * i, fp);
		for (int a = 0; a < 3; a++)
			fa[3 * i + a] += fabs(fp[a]);
	}
}

/* Share of the terms in colours of at least DC_PAR_MIN terms. */
static double big_colour_share(int ncolor, const int *start)
{
	int big = 0;
	for (int c = 0; c < ncolor; c++)
		if (start[c + 1] - start[c] >= DC_PAR_MIN)
			big += start[c + 1] - start[c];
	return (double)big / start[ncolor];
}

/* The whole model (stretch + bend + ring) through dc_model_eval and
 * dc_model_hessian on 2 threads and on 1, on a sheet large enough for both
 * threaded paths to run: R_p = 90 q0 (about 29,000 particles), where the
 * colours of at least DC_PAR_MIN terms hold over 90 % of the bonds and of
 * the triplets (the Hessian's colour loops run in parallel there; the
 * greedy colouring leaves a few small colours at the end) and the model has
 * far more than DC_PAR_MIN_EVAL terms (the forces take the per-thread
 * arrays).
 * - Hessian: bitwise equal, for the colour argument of test_hessian.
 * - Forces: on 2 threads each component is the same contributions (the
 *   same code on the same inputs) summed in another order: the second
 *   thread's share into its own array, added at the end.  So the two differ
 *   by at most 2 (m - 1) eps sum|contributions| (Higham, Accuracy and
 *   Stability, 4.2), m <= 16 contributions per component (6 bonds, 9
 *   triplets, the ring).
 * - Energies: per-thread sums added in thread order: within the summation
 *   bound 2 (nterms - 1) eps sum|E_t|.  Contact count and penetration are
 *   a count and a maximum: equal. */
static void test_model_threads(void **state)
{
	(void)state;
	const double R_big = 90.0;
	struct dc_sheet s;
	tu_sheet_build(&s, R_big, Q0, R_C, E_MOD, THICK);
	assert_true(big_colour_share(s.bonds.ncolor, s.bonds.color_start) > 0.9);
	assert_true(big_colour_share(s.trip.ncolor, s.trip.color_start) > 0.9);
	assert_true(s.bonds.n + s.trip.n > 10 * DC_PAR_MIN_EVAL);
	const int n = s.n;
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, &s, s.clamped, err), DC_OK);
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *f1 = malloc(3 * (size_t)n * sizeof *f1);
	double *f2 = malloc(3 * (size_t)n * sizeof *f2);
	double *fa = malloc(3 * (size_t)n * sizeof *fa);
	double *v2 = malloc((size_t)H.nnz * sizeof *v2);
	assert_non_null(x);
	assert_non_null(f1);
	assert_non_null(f2);
	assert_non_null(fa);
	assert_non_null(v2);
#ifdef _OPENMP
	const int saved = omp_get_max_threads();
#endif
	for (int c = 0; c < NCONF; c++) {
		struct tu_rng rng;
		tu_rng_seed(&rng, SEEDS[c]);
		tu_random_deform(s.x0, n, AMP * Q0, &rng, x);
		struct dc_ring ring;
		place_ring(&ring, x, n, R_big);
		ring.law = DC_CONTACT_HERTZ;
		struct dc_model m = { .sheet = &s, .ring = &ring, .f_ext = NULL,
		                      .fixed = s.clamped, .nthreads = 2 };
		assert_int_equal(dc_model_threads_init(&m, err), DC_OK);
#ifdef _OPENMP
		assert_int_equal(m.nbuf, 1);
#endif
		struct dc_energy e2, e1;
		assert_int_equal(dc_model_eval(&m, x, f2, &e2), DC_OK);
		assert_int_equal(dc_model_hessian(&m, x, &H), DC_OK);
		memcpy(v2, H.val, (size_t)H.nnz * sizeof *v2);
		m.nthreads = 1;
		assert_int_equal(dc_model_eval(&m, x, f1, &e1), DC_OK);
		assert_int_equal(dc_model_hessian(&m, x, &H), DC_OK);
		dc_model_threads_free(&m);
		assert_memory_equal(v2, H.val, (size_t)H.nnz * sizeof *v2);
		abs_contributions(&s, &ring, x, fa);
		double worst = 0.0;
		for (int k = 0; k < 3 * n; k++) {
			const double tol = 2.0 * 15.0 * TU_EPS * fa[k];
			const double d = fabs(f2[k] - f1[k]);
			if (!(d <= tol))
				fail_msg("conf %d: force component %d (particle %d) %.17g on 2 "
				         "threads, %.17g on 1: |difference| %.3g exceeds the "
				         "summation bound %.3g", c, k, k / 3, f2[k], f1[k], d, tol);
			if (tol > 0)
				worst = fmax(worst, d / tol);
		}
		const double nt = s.bonds.n + s.trip.n + n;
		assert_true(fabs(e1.total - e2.total)
		            <= 2.0 * nt * TU_EPS * (e1.stretch + e1.bend + e1.contact));
		assert_true(e1.n_contact > 0);
		assert_int_equal(e1.n_contact, e2.n_contact);
		assert_true(e1.max_pen == e2.max_pen);
		print_message("model on 2 and 1 threads, %d particles, conf %d: Hessians "
		              "bitwise equal, forces within %.3g of the summation bound, "
		              "%d contacts\n", n, c, worst, e1.n_contact);
	}
#ifdef _OPENMP
	omp_set_num_threads(saved);
#endif
	free(x);
	free(f1);
	free(f2);
	free(fa);
	free(v2);
	dc_hess_free(&H);
	dc_sheet_free(&s);
}

/* ---- (c) single vs bulk ------------------------------------------------- */

/* Bulk and single-based sums take the same per-term values (the bulk calls
 * the single function, or the same expressions), so they differ only by the
 * order of summation: energies by at most 2 (n-1) eps sum|E_t|, a force
 * component by at most 2 (m-1) eps sum|contributions| with m <= 9 terms per
 * particle. */
static void test_single(void **state)
{
	const enum term_kind kind = (enum term_kind)(intptr_t)*state;
	const int n = fx.s.n;
	double *fb = malloc(3 * (size_t)n * sizeof *fb);
	double *fs = malloc(3 * (size_t)n * sizeof *fs);
	double *fa = malloc(3 * (size_t)n * sizeof *fa); /* sum of |contributions| */
	double *ep = malloc((size_t)n * sizeof *ep);
	assert_non_null(fb);
	assert_non_null(fs);
	assert_non_null(fa);
	assert_non_null(ep);
	int bitwise = 1;
	for (int c = 0; c < NCONF; c++) {
		const double *x = fx.x[c];
		struct term T = make_term(kind, c);
		const double Eb = term_energy(&T, x, fb);
		memset(fs, 0, 3 * (size_t)n * sizeof *fs);
		memset(fa, 0, 3 * (size_t)n * sizeof *fa);
		memset(ep, 0, (size_t)n * sizeof *ep);
		double Es = 0.0, Eabs = 0.0, Ep = 0.0;
		int nterm = 0;
		if (kind == T_STRETCH) {
			const struct dc_bonds *b = &fx.s.bonds;
			for (int t = 0; t < b->n; t++) {
				const int i = b->ij[2 * t], j = b->ij[2 * t + 1];
				double d[3], g[3];
				for (int a = 0; a < 3; a++)
					d[a] = x[3 * i + a] - x[3 * j + a];
				double e = dc_stretch_single(b->k, b->q0, d, g);
				Es += e;
				Eabs += fabs(e);
				for (int a = 0; a < 3; a++) {
					fs[3 * i + a] -= g[a];
					fs[3 * j + a] += g[a];
					fa[3 * i + a] += fabs(g[a]);
					fa[3 * j + a] += fabs(g[a]);
				}
			}
			nterm = b->n;
			dc_stretch_per_particle(b, x, ep);
		} else if (kind == T_BEND) {
			const struct dc_triplets *t3 = &fx.s.trip;
			for (int t = 0; t < t3->n; t++) {
				const int *q = t3->ijk + 3 * t;
				double a[3], b[3], ga[3], gb[3];
				for (int m = 0; m < 3; m++) {
					a[m] = x[3 * q[0] + m] - x[3 * q[1] + m];
					b[m] = x[3 * q[2] + m] - x[3 * q[1] + m];
				}
				double e = dc_bend_single(t3->k, a, b, ga, gb);
				Es += e;
				Eabs += fabs(e);
				for (int m = 0; m < 3; m++) {
					fs[3 * q[0] + m] -= ga[m];
					fs[3 * q[2] + m] -= gb[m];
					fs[3 * q[1] + m] += ga[m] + gb[m];
					fa[3 * q[0] + m] += fabs(ga[m]);
					fa[3 * q[2] + m] += fabs(gb[m]);
					fa[3 * q[1] + m] += fabs(ga[m]) + fabs(gb[m]);
				}
			}
			nterm = t3->n;
			dc_bend_per_particle(t3, x, ep);
		} else {
			int nc = 0;
			double pen = 0.0;
			for (int i = 0; i < n; i++) {
				double e = dc_ring_single(T.ring, x + 3 * i, fs + 3 * i);
				Es += e;
				Eabs += fabs(e);
				for (int a = 0; a < 3; a++)
					fa[3 * i + a] += fabs(fs[3 * i + a]);
				if (e > 0) {
					nc++;
					double s = hypot(x[3 * i], x[3 * i + 1]);
					pen = fmax(pen, T.ring->reach - hypot(s - T.ring->R_t,
					                                      x[3 * i + 2] - T.ring->z_t));
				}
			}
			nterm = n;
			int ncb;
			double penb;
			double *f = calloc(3 * (size_t)n, sizeof *f);
			assert_non_null(f);
			dc_ring_compute(T.ring, n, x, f, &ncb, &penb);
			free(f);
			assert_int_equal(ncb, nc);
			/* penetration: same expression up to the rounding of dist */
			assert_true(fabs(penb - pen) <= 8 * TU_EPS * (T.ring->reach + 2 * T.ring->R_t));
			for (int i = 0; i < n; i++)
				ep[i] = dc_ring_single(T.ring, x + 3 * i, (double[3]){ 0, 0, 0 });
		}
		for (int i = 0; i < n; i++)
			Ep += ep[i];
		const double tolE = 2.0 * nterm * TU_EPS * Eabs;
		if (!(fabs(Es - Eb) <= tolE))
			fail_msg("%s, conf %d: sum of singles %.17g, bulk %.17g: |difference| "
			         "%.3g exceeds %.3g", term_name[kind], c, Es, Eb, fabs(Es - Eb), tolE);
		/* per particle: the halves (stretch) are exact, so the same bound */
		if (!(fabs(Ep - Eb) <= tolE))
			fail_msg("%s, conf %d: sum of per-particle energies %.17g, bulk %.17g",
			         term_name[kind], c, Ep, Eb);
		for (int k = 0; k < 3 * n; k++) {
			const double tolF = 2.0 * 8 * TU_EPS * fa[k];
			if (!(fabs(fs[k] - fb[k]) <= tolF))
				fail_msg("%s, conf %d: force %d from singles %.17g, bulk %.17g",
				         term_name[kind], c, k, fs[k], fb[k]);
			bitwise &= fs[k] == fb[k];
		}
		assert_true(Eb > 0.0);
	}
	print_message("%s: singles vs bulk within round-off; forces %s\n", term_name[kind],
	              bitwise ? "bitwise equal" : "equal to round-off");
	free(fb);
	free(fs);
	free(fa);
	free(ep);
}

/* dc_model_eval without forces (the single-element path) against the path
 * with forces: same energies to the summation bound, same contact count,
 * same largest penetration. */
static void test_model_energy_only(void **state)
{
	(void)state;
	const int n = fx.s.n;
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_non_null(f);
	for (int c = 0; c < NCONF; c++) {
		struct dc_model m = { .sheet = &fx.s, .ring = &fx.ring[c], .f_ext = NULL,
		                      .fixed = fx.s.clamped, .nthreads = 0 };
		struct dc_energy ef, e0;
		assert_int_equal(dc_model_eval(&m, fx.x[c], f, &ef), DC_OK);
		assert_int_equal(dc_model_eval(&m, fx.x[c], NULL, &e0), DC_OK);
		const double tol = 2.0 * (fx.s.bonds.n + fx.s.trip.n + n) * TU_EPS
		                   * (ef.stretch + ef.bend + ef.contact);
		assert_true(fabs(ef.stretch - e0.stretch) <= tol);
		assert_true(fabs(ef.bend - e0.bend) <= tol);
		assert_true(fabs(ef.contact - e0.contact) <= tol);
		assert_true(fabs(ef.total - e0.total) <= tol);
		assert_int_equal(ef.n_contact, e0.n_contact);
		if (!(ef.max_pen == e0.max_pen))
			fail_msg("conf %d: largest penetration %.17g with forces but %.17g "
			         "without", c, ef.max_pen, e0.max_pen);
	}
	free(f);
}

#define PER_TERM(fn)                                                           \
	cmocka_unit_test_prestate(fn, (void *)(intptr_t)T_STRETCH),            \
	cmocka_unit_test_prestate(fn, (void *)(intptr_t)T_BEND),               \
	cmocka_unit_test_prestate(fn, (void *)(intptr_t)T_RING_HOOKE),         \
	cmocka_unit_test_prestate(fn, (void *)(intptr_t)T_RING_HERTZ),         \
	cmocka_unit_test_prestate(fn, (void *)(intptr_t)T_RING_RAMP)

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_configurations),
		PER_TERM(test_forces),
		PER_TERM(test_hessian),
		PER_TERM(test_single),
		cmocka_unit_test(test_model_threads),
		cmocka_unit_test(test_model_energy_only),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
