/* The continuum constants of Eq. 1, measured through the code (the energy
 * terms and the Newton minimizer) and compared with the analytic values
 * (docs: PHYSICS-NOTES.md):
 *   2D Young's modulus Y = E h, Poisson ratio nu = 1/3,
 *   bending rigidity  B = 3 E h^3 / 32.
 *
 * 1. Uniaxial stretch.  A long rectangular strip of lattice, cut from a
 *    disk that dc_sheet_build made, is clamped in an end strip of 2.5 q0 at
 *    each end (the fixed particles are put at x -> (1 + eps) x along the
 *    stretch, nothing across), its long edges free, and Newton relaxes the
 *    rest.  Y = sigma / eps_mid with sigma the total reaction force on one
 *    end per unit width and eps_mid the strain fitted in the middle third;
 *    nu = -eps_across / eps_along there.
 *    Width.  Each particle stands for an area (sqrt 3/2) q0^2, so a strip
 *    of N rows (spacing sqrt 3/2 q0) is N (sqrt 3/2) q0 wide, one of M
 *    particles per row is M q0 wide: the width of the particles' cells,
 *    not the distance between the outermost particles.
 *    Along x the long edges are lattice rows.  In uniaxial stress along x
 *    the bonds at 60 and 120 degrees have strain eps/4 - (eps/3)(3/4) = 0,
 *    so the affine state is an exact equilibrium up to the free edge: no
 *    boundary layer, and the force per row is exactly 2 k eps q0, i.e.
 *    Y = 2 k / (sqrt 3/2) = E h.  What remains: the geometric nonlinearity
 *    of the bond length, O(eps) = 1e-4 relative, and the clamp's end
 *    disturbance, which decays along a free-edged strip as exp(-4.21 x/W)
 *    (first Papkovich-Fadle eigenvalue 2.106 over the half-width): the
 *    fit region starts 1.86 W from the clamps, exp(-7.8) = 4e-4 of a
 *    disturbance of relative size nu.  Bound: 1e-3, tighter than the 1 %
 *    asked for.
 *    Along y the long edges are zig-zag lines (normal along a bond).  There
 *    the affine state leaves a net force +-k eps (2/3) q0 on the outermost
 *    particles of alternate rows; they relax in a boundary layer of a few
 *    q0, which carries less stress: the total force is Y eps (W - s) with
 *    a surface deficit s = O(q0) per strip.  Two widths W and 2W give
 *    Y = 2 Y(2W) - Y(W), free of the O(q0/W) term (what remains is of
 *    order (q0/W)^2 from the corners where edge meets clamp, and the
 *    O(eps) and Saint-Venant terms above); that is held to the 1 %.  The
 *    strain is fitted at least 3 q0 away from the long edges, so nu sees
 *    no boundary layer: 1 % there too.
 *
 * 2. Bending onto a cylinder of radius R.  The flat disk is wrapped onto
 *    the cylinder with its axis at an angle alpha to the lattice's x
 *    direction, keeping arc length along the bending direction n:
 *       s = x.n,  x -> x - s n + R sin(s/R) n + R (1 - cos(s/R)) e_z.
 *    dc_bend_per_particle gives each particle's triplets; particles deeper
 *    than 3 q0 inside the edge have all three, and their mean energy per
 *    reference area (sqrt 3/2) q0^2 is compared with B / (2 R^2).
 *    Discretisation.  On the cylinder a triplet at angle beta to n with
 *    arc step d = q0 cos(beta) and axial step q0 sin(beta) has exactly
 *       1 + cos(theta) = 2 R^2 (1 - cos(d/R))^2 / (q0^2 sin^2 beta
 *                                                + 2 R^2 (1 - cos(d/R)))
 *                      = (q0^2 cos^4 beta / 2R^2)
 *                        [1 - d^2/(6 R^2) + d^4/(12 R^2 q0^2) + ...].
 *    The three lattice directions sum cos^4 to 9/8 for any beta (that is
 *    the isotropy: kb 9 q0^2/(16 R^2) per particle = B/(2R^2) per area);
 *    the bracket sums cos^6 = (30 + 3 cos 6beta)/32 and cos^8 =
 *    (105 + 24 cos 6beta)/128, whose cos 6beta parts cancel: the energy
 *    per area is B/(2 R^2) [1 - (5/64)(q0/R)^2 + O((q0/R)^4)] for every
 *    orientation.  The test holds each measurement within 1 % of B (as
 *    asked) and within (q0/R)^4 + 1e-9 (round-off of 1 + cos theta, whose
 *    value is (q0/R)^2/2 against terms of 1) of the discrete prediction
 *    1 - (5/64)(q0/R)^2, at R = 50, 100, 200 q0 and alpha = 0, 15, 30
 *    degrees (30 degrees: the axis is perpendicular to a bond).
 *
 * Parameters: E = 1000 MPa, h = 0.1 mm, q0 = 1 mm (Y = 100 N/mm,
 * B = 0.09375 mJ).  Each run is a few thousand particles: well under a
 * second in a Release build, so the file runs in the sanitizer pass too. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "solve/minimize.h"
#include "testutil.h"

static const double E_MOD = 1000.0; /* [MPa] */
static const double THICK = 0.1;    /* [mm] */
static const double Q0 = 1.0;       /* [mm] */
static const double STRAIN = 1e-4;  /* imposed end strain */

/* ---- a rectangular patch cut out of a disk ------------------------------ */

/* t = the particles of s with keep[i], their bonds and triplets (those
 * whose particles are all kept), re-coloured.  Freed with dc_sheet_free. */
static void sub_sheet(const struct dc_sheet *s, const unsigned char *keep,
                      struct dc_sheet *t)
{
	memset(t, 0, sizeof *t);
	int *map = malloc((size_t)s->n * sizeof *map);
	assert_non_null(map);
	int n = 0;
	for (int i = 0; i < s->n; i++)
		map[i] = keep[i] ? n++ : -1;
	assert_true(n > 0);
	t->n = n;
	t->p = s->p;
	t->x0 = malloc(3 * (size_t)n * sizeof *t->x0);
	t->r0 = malloc((size_t)n * sizeof *t->r0);
	t->phi0 = malloc((size_t)n * sizeof *t->phi0);
	t->ia = malloc((size_t)n * sizeof *t->ia);
	t->ib = malloc((size_t)n * sizeof *t->ib);
	t->clamped = calloc((size_t)n, 1);
	t->bonds.ij = malloc(2 * (size_t)s->bonds.n * sizeof *t->bonds.ij);
	t->trip.ijk = malloc(3 * (size_t)s->trip.n * sizeof *t->trip.ijk);
	assert_true(t->x0 && t->r0 && t->phi0 && t->ia && t->ib && t->clamped &&
	            t->bonds.ij && t->trip.ijk);
	t->centre = -1;
	for (int i = 0; i < s->n; i++) {
		const int k = map[i];
		if (k < 0)
			continue;
		memcpy(t->x0 + 3 * k, s->x0 + 3 * i, 3 * sizeof *t->x0);
		t->r0[k] = s->r0[i];
		t->phi0[k] = s->phi0[i];
		t->ia[k] = s->ia[i];
		t->ib[k] = s->ib[i];
		if (i == s->centre)
			t->centre = k;
	}
	int nb = 0;
	for (int b = 0; b < s->bonds.n; b++) {
		const int i = map[s->bonds.ij[2 * b]], j = map[s->bonds.ij[2 * b + 1]];
		if (i < 0 || j < 0)
			continue;
		t->bonds.ij[2 * nb] = i;
		t->bonds.ij[2 * nb + 1] = j;
		nb++;
	}
	int nt = 0;
	for (int q = 0; q < s->trip.n; q++) {
		const int i = map[s->trip.ijk[3 * q]], j = map[s->trip.ijk[3 * q + 1]],
		          k = map[s->trip.ijk[3 * q + 2]];
		if (i < 0 || j < 0 || k < 0)
			continue;
		t->trip.ijk[3 * nt] = i;
		t->trip.ijk[3 * nt + 1] = j;
		t->trip.ijk[3 * nt + 2] = k;
		nt++;
	}
	t->bonds.n = nb;
	t->bonds.k = s->bonds.k;
	t->bonds.q0 = s->bonds.q0;
	t->trip.n = nt;
	t->trip.k = s->trip.k;
	assert_int_equal(dc_color_terms(t->bonds.ij, nb, 2, n, &t->bonds.ncolor,
	                                &t->bonds.color_start), DC_OK);
	assert_int_equal(dc_color_terms(t->trip.ijk, nt, 3, n, &t->trip.ncolor,
	                                &t->trip.color_start), DC_OK);
	free(map);
}

/* Least squares u = c0 + c1 x + c2 y over the accumulated normal equations
 * S c = b (3x3, symmetric positive definite), by Cramer's rule. */
static double det3(const double M[3][3])
{
	return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1])
	       - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
	       + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
}

static double cramer(const double S[3][3], const double b[3], int k)
{
	double M[3][3];
	memcpy(M, S, sizeof M);
	for (int r = 0; r < 3; r++)
		M[r][k] = b[r];
	return det3(M) / det3(S);
}

/* ---- uniaxial stretch ---------------------------------------------------- */

enum axis { ALONG_X = 0, ALONG_Y = 1 };

struct stretch_result {
	double W, L;        /* strip width and length [mm] */
	int n;              /* particles */
	double force;       /* total reaction on the + end [N] */
	double force_minus; /* on the - end [N] */
	double eps_along, eps_across; /* fitted in the middle */
	double Y;           /* force / W / eps_along [N/mm] */
	double nu;
	struct dc_min_result min;
};

/* Strip along `ax`: `cells` rows (ALONG_X, 2 cells + 1 rows) or particles
 * per row (ALONG_Y, 2 cells) across, 6 widths long. */
static struct stretch_result stretch(enum axis ax, int cells)
{
	struct stretch_result res;
	memset(&res, 0, sizeof res);
	const double h3 = sqrt(3.0) / 2.0;
	res.W = ax == ALONG_X ? (2 * cells + 1) * h3 * Q0 : 2 * cells * Q0;
	res.L = 6.0 * res.W;
	const double R = sqrt(0.25 * res.L * res.L + 0.25 * res.W * res.W) + 3.0 * Q0;
	struct dc_sheet disk, s;
	tu_sheet_build(&disk, R, Q0, 0.0, E_MOD, THICK);
	unsigned char *keep = calloc((size_t)disk.n, 1);
	assert_non_null(keep);
	for (int i = 0; i < disk.n; i++) {
		const double x = disk.x0[3 * i] / Q0, y = disk.x0[3 * i + 1] / Q0;
		/* across: ALONG_X keeps rows |ib| <= cells; ALONG_Y keeps the
		 * 2 cells sites of every row in [-cells - 1/4, cells - 1/4) (rows
		 * sit at integer or half-integer x, so each row has 2 cells) */
		const int in_w = ax == ALONG_X ? abs(disk.ib[i]) <= cells
		                               : (x + 0.25 >= -cells && x + 0.25 < cells);
		const double along = ax == ALONG_X ? x : y;
		keep[i] = in_w && fabs(along) * Q0 <= 0.5 * res.L;
	}
	sub_sheet(&disk, keep, &s);
	free(keep);
	dc_sheet_free(&disk);
	const int n = s.n;
	res.n = n;

	const int a = ax == ALONG_X ? 0 : 1, c = 1 - a; /* along, across */
	const double end = 0.5 * res.L - 2.5 * Q0;
	unsigned char *fixed = calloc((size_t)n, 1);
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_true(fixed && x && f);
	memcpy(x, s.x0, 3 * (size_t)n * sizeof *x);
	for (int i = 0; i < n; i++)
		if (fabs(s.x0[3 * i + a]) > end) {
			fixed[i] = 1;
			x[3 * i + a] *= 1.0 + STRAIN;
		}
	/* One thread: a few thousand particles gain nothing from more. */
	struct dc_model m = { .sheet = &s, .ring = NULL, .f_ext = NULL, .fixed = fixed,
	                      .nthreads = 1 };
	char err[DC_ERRLEN] = "";
	struct dc_newton *w = NULL;
	assert_int_equal(dc_newton_create(&w, &m, err), DC_OK);
	struct dc_newton_opts o;
	dc_newton_defaults(&o);
	/* a bond force is 2 k eps q0 = 8.7e-3 N; 1e-8 of it is far below what
	 * the measurement resolves and above the round-off (k L 1e-16 ~ 1e-12) */
	o.ftol = 1e-8 * 2.0 * s.bonds.k * STRAIN * Q0;
	int rc = dc_newton_minimize(w, &m, x, &o, &res.min, err);
	dc_newton_destroy(w);
	if (rc != DC_OK || res.min.outcome != DC_MIN_CONVERGED)
		fail_msg("Newton on the %s strip (%d particles): %s, outcome %s after %d "
		         "iterations, residual %.3g N (ftol %.3g N) %s",
		         ax == ALONG_X ? "x" : "y", n, dc_strerror(rc),
		         dc_min_outcome_name(res.min.outcome), res.min.iterations,
		         res.min.residual, o.ftol, err);

	struct dc_energy e;
	assert_int_equal(dc_model_eval(&m, x, f, &e), DC_OK);
	/* f on a fixed particle is the force the sheet exerts on it; what
	 * holds the end applies -f.  Forces among particles of one end cancel
	 * in the sum, so this is the force carried across the strip. */
	for (int i = 0; i < n; i++) {
		if (!fixed[i])
			continue;
		if (s.x0[3 * i + a] > 0)
			res.force -= f[3 * i + a];
		else
			res.force_minus += f[3 * i + a];
	}
	/* strains in the middle third, at least 3 q0 from the long edges */
	double S[3][3] = { { 0 } }, ba[3] = { 0 }, bc[3] = { 0 };
	for (int i = 0; i < n; i++) {
		const double *X = s.x0 + 3 * i;
		if (fabs(X[a]) > res.L / 6.0 || fabs(X[c]) > 0.5 * res.W - 3.0 * Q0)
			continue;
		const double v[3] = { 1.0, X[a], X[c] };
		const double ua = x[3 * i + a] - X[a], uc = x[3 * i + c] - X[c];
		for (int p = 0; p < 3; p++) {
			for (int q = 0; q < 3; q++)
				S[p][q] += v[p] * v[q];
			ba[p] += v[p] * ua;
			bc[p] += v[p] * uc;
		}
	}
	res.eps_along = cramer(S, ba, 1);
	res.eps_across = cramer(S, bc, 2);
	res.Y = res.force / res.W / res.eps_along;
	res.nu = -res.eps_across / res.eps_along;
	printf("# stretch along %s: %d particles, W = %.3f q0, L = %.1f q0, Newton %d it "
	       "(residual %.2g N); end forces %.9g / %.9g N; eps_mid = %.6e (imposed "
	       "%.1e); Y/(E h) = %.6f, nu = %.6f\n",
	       ax == ALONG_X ? "x" : "y", n, res.W / Q0, res.L / Q0, res.min.iterations,
	       res.min.residual, res.force, res.force_minus, res.eps_along, STRAIN,
	       res.Y / (E_MOD * THICK), res.nu);
	free(fixed);
	free(x);
	free(f);
	dc_sheet_free(&s);
	return res;
}

static void test_stretch_along_x(void **state)
{
	(void)state;
	const struct stretch_result r = stretch(ALONG_X, 10); /* 21 rows */
	const double Y = E_MOD * THICK, dY = r.Y / Y - 1.0, dnu = 3.0 * r.nu - 1.0;
	/* 1e-3: O(eps) nonlinearity + exp(-7.8) end disturbance (see the top) */
	if (!(fabs(dY) <= 1e-3))
		fail_msg("uniaxial stretch along x: Y = %.6f N/mm, E h = %.6f N/mm, "
		         "relative error %.3e beyond 1e-3", r.Y, Y, dY);
	if (!(fabs(dnu) <= 1e-3))
		fail_msg("uniaxial stretch along x: nu = %.6f, 1/3 expected, relative "
		         "error %.3e beyond 1e-3", r.nu, dnu);
}

static void test_stretch_along_y(void **state)
{
	(void)state;
	const struct stretch_result r1 = stretch(ALONG_Y, 5);  /* 10 q0 wide */
	const struct stretch_result r2 = stretch(ALONG_Y, 10); /* 20 q0 wide */
	const double Y = E_MOD * THICK;
	/* Y(W) = Y (1 - s/W): eliminate the surface term */
	const double Y_inf = 2.0 * r2.Y - r1.Y;
	const double s = (r2.Y - r1.Y) / (Y_inf * (1.0 / r1.W - 1.0 / r2.W));
	printf("# stretch along y: Y(W = %g)/(E h) = %.6f, Y(W = %g)/(E h) = %.6f; "
	       "extrapolated %.6f; zig-zag surface deficit s = %.3f q0 (both edges)\n",
	       r1.W / Q0, r1.Y / Y, r2.W / Q0, r2.Y / Y, Y_inf / Y, s / Q0);
	const double dY = Y_inf / Y - 1.0, dnu = 3.0 * r2.nu - 1.0;
	if (!(fabs(dY) <= 1e-2))
		fail_msg("uniaxial stretch along y: Y = %.6f N/mm (extrapolated from "
		         "W = %g and %g q0: %.6f and %.6f N/mm), E h = %.6f N/mm, relative "
		         "error %.3e beyond 1e-2", Y_inf, r1.W / Q0, r2.W / Q0, r1.Y, r2.Y, Y,
		         dY);
	if (!(fabs(dnu) <= 1e-2))
		fail_msg("uniaxial stretch along y: nu = %.6f at W = %g q0, 1/3 expected, "
		         "relative error %.3e beyond 1e-2", r2.nu, r2.W / Q0, dnu);
}

/* ---- bending onto a cylinder ---------------------------------------------- */

static void test_cylinder(void **state)
{
	(void)state;
	const double R_patch = 20.0 * Q0, R_in = R_patch - 3.0 * Q0;
	struct dc_sheet s;
	tu_sheet_build(&s, R_patch, Q0, 0.0, E_MOD, THICK);
	const int n = s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *e = malloc((size_t)n * sizeof *e);
	assert_true(x && e);
	const double pi = acos(-1.0), A = sqrt(3.0) / 2.0 * Q0 * Q0;
	const double B = 3.0 * E_MOD * THICK * THICK * THICK / 32.0;
	const double radii[] = { 50.0, 100.0, 200.0 };
	const double angles[] = { 0.0, 15.0, 30.0 };
	for (size_t ir = 0; ir < sizeof radii / sizeof radii[0]; ir++)
		for (size_t ia = 0; ia < sizeof angles / sizeof angles[0]; ia++) {
			const double R = radii[ir] * Q0, al = angles[ia] * pi / 180.0;
			const double nx = -sin(al), ny = cos(al); /* bending direction */
			for (int i = 0; i < n; i++) {
				const double X = s.x0[3 * i], Yc = s.x0[3 * i + 1];
				const double sa = X * nx + Yc * ny;
				const double ds = R * sin(sa / R) - sa;
				x[3 * i] = X + ds * nx;
				x[3 * i + 1] = Yc + ds * ny;
				x[3 * i + 2] = R * (1.0 - cos(sa / R));
			}
			/* dc_bend_per_particle adds into e */
			memset(e, 0, (size_t)n * sizeof *e);
			dc_bend_per_particle(&s.trip, x, e);
			double sum = 0.0;
			int cnt = 0;
			for (int i = 0; i < n; i++)
				if (s.r0[i] <= R_in) {
					sum += e[i];
					cnt++;
				}
			const double B_meas = 2.0 * R * R * sum / (cnt * A);
			const double ratio = B_meas / B, qr = Q0 / R;
			const double pred = 1.0 - 5.0 / 64.0 * qr * qr;
			printf("# cylinder R = %g q0, axis at %g deg: %d interior particles, "
			       "B_meas/B = %.10f (1 - 5/64 (q0/R)^2 = %.10f, difference %.2e)\n",
			       radii[ir], angles[ia], cnt, ratio, pred, ratio - pred);
			if (!(fabs(ratio - 1.0) <= 1e-2))
				fail_msg("cylinder R = %g q0, axis at %g deg: B = %.8g mJ, 3 E h^3/32 "
				         "= %.8g mJ, relative error %.3e beyond 1e-2",
				         radii[ir], angles[ia], B_meas, B, ratio - 1.0);
			const double tol = qr * qr * qr * qr + 1e-9;
			if (!(fabs(ratio - pred) <= tol))
				fail_msg("cylinder R = %g q0, axis at %g deg: B_meas/B = %.12f, "
				         "discrete prediction 1 - (5/64)(q0/R)^2 = %.12f, off by "
				         "%.3e beyond (q0/R)^4 + 1e-9 = %.3e",
				         radii[ir], angles[ia], ratio, pred, ratio - pred, tol);
		}
	free(x);
	free(e);
	dc_sheet_free(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_stretch_along_x),
		cmocka_unit_test(test_stretch_along_y),
		cmocka_unit_test(test_cylinder),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
