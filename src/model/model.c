/* The model: sum of the energy terms, forces, Hessian, residual. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/parallel.h"
#include "model/model.h"
#include "dcone/dcone.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static void set_threads(const struct dc_model *m)
{
#ifdef _OPENMP
	if (m->nthreads > 0)
		omp_set_num_threads(m->nthreads);
#else
	(void)m;
#endif
}

#ifdef _OPENMP
/* The threads m asks for (0: OpenMP's default). */
static int asked_threads(const struct dc_model *m)
{
	return m->nthreads > 0 ? m->nthreads : omp_get_max_threads();
}
#endif

int dc_model_threads_init(struct dc_model *m, char *err)
{
	m->fbuf = NULL;
	m->nbuf = 0;
#ifdef _OPENMP
	int T = asked_threads(m);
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
	int T = asked_threads(m);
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

/* Forces on T threads: thread id takes the id-th share of the bonds, of the
 * triplets and of the particles (for the ring) into its own array (the
 * first into f), then each thread sums the arrays over its share of f.
 * Energies are summed per thread and then in thread order, so the result
 * depends on T only. */
static void eval_threaded(const struct dc_model *m, int T, const double *x, double *f,
                          struct dc_energy *e)
{
#ifdef _OPENMP
	const struct dc_sheet *s = m->sheet;
	const int n = s->n;
	const size_t n3 = 3 * (size_t)n;
	double part[DC_MAX_THREADS][4] = { { 0 } };
	int ncpart[DC_MAX_THREADS] = { 0 };
	int used = 1;
#pragma omp parallel num_threads(T)
	{
		const int id = omp_get_thread_num(), nt = omp_get_num_threads();
		double *ft = id == 0 ? f : m->fbuf + (size_t)(id - 1) * n3;
		if (id == 0)
			used = nt;
		memset(ft, 0, n3 * sizeof *ft);
		part[id][0] = dc_stretch_range(&s->bonds, share(s->bonds.n, id, nt),
		                               share(s->bonds.n, id + 1, nt), x, ft);
		part[id][1] = dc_bend_range(&s->trip, share(s->trip.n, id, nt),
		                            share(s->trip.n, id + 1, nt), x, ft);
		if (m->ring)
			part[id][2] = dc_ring_range(m->ring, share(n, id, nt), share(n, id + 1, nt),
			                            x, ft, &ncpart[id], &part[id][3]);
#pragma omp barrier
		const int lo = share((int)n3, id, nt), hi = share((int)n3, id + 1, nt);
		for (int b = 1; b < nt; b++) {
			const double *restrict fb = m->fbuf + (size_t)(b - 1) * n3;
			for (int k = lo; k < hi; k++)
				f[k] += fb[k];
		}
	}
	for (int id = 0; id < used; id++) {
		e->stretch += part[id][0];
		e->bend += part[id][1];
		e->contact += part[id][2];
		e->n_contact += ncpart[id];
		if (part[id][3] > e->max_pen)
			e->max_pen = part[id][3];
	}
#else
	(void)m;
	(void)T;
	(void)x;
	(void)f;
	(void)e;
#endif
}

int dc_model_eval(const struct dc_model *m, const double *x, double *f,
                  struct dc_energy *e)
{
	const struct dc_sheet *s = m->sheet;
	const int n = s->n;
	set_threads(m);
	memset(e, 0, sizeof *e);
	const int T = f ? dc_model_eval_threads(m) : 1;
	if (T > 1) {
		eval_threaded(m, T, x, f, e);
	} else if (f) {
		memset(f, 0, 3 * (size_t)n * sizeof *f);
		e->stretch = dc_stretch_compute(&s->bonds, x, f);
		e->bend = dc_bend_compute(&s->trip, x, f);
		if (m->ring)
			e->contact = dc_ring_compute(m->ring, n, x, f, &e->n_contact, &e->max_pen);
	} else {
		/* energy only: forces into a discarded accumulator would need
		 * memory; evaluate the single-element functions instead */
		double E = 0.0;
		for (int t = 0; t < s->bonds.n; t++) {
			const int i = s->bonds.ij[2 * t], j = s->bonds.ij[2 * t + 1];
			double d[3] = { x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1],
			                x[3 * i + 2] - x[3 * j + 2] }, g[3];
			E += dc_stretch_single(s->bonds.k, s->bonds.q0, d, g);
		}
		e->stretch = E;
		E = 0.0;
		for (int t = 0; t < s->trip.n; t++) {
			const int *q = s->trip.ijk + 3 * t;
			double a[3], b[3], ga[3], gb[3];
			for (int c = 0; c < 3; c++) {
				a[c] = x[3 * q[0] + c] - x[3 * q[1] + c];
				b[c] = x[3 * q[2] + c] - x[3 * q[1] + c];
			}
			E += dc_bend_single(s->trip.k, a, b, ga, gb);
		}
		e->bend = E;
		if (m->ring)
			e->contact = dc_ring_compute(m->ring, n, x, NULL, &e->n_contact,
			                             &e->max_pen);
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
	e->total = e->stretch + e->bend + e->contact + e->external;
	return isfinite(e->total) ? DC_OK : DC_ENAN;
}

int dc_model_hessian(const struct dc_model *m, const double *x, struct dc_hess *H)
{
	set_threads(m);
	dc_hess_zero(H);
	dc_stretch_hessian(&m->sheet->bonds, x, H);
	dc_bend_hessian(&m->sheet->trip, x, H);
	if (m->ring)
		dc_ring_hessian(m->ring, m->sheet->n, x, H);
	return DC_OK;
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
