/* A circular plate with a clamped edge under a central point load F
 * (model.f_ext on the centre particle, along +z), solved with Newton, against
 *   small load:  Kirchhoff, delta = F a^2 / (16 pi B),   B = 3 E h^3/32;
 *   large load:  the membrane limit, F = (pi/3) E h delta^3 / a^2;
 * and FIRE against Newton on a smaller plate.
 *
 * Geometry.  dc_sheet_build makes a disk of radius r_f + 2 q0; particles
 * with r0 <= r_f are free, the others (an annulus 2 q0 wide, two to three
 * rows) stay at their flat positions: position and slope held.  2 q0 is the
 * least width for which every triplet through a free particle exists (a free
 * i, a fixed neighbour j and k = 2j - i lie within r_f + 2 q0); narrower,
 * some edge triplets are missing and the clamp is a hinge there.  The test
 * checks it: each free-fixed bond must end a triplet centred on the fixed
 * particle.
 *
 * Which radius a.  On a lattice the clamp is a band, and a plate (fourth
 * order) and a membrane (second order) see different radii in it.  Start
 * from the free/fixed interface, averaged over the ragged edge:
 *   a_free = sqrt(N_free (sqrt 3/2) q0^2 / pi),
 * the radius of the disk that the free particles' cells fill.
 *   Plate.  A straight edge along a lattice row (row spacing d = sqrt 3/2 q0),
 *   fixed rows m <= 0, free m >= 1, w = w(m): only the 60 and 120 degree
 *   triplets bend, each by the second difference w[m-1] - 2w[m] + w[m+1]
 *   (1 + cos theta = (second difference)^2 / (2 q0^2) at small slope); the
 *   equilibrium equations (fourth differences) are exact on cubics, so the
 *   discrete solution is a smooth one through w[-1] = w[0] = 0: the clamp
 *   (w = w' = 0) is midway between the two fixed rows, to O(d^2/a^2), a
 *   distance d = 0.866 q0 beyond the interface (which is halfway between
 *   the last free and the first fixed row).  A zig-zag edge (normal along
 *   a bond, columns q0/2 apart) gives the same reduction with two
 *   boundary-layer modes besides the cubics; solved exactly (rational
 *   arithmetic, free spans of 60 and 120 columns, extrapolated in 1/span),
 *   its clamp is 0.765 q0 beyond the interface.
 *   The disk's edge runs through all orientations, and to first order the
 *   centre deflection depends on the angular mean of the local offset (the
 *   solution is axisymmetric, so the weight of a boundary shift is the same
 *   at every angle).  So a_K = a_free + c_K, c_K = 0.815 q0 (the mean of
 *   the two) with an uncertainty of dc_K = 0.051 q0: 2 dc_K / a in delta.
 *   Membrane.  Only the position is held.  For the row edge the second
 *   difference along m is exact on linear functions: w = 0 at the inner
 *   fixed row, d/2 = 0.433 q0 beyond the interface; for the zig-zag edge
 *   (the same exact solution with equal bond tensions) 0.356 q0.  So
 *   a_M = a_free + c_M, c_M = 0.394 q0, dc_M = 0.039 q0.  (The in-plane
 *   clamp does not enter at leading order: the membrane solution below has
 *   no in-plane displacement.)
 *   For comparison: the smallest radius of a fixed particle lies about
 *   0.8 q0 inside a_K (a +4 % error in delta at a = 40), the mean radius of
 *   the fixed particles bonded to free ones ("the inner fixed row") about
 *   0.35 q0 inside a_K and within 0.1 q0 of a_M.
 *
 * Small load (E = 1000 MPa, h = 0.1 mm = q0/10, the model's default ratio):
 * F = 16 pi B delta_K / a_K^2 with delta_K = 0.03 h.  Membrane stretching
 * stiffens the plate by about the ratio of the membrane force to the bending
 * force, (pi/3) E h delta^3 / (16 pi B delta) = (2/9)(delta/h)^2 = 2e-4.
 * Tolerance 2 dc_K / a_K + 5 (q0/a_K)^2 + 2e-4: the second term is an
 * allowance for the second order, whose coefficient is not derived here: the
 * edge's curvature shifts a band of width c by c^2/(2a), (c/a)^2 =
 * 0.7 (q0/a)^2 in delta, and the point load acts on a lattice, not a
 * continuum, within q0 of the centre, a term of the same order.  At
 * a = 41 q0 that is 0.6 %, tighter than the 5 % asked for at a >= 40 q0
 * (also asserted); the plates with a = 11 and 21 q0 are held to
 * their own bound.  The solver's share: the deflection is linear in the
 * forces and the centre is the most compliant point of a clamped plate,
 * so a residual out-of-plane force r_i changes delta by at most
 * (delta/F) sum |r_i|, asserted below a tenth of the tolerance.
 *
 * Large load, the membrane limit.  For nu = 1/3 the point-loaded clamped
 * membrane (Foeppl-von Karman without bending; Schwerin 1929 for general
 * nu) has a closed form: with sigma_rr = K r^(-2/3), in-plane equilibrium
 * gives sigma_tt = (r sigma_rr)' = sigma_rr / 3 = nu sigma_rr, so the hoop
 * strain (sigma_tt - nu sigma_rr)/Y vanishes: u = 0 everywhere, the clamp
 * u(a) = 0 included.  The radial strain (1 - nu^2) sigma_rr / Y must be
 * w'^2/2, with w' = -F / (2 pi r sigma_rr) from the vertical balance: so
 * K^3 = 9 Y F^2 / (64 pi^2), w = delta (1 - (r/a)^(2/3)),
 * delta = 3 F a^(2/3) / (4 pi K), i.e. F = (pi/3) Y delta^3 / a^2.  (The
 * indentation formula in use for graphene, F = Y q^-3 delta^3/a^2 with
 * q = 1.05 - 0.15 nu - 0.16 nu^2, a fit to the numerical solutions, gives
 * 1.055 at nu = 1/3 against pi/3 = 1.047.)
 *   Parameters: h = 0.005 mm = q0/200, delta = 100 h = q0/2.  The limit
 *   needs delta >> h while the slope ~delta/a and the strain ~(delta/a)^2
 *   stay small (the assumptions of Foeppl-von Karman); with the default
 *   q0 = 10 h, delta = 100 h would be 10 q0, a slope of 0.25 at a = 40 q0.
 *   h and q0 are independent parameters of Eq. 1, so h is chosen small.
 *   Bending: the linear bending force is 4.5 (h/delta)^2 = 0.05 % of the
 *   membrane force; the bending boundary layer at the clamp has the width
 *   l = sqrt(B / sigma_rr(a)) = 0.61 a h / delta (sigma_rr(a) =
 *   0.25 Y (delta/a)^2), an O(l/a) = 0.6 % effect; at the load bending
 *   would act within 0.5 a (h/delta)^(3/2) = a/2000 (where B/r^2 exceeds
 *   sigma_rr(r)), below the lattice scale.
 *   The lattice core: w(0) - w(r) = delta (r/a)^(2/3), so the lattice, which
 *   replaces the continuum within ~q0 of the load, changes the central
 *   deflection by O(delta (q0/a)^(2/3)): several per cent in F at a = 40,
 *   vanishing slowly.  Hence two measurements:
 *   (i) delta_fit, least squares of w = delta_fit (1 - (r/a_M)^(2/3)) over
 *       the free particles with a_M/4 <= r <= 3 a_M/4.  Linearised about
 *       the solution, a disturbance at the centre decays as (q0/r)^2
 *       (modes r^(+-5/3) against r^(1/3)), <= 1 % at r >= 10 q0; with the
 *       clamp (2 dc_M/a = 0.2 %) and bending (0.6 %) about 2 % is expected,
 *       held to the 5 % asked for, at a = 20 and 40 q0.
 *   (ii) the central deflection itself at a = 20 and 40 q0, each off by
 *       C (q0/a)^(2/3) to leading order: the limit
 *       L = ratio(a2) + (ratio(a2) - ratio(a1)) s2 / (s1 - s2),
 *       s = (q0/a)^(2/3), is held to the 5 %.
 *
 * FIRE against Newton (a = 11 q0, both loads): each minimizer stops at a
 * residual force r_i; the deflection moves by at most (delta/F) sum |r_i|
 * (exact for the linear plate, out-of-plane components; for the membrane
 * an estimate, three times the tangent compliance of the centre,
 * d delta/dF = delta/(3F), over all components), and the two deflections
 * must agree within the sum of both bounds.
 *
 * Threads: one.  With two OpenMP threads the CHOLMOD factorization (through
 * OpenMP-threaded BLAS) ran 12 times slower than with one on a loaded
 * 2-core machine (7.5 s against 0.63 s for 17 000 dofs).
 * Run time: Release, 2 cores shared with other jobs (load 6 to 11), 6 to
 * 17 s wall, 3 to 4 s of CPU, most of it the 41 q0 membrane (10 Newton
 * iterations).  Under the sanitizers (a Debug build) the full set took 20 s
 * (the reduced one 7 to 10 s), so there the file runs a
 * reduced set, chosen at compile time (REDUCED below; the ctest label is
 * per file, so `slow` would drop the plate from that pass altogether): the
 * a = 41 q0 Kirchhoff plate is skipped and the membrane pair is a = 10 and
 * 20 q0 instead of 20 and 40 q0, each held to the same bounds. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "fit/converge.h"
#include "solve/minimize.h"
#include "testutil.h"

#if defined(__SANITIZE_ADDRESS__)
#define REDUCED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REDUCED 1
#endif
#endif
#ifndef REDUCED
#define REDUCED 0
#endif

static const double E_MOD = 1000.0; /* [MPa] */
static const double Q0 = 1.0;       /* [mm] */
static const double H_PLATE = 0.1;  /* Kirchhoff thickness [mm] */
static const double H_MEMB = 0.005; /* membrane thickness [mm] */
static const double BAND = 2.0;     /* width of the fixed annulus [q0] */

/* clamp offsets beyond the interface and their uncertainties [q0] */
static const double C_K = 0.815, DC_K = 0.051; /* plate: w = w' = 0 */
static const double C_M = 0.394, DC_M = 0.039; /* membrane: w = 0 */

struct plate {
	struct dc_sheet s;
	unsigned char *fixed;
	double *f_ext;
	int n_free;
	double a_free;        /* [mm] */
	double r_inner;       /* mean radius of fixed particles bonded to free ones */
	double r_min_fixed;   /* smallest radius of a fixed particle */
	struct dc_model m;
};

static void plate_build(struct plate *p, double r_f, double h)
{
	memset(p, 0, sizeof *p);
	tu_sheet_build(&p->s, r_f + BAND * Q0, Q0, 0.0, E_MOD, h);
	const int n = p->s.n;
	p->fixed = calloc((size_t)n, 1);
	p->f_ext = calloc(3 * (size_t)n, sizeof *p->f_ext);
	assert_true(p->fixed && p->f_ext);
	p->r_min_fixed = INFINITY;
	for (int i = 0; i < n; i++) {
		p->fixed[i] = p->s.r0[i] > r_f + 1e-9 * Q0;
		if (!p->fixed[i])
			p->n_free++;
		else if (p->s.r0[i] < p->r_min_fixed)
			p->r_min_fixed = p->s.r0[i];
	}
	assert_false(p->fixed[p->s.centre]);
	p->a_free = sqrt(p->n_free * (sqrt(3.0) / 2.0) * Q0 * Q0 / acos(-1.0));
	/* the clamp must hold the slope everywhere: every free-fixed bond is
	 * the end of a triplet centred on its fixed particle */
	unsigned char *inner = calloc((size_t)n, 1);
	assert_non_null(inner);
	int n_ff = 0, n_tf = 0, n_inner = 0;
	for (int b = 0; b < p->s.bonds.n; b++) {
		const int i = p->s.bonds.ij[2 * b], j = p->s.bonds.ij[2 * b + 1];
		if (p->fixed[i] != p->fixed[j]) {
			n_ff++;
			inner[p->fixed[i] ? i : j] = 1;
		}
	}
	for (int t = 0; t < p->s.trip.n; t++) {
		const int *q = p->s.trip.ijk + 3 * t;
		if (p->fixed[q[1]])
			n_tf += !p->fixed[q[0]] + !p->fixed[q[2]];
	}
	for (int i = 0; i < n; i++)
		if (inner[i]) {
			n_inner++;
			p->r_inner += p->s.r0[i];
		}
	p->r_inner /= n_inner;
	free(inner);
	if (n_tf != n_ff)
		fail_msg("plate r_f = %g q0: %d free-fixed bonds but only %d of them end a "
		         "triplet centred on the fixed particle: the clamp does not hold the "
		         "slope everywhere", r_f, n_ff, n_tf);
	/* One thread: see the top of the file. */
	p->m = (struct dc_model){ .sheet = &p->s, .ring = NULL, .f_ext = p->f_ext,
	                          .fixed = p->fixed, .nthreads = 1 };
}

static void plate_free(struct plate *p)
{
	dc_sheet_free(&p->s);
	free(p->fixed);
	free(p->f_ext);
}

/* Sum of |f| over the free particles' components (all three, or z only). */
static double residual_l1(const struct plate *p, const double *x, int z_only)
{
	const int n = p->s.n;
	double *f = malloc(3 * (size_t)n * sizeof *f);
	assert_non_null(f);
	struct dc_energy e;
	assert_int_equal(dc_model_eval(&p->m, x, f, &e), DC_OK);
	double s = 0.0;
	for (int i = 0; i < n; i++)
		if (!p->fixed[i])
			for (int c = z_only ? 2 : 0; c < 3; c++)
				s += fabs(f[3 * i + c]);
	free(f);
	return s;
}

/* Newton from the flat sheet under the central load F; returns x (3n,
 * malloc'd). */
static double *solve_newton(struct plate *p, double F, double ftol,
                            struct dc_min_result *r)
{
	const int n = p->s.n;
	memset(p->f_ext, 0, 3 * (size_t)n * sizeof *p->f_ext);
	p->f_ext[3 * p->s.centre + 2] = F;
	double *x = malloc(3 * (size_t)n * sizeof *x);
	assert_non_null(x);
	memcpy(x, p->s.x0, 3 * (size_t)n * sizeof *x);
	char err[DC_ERRLEN] = "";
	struct dc_newton *w = NULL;
	assert_int_equal(dc_newton_create(&w, &p->m, err), DC_OK);
	struct dc_newton_opts o;
	dc_newton_defaults(&o);
	o.ftol = ftol;
	const int rc = dc_newton_minimize(w, &p->m, x, &o, r, err);
	dc_newton_destroy(w);
	if (rc != DC_OK || r->outcome != DC_MIN_CONVERGED || r->stable != 1)
		fail_msg("Newton on the plate (a_free = %.3f q0, F = %.4g N): %s, outcome %s "
		         "after %d iterations, residual %.3g N (ftol %.3g N), stable %d %s",
		         p->a_free / Q0, F, dc_strerror(rc), dc_min_outcome_name(r->outcome),
		         r->iterations, r->residual, ftol, r->stable, err);
	return x;
}

/* ---- small load: Kirchhoff ------------------------------------------------ */

static void kirchhoff(double r_f)
{
	struct plate p;
	plate_build(&p, r_f, H_PLATE);
	const double pi = acos(-1.0), h = H_PLATE;
	const double B = 3.0 * E_MOD * h * h * h / 32.0;
	const double a = p.a_free + C_K * Q0;
	const double F = 16.0 * pi * B * 0.03 * h / (a * a);
	struct dc_min_result r;
	/* 1e-6 F: above the round-off of the in-plane forces (~1e-12 N at
	 * a = 40 q0), the deflection's error is bounded separately below */
	double *x = solve_newton(&p, F, 1e-6 * F, &r);
	const double delta = x[3 * p.s.centre + 2];
	const double delta_K = F * a * a / (16.0 * pi * B);
	const double ratio = delta / delta_K;
	const double qa = Q0 / a;
	const double tol = 2.0 * DC_K * qa + 5.0 * qa * qa + 2.0 / 9.0 * pow(delta / h, 2);
	const double solver = residual_l1(&p, x, 1) / F; /* relative bound on delta */
	const double a_eff = sqrt(16.0 * pi * B * delta / F);
	printf("# Kirchhoff: a_free = %.4f, a_K = %.4f q0 (inner fixed row %.4f, min "
	       "fixed %.4f); %d particles, Newton %d it (%d factorizations, residual "
	       "%.2g N); delta/h = %.4f; delta/delta_K = %.5f (tolerance %.4f); "
	       "clamp offset seen by delta %.3f q0; with a = min fixed radius %.4f; "
	       "solver bound %.1e\n",
	       p.a_free / Q0, a / Q0, p.r_inner / Q0, p.r_min_fixed / Q0, p.s.n,
	       r.iterations, r.factorizations, r.residual, delta / h, ratio, tol,
	       (a_eff - p.a_free) / Q0,
	       delta / (F * p.r_min_fixed * p.r_min_fixed / (16.0 * pi * B)), solver);
	if (!(solver <= 0.1 * tol))
		fail_msg("Kirchhoff a = %.3f q0: the solver's bound on the deflection error, "
		         "%.3e, is not below a tenth of the tolerance %.3e",
		         a / Q0, solver, tol);
	if (!(fabs(ratio - 1.0) <= tol))
		fail_msg("Kirchhoff a = %.3f q0: delta = %.8g mm against F a^2/(16 pi B) = "
		         "%.8g mm, ratio %.5f, off by %.3e beyond 2 dc/a + 5 (q0/a)^2 + "
		         "(2/9)(delta/h)^2 = %.3e", a / Q0, delta, delta_K, ratio,
		         ratio - 1.0, tol);
	if (a >= 40.0 * Q0 && !(fabs(ratio - 1.0) <= 0.05))
		fail_msg("Kirchhoff a = %.3f q0: delta/delta_K = %.5f beyond 5 %%", a / Q0, ratio);
	free(x);
	plate_free(&p);
}

static void test_kirchhoff_a11(void **state) { (void)state; kirchhoff(10.0 * Q0); }
static void test_kirchhoff_a21(void **state) { (void)state; kirchhoff(20.0 * Q0); }
static void test_kirchhoff_a41(void **state)
{
	(void)state;
	if (REDUCED) {
		printf("# Kirchhoff a = 41 q0: skipped in the sanitizer build\n");
		skip();
	}
	kirchhoff(40.0 * Q0);
}

/* ---- the order of convergence, through dcone converge's estimator ------------ */

/* delta / delta_K(r_f): the centre deflection of the plate whose free
 * particles lie within r_f (in q0), against Kirchhoff's at the radius r_f
 * itself, under a load giving delta_K = 0.03 h. */
static double kirchhoff_ratio(double r_f)
{
	struct plate p;
	plate_build(&p, r_f, H_PLATE);
	const double pi = acos(-1.0), h = H_PLATE;
	const double B = 3.0 * E_MOD * h * h * h / 32.0;
	const double F = 16.0 * pi * B * 0.03 * h / (r_f * r_f);
	struct dc_min_result r;
	double *x = solve_newton(&p, F, 1e-6 * F, &r);
	const double ratio = x[3 * p.s.centre + 2] / (F * r_f * r_f / (16.0 * pi * B));
	free(x);
	plate_free(&p);
	return ratio;
}

/* The plate at a fixed physical radius R = r_f with q0 = R/r_f refined,
 * r_f = 10, 10 sqrt 2, ..., 40 (a constant ratio sqrt 2), through the
 * estimator of dcone converge (fit/converge.h).  Theory gives order 1: the
 * interior equations are second-order differences (exact on cubics, see
 * above), but the clamp sits c_K q0 = 0.815 q0 beyond the free particles'
 * edge, so delta/delta_K(R) = (a_K/R)^2 = 1 + 2 c q0/R + O(q0^2), and the
 * ragged edge moves a_free by a fraction of q0 from one r_f to the next
 * (scatter at the same order, which makes the observed order wander about
 * 1).  Asserted: the observed order within [0.5, 2], no flag, and both
 * bands hold the continuum value 1: Roache's f_fine -+ GCI and the quoted
 * f0 -+ u.  (Measured: 1.209, 1.137, 1.089, 1.062, 1.042; p = 0.85,
 * f0 = 0.982 -+ 0.074.)  The sanitizer build takes the three coarsest
 * (p = 1.14, f0 = 0.989 -+ 0.125). */
static void test_kirchhoff_order(void **state)
{
	(void)state;
	const int n = REDUCED ? 3 : 5;
	double q[5], f[5];
	for (int k = 0; k < n; k++) {
		double rf = 10.0 * pow(sqrt(2.0), k);
		q[k] = 1.0 / rf;
		f[k] = kirchhoff_ratio(rf);
		printf("# order: R = %.3f q0: delta/delta_K(R) = %.6f\n", rf, f[k]);
	}
	struct dc_conv_opts o = dc_conv_opts_default();
	struct dc_conv c;
	char err[DC_ERRLEN];
	assert_int_equal(dc_conv_estimate(n, q, f, &o, &c, err), DC_OK);
	printf("# order: %d levels: p = %.4f, f0 = %.6f, GCI %.4g, spread %.4g, u %.4g\n", n, c.p,
	       c.f0, c.gci, c.spread, c.u);
	if (c.flags != 0)
		fail_msg("the plate's convergence is flagged: %s", c.message);
	if (!(c.p >= 0.5 && c.p <= 2.0))
		fail_msg("observed order %.4f, theory 1 (the clamp's offset)", c.p);
	if (!(fabs(c.f_fine - 1.0) <= c.gci) || !(fabs(c.f0 - 1.0) <= c.u))
		fail_msg("the bands miss Kirchhoff's 1: finest %.6f -+ GCI %.4g, f0 = %.6f -+ %.4g",
		         c.f_fine, c.gci, c.f0, c.u);
}

/* ---- large load: the membrane limit ---------------------------------------- */

struct memb_result {
	double a;          /* a_M [mm] */
	double delta;      /* central deflection [mm] */
	double delta_fit;  /* from the profile [mm] */
	double ratio_c, ratio_fit; /* F a^2 / ((pi/3) Y delta^3) */
	double u_rel;      /* max |u_r| / (delta^2/a) over the fitted annulus */
};

static struct memb_result membrane(double r_f)
{
	struct memb_result m;
	struct plate p;
	plate_build(&p, r_f, H_MEMB);
	const double pi = acos(-1.0), h = H_MEMB, Y = E_MOD * h;
	m.a = p.a_free + C_M * Q0;
	const double d_target = 100.0 * h;
	const double F = pi / 3.0 * Y * pow(d_target, 3) / (m.a * m.a);
	struct dc_min_result r;
	double *x = solve_newton(&p, F, 1e-8 * F, &r);
	m.delta = x[3 * p.s.centre + 2];
	double sgg = 0.0, sgw = 0.0, umax = 0.0;
	for (int i = 0; i < p.s.n; i++) {
		const double rho = p.s.r0[i] / m.a;
		if (p.fixed[i] || rho < 0.25 || rho > 0.75)
			continue;
		const double g = 1.0 - pow(rho, 2.0 / 3.0);
		sgg += g * g;
		sgw += g * x[3 * i + 2];
		const double *X = p.s.x0 + 3 * i;
		const double ur = ((x[3 * i] - X[0]) * X[0] + (x[3 * i + 1] - X[1]) * X[1])
		                  / p.s.r0[i];
		if (fabs(ur) > umax)
			umax = fabs(ur);
	}
	m.delta_fit = sgw / sgg;
	const double law = pi / 3.0 * Y / (m.a * m.a);
	m.ratio_c = F / (law * pow(m.delta, 3));
	m.ratio_fit = F / (law * pow(m.delta_fit, 3));
	m.u_rel = umax / (m.delta * m.delta / m.a);
	printf("# membrane: a_free = %.4f, a_M = %.4f q0 (inner fixed row %.4f); %d "
	       "particles, Newton %d it (%d factorizations, %d shifted, residual %.2g N, "
	       "%.1e of F summed); F = %.5g N; delta/h = %.2f; F/((pi/3) Y delta^3/a^2): "
	       "central %.5f, profile fit %.5f (clamp share 2 dc_M/a = %.4f); max |u_r| "
	       "= %.4f delta^2/a\n",
	       p.a_free / Q0, m.a / Q0, p.r_inner / Q0, p.s.n, r.iterations,
	       r.factorizations, r.n_shifted, r.residual, residual_l1(&p, x, 0) / F, F,
	       m.delta / h, m.ratio_c, m.ratio_fit, 2.0 * DC_M * Q0 / m.a, m.u_rel);
	if (!(m.delta >= 20.0 * h))
		fail_msg("membrane a = %.3f q0: delta = %.4g mm is not the large-deflection "
		         "regime (>= 20 h = %.4g mm)", m.a / Q0, m.delta, 20.0 * h);
	if (!(fabs(m.ratio_fit - 1.0) <= 0.05))
		fail_msg("membrane a = %.3f q0: F = %.6g N, (pi/3) E h delta^3/a^2 = %.6g N "
		         "with delta = %.6g mm from the profile at a/4..3a/4: ratio %.5f, "
		         "beyond 5 %%", m.a / Q0, F, law * pow(m.delta_fit, 3), m.delta_fit,
		         m.ratio_fit);
	free(x);
	plate_free(&p);
	return m;
}

static void test_membrane(void **state)
{
	(void)state;
	const double r1 = REDUCED ? 10.0 : 20.0, r2 = 2.0 * r1;
	const struct memb_result m1 = membrane(r1 * Q0), m2 = membrane(r2 * Q0);
	const double s1 = pow(Q0 / m1.a, 2.0 / 3.0), s2 = pow(Q0 / m2.a, 2.0 / 3.0);
	const double C = (m1.ratio_c - m2.ratio_c) / (s1 - s2);
	/* = ratio(a2) + (ratio(a2) - ratio(a1)) s2 / (s1 - s2) */
	const double L = m2.ratio_c - C * s2;
	printf("# membrane, central deflection: ratio %.5f (a = %.2f q0), %.5f (a = %.2f "
	       "q0); ratio = L + C (q0/a)^(2/3): L = %.5f, C = %.3f\n",
	       m1.ratio_c, m1.a / Q0, m2.ratio_c, m2.a / Q0, L, C);
	if (!(fabs(L - 1.0) <= 0.05))
		fail_msg("membrane, central deflection: F/((pi/3) E h delta^3/a^2) = %.5f at "
		         "a = %.2f q0 and %.5f at a = %.2f q0 extrapolate in (q0/a)^(2/3) to "
		         "%.5f, beyond 5 %%", m1.ratio_c, m1.a / Q0, m2.ratio_c, m2.a / Q0, L);
}

/* ---- FIRE against Newton --------------------------------------------------- */

static void fire_vs_newton(double h, double F_of_a(double a), int z_only,
                           const char *what)
{
	struct plate p;
	plate_build(&p, 10.0 * Q0, h);
	const double F = F_of_a(p.a_free);
	struct dc_min_result rn, rf;
	double *xn = solve_newton(&p, F, 1e-7 * F, &rn);
	double *xf = malloc(3 * (size_t)p.s.n * sizeof *xf);
	assert_non_null(xf);
	memcpy(xf, p.s.x0, 3 * (size_t)p.s.n * sizeof *xf);
	struct dc_fire_opts o;
	dc_fire_defaults(&o);
	o.ftol = 1e-8 * F;
	o.max_iter = 200000;
	char err[DC_ERRLEN] = "";
	const int rc = dc_fire_minimize(&p.m, xf, &o, &rf, err);
	if (rc != DC_OK || rf.outcome != DC_MIN_CONVERGED)
		fail_msg("FIRE on the %s plate (a_free = %.3f q0): %s, outcome %s after %d "
		         "steps, residual %.3g N (ftol %.3g N) %s", what, p.a_free / Q0,
		         dc_strerror(rc), dc_min_outcome_name(rf.outcome), rf.iterations,
		         rf.residual, o.ftol, err);
	const double dn = xn[3 * p.s.centre + 2], df = xf[3 * p.s.centre + 2];
	const double tol = (residual_l1(&p, xn, z_only) + residual_l1(&p, xf, z_only)) / F;
	printf("# FIRE vs Newton, %s plate a_free = %.3f q0: Newton %d it, FIRE %d steps "
	       "(residual %.2g N); delta %.12g vs %.12g mm, relative difference %.2e "
	       "(bound %.2e); energies %.12g vs %.12g mJ\n",
	       what, p.a_free / Q0, rn.iterations, rf.iterations, rf.residual, dn, df,
	       df / dn - 1.0, tol, rn.energy, rf.energy);
	if (!(fabs(df / dn - 1.0) <= tol))
		fail_msg("%s plate: FIRE's deflection %.12g mm and Newton's %.12g mm differ "
		         "by %.3e relative, beyond the residuals' bound %.3e", what, df, dn,
		         df / dn - 1.0, tol);
	free(xn);
	free(xf);
	plate_free(&p);
}

static double F_kirchhoff(double a_free)
{
	const double a = a_free + C_K * Q0, h = H_PLATE;
	return 16.0 * acos(-1.0) * (3.0 * E_MOD * h * h * h / 32.0) * 0.03 * h / (a * a);
}

static double F_membrane(double a_free)
{
	const double a = a_free + C_M * Q0, d = 100.0 * H_MEMB;
	return acos(-1.0) / 3.0 * E_MOD * H_MEMB * d * d * d / (a * a);
}

static void test_fire_kirchhoff(void **state)
{
	(void)state;
	fire_vs_newton(H_PLATE, F_kirchhoff, 1, "Kirchhoff");
}

static void test_fire_membrane(void **state)
{
	(void)state;
	fire_vs_newton(H_MEMB, F_membrane, 0, "membrane");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kirchhoff_a11),
		cmocka_unit_test(test_kirchhoff_a21),
		cmocka_unit_test(test_kirchhoff_a41),
		cmocka_unit_test(test_kirchhoff_order),
		cmocka_unit_test(test_membrane),
		cmocka_unit_test(test_fire_kirchhoff),
		cmocka_unit_test(test_fire_membrane),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
