/* The self-contact term (src/terms/self.c) and the pass-through check
 * (src/analysis/selfcheck.c), beside test_terms.c's finite differences:
 *   - the flat sheet: no pair in contact, zero energy, no crossing;
 *   - a strongly deformed sheet: with the radius below every distance of
 *     two particles that are not lattice neighbours (found by brute force
 *     over all pairs) no pair is in contact and the energy is zero; folded
 *     onto itself (with noise), the pairs in contact, the check's close
 *     pairs and the brute force agree;
 *   - two flat layers, particle over particle at distance D (the half
 *     x > X_M of the sheet mirrored over the lattice line x = X_M and
 *     lifted by D): the energy is the law's phi(r - D) times the pairs
 *     that are not excluded, for Hooke, Hooke with a ramp and Hertz, and
 *     the same with the layers exchanged, forces mirrored, net force zero;
 *   - forces against the energy and the Hessian against the forces by
 *     central differences, for each law, on those layers with noise;
 *   - the check: a sheet folded onto itself close but apart has no
 *     crossing; the same fold pushed through itself is detected;
 *   - Newton on a sheet pressed onto itself.
 * Tolerances: sums of at most a few hundred terms of size S, each off by a
 * few ulps: 64 eps S. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/analysis.h"
#include "dcone/params.h"
#include "model/model.h"
#include "solve/minimize.h"
#include "terms/term.h"
#include "testutil.h"

static const double R_P = 6.0, Q0 = 1.0, E_MOD = 1.7, THICK = 0.1;

struct bound {
	struct dc_params p;
	void *state[DC_NTERMS];
	struct dc_term t;   /* the self-contact */
};

static void bind_self(struct bound *b, const struct dc_sheet *s, double r, const char *law,
                      double k, double ramp, const double *x)
{
	char err[DC_ERRLEN];
	dc_params_defaults(&b->p);
	b->p.h = THICK;
	b->p.q0 = Q0;
	b->p.E = E_MOD;
	assert_int_equal(dc_params_set(&b->p, NULL, "self_contact", "on", "the test", err), DC_OK);
	assert_int_equal(dc_params_set(&b->p, NULL, "contact_law", law, "the test", err), DC_OK);
	b->p.self_radius = r;
	b->p.contact_k = k;
	b->p.contact_ramp = ramp;
	const struct dc_term_src made = { s, NULL, &b->p, NULL, 0.0 };
	assert_int_equal(dc_terms_create(&made, b->state, err), DC_OK);
	dc_terms_prepare(b->state, s->n, x, 1);
	const struct dc_term_src src = { s, NULL, &b->p, b->state, 0.0 };
	struct dc_term t[DC_NTERMS];
	const int nt = dc_terms_bind(&src, t);
	int found = 0;
	for (int k2 = 0; k2 < nt; k2++)
		if (t[k2].slot == DC_TERM_self) {
			b->t = t[k2];
			found = 1;
		}
	assert_true(found);
}

static double energy(const struct bound *b, int n, const double *x, double *f)
{
	struct dc_term_contact c = { 0, 0.0 };
	if (f)
		memset(f, 0, 3 * (size_t)n * sizeof *f);
	return f ? b->t.ops->range(b->t.data, 0, n, x, f, &c) : b->t.ops->energy(b->t.data, n, x, &c);
}

static int in_contact(struct bound *b, const double *x)
{
	const int *ij;
	return dc_term_self.pairs(b->state[DC_TERM_self], x, 1, &ij);
}

static void unbind(struct bound *b)
{
	dc_terms_destroy(b->state);
}

static double dist2(const double *a, const double *b)
{
	return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
	       (a[2] - b[2]) * (a[2] - b[2]);
}

/* Brute force: pairs not excluded (rest distance >= dc_self_exclusion)
 * closer than r, and the smallest distance of such pairs. */
static int brute_close(const struct dc_sheet *s, const double *x, double r, double *dmin)
{
	const double ex = dc_self_exclusion(Q0, r);
	int m = 0;
	*dmin = INFINITY;
	for (int i = 0; i < s->n; i++)
		for (int j = i + 1; j < s->n; j++) {
			if (dist2(s->x0 + 3 * i, s->x0 + 3 * j) < ex * ex)
				continue;
			const double d = sqrt(dist2(x + 3 * i, x + 3 * j));
			*dmin = fmin(*dmin, d);
			m += d < r;
		}
	return m;
}

static struct dc_selfcheck_result check(const struct dc_sheet *s, const double *x, double r)
{
	char err[DC_ERRLEN];
	struct dc_selfcheck *c;
	struct dc_selfcheck_result res;
	assert_int_equal(dc_selfcheck_create(&c, s, r, err), DC_OK);
	assert_int_equal(dc_selfcheck_run(c, x, &res, err), DC_OK);
	dc_selfcheck_destroy(c);
	return res;
}

static void test_flat(void **state)
{
	(void)state;
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	struct bound b;
	/* up to the largest radius the rule allows at rest: r + q0 excluded */
	for (double r = 0.6; r <= 3.0; r += 0.6) {
		bind_self(&b, &s, r, "hooke", 2.0, 0.0, s.x0);
		assert_int_equal(in_contact(&b, s.x0), 0);
		assert_true(energy(&b, s.n, s.x0, NULL) == 0.0);
		const struct dc_selfcheck_result res = check(&s, s.x0, r);
		assert_int_equal(res.n_close, 0);
		assert_int_equal(res.n_cross, 0);
		unbind(&b);
	}
	dc_sheet_free(&s);
}

/* The flat sheet beyond x = 1 folded back over a hairpin of radius a (its
 * layers 2a apart); tilt > 0 then lowers the folded layer by tilt times
 * its distance from the fold, so that it passes through the lower one. */
static void hairpin(const struct dc_sheet *s, double a, double tilt, double *x)
{
	memcpy(x, s->x0, 3 * (size_t)s->n * sizeof *x);
	tu_fold(x, s->n, 1.0, a, tilt);
}

static void test_deformed(void **state)
{
	(void)state;
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	double *x = malloc(3 * (size_t)s.n * sizeof *x), *f = malloc(3 * (size_t)s.n * sizeof *f);
	assert_non_null(x);
	assert_non_null(f);
	struct tu_rng rng;
	tu_rng_seed(&rng, 5);
	for (int trial = 0; trial < 3; trial++) {
		tu_random_deform(s.x0, s.n, 0.2 * Q0, &rng, x);
		double dmin;
		brute_close(&s, x, 1.0, &dmin);
		/* every such distance above r: nothing */
		struct bound b;
		const double r0 = 0.9 * fmin(dmin, 2.0);
		bind_self(&b, &s, r0, "hooke", 2.0, 0.0, x);
		assert_int_equal(brute_close(&s, x, r0, &dmin), 0);
		assert_int_equal(in_contact(&b, x), 0);
		assert_true(energy(&b, s.n, x, f) == 0.0);
		assert_true(tu_max_abs(f, 3 * s.n) == 0.0);
		assert_int_equal(check(&s, x, r0).n_close, 0);
		unbind(&b);
		/* folded onto itself, with noise: the same pairs everywhere */
		hairpin(&s, 0.3, 0.0, f);
		for (int i = 0; i < 3 * s.n; i++)
			x[i] = f[i] + tu_rng_range(&rng, -0.05, 0.05);
		const double r1 = 0.8;
		bind_self(&b, &s, r1, "hooke", 2.0, 0.0, x);
		const int m = brute_close(&s, x, r1, &dmin);
		assert_true(m > 0);
		assert_int_equal(in_contact(&b, x), m);
		assert_int_equal(check(&s, x, r1).n_close, m);
		assert_true(energy(&b, s.n, x, NULL) > 0.0);
		unbind(&b);
	}
	free(x);
	free(f);
	dc_sheet_free(&s);
}

/* The mirror line x = X_M (a lattice line: half a spacing's multiple) and
 * the layers' distance. */
static const double X_M = 0.5, D = 0.5;

/* The two layers: the particles beyond X_M mirrored onto x' = 2 X_M - x at
 * height D (upper = 1: at z = D, else the lower layer lifted instead:
 * the layers exchanged).  Returns the pairs in contact by construction,
 * particle over particle, that the exclusion rule keeps. */
static int two_layers(const struct dc_sheet *s, double r, int upper, double *x)
{
	const double ex = dc_self_exclusion(Q0, r);
	memcpy(x, s->x0, 3 * (size_t)s->n * sizeof *x);
	int m = 0;
	for (int i = 0; i < s->n; i++) {
		const double *p = s->x0 + 3 * i;
		if (p[0] <= X_M + 1e-9) {
			x[3 * i + 2] = upper ? 0.0 : D;
			continue;
		}
		x[3 * i] = 2.0 * X_M - p[0];
		x[3 * i + 2] = upper ? D : 0.0;
		for (int j = 0; j < s->n; j++)
			if (fabs(s->x0[3 * j] - x[3 * i]) < 1e-9 && fabs(s->x0[3 * j + 1] - p[1]) < 1e-9 &&
			    2.0 * (p[0] - X_M) >= ex)
				m++;
	}
	return m;
}

static void law_case(const char *law, double k, double ramp)
{
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	const int n = s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x), *y = malloc(3 * (size_t)n * sizeof *y);
	double *f = malloc(3 * (size_t)n * sizeof *f), *g = malloc(3 * (size_t)n * sizeof *g);
	assert_non_null(x);
	assert_non_null(y);
	assert_non_null(f);
	assert_non_null(g);
	/* r between D (particle over particle) and sqrt(D^2 + q0^2) (the next) */
	const double r = 1.0;
	const int m = two_layers(&s, r, 1, x);
	assert_int_equal(two_layers(&s, r, 0, y), m);
	assert_true(m >= 10);
	struct bound b;
	bind_self(&b, &s, r, law, k, ramp, x);
	double d1, d2;
	const double phi = dc_contact_phi(b.p.contact_law, k, ramp, r - D, &d1, &d2);
	const double E = energy(&b, n, x, f);
	const double tol = 64 * TU_EPS * m * phi;
	print_message("%s (ramp %g): %d pairs, E %.17g, m phi %.17g\n", law, ramp, m, E, m * phi);
	assert_int_equal(in_contact(&b, x), m);
	assert_true(fabs(E - m * phi) <= tol);
	/* each pair pushes its ends apart along z by phi' */
	double net[3] = { 0, 0, 0 };
	for (int i = 0; i < n; i++)
		for (int a = 0; a < 3; a++)
			net[a] += f[3 * i + a];
	for (int a = 0; a < 3; a++)
		assert_true(fabs(net[a]) <= 64 * TU_EPS * m * d1);
	unbind(&b);
	/* the layers exchanged: the same energy, the forces mirrored in z */
	bind_self(&b, &s, r, law, k, ramp, y);
	const double Ey = energy(&b, n, y, g);
	assert_true(fabs(Ey - E) <= tol);
	for (int i = 0; i < n; i++) {
		assert_true(fabs(g[3 * i] - f[3 * i]) <= 64 * TU_EPS * d1);
		assert_true(fabs(g[3 * i + 1] - f[3 * i + 1]) <= 64 * TU_EPS * d1);
		assert_true(fabs(g[3 * i + 2] + f[3 * i + 2]) <= 64 * TU_EPS * d1);
	}
	unbind(&b);
	free(x);
	free(y);
	free(f);
	free(g);
	dc_sheet_free(&s);
}

static void test_two_layers(void **state)
{
	(void)state;
	law_case("hooke", 2.0, 0.0);
	law_case("hooke", 2.0, 0.2);    /* r - D = 0.5 beyond the ramp */
	law_case("hooke", 2.0, 0.8);    /* within it */
	law_case("hertz", 2.0, 0.0);
}

static void test_check_fold(void **state)
{
	(void)state;
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	double *x = malloc(3 * (size_t)s.n * sizeof *x);
	assert_non_null(x);
	/* close (layers 0.3 q0 apart, below the radius) but not through */
	hairpin(&s, 0.15, 0.0, x);
	struct dc_selfcheck_result res = check(&s, x, 0.6);
	print_message("fold: %d close, %d crossings\n", res.n_close, res.n_cross);
	assert_true(res.n_close > 0);
	assert_int_equal(res.n_cross, 0);
	/* apart: neither */
	hairpin(&s, 1.0, 0.0, x);
	res = check(&s, x, 0.6);
	assert_int_equal(res.n_close, 0);
	assert_int_equal(res.n_cross, 0);
	/* through itself: the folded layer crosses z = 0 at 2a/tilt = 2 q0
	 * from the fold */
	hairpin(&s, 0.3, 0.3, x);
	res = check(&s, x, 0.6);
	print_message("through: %d close, %d crossings\n", res.n_close, res.n_cross);
	assert_true(res.n_cross > 0);
	free(x);
	dc_sheet_free(&s);
}

/* ---- forces = -grad E, Hessian = grad(-F) for each law ----------------
 * The two layers with noise (every pair in contact at delta = 0.5 +- 0.1,
 * away from the laws' kinks at 0 and at the ramp's end), by central
 * differences with test_terms.c's bounds: round-off r / h (r from the
 * energy's scale) plus 4 |D(2h) - D(h)| for the truncation. */
enum { C_ROUND = 16 };
static const double STEP = 1e-6;

struct fd_ctx {
	struct bound *b;
	int n;
};

static double fd_energy(void *ctx, const double *x, double *f)
{
	const struct fd_ctx *c = ctx;
	return energy(c->b, c->n, x, f);
}

static double fd_energy_only(void *ctx, const double *x, double *f)
{
	const struct fd_ctx *c = ctx;
	(void)f;
	return energy(c->b, c->n, x, NULL);
}

static double fd_tol(double d_h, double d_2h, double r, double h)
{
	return r / h + 4.0 * fabs(d_2h - d_h);
}

static void fd_case(const char *law, double ramp)
{
	char err[DC_ERRLEN];
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	const int n = s.n, n3 = 3 * n;
	double *x = malloc(n3 * sizeof *x), *f = malloc(n3 * sizeof *f);
	double *scr = malloc(n3 * sizeof *scr), *fm = malloc(n3 * sizeof *fm);
	double *d1 = malloc(n3 * sizeof *d1), *d2 = malloc(n3 * sizeof *d2);
	assert_non_null(x);
	assert_non_null(f);
	assert_non_null(scr);
	assert_non_null(fm);
	assert_non_null(d1);
	assert_non_null(d2);
	two_layers(&s, 1.0, 1, x);
	struct tu_rng rng;
	tu_rng_seed(&rng, 9);
	for (int i = 0; i < n3; i++)
		x[i] += tu_rng_range(&rng, -0.03, 0.03);
	struct bound b;
	bind_self(&b, &s, 1.0, law, 2.0, ramp, x);
	struct fd_ctx c = { &b, n };
	const double E = fd_energy(&c, x, f);
	assert_true(E > 0.0);
	const double r_e = 2 * C_ROUND * TU_EPS * (n + 1) * E;
	for (int q = 0; q < n3; q++) {
		const double a = tu_fd_energy(fd_energy_only, &c, x, q, STEP, scr);
		const double a2 = tu_fd_energy(fd_energy_only, &c, x, q, 2 * STEP, scr);
		const double tol = fd_tol(a, a2, r_e, STEP) + C_ROUND * TU_EPS * fabs(f[q]);
		if (!(fabs(-a - f[q]) <= tol))
			fail_msg("%s: coordinate %d: F = %.17g, by differences %.17g (bound %.3g)",
			         law, q, f[q], -a, tol);
	}
	/* the Hessian in a pattern with the term's pairs */
	const int *ij;
	const int np = dc_term_self.pairs(b.state[DC_TERM_self], x, 0, &ij);
	struct dc_hess H;
	assert_int_equal(dc_hess_build_pairs(&H, &s, s.clamped, ij, np, err), DC_OK);
	dc_hess_zero(&H);
	b.t.ops->hessian(b.t.data, n, x, &H, 1);
	const double fscale = tu_max_abs(f, n3);
	double hmax = 0.0;
	for (int col = 0; col < H.ncol; col++) {
		const int qc = 3 * H.part[col / 3] + col % 3;
		tu_fd_force(fd_energy, &c, x, qc, STEP, n3, scr, fm, d1);
		tu_fd_force(fd_energy, &c, x, qc, 2 * STEP, n3, scr, fm, d2);
		for (int row = 0; row < H.ncol; row++) {
			const int qr = 3 * H.part[row / 3] + row % 3;
			const double fd = -d1[qr];
			if (!tu_hess_has(&H, row, col)) {
				if (fd != 0.0)
					fail_msg("%s: entry (%d, %d) outside the pattern, %.3g by "
					         "differences", law, row, col, fd);
				continue;
			}
			const double an = dc_hess_get(&H, row, col);
			const double tol = fd_tol(d1[qr], d2[qr], 2 * C_ROUND * TU_EPS * n * fscale,
			                          STEP) + C_ROUND * TU_EPS * fabs(an);
			hmax = fmax(hmax, fabs(an));
			if (!(fabs(fd - an) <= tol))
				fail_msg("%s: Hessian (%d, %d) = %.17g, by differences %.17g (bound "
				         "%.3g)", law, row, col, an, fd, tol);
		}
	}
	assert_true(hmax > 0.0);
	print_message("%s (ramp %g): E %.6g, %d candidate pairs, max |H| %.3g\n", law, ramp, E,
	              np, hmax);
	dc_hess_free(&H);
	unbind(&b);
	free(x);
	free(f);
	free(scr);
	free(fm);
	free(d1);
	free(d2);
	dc_sheet_free(&s);
}

static void test_fd(void **state)
{
	(void)state;
	fd_case("hooke", 0.0);
	fd_case("hooke", 0.2);
	fd_case("hooke", 0.8);
	fd_case("hertz", 0.0);
}

/* Newton on a sheet pressed onto itself: the hairpin's layers pushed
 * together by opposite forces (net zero), held apart by the self-contact,
 * its pairs in and out of contact as the iteration goes (so the Hessian's
 * pattern changes): converged to a stable equilibrium with pairs in
 * contact, the same as from a fresh solver at that equilibrium. */
static void test_newton(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	struct dc_sheet s;
	tu_sheet_build(&s, R_P, Q0, 1.0, E_MOD, THICK);
	const int n = s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x), *fe = calloc(3 * (size_t)n, sizeof *fe);
	assert_non_null(x);
	assert_non_null(fe);
	hairpin(&s, 0.45, 0.0, x);
	int nu = 0, nl = 0;
	for (int i = 0; i < n; i++) {
		if (s.clamped[i])
			continue;
		if (x[3 * i + 2] > 0.8)
			nu++;
		else if (s.x0[3 * i] < 1.0)
			nl++;
	}
	const double F = 2e-3;
	for (int i = 0; i < n; i++) {
		if (s.clamped[i])
			continue;
		if (x[3 * i + 2] > 0.8)
			fe[3 * i + 2] = -F;
		else if (s.x0[3 * i] < 1.0)
			fe[3 * i + 2] = F * nu / nl;
	}
	struct dc_params p;
	dc_params_defaults(&p);
	p.h = THICK;
	p.q0 = Q0;
	p.E = E_MOD;
	assert_int_equal(dc_params_set(&p, NULL, "self_contact", "on", "the test", err), DC_OK);
	p.self_radius = 0.8;
	p.contact_k = 2.0;
	p.contact_ramp = 0.0;
	struct dc_model m = { .sheet = &s, .params = &p, .f_ext = fe, .fixed = s.clamped,
	                      .nthreads = 1 };
	assert_int_equal(dc_model_terms_init(&m, err), DC_OK);
	struct dc_newton *w;
	assert_int_equal(dc_newton_create(&w, &m, err), DC_OK);
	struct dc_newton_opts o;
	dc_newton_defaults(&o);
	o.ftol = 1e-10;
	o.max_step = 0.1;
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, &m, x, &o, &r, err), DC_OK);
	struct dc_energy e;
	assert_int_equal(dc_model_eval(&m, x, NULL, &e), DC_OK);
	const int *ij;
	const int nc = dc_term_self.pairs(m.state[DC_TERM_self], x, 1, &ij);
	print_message("newton: %s after %d iterations, residual %.3g N, stable %d, E_self %.6g, "
	              "%d pairs in contact\n", dc_min_outcome_name(r.outcome), r.iterations,
	              r.residual, r.stable, e.self, nc);
	assert_true(nc > 0);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	assert_int_equal(r.stable, 1);
	assert_true(e.self > 0.0);
	/* a fresh solver (its pattern built at the equilibrium) agrees */
	struct dc_newton *w2;
	assert_int_equal(dc_newton_create(&w2, &m, err), DC_OK);
	assert_int_equal(dc_newton_is_stable(w2, &m, x), 1);
	dc_newton_destroy(w2);
	dc_newton_destroy(w);
	dc_model_terms_free(&m);
	free(x);
	free(fe);
	dc_sheet_free(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_flat),
		cmocka_unit_test(test_deformed),
		cmocka_unit_test(test_two_layers),
		cmocka_unit_test(test_fd),
		cmocka_unit_test(test_check_fold),
		cmocka_unit_test(test_newton),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
