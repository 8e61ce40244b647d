/* The model: the energy terms of the registry (terms/term.h) bound to the
 * set-up, walked for energy, forces, Hessian and the projection of trial
 * points; the residual.  No thread count is set for the process: each
 * parallel region is given the model's (num_threads). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/parallel.h"
#include "model/model.h"
#include "dcone/dcone.h"
#include "support/gauge.h"
#include "terms/term.h"

#ifdef _OPENMP
#include <omp.h>
#endif

int dc_model_threads(const struct dc_model *m)
{
	return dc_par_threads(m->nthreads);
}

/* The model's terms: the registered ones bound to its sheet and ring. */
static int bound_terms(const struct dc_model *m, struct dc_term *t)
{
	const struct dc_term_src src = { m->sheet, m->ring, m->params, m->state, m->load };
	return dc_terms_bind(&src, t);
}

int dc_model_terms_init(struct dc_model *m, char *err)
{
	const struct dc_term_src src = { m->sheet, m->ring, m->params, NULL, m->load };
	return dc_terms_create(&src, m->state, err);
}

void dc_model_terms_free(struct dc_model *m)
{
	dc_terms_destroy(m->state);
}

/* The pairs term k's storage couples at x (terms/term.h: pairs), 0 for a
 * term without. */
static int term_pairs(const struct dc_model *m, int k, const double *x, int in_contact,
                      const int **ij)
{
	const struct dc_term_ops *o = dc_term_registry[k];
	*ij = NULL;
	return m->state[k] && o->pairs ? o->pairs(m->state[k], x, in_contact, ij) : 0;
}

int dc_model_pattern_holds(const struct dc_model *m, const double *x, const struct dc_hess *H)
{
	dc_terms_prepare(m->state, m->sheet->n, x, 0);
	for (int k = 0; k < DC_NTERMS; k++) {
		const int *ij;
		const int np = term_pairs(m, k, x, 1, &ij);
		for (int t = 0; t < np; t++)
			if (!dc_hess_has_pair(H, ij[2 * t], ij[2 * t + 1]))
				return 0;
	}
	return 1;
}

int dc_model_pattern_pairs(const struct dc_model *m, const double *x, int force, int **ij)
{
	*ij = NULL;
	dc_terms_prepare(m->state, m->sheet->n, x, force);
	int total = 0;
	for (int pass = 0; pass < 2; pass++) {
		int at = 0;
		for (int k = 0; k < DC_NTERMS; k++) {
			const int *p;
			const int np = term_pairs(m, k, x, 0, &p);
			if (pass == 1 && np > 0)
				memcpy(*ij + 2 * (size_t)at, p, 2 * (size_t)np * sizeof *p);
			at += np;
		}
		if (pass == 0) {
			total = at;
			if (total == 0)
				return 0;
			*ij = malloc(2 * (size_t)total * sizeof **ij);
			if (!*ij)
				return -1;
		}
	}
	return total;
}

/* Adds the contact statistics c of the term in slot into e. */
static void add_contact(struct dc_energy *e, int slot, const struct dc_term_contact *c)
{
	e->n_contact += c->n_contact;
	if (c->max_pen > e->max_pen)
		e->max_pen = c->max_pen;
	e->touch[slot].n_contact += c->n_contact;
	if (c->max_pen > e->touch[slot].max_pen)
		e->touch[slot].max_pen = c->max_pen;
}

int dc_model_threads_init(struct dc_model *m, char *err)
{
	m->fbuf = NULL;
	m->nbuf = 0;
#ifdef _OPENMP
	int T = dc_model_threads(m);
	if (T > DC_MAX_THREADS)
		T = DC_MAX_THREADS;
	if (T < 2)
		return DC_OK;
	const size_t len = (size_t)(T - 1) * 3 * (size_t)m->sheet->n;
	m->fbuf = malloc(len * sizeof *m->fbuf);
	if (!m->fbuf) {
		snprintf(err, DC_ERRLEN, "out of memory for the force arrays of %d threads "
		         "(%.0f MB)", T, len * 8e-6);
		return DC_ENOMEM;
	}
	m->nbuf = T - 1;
#else
	(void)err;
#endif
	return DC_OK;
}

void dc_model_threads_free(struct dc_model *m)
{
	free(m->fbuf);
	m->fbuf = NULL;
	m->nbuf = 0;
}

/* Threads for the forces: as many as asked for and allocated, one below
 * DC_PAR_MIN_EVAL terms. */
int dc_model_eval_threads(const struct dc_model *m)
{
#ifdef _OPENMP
	const struct dc_sheet *s = m->sheet;
	int T = dc_model_threads(m);
	if (T > m->nbuf + 1)
		T = m->nbuf + 1;
	if (s->bonds.n + s->trip.n < DC_PAR_MIN_EVAL)
		T = 1;
	return T;
#else
	(void)m;
	return 1;
#endif
}

/* [lo, hi) of thread id's share of n items among nt. */
static inline int share(int n, int id, int nt)
{
	return (int)((long long)n * id / nt);
}

/* Forces on T threads: thread id takes the id-th share of each term's
 * items into its own array (the first into f), then each thread sums the
 * arrays over its share of f.  Energies are summed per thread and then in
 * thread order, so the result depends on T only. */
static void eval_threaded(const struct dc_model *m, const struct dc_term *t, int nt_terms,
                          int T, const double *x, double *f, struct dc_energy *e)
{
#ifdef _OPENMP
	const int n = m->sheet->n;
	const size_t n3 = 3 * (size_t)n;
	double part[DC_MAX_THREADS][DC_NTERMS] = { { 0 } };
	struct dc_term_contact cpart[DC_MAX_THREADS][DC_NTERMS] = { { { 0, 0.0 } } };
	int used = 1;
#pragma omp parallel num_threads(T)
	{
		const int id = omp_get_thread_num(), nt = omp_get_num_threads();
		double *ft = id == 0 ? f : m->fbuf + (size_t)(id - 1) * n3;
		if (id == 0)
			used = nt;
		memset(ft, 0, n3 * sizeof *ft);
		for (int k = 0; k < nt_terms; k++) {
			const int c = t[k].ops->count(t[k].data, n);
			part[id][k] = t[k].ops->range(t[k].data, share(c, id, nt), share(c, id + 1, nt),
			                              x, ft, &cpart[id][k]);
		}
#pragma omp barrier
		const int lo = share((int)n3, id, nt), hi = share((int)n3, id + 1, nt);
		for (int b = 1; b < nt; b++) {
			const double *restrict fb = m->fbuf + (size_t)(b - 1) * n3;
			for (int k = lo; k < hi; k++)
				f[k] += fb[k];
		}
	}
	for (int id = 0; id < used; id++)
		for (int k = 0; k < nt_terms; k++) {
			e->term[t[k].slot] += part[id][k];
			if (t[k].ops->has_contact)
				add_contact(e, t[k].slot, &cpart[id][k]);
		}
#else
	(void)m;
	(void)t;
	(void)nt_terms;
	(void)T;
	(void)x;
	(void)f;
	(void)e;
#endif
}

int dc_model_eval(const struct dc_model *m, const double *x, double *f,
                  struct dc_energy *e)
{
	const int n = m->sheet->n;
	struct dc_term t[DC_NTERMS];
	const int nt = bound_terms(m, t);
	dc_terms_prepare(m->state, n, x, 0);
	memset(e, 0, sizeof *e);
	const int T = f ? dc_model_eval_threads(m) : 1;
	if (T > 1) {
		eval_threaded(m, t, nt, T, x, f, e);
	} else {
		if (f)
			memset(f, 0, 3 * (size_t)n * sizeof *f);
		for (int k = 0; k < nt; k++) {
			struct dc_term_contact c = { 0, 0.0 };
			/* energy only: forces into a discarded accumulator would
			 * need memory; the term evaluates its energy alone */
			e->term[t[k].slot] = f ? t[k].ops->range(t[k].data, 0, t[k].ops->count(t[k].data, n),
			                                         x, f, &c)
			                       : t[k].ops->energy(t[k].data, n, x, &c);
			if (t[k].ops->has_contact)
				add_contact(e, t[k].slot, &c);
		}
	}
	if (m->f_ext) {
		double W = 0.0;
		for (int i = 0; i < 3 * n; i++) {
			W += m->f_ext[i] * x[i];
			if (f)
				f[i] += m->f_ext[i];
		}
		e->external = -W;
	}
	double E = e->term[0];
	for (int k = 1; k < DC_NTERMS; k++)
		E += e->term[k];
	e->total = E + e->external;
	if (m->gauge && m->gauge->n) {
		e->gauge = dc_gauge_eval(m->gauge, x, f);
		e->total += e->gauge;
	}
	return isfinite(e->total) ? DC_OK : DC_ENAN;
}

int dc_model_hessian(const struct dc_model *m, const double *x, struct dc_hess *H)
{
	struct dc_term t[DC_NTERMS];
	const int nt = bound_terms(m, t);
	const int T = dc_model_threads(m);
	dc_terms_prepare(m->state, m->sheet->n, x, 0);
	dc_hess_zero(H);
	for (int k = 0; k < nt; k++)
		t[k].ops->hessian(t[k].data, m->sheet->n, x, H, T);
	const struct dc_gauge *g = m->gauge;
	for (int c = 0; g && c < g->n; c++) {
		double B[9];
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++)
				B[3 * a + b] = g->k * g->dir[c][a] * g->dir[c][b];
		dc_hess_add_diag(H, g->part[c], B);
	}
	return DC_OK;
}

void dc_model_trial(const struct dc_model *m, const struct dc_hess *H, const double *x,
                    const double *p, double alpha, double ftol, double *xt)
{
	struct dc_term t[DC_NTERMS];
	const int nt = bound_terms(m, t);
	if (m->gauge && m->gauge->n_soft)
		dc_gauge_turn(m->gauge, H->nfree, H->part, x, p, alpha, xt);
	for (int k = 0; k < nt; k++)
		if (t[k].ops->trial)
			t[k].ops->trial(t[k].data, H->nfree, H->part, x, p, alpha, ftol, xt);
}

int dc_model_follow(const struct dc_model *m, const double *x, double *xt)
{
	struct dc_term t[DC_NTERMS];
	const int nt = bound_terms(m, t);
	int moved = 0;
	for (int k = 0; k < nt; k++)
		if (t[k].ops->follow)
			moved += t[k].ops->follow(t[k].data, m->sheet->n, m->fixed, x, xt);
	return moved;
}

double dc_model_max_distance(const struct dc_model *m, const double *a, const double *b)
{
	double c2 = 0.0;
	for (int i = 0; i < m->sheet->n; i++) {
		if (m->fixed[i])
			continue;
		double s = 0.0;
		for (int q = 0; q < 3; q++) {
			const double u = a[3 * i + q] - b[3 * i + q];
			s += u * u;
		}
		if (s > c2)
			c2 = s;
	}
	return sqrt(c2);
}

double dc_model_roundoff(const struct dc_model *m, const double *x, const struct dc_energy *e)
{
	const int n = m->sheet->n;
	struct dc_term t[DC_NTERMS];
	const int nt = bound_terms(m, t);
	double b = 0.0;
	for (int k = 0; k < nt; k++) {
		const double E = e->term[t[k].slot];
		b += t[k].ops->roundoff ? t[k].ops->roundoff(t[k].data, n, x, E)
		                        : t[k].ops->count(t[k].data, n) * DBL_EPSILON * fabs(E);
	}
	if (m->f_ext) {
		double W = 0.0;
		for (int i = 0; i < 3 * n; i++)
			W += fabs(m->f_ext[i] * x[i]);
		b += 3.0 * n * DBL_EPSILON * W;
	}
	if (m->gauge)
		b += m->gauge->n * DBL_EPSILON * fabs(e->gauge);
	return b;
}

double dc_model_residual(const struct dc_model *m, const double *f)
{
	double r2 = 0.0;
	for (int i = 0; i < m->sheet->n; i++) {
		if (m->fixed[i])
			continue;
		double a = f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1]
		           + f[3 * i + 2] * f[3 * i + 2];
		if (!isfinite(a))
			return NAN;
		if (a > r2)
			r2 = a;
	}
	return sqrt(r2);
}
