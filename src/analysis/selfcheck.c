/* The pass-through check (dcone/analysis.h): whether the sheet comes
 * through itself.  Two counts at positions x, both over a cell grid
 * (core/grid.h) in O(n):
 *   close: pairs of particles that are not lattice neighbours (the
 *     self-contact's rule, terms/forces.h: rest distance at least
 *     dc_self_exclusion) closer than the contact radius r;
 *   cross: (edge, triangle) pairs of the lattice, sharing no particle,
 *     where the edge passes strictly through the triangle: its ends on
 *     strictly opposite sides of the triangle's plane, and the line through
 *     them strictly inside the triangle's three edges (signed volumes).  A
 *     touching or coplanar pair does not count, so the flat sheet has none.
 * An edge that crosses a triangle meets it within L/2 of the edge's
 * midpoint and within L of each corner (L the longest bond at x), so every
 * corner of the triangle lies within 3L/2 of the edge's midpoint: the grid
 * of cells max(3L/2, r) finds each candidate, and each triangle is visited
 * through its first corner alone (tri[3t], its owner), once per edge. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/grid.h"
#include "dcone/analysis.h"
#include "dcone/dcone.h"
#include "terms/forces.h"

struct dc_selfcheck {
	const struct dc_sheet *s;
	double r, excl2;
	int *tri, ntri;
	int *own_start, *own;   /* n + 1, ntri: the triangles each particle owns */
	struct dc_grid grid;
};

int dc_selfcheck_create(struct dc_selfcheck **cp, const struct dc_sheet *s, double radius,
                        char *err)
{
	struct dc_selfcheck *c = calloc(1, sizeof *c);
	if (!c) {
		snprintf(err, DC_ERRLEN, "out of memory for the pass-through check");
		return DC_ENOMEM;
	}
	c->s = s;
	c->r = radius;
	const double ex = dc_self_exclusion(s->bonds.q0, radius);
	c->excl2 = ex * ex;
	int rc = dc_sheet_triangles(s, &c->tri, &c->ntri, err);
	if (rc != DC_OK) {
		free(c);
		return rc;
	}
	c->own_start = calloc((size_t)s->n + 1, sizeof *c->own_start);
	c->own = malloc((size_t)(c->ntri > 0 ? c->ntri : 1) * sizeof *c->own);
	if (!c->own_start || !c->own) {
		dc_selfcheck_destroy(c);
		snprintf(err, DC_ERRLEN, "out of memory for the pass-through check");
		return DC_ENOMEM;
	}
	for (int t = 0; t < c->ntri; t++)
		c->own_start[c->tri[3 * t] + 1]++;
	for (int i = 0; i < s->n; i++)
		c->own_start[i + 1] += c->own_start[i];
	for (int t = c->ntri - 1; t >= 0; t--)
		c->own[--c->own_start[c->tri[3 * t] + 1]] = t;
	/* own_start[i + 1] is now i's first: shift back */
	for (int i = 0; i < s->n; i++)
		c->own_start[i] = c->own_start[i + 1];
	c->own_start[s->n] = c->ntri;
	*cp = c;
	return DC_OK;
}

void dc_selfcheck_destroy(struct dc_selfcheck *c)
{
	if (!c)
		return;
	free(c->tri);
	free(c->own_start);
	free(c->own);
	dc_grid_free(&c->grid);
	free(c);
}

/* The signed volume (b - a) x (c - a) . (d - a). */
static inline double orient(const double *a, const double *b, const double *c, const double *d)
{
	const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
	const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
	const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
	return (u[1] * v[2] - u[2] * v[1]) * w[0] + (u[2] * v[0] - u[0] * v[2]) * w[1] +
	       (u[0] * v[1] - u[1] * v[0]) * w[2];
}

/* Segment pq passes strictly through triangle abc. */
static int crosses(const double *p, const double *q, const double *a, const double *b,
                   const double *c)
{
	const double o1 = orient(a, b, c, p), o2 = orient(a, b, c, q);
	if (!((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)))
		return 0;
	const double v1 = orient(p, q, a, b), v2 = orient(p, q, b, c), v3 = orient(p, q, c, a);
	return (v1 > 0.0 && v2 > 0.0 && v3 > 0.0) || (v1 < 0.0 && v2 < 0.0 && v3 < 0.0);
}

int dc_selfcheck_run(struct dc_selfcheck *c, const double *x, struct dc_selfcheck_result *res,
                     char *err)
{
	const struct dc_sheet *s = c->s;
	double L2 = 0.0;
	for (int t = 0; t < s->bonds.n; t++) {
		const double *a = x + 3 * s->bonds.ij[2 * t], *b = x + 3 * s->bonds.ij[2 * t + 1];
		const double u = a[0] - b[0], v = a[1] - b[1], w = a[2] - b[2];
		L2 = fmax(L2, u * u + v * v + w * w);
	}
	const double reach = 1.5 * sqrt(L2), reach2 = reach * reach;
	const double h = fmax(reach, c->r);
	res->n_close = res->n_cross = 0;
	if (!(h > 0.0) || !isfinite(h)) {
		snprintf(err, DC_ERRLEN, "the pass-through check: positions not finite");
		return DC_ENAN;
	}
	int rc = dc_grid_build(&c->grid, s->n, x, h, err);
	if (rc != DC_OK)
		return rc;
	const double r2 = c->r * c->r;
	struct dc_grid_iter it;
	for (int i = 0; i < s->n; i++) {
		const double *p = x + 3 * i, *p0 = s->x0 + 3 * i;
		dc_grid_iter_init(&it, &c->grid, c->grid.cell + 3 * i);
		for (int j; (j = dc_grid_next(&it)) >= 0;) {
			if (j <= i)
				continue;
			const double *o = x + 3 * j, *o0 = s->x0 + 3 * j;
			const double d2 = (p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
			                  (p[2] - o[2]) * (p[2] - o[2]);
			if (!(d2 < r2))
				continue;
			const double e2 = (p0[0] - o0[0]) * (p0[0] - o0[0]) +
			                  (p0[1] - o0[1]) * (p0[1] - o0[1]) +
			                  (p0[2] - o0[2]) * (p0[2] - o0[2]);
			res->n_close += !(e2 < c->excl2);
		}
	}
	for (int e = 0; e < s->bonds.n; e++) {
		const int i = s->bonds.ij[2 * e], j = s->bonds.ij[2 * e + 1];
		const double m[3] = { 0.5 * (x[3 * i] + x[3 * j]), 0.5 * (x[3 * i + 1] + x[3 * j + 1]),
		                      0.5 * (x[3 * i + 2] + x[3 * j + 2]) };
		int cm[3];
		dc_grid_cell_of(&c->grid, m, cm);
		dc_grid_iter_init(&it, &c->grid, cm);
		for (int o; (o = dc_grid_next(&it)) >= 0;) {
			const double *po = x + 3 * o;
			if ((po[0] - m[0]) * (po[0] - m[0]) + (po[1] - m[1]) * (po[1] - m[1]) +
			    (po[2] - m[2]) * (po[2] - m[2]) > reach2)
				continue;
			for (int k = c->own_start[o]; k < c->own_start[o + 1]; k++) {
				const int *t = c->tri + 3 * c->own[k];
				if (t[0] == i || t[1] == i || t[2] == i || t[0] == j || t[1] == j ||
				    t[2] == j)
					continue;
				res->n_cross += crosses(x + 3 * i, x + 3 * j, x + 3 * t[0], x + 3 * t[1],
				                        x + 3 * t[2]);
			}
		}
	}
	return DC_OK;
}
