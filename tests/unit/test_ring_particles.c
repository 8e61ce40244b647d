/* The ring as particles (ring_model = particles, src/terms/ring_particles.c):
 *   (a) forces against central differences of the energy and the Hessian
 *       against central differences of the forces, on a small sheet laid
 *       across the ring with noise so that its particles touch one, two or
 *       several ring particles, with bounds derived from the step and the
 *       law's derivatives (below);
 *   (b) a particle straight above one ring particle, touching it alone:
 *       energy (k/2) delta^2, force k delta along the normal, Hessian k
 *       along the normal and -k delta/r across, the torus's values there;
 *   (c) the force curve pressed along the normal, over a ring particle and
 *       midway between two, against the torus's (docs/model.md, "The ring
 *       as particles"): equal over one while delta < a^2/(2 reach), none
 *       midway until delta = a^2/(8 reach) and then at most twice the
 *       torus's; the largest difference is printed.
 *
 * Bounds of (a).  Per pair E = (k/2)(reach - r)^2, and along a unit
 * direction of x_i the distance r obeys |r'| <= 1, |r^(m)| <= m!/r^(m-1)
 * (its majorant series), so per pair
 *   |E'''|  <= 6k/r + 6k delta/r^2,
 *   |E''''| <= 36k/r^2 + 24k delta/r^3,
 * summed over the particle's pairs (at the stencil's worst point: r and
 * delta moved by the step).  A central difference of a value computed to
 * an absolute error rho differs from the derivative by at most rho/h +
 * (h^2/6) M3; rho is 16 eps (E + G l) for the energy (l the coordinates'
 * size, G the force) and 16 eps (G + H l) for a force (H <= k (1 + 2
 * delta/r) per pair), as tests/support/fdbound.h states for the torus.
 * Particles within 2h of a pair's cutoff are skipped (Hooke's stiffness
 * jumps there). */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/params.h"
#include "terms/term.h"
#include "fdbound.h"
#include "testutil.h"

static const double STEP = 1e-6;

struct bound_ctx {
	const struct dc_term *t;
	int n;
};

static double energy_fn(void *ctx, const double *x, double *f)
{
	const struct bound_ctx *c = ctx;
	struct dc_term_contact tc;
	memset(f, 0, 3 * (size_t)c->n * sizeof *f);
	return c->t->ops->range(c->t->data, 0, c->n, x, f, &tc);
}

/* The ring (R_t, z_t, reach, k: Hooke) and its particles of spacing a
 * bound as the model binds them. */
static void bind_ring(struct dc_term *t, struct dc_ring *r, struct dc_params *p, double R_t,
                      double reach, double k, double a)
{
	dc_params_defaults(p);
	p->ring_model = DC_RING_PARTICLES;
	p->ring_spacing = a;
	*r = (struct dc_ring){ .R_t = R_t, .z_t = reach, .reach = reach, .k = k,
		               .law = DC_CONTACT_HOOKE, .ramp = 0.0 };
	const struct dc_term_src src = { NULL, r, p, NULL, 0.0 };
	const void *d = dc_term_ring_particles.bind(&src);
	assert_non_null(d);
	*t = (struct dc_term){ &dc_term_ring_particles, d, DC_TERM_contact, { 0 } };
	t->data = dc_term_ring_particles.bind_store(&src, t->store);
}

/* Per-particle scales of (a): largest E''' and E'''' over its pairs on the
 * stencil, its stiffness, and whether a pair's cutoff is within 2h. */
static void pair_scales(const struct dc_ring *r, int m, const double *p, double h,
                        double *M3, double *M4, double *Hs, int *skip)
{
	*M3 = *M4 = *Hs = 0.0;
	*skip = 0;
	const double k = r->k;
	for (int j = 0; j < m; j++) {
		double c[3];
		dc_ring_particle_pos(r, m, j, c);
		const double rr = sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
		                       (p[2] - c[2]) * (p[2] - c[2]));
		if (fabs(rr - r->reach) < 2.0 * h)
			*skip = 1;
		if (rr >= r->reach + 2.0 * h)
			continue;
		const double rm = rr - 2.0 * h, dl = r->reach - rm;
		*M3 += 6.0 * k / rm + 6.0 * k * dl / (rm * rm);
		*M4 += 36.0 * k / (rm * rm) + 24.0 * k * dl / (rm * rm * rm);
		*Hs += k * (1.0 + 2.0 * dl / rm);
	}
}

static void test_fd(void **state)
{
	(void)state;
	struct dc_sheet s;
	/* R_p = 3 q0 across a ring of reach 0.8 q0, spacing 0.3 q0 */
	tu_sheet_build(&s, 3.0, 0.5, 0.0, 1.3, 0.1);
	const int n = s.n;
	struct dc_term t;
	struct dc_ring r;
	struct dc_params p;
	bind_ring(&t, &r, &p, 6.0, 0.8, 7.0, 0.3);
	const int m = dc_ring_particles_count(&r, p.ring_spacing);
	double *x = malloc(3 * (size_t)n * sizeof *x), *f = calloc(3 * (size_t)n, sizeof *f);
	double *fp = malloc(3 * (size_t)n * sizeof *fp), *fm = malloc(3 * (size_t)n * sizeof *fm);
	double *dF = malloc(3 * (size_t)n * sizeof *dF), *scr = malloc(3 * (size_t)n * sizeof *scr);
	assert_non_null(x);
	assert_non_null(f);
	assert_non_null(fp);
	assert_non_null(fm);
	assert_non_null(dF);
	assert_non_null(scr);
	struct tu_rng rng;
	tu_rng_seed(&rng, 5);
	/* the disk centred over the centre-line at angle 0.2, 0.45 reach below */
	for (int i = 0; i < n; i++) {
		x[3 * i] = s.x0[3 * i] + r.R_t * cos(0.2) + tu_rng_range(&rng, -0.05, 0.05);
		x[3 * i + 1] = s.x0[3 * i + 1] + r.R_t * sin(0.2) + tu_rng_range(&rng, -0.05, 0.05);
		x[3 * i + 2] = r.z_t - 0.45 * r.reach + 0.1 * s.x0[3 * i] * s.x0[3 * i] +
		               tu_rng_range(&rng, -0.05, 0.05);
	}
	struct bound_ctx ctx = { &t, n };
	const double E = energy_fn(&ctx, x, f);
	struct dc_term_contact tc;
	t.ops->energy(t.data, n, x, &tc);
	assert_true(E > 0.0 && tc.n_contact > 0);
	const double Gmax = tu_max_abs(f, 3 * n), l = r.R_t + r.reach;
	unsigned char fixed[4096] = { 0 };
	assert_true(n <= 4096);
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, &s, fixed, err), DC_OK);
	dc_hess_zero(&H);
	t.ops->hessian(t.data, n, x, &H, 1);
	double worst_f = 0.0, worst_h = 0.0;
	int checked = 0, multi = 0;
	for (int i = 0; i < n; i++) {
		double M3, M4, Hs;
		int skip;
		pair_scales(&r, m, x + 3 * i, STEP, &M3, &M4, &Hs, &skip);
		if (skip)
			continue;
		double g1[3] = { 0, 0, 0 };
		const double Ei = dc_ring_particles_single(&r, m, x + 3 * i, g1);
		(void)Ei;
		multi += Hs > 1.5 * r.k;
		for (int a = 0; a < 3; a++) {
			const int q = 3 * i + a;
			const double tol_f = FDB_C_ROUND * DBL_EPSILON * (E + Gmax * l) / STEP +
			                     STEP * STEP / 6.0 * M3 +
			                     FDB_C_ROUND * DBL_EPSILON * (Gmax + Hs * l);
			const double fd = -tu_fd_energy(energy_fn, &ctx, x, q, STEP, scr);
			assert_true(fabs(fd - f[q]) <= tol_f);
			assert_true(fabs(g1[a] - f[q]) <= FDB_C_ROUND * DBL_EPSILON * (Gmax + Hs * l));
			if (fabs(fd - f[q]) / tol_f > worst_f)
				worst_f = fabs(fd - f[q]) / tol_f;
			tu_fd_force(energy_fn, &ctx, x, q, STEP, 3 * n, fp, fm, dF);
			const double tol_h = FDB_C_ROUND * DBL_EPSILON * (Gmax + Hs * l) / STEP +
			                     STEP * STEP / 6.0 * M4 + FDB_C_ROUND * DBL_EPSILON * Hs;
			for (int rw = 0; rw < 3 * n; rw++) {
				const double h_rc = rw / 3 == i ? dc_hess_get(&H, 3 * H.dof[i] + rw % 3,
				                                                3 * H.dof[i] + a)
				                                : 0.0;
				const double e = fabs(-dF[rw] - h_rc);
				if (rw / 3 != i) {
					assert_true(dF[rw] == 0.0);   /* the ring's particles are fixed */
					continue;
				}
				assert_true(e <= tol_h);
				if (e / tol_h > worst_h)
					worst_h = e / tol_h;
			}
		}
		checked += Hs > 0.0;
	}
	print_message("ring particles: %d ring particles, %d sheet particles in contact (%d on "
	              "two or more), E %.6g mJ; largest error / bound: forces %.3g, Hessian %.3g\n",
	              m, checked, multi, E, worst_f, worst_h);
	assert_true(checked > 5 && multi > 0);
	dc_hess_free(&H);
	free(x);
	free(f);
	free(fp);
	free(fm);
	free(dF);
	free(scr);
	dc_sheet_free(&s);
}

/* Energy and force (g = -dE/dp) of one particle at p, through the term. */
static double one(const struct dc_term *t, const double p[3], double g[3])
{
	struct dc_term_contact tc;
	g[0] = g[1] = g[2] = 0.0;
	return t->ops->range(t->data, 0, 1, p, g, &tc);
}

static void test_above_one(void **state)
{
	(void)state;
	struct dc_term t;
	struct dc_ring r;
	struct dc_params p;
	const double a = 0.2, reach = 1.0, k = 50.0;
	bind_ring(&t, &r, &p, 5.0, reach, k, a);
	const int m = dc_ring_particles_count(&r, a);
	const double sp = 2.0 * r.R_t * sin(M_PI / m);   /* chord between neighbours */
	double c[3];
	dc_ring_particle_pos(&r, m, 7, c);
	/* straight below particle 7 (in the plane through the axis), inside
	 * the torus, penetration below sp^2/(2 reach): it touches 7 alone */
	const double delta = 0.4 * sp * sp / (2.0 * reach);
	const double pt[3] = { c[0], c[1], c[2] - (reach - delta) };
	double g[3];
	const double E = one(&t, pt, g);
	const double Et = dc_ring_particles_single(&r, m, pt, (double[3]){ 0, 0, 0 });
	double ft[3] = { 0, 0, 0 };
	const double Eto = dc_ring_single(&r, pt, ft);
	assert_true(fabs(E - 0.5 * k * delta * delta) <= 1e-12 * E);
	assert_true(fabs(Et - E) <= 1e-15 * E);
	assert_true(fabs(Eto - E) <= 1e-9 * E);
	assert_true(fabs(g[2] + k * delta) <= 1e-12 * k * delta);
	assert_true(fabs(g[0]) <= 1e-12 * k * delta && fabs(g[1]) <= 1e-12 * k * delta);
	assert_true(fabs(ft[2] - g[2]) <= 1e-9 * k * delta);
	/* its Hessian block: k along the normal z, -k delta/r across */
	struct dc_sheet s;
	tu_sheet_build(&s, 1.0, 1.0, 0.0, 1.0, 0.1);   /* a hexagon: 7 particles */
	assert_true(s.n <= 16);
	unsigned char fixed[16] = { 0 };
	double xs[48];
	for (int i = 0; i < 3 * s.n; i++)
		xs[i] = -100.0;                          /* out of reach, but particle 0 */
	memcpy(xs, pt, sizeof pt);
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, &s, fixed, err), DC_OK);
	dc_hess_zero(&H);
	t.ops->hessian(t.data, s.n, xs, &H, 1);
	const double rr = reach - delta;
	/* across: along the ring's tangent and the radius */
	const double Hzz = dc_hess_get(&H, 2, 2), Hxx = dc_hess_get(&H, 0, 0);
	const double Hyy = dc_hess_get(&H, 1, 1);
	print_message("over one ring particle (delta %.3g mm): E %.9g mJ (torus %.9g), "
	              "F %.9g N (torus %.9g), H_zz %.9g (k %.9g), H_xx %.6g H_yy %.6g "
	              "(-k delta/r %.6g)\n", delta, E, Eto, -g[2], -ft[2], Hzz, k, Hxx, Hyy,
	              -k * delta / rr);
	assert_true(fabs(Hzz - k) <= 1e-12 * k);
	assert_true(fabs(Hxx + k * delta / rr) <= 1e-12 * k);
	assert_true(fabs(Hyy + k * delta / rr) <= 1e-12 * k);
	dc_hess_free(&H);
	dc_sheet_free(&s);
}

/* The force along the normal over particle j0 (mid = 0) or midway between
 * j0 and j0 + 1 (mid = 1), at torus penetration delta. */
static double normal_force(const struct dc_term *t, const struct dc_ring *r, int m, int j0,
                           int mid, double delta, double *f_torus)
{
	const double th = 2.0 * M_PI * (j0 + 0.5 * mid) / m;
	const double pt[3] = { r->R_t * cos(th), r->R_t * sin(th), r->z_t - (r->reach - delta) };
	double g[3], ft[3] = { 0, 0, 0 };
	one(t, pt, g);
	dc_ring_single(r, pt, ft);
	*f_torus = -ft[2];
	return -g[2];
}

static void test_force_curve(void **state)
{
	(void)state;
	struct dc_term t;
	struct dc_ring r;
	struct dc_params p;
	/* the default experiment's ring: reach 0.625 mm, k 3000 N/mm, spacing
	 * reach/20 (ring_spacing's auto) */
	const double reach = 0.625, k = 3000.0;
	bind_ring(&t, &r, &p, 15.625, reach, k, reach / 20.0);
	const int m = dc_ring_particles_count(&r, p.ring_spacing);
	const double sp = 2.0 * r.R_t * sin(M_PI / m);
	const double one_only = sp * sp / (2.0 * reach), dip = sp * sp / (8.0 * reach);
	print_message("force curve, spacing %.4g mm: touches one alone below %.3g mm, midway "
	              "from %.3g mm\n  delta [mm]   torus F [N]   over one   midway\n", sp, one_only,
	              dip);
	double worst_one = 0.0, worst_mid = 0.0;
	for (int e = -8; e <= -2; e++)
		for (int q = 1; q <= 5; q += 2) {
			const double delta = q * pow(10.0, e);
			if (delta > 0.1 * reach)
				continue;
			double ft, ft2;
			const double f1 = normal_force(&t, &r, m, 3, 0, delta, &ft);
			const double f2 = normal_force(&t, &r, m, 3, 1, delta, &ft2);
			print_message("  %-11.3g  %-12.6g  %-9.6g  %-9.6g\n", delta, ft, f1, f2);
			if (delta < one_only)
				assert_true(fabs(f1 - ft) <= 1e-9 * fabs(ft));
			if (delta < 0.99 * dip)
				assert_true(f2 == 0.0);
			/* midway, the next pair is 1.5 chords along: two pairs alone
			 * while 2 reach delta < (1.5 sp)^2, each pushing less than
			 * k delta */
			if (delta < 2.25 * one_only)
				assert_true(f2 >= 0.0 && f2 <= 2.0 * ft2 * (1.0 + 1e-12));
			if (fabs(f1 - ft) / ft > worst_one)
				worst_one = fabs(f1 - ft) / ft;
			if (fabs(f2 - ft2) / ft2 > worst_mid)
				worst_mid = fabs(f2 - ft2) / ft2;
		}
	print_message("  largest |F - F_torus| / F_torus: over one %.3g, midway %.3g\n", worst_one,
	              worst_mid);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fd),
		cmocka_unit_test(test_above_one),
		cmocka_unit_test(test_force_curve),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
