/* The energy-term registry (src/terms/term.h) through its generic
 * interface alone, so that a term is tested by being registered:
 *   - every line of DC_TERMS has its table, under its name, with the
 *     hooks the model calls, and parameter keys the parameter table has;
 *     dc_term_find of an unknown name is NULL;
 *   - every term bound to a deformed sheet, partly folded onto itself,
 *     with a ring in contact (so that each one is active and not
 *     trivially zero, the self-contact too): energy-only equals
 *     the range's energy, the ranges [0, m) and [m, count) add up to the
 *     whole, the per-particle energies add up to it, its forces are
 *     -grad E and its Hessian is grad(-F) by central differences.
 * Tolerances: a central difference with step h of a value rounded to
 * delta differs from the derivative by at most delta / h + (h^2/6) |f'''|.
 * The round-off delta is bounded by C eps S with S the sum of the absolute
 * contributions the term adds (C = 16 per operation chain, times the
 * number of items summed, as tests/support/fdbound.h); the truncation part
 * is estimated from the step itself by Richardson's difference of the
 * steps h and 2h, D(2h) - D(h) = (h^2/2) f''' + O(h^4), so 4 |D(2h) -
 * D(h)| bounds (h^2/6) |f'''| with a margin of 12 on the leading term.  A
 * term needs no bound of its own derivatives to be checked. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "model/model.h"
#include "dcone/params.h"
#include "terms/term.h"
#include "testutil.h"

/* the sheet of test_forces_fd: 127 particles, E and h not 1 */
static const double R_P = 6.0, Q0 = 1.0, R_C = 1.0, E_MOD = 1.7, THICK = 0.6;
static const double STEP = 1e-6;
static const double AMP = 0.2;
static const double EPS = 0x1p-53;
enum { C_ROUND = 16 };

struct fixture {
	struct dc_sheet s;
	struct dc_ring ring;
	double *x;
	struct dc_params p;
	void *state[DC_NTERMS];   /* the terms' storage (dc_terms_create) */
	struct dc_term t[DC_NTERMS];
	int nt;
};
static struct fixture fx;

/* The parameters the terms are bound with: the defaults with the fixture's
 * sheet (h, q0, E), and every key a term reads that is 0 there (a term
 * off by default, as an optional force) set to 1, and every off|on switch
 * it reads set to on, so that every registered term is on and checked
 * below, whatever its keys. */
static void term_params(struct dc_params *p)
{
	char err[DC_ERRLEN];
	dc_params_defaults(p);
	p->h = THICK;
	p->q0 = Q0;
	p->E = E_MOD;
	for (int k = 0; k < DC_NTERMS; k++)
		for (const char *const *key = dc_term_registry[k]->keys; key && *key; key++) {
			const int i = dc_params_index(*key);
			if (i < 0)
				continue;   /* test_registry names it */
			const struct dc_param_info *pi = dc_params_info(i);
			char val[64];
			dc_params_format_value(p, i, val, sizeof val);
			if (pi->type == DC_PARAM_ENUM && strcmp(val, "off") == 0 &&
			    dc_params_set(p, NULL, *key, "on", "the test", err) != DC_OK)
				fail_msg("%s", err);
			if (pi->type != DC_PARAM_DOUBLE && pi->type != DC_PARAM_INT)
				continue;
			const char *field = (const char *)p + pi->offset;
			const int zero = pi->type == DC_PARAM_DOUBLE ? *(const double *)field == 0.0
			                                             : *(const int *)field == 0;
			if (zero && dc_params_set(p, NULL, *key, "1", "the test", err) != DC_OK)
				fail_msg("%s", err);
		}
}

/* The sheet beyond x = FOLD_X folded back over itself (tu_fold, a hairpin
 * of radius FOLD_A, the deformation kept), so that its two layers, about
 * 2 FOLD_A apart, are in self-contact (radius 1 = q0 below). */
static const double FOLD_X = 2.5, FOLD_A = 0.35;

static int setup(void **state)
{
	(void)state;
	tu_sheet_build(&fx.s, R_P, Q0, R_C, E_MOD, THICK);
	struct tu_rng rng;
	tu_rng_seed(&rng, 11);
	fx.x = malloc(3 * (size_t)fx.s.n * sizeof *fx.x);
	if (!fx.x)
		return -1;
	tu_random_deform(fx.s.x0, fx.s.n, AMP * Q0, &rng, fx.x);
	/* a Hooke ring with a ramp over an annulus of the deformed sheet
	 * (test_forces_fd's placement): penetrations on both pieces */
	fx.ring = (struct dc_ring){ .R_t = 0.8 * R_P, .reach = Q0, .k = 3.0,
	                            .law = DC_CONTACT_HOOKE, .ramp = 0.3 * Q0 };
	double zs = 0.0;
	int m = 0;
	for (int i = 0; i < fx.s.n; i++)
		if (fabs(hypot(fx.x[3 * i], fx.x[3 * i + 1]) - fx.ring.R_t) < 0.5 * Q0) {
			zs += fx.x[3 * i + 2];
			m++;
		}
	fx.ring.z_t = zs / m + 0.5 * fx.ring.reach;
	tu_fold(fx.x, fx.s.n, FOLD_X, FOLD_A, 0.0);
	term_params(&fx.p);
	/* an indenter (support = indent) of radius 3 q0 at a travel of q0:
	 * it holds the free particles of the second and third shells about
	 * the clamped centre (at the radius 1 above it would reach the clamped
	 * ones alone) */
	fx.p.indenter_radius = 3.0 * Q0;
	char err[DC_ERRLEN];
	const struct dc_term_src made = { &fx.s, &fx.ring, &fx.p, NULL, Q0 };
	if (dc_terms_create(&made, fx.state, err) != DC_OK)
		fail_msg("%s", err);
	dc_terms_prepare(fx.state, fx.s.n, fx.x, 1);
	const struct dc_term_src src = { &fx.s, &fx.ring, &fx.p, fx.state, Q0 };
	fx.nt = dc_terms_bind(&src, fx.t);
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	dc_terms_destroy(fx.state);
	free(fx.x);
	dc_sheet_free(&fx.s);
	return 0;
}

/* ---- the registry ------------------------------------------------------- */

static void test_registry(void **state)
{
	(void)state;
	static const char *const names[DC_NTERMS] = {
#define TERM_NAME(name, title) #name,
		DC_TERMS(TERM_NAME)
#undef TERM_NAME
	};
	for (int k = 0; k < DC_NTERMS; k++) {
		const struct dc_term_ops *o = dc_term_registry[k];
		assert_non_null(o);
		assert_string_equal(o->name, names[k]);
		assert_ptr_equal(dc_term_find(names[k]), o);
		assert_non_null(o->bind);
		assert_non_null(o->count);
		assert_non_null(o->range);
		assert_non_null(o->energy);
		assert_non_null(o->hessian);
		assert_non_null(o->per_particle);
		assert_non_null(o->legend);
		assert_non_null(o->log_name);
		assert_non_null(o->lammps_energy);
		assert_true(!o->snap_force || o->particle_force);
		assert_non_null(o->keys);
		for (const char *const *key = o->keys; *key; key++)
			if (dc_params_index(*key) < 0)
				fail_msg("term %s reads parameter '%s', which the parameter "
				         "table does not have", o->name, *key);
	}
	assert_null(dc_term_find("no-such-term"));
	assert_null(dc_term_find(NULL));
	/* every term is active on this set-up, in registry order */
	assert_int_equal(fx.nt, DC_NTERMS);
	for (int k = 0; k < fx.nt; k++)
		assert_int_equal(fx.t[k].slot, k);
	/* without a ring: the ring's contact is not bound */
	const struct dc_term_src bare = { &fx.s, NULL, &fx.p, fx.state, Q0 };
	struct dc_term t[DC_NTERMS];
	const int nb = dc_terms_bind(&bare, t);
	assert_int_equal(nb, DC_NTERMS - 1);
	for (int k = 0; k < nb; k++)
		assert_string_not_equal(t[k].ops->name, "contact");
}

/* ---- a term as a callback ----------------------------------------------- */

static double term_energy(void *ctx, const double *x, double *f)
{
	const struct dc_term *t = ctx;
	struct dc_term_contact c = { 0, 0.0 };
	memset(f, 0, 3 * (size_t)fx.s.n * sizeof *f);
	return t->ops->range(t->data, 0, t->ops->count(t->data, fx.s.n), x, f, &c);
}

static double energy_only(void *ctx, const double *x, double *f)
{
	const struct dc_term *t = ctx;
	struct dc_term_contact c = { 0, 0.0 };
	(void)f;
	return t->ops->energy(t->data, fx.s.n, x, &c);
}

/* Sum of the absolute per-particle energies of t at x (the scale of the
 * energy's round-off), and the number of its items. */
static double energy_scale(const struct dc_term *t, const double *x, int *items)
{
	const int n = fx.s.n;
	double *e = calloc((size_t)n, sizeof *e);
	assert_non_null(e);
	t->ops->per_particle(t->data, n, x, e);
	double S = 0.0;
	for (int i = 0; i < n; i++)
		S += fabs(e[i]);
	free(e);
	*items = t->ops->count(t->data, n);
	return S;
}

static void test_sums(void **state)
{
	(void)state;
	const int n = fx.s.n;
	double *f = malloc(3 * (size_t)n * sizeof *f), *g = malloc(3 * (size_t)n * sizeof *g);
	double *e = calloc((size_t)n, sizeof *e);
	assert_non_null(f);
	assert_non_null(g);
	assert_non_null(e);
	for (int k = 0; k < fx.nt; k++) {
		const struct dc_term *t = &fx.t[k];
		int items;
		const double S = energy_scale(t, fx.x, &items);
		const double tol = C_ROUND * EPS * (items + 1) * S;
		const double E = term_energy((void *)t, fx.x, f);
		assert_true(E > 0);
		assert_true(fabs(energy_only((void *)t, fx.x, NULL) - E) <= tol);
		/* two ranges add up to the whole, forces and energy */
		const int m = items / 3;
		struct dc_term_contact c = { 0, 0.0 };
		memset(g, 0, 3 * (size_t)n * sizeof *g);
		double E2 = t->ops->range(t->data, 0, m, fx.x, g, &c);
		E2 += t->ops->range(t->data, m, items, fx.x, g, &c);
		assert_true(fabs(E2 - E) <= tol);
		const double fscale = tu_max_abs(f, 3 * n);
		for (int i = 0; i < 3 * n; i++)
			assert_true(fabs(g[i] - f[i]) <= C_ROUND * EPS * items * fscale);
		memset(e, 0, (size_t)n * sizeof *e);
		t->ops->per_particle(t->data, n, fx.x, e);
		double Ep = 0.0;
		for (int i = 0; i < n; i++)
			Ep += e[i];
		assert_true(fabs(Ep - E) <= tol);
		print_message("%s: E %.6g over %d items\n", t->ops->name, E, items);
	}
	free(f);
	free(g);
	free(e);
}

/* ---- forces = -grad E, Hessian = grad(-F) ------------------------------- */

/* |D(h) - derivative| bound: round-off r / h plus 4 |D(2h) - D(h)|. */
static double fd_tol(double d_h, double d_2h, double r, double h)
{
	return r / h + 4.0 * fabs(d_2h - d_h);
}

static void test_forces(void **state)
{
	(void)state;
	const int n = fx.s.n;
	double *x = malloc(3 * (size_t)n * sizeof *x), *f = malloc(3 * (size_t)n * sizeof *f);
	double *scr = malloc(3 * (size_t)n * sizeof *scr);
	assert_non_null(x);
	assert_non_null(f);
	assert_non_null(scr);
	memcpy(x, fx.x, 3 * (size_t)n * sizeof *x);
	for (int k = 0; k < fx.nt; k++) {
		struct dc_term *t = &fx.t[k];
		int items;
		const double S = energy_scale(t, x, &items);
		term_energy(t, x, f);
		double worst = 0.0, fbig = 0.0;
		for (int q = 0; q < 3 * n; q++) {
			const double d1 = tu_fd_energy(energy_only, t, x, q, STEP, scr);
			const double d2 = tu_fd_energy(energy_only, t, x, q, 2 * STEP, scr);
			const double tol = fd_tol(d1, d2, 2 * C_ROUND * EPS * (items + 1) * S, STEP) +
			                   C_ROUND * EPS * fabs(f[q]);
			const double err = fabs(-d1 - f[q]);
			worst = fmax(worst, err / tol);
			fbig = fmax(fbig, fabs(f[q]));
			if (!(err <= tol))
				fail_msg("%s: coordinate %d: F = %.17g, -dE/dx by differences %.17g: "
				         "|difference| %.3g exceeds %.3g", t->ops->name, q, f[q], -d1,
				         err, tol);
		}
		assert_memory_equal(x, fx.x, 3 * (size_t)n * sizeof *x);
		print_message("%s forces: max |F| %.3g, max error/bound %.3g\n", t->ops->name,
		              fbig, worst);
		/* a force to compare: a term checked against zero forces alone
		 * would say nothing (the tolerances above are relative to S) */
		assert_true(fbig > 0.0);
	}
	free(x);
	free(f);
	free(scr);
}

static void test_hessian(void **state)
{
	(void)state;
	const int n = fx.s.n;
	char err[DC_ERRLEN];
	struct dc_hess H;
	/* the pattern with the pairs the terms couple beyond the lattice's */
	int *extra = NULL, nextra = 0;
	for (int k = 0; k < DC_NTERMS; k++) {
		const struct dc_term_ops *o = dc_term_registry[k];
		const int *ij;
		const int np = fx.state[k] && o->pairs ? o->pairs(fx.state[k], fx.x, 0, &ij) : 0;
		extra = realloc(extra, 2 * (size_t)(nextra + np + 1) * sizeof *extra);
		assert_non_null(extra);
		if (np > 0)
			memcpy(extra + 2 * nextra, ij, 2 * (size_t)np * sizeof *extra);
		nextra += np;
	}
	assert_int_equal(dc_hess_build_pairs(&H, &fx.s, fx.s.clamped, extra, nextra, err), DC_OK);
	free(extra);
	double *x = malloc(3 * (size_t)n * sizeof *x);
	double *fp = malloc(3 * (size_t)n * sizeof *fp), *fm = malloc(3 * (size_t)n * sizeof *fm);
	double *d1 = malloc(3 * (size_t)n * sizeof *d1), *d2 = malloc(3 * (size_t)n * sizeof *d2);
	double *fa = calloc(3 * (size_t)n, sizeof *fa);
	assert_non_null(x);
	assert_non_null(fp);
	assert_non_null(fm);
	assert_non_null(d1);
	assert_non_null(d2);
	assert_non_null(fa);
	memcpy(x, fx.x, 3 * (size_t)n * sizeof *x);
	for (int k = 0; k < fx.nt; k++) {
		struct dc_term *t = &fx.t[k];
		const int items = t->ops->count(t->data, n);
		dc_hess_zero(&H);
		t->ops->hessian(t->data, n, x, &H, 1);
		/* the scale of each force's round-off: its largest value near x */
		term_energy(t, x, fa);
		double fscale = tu_max_abs(fa, 3 * n);
		double worst = 0.0, hmax = 0.0;
		long compared = 0;
		for (int c = 0; c < H.ncol; c++) {
			const int pc = H.part[c / 3], qc = 3 * pc + c % 3;
			tu_fd_force(term_energy, t, x, qc, STEP, 3 * n, fp, fm, d1);
			tu_fd_force(term_energy, t, x, qc, 2 * STEP, 3 * n, fp, fm, d2);
			for (int r = 0; r < H.ncol; r++) {
				const int pr = H.part[r / 3], qr = 3 * pr + r % 3;
				const double fd = -d1[qr];
				if (!tu_hess_has(&H, r, c)) {
					if (fd != 0.0)
						fail_msg("%s: entry (%d, %d) is outside the pattern but "
						         "%.3g by differences", t->ops->name, r, c, fd);
					continue;
				}
				const double an = dc_hess_get(&H, r, c);
				const double tol = fd_tol(d1[qr], d2[qr],
				                          2 * C_ROUND * EPS * items * fscale, STEP) +
				                   C_ROUND * EPS * fabs(an);
				const double e = fabs(fd - an);
				worst = fmax(worst, e / tol);
				hmax = fmax(hmax, fabs(an));
				compared++;
				if (!(e <= tol))
					fail_msg("%s: Hessian entry (%d, %d) = %.17g, by differences "
					         "%.17g: |difference| %.3g exceeds %.3g", t->ops->name, r,
					         c, an, fd, e, tol);
			}
		}
		assert_memory_equal(x, fx.x, 3 * (size_t)n * sizeof *x);
		print_message("%s Hessian: %ld entries, max |H| %.3g, max error/bound %.3g\n",
		              t->ops->name, compared, hmax, worst);
		/* a Hessian to compare, unless the term is linear in x (its forces
		 * the same in the flat sheet: gravity, a constant load), whose
		 * Hessian is zero and was compared above with differences that
		 * are zero too */
		term_energy(t, fx.s.x0, fp);
		const int linear = memcmp(fa, fp, 3 * (size_t)n * sizeof *fa) == 0;
		assert_true(hmax > 0.0 || linear);
	}
	free(x);
	free(fp);
	free(fm);
	free(d1);
	free(d2);
	free(fa);
	dc_hess_free(&H);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_registry),
		cmocka_unit_test(test_sums),
		cmocka_unit_test(test_forces),
		cmocka_unit_test(test_hessian),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
