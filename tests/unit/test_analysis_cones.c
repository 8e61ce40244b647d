/* Cones from synthetic ring-contact patterns with known lifted arcs.
 *
 * Contacts: on the default lattice (sheet centre offset 0.1 mm from the
 * ring axis), every particle whose distance from the ring axis is within
 * q0 of R_t is marked touching, except those whose angle lies in a known
 * arc (lo, hi).  The found arc is bounded by the nearest touching particles
 * outside it, so its ends lie in (lo - D, lo] and [hi, hi + D), D the
 * largest angular step between neighbouring particles of the band (computed
 * from the band itself: the lattice's angular resolution here).  Hence the
 * centre is within D/2 of the truth and theta_c in [theta, theta + D).
 *
 * Gap profile: synthetic g(phi) with lifted bumps; and the library's
 * sampling of a real sheet surface pressed flat against the ring with
 * lifted sectors (step in z), whose ends are resolved within a lattice
 * triangle plus a bin. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/analysis.h"
#include "testutil.h"

static const double R_P = 30, Q0 = 0.75, R_C = 11, E_MOD = 3600, H = 0.075;
static const double R_T = 15.625, REACH = 0.625, OFFSET = 0.1;

struct arc {
	double centre, half;
	int major;
};
/* Major arcs of similar size, one across phi = +-pi, and a narrow one
 * (0.08 < narrow_frac * 0.45; its width 0.16 exceeds contact_gap_min =
 * 3 q0 / R_t = 0.144). */
static const struct arc ARCS[] = {
	{ -2.2, 0.45, 1 }, { -0.9, 0.08, 0 }, { 0.5, 0.40, 1 }, { 2.0, 0.35, 1 },
	{ 3.0, 0.30, 1 } /* spans 2.7 .. 3.3 = -2.98 */,
};
enum { NARC = sizeof ARCS / sizeof ARCS[0] };

struct fixture {
	struct dc_sheet s;
	struct dc_lattice_map m;
	double *x, *work;
	unsigned char *contact;
};

static int setup(void **state)
{
	struct fixture *f = calloc(1, sizeof *f);
	tu_sheet_map_build(&f->s, &f->m, R_P, Q0, R_C, E_MOD, H);
	f->x = malloc(3 * (size_t)f->s.n * sizeof *f->x);
	f->work = malloc((size_t)f->s.n * sizeof *f->work);
	f->contact = malloc((size_t)f->s.n);
	for (int i = 0; i < f->s.n; i++) {
		f->x[3 * i] = f->s.x0[3 * i] + OFFSET;
		f->x[3 * i + 1] = f->s.x0[3 * i + 1];
		f->x[3 * i + 2] = 0;
	}
	*state = f;
	return 0;
}

static int teardown(void **state)
{
	struct fixture *f = *state;
	tu_sheet_map_free(&f->s, &f->m);
	free(f->x);
	free(f->work);
	free(f->contact);
	free(f);
	return 0;
}

static double circ(double a, double b)
{
	double d = fmod(fabs(a - b), 2 * M_PI);
	return d > M_PI ? 2 * M_PI - d : d;
}

static int in_arc(double phi, const struct arc *a)
{
	return circ(phi, a->centre) < a->half;
}

static int cmp_d(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Marks the band and returns its angular resolution D. */
static double mark(struct fixture *f, const struct arc *arcs, int narc)
{
	int nb = 0;
	for (int i = 0; i < f->s.n; i++) {
		double X = f->x[3 * i], Y = f->x[3 * i + 1];
		int band = fabs(hypot(X, Y) - R_T) < Q0;
		double phi = atan2(Y, X);
		if (band)
			f->work[nb++] = phi;
		int c = band;
		for (int a = 0; a < narc; a++)
			if (in_arc(phi, &arcs[a]))
				c = 0;
		f->contact[i] = (unsigned char)c;
	}
	qsort(f->work, (size_t)nb, sizeof *f->work, cmp_d);
	double D = f->work[0] + 2 * M_PI - f->work[nb - 1];
	for (int k = 0; k + 1 < nb; k++)
		if (f->work[k + 1] - f->work[k] > D)
			D = f->work[k + 1] - f->work[k];
	return D;
}

static void test_contacts_known_arcs(void **state)
{
	struct fixture *f = *state;
	double D = mark(f, ARCS, NARC);
	/* a dense band: D is about a lattice spacing, far below the arcs */
	assert_true(D < Q0 / R_T);
	struct dc_cone_opts o;
	dc_cone_opts_default(&o, Q0, R_T, H);
	struct dc_cone cone[16];
	struct dc_cone_set cs;
	char err[DC_ERRLEN];
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 16,
	                                        &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, NARC);
	assert_int_equal(cs.n_major, 4);
	assert_int_equal(cs.n_narrow, 1);
	/* stored by centre in [-pi, pi): the arc across +-pi (centre 3.0) last */
	static const int order[NARC] = { 0, 1, 2, 3, 4 };
	double sum = 0;
	for (int k = 0; k < NARC; k++) {
		const struct arc *a = &ARCS[order[k]];
		const struct dc_cone *c = &cone[k];
		if (circ(c->centre, a->centre) >= D / 2 || c->half_angle < a->half ||
		    c->half_angle >= a->half + D)
			fail_msg("arc %d: centre %.4f half %.4f, want %.4f, %.4f (D = %.4f)", k,
			         c->centre, c->half_angle, a->centre, a->half, D);
		assert_int_equal(c->major, a->major);
		assert_true(c->centre >= -M_PI && c->centre < M_PI);
		assert_true(isnan(c->lift));
		if (c->major)
			sum += c->half_angle;
	}
	assert_true(fabs(cs.theta_mean - sum / 4) < 1e-15);
	/* the arc across +-pi: its bounds straddle pi */
	assert_true(cone[4].lo < M_PI && cone[4].hi > M_PI);
	/* cap too small: an error, not a silent truncation */
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 3,
	                                        &cs, err), DC_EINVAL);
	assert_int_equal(cs.n_arcs, NARC);
}

static void test_contacts_edge_cases(void **state)
{
	struct fixture *f = *state;
	struct dc_cone_opts o;
	dc_cone_opts_default(&o, Q0, R_T, H);
	struct dc_cone cone[4];
	struct dc_cone_set cs;
	char err[DC_ERRLEN];
	/* full contact: no gap, no cone */
	mark(f, NULL, 0);
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 4,
	                                        &cs, err), DC_OK);
	assert_true(cs.n_touch > 0);
	assert_int_equal(cs.n_arcs, 0);
	assert_int_equal(cs.n_major, 0);
	assert_true(isnan(cs.theta_mean));
	/* no contact (before touching, or lifted off): no cone */
	memset(f->contact, 0, (size_t)f->s.n);
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 4,
	                                        &cs, err), DC_OK);
	assert_int_equal(cs.n_touch, 0);
	assert_int_equal(cs.n_arcs, 0);
	/* one touching particle: one arc of half-angle pi opposite it */
	int i1 = -1;
	for (int i = 0; i < f->s.n && i1 < 0; i++)
		if (fabs(hypot(f->x[3 * i], f->x[3 * i + 1]) - R_T) < Q0 && f->x[3 * i + 1] > 1)
			i1 = i;
	f->contact[i1] = 1;
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 4,
	                                        &cs, err), DC_OK);
	assert_int_equal(cs.n_major, 1);
	assert_true(fabs(cone[0].half_angle - M_PI) < 1e-12);
	double phi1 = atan2(f->x[3 * i1 + 1], f->x[3 * i1]);
	assert_true(fabs(circ(cone[0].centre, phi1) - M_PI) < 1e-12);
	/* a gap of two missing neighbours is below contact_gap_min: no cone */
	const struct arc small = { 1.0, 0.9 * Q0 / R_T, 1 };
	mark(f, &small, 1);
	assert_int_equal(dc_cones_from_contacts(f->s.n, f->x, f->contact, &o, f->work, cone, 4,
	                                        &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, 0);
}

/* Contact mask: tol = 0 is exactly dc_ring_single's nonzero energy. */
static void test_contact_mask(void **state)
{
	struct fixture *f = *state;
	struct dc_ring ring = { R_T, REACH, REACH, 100, DC_CONTACT_HERTZ, 0.0 };
	struct tu_rng rng;
	tu_rng_seed(&rng, 5);
	double *x = malloc(3 * (size_t)f->s.n * sizeof *x);
	for (int i = 0; i < f->s.n; i++) {
		x[3 * i] = f->x[3 * i];
		x[3 * i + 1] = f->x[3 * i + 1];
		x[3 * i + 2] = tu_rng_range(&rng, -0.1, 0.1);
	}
	unsigned char *c = malloc((size_t)f->s.n);
	int n = dc_ring_contact_mask(&ring, f->s.n, x, 0, c), m = 0;
	assert_true(n > 0);
	for (int i = 0; i < f->s.n; i++) {
		double fp[3] = { 0, 0, 0 };
		int e = dc_ring_single(&ring, x + 3 * i, fp) > 0;
		assert_int_equal(c[i], e);
		m += e;
	}
	assert_int_equal(n, m);
	assert_true(dc_ring_contact_mask(&ring, f->s.n, x, H, c) > n);
	free(c);
	free(x);
}

static void test_gap_synthetic(void **state)
{
	(void)state;
	enum { NB = 262 };
	double g[NB];
	const double dphi = 2 * M_PI / NB;
	struct dc_cone_opts o;
	dc_cone_opts_default(&o, Q0, R_T, H);
	struct dc_cone cone[16];
	struct dc_cone_set cs;
	char err[DC_ERRLEN];
	/* wrinkle-like modulation of the contact, up to 0.8 h: no cone */
	for (int b = 0; b < NB; b++) {
		double phi = -M_PI + (b + 0.5) * dphi;
		g[b] = 0.8 * H * 0.5 * (1 + cos(6 * phi)) - 0.005;
	}
	assert_int_equal(dc_cones_from_gap(NB, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, 0);
	assert_true(cs.n_touch > 0 && cs.n_touch < NB);
	/* the known arcs as parabolic bumps 1 mm deep (and a narrow one 0.1 mm) */
	for (int b = 0; b < NB; b++) {
		double phi = -M_PI + (b + 0.5) * dphi;
		g[b] = -0.003;
		for (int a = 0; a < NARC; a++) {
			double u = circ(phi, ARCS[a].centre) / ARCS[a].half;
			if (u < 1)
				g[b] = (ARCS[a].major ? 1.0 : 0.1) * (1 - u * u);
		}
	}
	assert_int_equal(dc_cones_from_gap(NB, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, NARC);
	assert_int_equal(cs.n_major, 4);
	assert_int_equal(cs.n_narrow, 1);
	for (int k = 0; k < NARC; k++) {
		/* bounded by the centres of the touching bins: ends within a bin,
		 * and within the bin holding the lift-off point where g = touch */
		double tol = dphi;
		if (circ(cone[k].centre, ARCS[k].centre) > tol ||
		    fabs(cone[k].half_angle - ARCS[k].half) > tol)
			fail_msg("arc %d: centre %.4f half %.4f, want %.4f %.4f +- %.4f", k,
			         cone[k].centre, cone[k].half_angle, ARCS[k].centre, ARCS[k].half, tol);
		assert_int_equal(cone[k].major, ARCS[k].major);
		assert_true(cone[k].lift > o.lift_min);
	}
	/* no bin touching: the sheet is off the ring, no cone */
	for (int b = 0; b < NB; b++)
		g[b] = INFINITY;
	assert_int_equal(dc_cones_from_gap(NB, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_touch, 0);
	assert_int_equal(cs.n_arcs, 0);
	/* all touching: no cone */
	for (int b = 0; b < NB; b++)
		g[b] = 0;
	assert_int_equal(dc_cones_from_gap(NB, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, 0);
	/* a single touching bin: one arc of half-angle pi */
	for (int b = 0; b < NB; b++)
		g[b] = b == 17 ? 0 : 2;
	assert_int_equal(dc_cones_from_gap(NB, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_major, 1);
	assert_true(fabs(cone[0].half_angle - M_PI) < 1e-12);
	assert_true(fabs(circ(cone[0].centre, -M_PI + 17.5 * dphi) - M_PI) < 1e-12);
}

/* The sampled surface of a sheet lying flat at z = 0 touches the ring
 * (g = 0 at the ring's radius) except in sectors pushed down by 1 mm. */
/* The flat sheet at its offset, the sectors ARCS (angles about the ring's
 * axis) pushed down by 1 mm, then all of it turned by beta about the axis. */
static void mark_sectors(struct fixture *f, double beta)
{
	const double cb = cos(beta), sb = sin(beta);
	for (int i = 0; i < f->s.n; i++) {
		double x0 = f->s.x0[3 * i] + OFFSET, y0 = f->s.x0[3 * i + 1];
		double phi = atan2(y0, x0);
		f->x[3 * i] = cb * x0 - sb * y0;
		f->x[3 * i + 1] = sb * x0 + cb * y0;
		f->x[3 * i + 2] = 0;
		for (int a = 0; a < NARC; a++)
			if (in_arc(phi, &ARCS[a]))
				f->x[3 * i + 2] = -1.0;
	}
}

static void test_gap_profile_sheet(void **state)
{
	struct fixture *f = *state;
	struct dc_ring ring = { R_T, REACH, REACH, 1, DC_CONTACT_HERTZ, 0.0 };
	mark_sectors(f, 0.0);
	int nb = (int)ceil(4 * M_PI * R_T / Q0);
	double *g = malloc((size_t)nb * sizeof *g);
	char err[DC_ERRLEN];
	assert_int_equal(dc_ring_gap_profile(&f->m, &ring, f->x, NULL, nb, g, err), DC_OK);
	struct dc_cone_opts o;
	dc_cone_opts_default(&o, Q0, R_T, H);
	struct dc_cone cone[16];
	struct dc_cone_set cs;
	assert_int_equal(dc_cones_from_gap(nb, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, NARC);
	assert_int_equal(cs.n_major, 4);
	/* A touching sample may lie on a triangle with one vertex outside the
	 * arc: at most one edge, q0, into it (angle q0 / (R_t - q0) at the
	 * ring), plus half a bin for the bin centre. */
	double tol = Q0 / (R_T - Q0) + M_PI / nb;
	for (int k = 0; k < NARC; k++) {
		if (circ(cone[k].centre, ARCS[k].centre) > tol ||
		    fabs(cone[k].half_angle - ARCS[k].half) > tol)
			fail_msg("arc %d: centre %.4f half %.4f, want %.4f %.4f +- %.4f", k,
			         cone[k].centre, cone[k].half_angle, ARCS[k].centre, ARCS[k].half, tol);
		assert_int_equal(cone[k].major, ARCS[k].major);
	}
	/* flat everywhere: the gap is 0 to within the chord sag and sampling of
	 * the ring by a plane (|g| below touch), so no cone */
	for (int i = 0; i < f->s.n; i++)
		f->x[3 * i + 2] = 0;
	assert_int_equal(dc_ring_gap_profile(&f->m, &ring, f->x, NULL, nb, g, err), DC_OK);
	for (int b = 0; b < nb; b++)
		assert_true(fabs(g[b]) < o.touch);
	assert_int_equal(dc_cones_from_gap(nb, g, &o, cone, 16, &cs, err), DC_OK);
	assert_int_equal(cs.n_arcs, 0);
	assert_int_equal(cs.n_touch, nb);
	free(g);
}

/* The flat sheet's angles (x_ref): the sectors of test_gap_profile_sheet,
 * marked on the material, then the whole sheet turned rigidly by beta about
 * the ring's axis.  About the ring's axis the arcs turn by beta; in the flat
 * sheet's angles they stay where they were marked, to the same tolerance
 * as there plus the offset's parallax (the sheet's centre is OFFSET from the
 * axis: at most OFFSET / (R_t - q0) of angle at the ring). */
static void test_gap_profile_material(void **state)
{
	struct fixture *f = *state;
	struct dc_ring ring = { R_T, REACH, REACH, 1, DC_CONTACT_HERTZ, 0.0 };
	const double beta = 0.3;
	mark_sectors(f, beta);
	int nb = (int)ceil(4 * M_PI * R_T / Q0);
	double *g = malloc((size_t)nb * sizeof *g);
	char err[DC_ERRLEN];
	struct dc_cone_opts o;
	dc_cone_opts_default(&o, Q0, R_T, H);
	struct dc_cone cone[16];
	struct dc_cone_set cs;
	const double tol = Q0 / (R_T - Q0) + M_PI / nb, parallax = OFFSET / (R_T - Q0);
	for (int material = 0; material <= 1; material++) {
		assert_int_equal(dc_ring_gap_profile(&f->m, &ring, f->x, material ? f->s.x0 : NULL,
		                                     nb, g, err), DC_OK);
		assert_int_equal(dc_cones_from_gap(nb, g, &o, cone, 16, &cs, err), DC_OK);
		assert_int_equal(cs.n_arcs, NARC);
		/* cones are ordered by centre: find each marked arc's */
		for (int k = 0; k < NARC; k++) {
			double want = ARCS[k].centre + (material ? 0.0 : beta), best = 10;
			int m = -1;
			for (int c = 0; c < cs.n_arcs; c++)
				if (circ(cone[c].centre, want) < best) {
					best = circ(cone[c].centre, want);
					m = c;
				}
			double t = tol + (material ? parallax : 0.0);
			if (best > t || fabs(cone[m].half_angle - ARCS[k].half) > t)
				fail_msg("%s angles, arc %d: centre %.4f half %.4f, want %.4f %.4f +- %.4f",
				         material ? "sheet" : "ring", k, cone[m].centre, cone[m].half_angle,
				         want, ARCS[k].half, t);
		}
	}
	free(g);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_contacts_known_arcs),
		cmocka_unit_test(test_contacts_edge_cases),
		cmocka_unit_test(test_contact_mask),
		cmocka_unit_test(test_gap_synthetic),
		cmocka_unit_test(test_gap_profile_sheet),
		cmocka_unit_test(test_gap_profile_material),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
