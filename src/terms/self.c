/* Self-contact: a frictionless repulsion between particles of the sheet
 * that are not lattice neighbours (docs/model.md, "Self-contact").  With
 * d = |x_i - x_j| and delta = r - d > 0 (r = self_radius):
 *   E = sum over the pairs in contact of phi(delta)        [mJ]
 * phi the ring's law (forces.h: Hooke, with its ramp, or Hertz; contact_law,
 * contact_k, contact_ramp).  Excluded are the pairs whose rest distance
 * |x0_i - x0_j| is below max(5 q0/2, r + q0): the bonded pairs (q0), the
 * second neighbours (sqrt3 q0) and the ends of the bending triplets (2 q0),
 * which the lattice's own terms hold (the next shell lies at sqrt7 q0 =
 * 2.65 q0), and every pair that an in-plane compression of less than
 * q0 / (r + q0) would bring into contact, so that the flat sheet, and any
 * sheet that is not folded onto itself, has none.
 *
 * Its storage (create, destroy): a neighbour list, the pairs (i < j) closer
 * than r + skin at the positions it was built at, found with a cell grid
 * (core/grid.h) in O(n); it holds every pair in contact while no particle
 * has moved more than skin/2 since (Verlet's list), and prepare rebuilds it
 * when one has.  The items are the particles: item i is the pairs (i, j >
 * i) of the list, j ascending, of which only those in contact add
 * anything, so energy, forces and their order of summation are those of
 * the pairs in contact alone, whatever the list holds beside them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/grid.h"
#include "dcone/params.h"
#include "terms/forces.h"
#include "terms/term.h"

/* The list's reach beyond the radius, as a fraction of it. */
#define SKIN 0.5

struct self {
	const struct dc_sheet *sheet;
	double r;              /* contact radius [mm] */
	double excl2;          /* pairs with a squared rest distance below this are
	                          excluded [mm^2] */
	double skin;           /* [mm] */
	enum dc_contact_law law;
	double k, ramp;
	int n;
	int built;             /* the list is of xref */
	double *xref;          /* 3n */
	int *start;            /* n + 1: particle i's pairs nbr[start[i] .. start[i + 1]) */
	int *nbr;              /* cap */
	int cap;
	int *pair;             /* 2 cap_pair: pairs() */
	int cap_pair;
	struct dc_grid grid;
};

/* The rule of exclusion, from the rest positions. */
static int excluded(const struct self *s, int i, int j)
{
	const double *a = s->sheet->x0 + 3 * i, *b = s->sheet->x0 + 3 * j;
	const double u = a[0] - b[0], v = a[1] - b[1], w = a[2] - b[2];
	return u * u + v * v + w * w < s->excl2;
}

static int grow_list(struct self *s, int need)
{
	if (need <= s->cap)
		return 1;
	int cap = s->cap > 0 ? s->cap : 1024;
	while (cap < need)
		cap *= 2;
	int *nbr = realloc(s->nbr, (size_t)cap * sizeof *nbr);
	if (!nbr)
		return 0;
	s->nbr = nbr;
	s->cap = cap;
	return 1;
}

/* The list at x: every pair (i < j), not excluded, closer than r + skin;
 * each particle's partners ascending. */
static void rebuild(struct self *s, const double *x)
{
	const int n = s->n;
	const double L = s->r + s->skin, L2 = L * L;
	s->built = 0;
	if (dc_grid_build(&s->grid, n, x, L, NULL) != DC_OK)
		return;   /* not built: the energy is NAN, a status the solver sees */
	int m = 0;
	for (int i = 0; i < n; i++) {
		s->start[i] = m;
		const double *p = x + 3 * i;
		struct dc_grid_iter it;
		dc_grid_iter_init(&it, &s->grid, s->grid.cell + 3 * i);
		for (int j; (j = dc_grid_next(&it)) >= 0;) {
			if (j <= i)
				continue;
			const double *o = x + 3 * j;
			const double u = p[0] - o[0], v = p[1] - o[1], w = p[2] - o[2];
			if (!(u * u + v * v + w * w < L2) || excluded(s, i, j))
				continue;
			if (!grow_list(s, m + 1))
				return;
			/* insert in order */
			int at = m++;
			while (at > s->start[i] && s->nbr[at - 1] > j) {
				s->nbr[at] = s->nbr[at - 1];
				at--;
			}
			s->nbr[at] = j;
		}
	}
	s->start[n] = m;
	memcpy(s->xref, x, 3 * (size_t)n * sizeof *x);
	s->built = 1;
}

static void self_prepare(void *state, int n, const double *x, int force)
{
	struct self *s = state;
	(void)n;
	if (s->built && !force) {
		const double lim2 = 0.25 * s->skin * s->skin;
		int ok = 1;
		for (int i = 0; i < 3 * s->n && ok; i += 3) {
			const double u = x[i] - s->xref[i], v = x[i + 1] - s->xref[i + 1],
			             w = x[i + 2] - s->xref[i + 2];
			ok = u * u + v * v + w * w <= lim2;
		}
		if (ok)
			return;
	}
	rebuild(s, x);
}

/* Pair (i, j) at x: 1 if in contact, with d, delta and the unit vector n
 * from j to i. */
static inline int pair_geom(const struct self *s, const double *x, int i, int j, double *d,
                            double *delta, double nv[3])
{
	const double *a = x + 3 * i, *b = x + 3 * j;
	const double u[3] = { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
	const double d2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
	if (!(d2 < s->r * s->r))
		return 0;
	*d = sqrt(d2);
	*delta = s->r - *d;
	for (int c = 0; c < 3; c++)
		nv[c] = u[c] / *d;
	return *d > 0.0;
}

/* Energy of particles [lo, hi)'s pairs, their forces into f (NULL: none),
 * and, if e is not NULL, half of each pair's energy to each end. */
static double pairs_range(const struct self *s, int lo, int hi, const double *restrict x,
                          double *restrict f, double *e)
{
	double E = 0.0;
	if (!s->built)
		return NAN;   /* out of memory for the list: no energy known */
	for (int i = lo; i < hi; i++)
		for (int q = s->start[i]; q < s->start[i + 1]; q++) {
			const int j = s->nbr[q];
			double d, delta, nv[3], d1, d2;
			if (!pair_geom(s, x, i, j, &d, &delta, nv))
				continue;
			const double Ep = dc_contact_phi(s->law, s->k, s->ramp, delta, &d1, &d2);
			E += Ep;
			if (f)
				for (int c = 0; c < 3; c++) {
					/* -dE/dx_i = phi'(delta) n */
					f[3 * i + c] += d1 * nv[c];
					f[3 * j + c] -= d1 * nv[c];
				}
			if (e) {
				e[i] += 0.5 * Ep;
				e[j] += 0.5 * Ep;
			}
		}
	return E;
}

static const void *self_bind(const struct dc_term_src *src)
{
	if (!src->params || !src->params->self_contact || !src->state)
		return NULL;
	return src->state[DC_TERM_self];
}

static int self_count(const void *data, int n)
{
	(void)data;
	return n;
}

static double self_range(const void *data, int lo, int hi, const double *restrict x,
                         double *restrict f, struct dc_term_contact *c)
{
	(void)c;
	return pairs_range(data, lo, hi, x, f, NULL);
}

static double self_energy(const void *data, int n, const double *x, struct dc_term_contact *c)
{
	(void)c;
	return pairs_range(data, 0, n, x, NULL, NULL);
}

static void self_per_particle(const void *data, int n, const double *x, double *e)
{
	pairs_range(data, 0, n, x, NULL, e);
}

/* E = phi(r - d): with n = (x_i - x_j)/d,
 *   d2E/dx_i2 = K = phi'' n n^T - (phi'/d) (I - n n^T),
 * the block (i, i) and (j, j) K, (i, j) -K.  On one thread: the pairs in
 * contact are few, and two of them may share a particle. */
static void self_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                         int nthreads)
{
	const struct self *s = data;
	(void)nthreads;
	if (!s->built)
		return;
	for (int i = 0; i < n; i++)
		for (int q = s->start[i]; q < s->start[i + 1]; q++) {
			const int j = s->nbr[q];
			double d, delta, nv[3], d1, d2;
			if (!pair_geom(s, x, i, j, &d, &delta, nv))
				continue;
			dc_contact_phi(s->law, s->k, s->ramp, delta, &d1, &d2);
			double K[9], N[9];
			for (int a = 0; a < 3; a++)
				for (int c = 0; c < 3; c++) {
					const double nn = nv[a] * nv[c];
					K[3 * a + c] = d2 * nn - d1 / d * ((a == c) - nn);
					N[3 * a + c] = -K[3 * a + c];
				}
			dc_hess_add_diag(H, i, K);
			dc_hess_add_diag(H, j, K);
			dc_hess_add(H, dc_hess_pair_slot(H, i, j), N);
		}
}

static int self_pairs(void *state, const double *x, int in_contact, const int **ij)
{
	struct self *s = state;
	*ij = s->pair;
	if (!s->built)
		return 0;
	int m = 0;
	for (int i = 0; i < s->n; i++)
		for (int q = s->start[i]; q < s->start[i + 1]; q++) {
			const int j = s->nbr[q];
			double d, delta, nv[3];
			if (in_contact && !pair_geom(s, x, i, j, &d, &delta, nv))
				continue;
			if (m >= s->cap_pair) {
				const int cap = s->cap_pair > 0 ? 2 * s->cap_pair : 256;
				int *p = realloc(s->pair, 2 * (size_t)cap * sizeof *p);
				if (!p)
					return m;   /* the pattern then lacks pairs (Newton's
					               direction, not its energy) */
				s->pair = p;
				s->cap_pair = cap;
			}
			s->pair[2 * m] = i;
			s->pair[2 * m + 1] = j;
			m++;
		}
	*ij = s->pair;
	return m;
}

static void self_destroy(void *state)
{
	struct self *s = state;
	if (!s)
		return;
	free(s->xref);
	free(s->start);
	free(s->nbr);
	free(s->pair);
	dc_grid_free(&s->grid);
	free(s);
}

static int self_create(const struct dc_term_src *src, void **state, char *err)
{
	*state = NULL;
	const struct dc_params *p = src->params;
	if (!p || !p->self_contact)
		return DC_OK;
	const int n = src->sheet->n;
	struct self *s = calloc(1, sizeof *s);
	if (s) {
		s->xref = malloc(3 * (size_t)n * sizeof *s->xref);
		s->start = malloc(((size_t)n + 1) * sizeof *s->start);
	}
	if (!s || !s->xref || !s->start) {
		self_destroy(s);
		snprintf(err, DC_ERRLEN, "out of memory for the self-contact's list of %d "
		         "particles", n);
		return DC_ENOMEM;
	}
	const double q0 = src->sheet->bonds.q0;
	s->sheet = src->sheet;
	s->n = n;
	s->r = p->self_radius;
	const double ex = dc_self_exclusion(q0, s->r);
	s->excl2 = ex * ex;
	s->skin = SKIN * s->r;
	s->law = p->contact_law;
	s->k = p->contact_k;
	s->ramp = p->contact_law == DC_CONTACT_HOOKE ? p->contact_ramp : 0.0;
	*state = s;
	return DC_OK;
}

static const char *const self_keys[] = { "self_contact", "self_radius", "contact_law",
	                                 "contact_k", "contact_ramp", NULL };

const struct dc_term_ops dc_term_self = {
	.name = "self",
	.legend = "self-contact",
	.log_name = "E_sc",
	.keys = self_keys,
	.bind = self_bind,
	.count = self_count,
	.range = self_range,
	.energy = self_energy,
	.hessian = self_hessian,
	.per_particle = self_per_particle,
	.snap_energy = "e_self",
	.create = self_create,
	.destroy = self_destroy,
	.prepare = self_prepare,
	.pairs = self_pairs,
	/* not in the LAMMPS deck: export-lammps refuses self_contact = on */
	.lammps_energy = "0",
};
