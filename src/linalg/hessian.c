/* Fixed-pattern sparse Hessian over the free degrees of freedom (upper
 * triangle, compressed columns), with precomputed slots for the bonds and
 * triplets and a sorted table of its pairs for any other pair's slot. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/hessian.h"

static int pair_cmp(const void *x, const void *y)
{
	const struct dc_hess_pair *a = x, *b = y;
	if (a->q != b->q)
		return a->q < b->q ? -1 : 1;
	return (a->p > b->p) - (a->p < b->p);
}

static int add_pair(struct dc_hess_pair *v, long *n, const int *dof, int i, int j)
{
	int a = dof[i], b = dof[j];
	if (a < 0 || b < 0 || a == b)
		return 0;
	v[*n].q = a > b ? a : b;
	v[*n].p = a > b ? b : a;
	(*n)++;
	return 1;
}

/* Block id of the pair (p, q), p < q, or -1. */
static int find_pair(const struct dc_hess_pair *v, int np, int p, int q)
{
	int lo = 0, hi = np - 1;
	while (lo <= hi) {
		int mid = (lo + hi) / 2;
		if (v[mid].q < q || (v[mid].q == q && v[mid].p < p))
			lo = mid + 1;
		else if (v[mid].q == q && v[mid].p == p)
			return mid;
		else
			hi = mid - 1;
	}
	return -1;
}

/* Slot for the block (rows i, columns j) of two particles. */
static int slot_of(const struct dc_hess *H, const struct dc_hess_pair *v, int np, int i, int j)
{
	int a = H->dof[i], b = H->dof[j];
	if (a < 0 || b < 0)
		return -1;
	if (a == b)
		return H->diag_blk[a];
	int id = find_pair(v, np, a < b ? a : b, a < b ? b : a);
	return a < b ? id : -2 - id;
}

int dc_hess_build(struct dc_hess *H, const struct dc_sheet *s,
                  const unsigned char *fixed, char *err)
{
	return dc_hess_build_pairs(H, s, fixed, NULL, 0, err);
}

int dc_hess_build_pairs(struct dc_hess *H, const struct dc_sheet *s,
                        const unsigned char *fixed, const int *extra, int nextra, char *err)
{
	memset(H, 0, sizeof *H);
	H->n = s->n;
	H->dof = malloc((size_t)s->n * sizeof *H->dof);
	H->part = malloc((size_t)s->n * sizeof *H->part);
	if (!H->dof || !H->part)
		goto nomem;
	for (int i = 0; i < s->n; i++) {
		H->dof[i] = fixed[i] ? -1 : H->nfree;
		if (!fixed[i])
			H->part[H->nfree++] = i;
	}
	if (H->nfree == 0) {
		snprintf(err, DC_ERRLEN, "every particle is constrained: nothing to solve");
		dc_hess_free(H);
		return DC_EINVAL;
	}
	H->ncol = 3 * H->nfree;
	long cap = (long)s->bonds.n + 3L * s->trip.n + (nextra > 0 ? nextra : 0);
	struct dc_hess_pair *v = malloc((size_t)(cap > 0 ? cap : 1) * sizeof *v);
	if (!v)
		goto nomem;
	long np = 0;
	for (int t = 0; t < s->bonds.n; t++)
		add_pair(v, &np, H->dof, s->bonds.ij[2 * t], s->bonds.ij[2 * t + 1]);
	for (int t = 0; t < s->trip.n; t++) {
		const int *q = s->trip.ijk + 3 * t;
		add_pair(v, &np, H->dof, q[0], q[1]);
		add_pair(v, &np, H->dof, q[1], q[2]);
		add_pair(v, &np, H->dof, q[0], q[2]);
	}
	for (int t = 0; t < nextra; t++)
		add_pair(v, &np, H->dof, extra[2 * t], extra[2 * t + 1]);
	qsort(v, (size_t)np, sizeof *v, pair_cmp);
	long u = 0;
	for (long k = 0; k < np; k++)
		if (u == 0 || v[k].q != v[u - 1].q || v[k].p != v[u - 1].p)
			v[u++] = v[k];
	np = u;
	const int nf = H->nfree;
	int *nlow = calloc((size_t)nf, sizeof *nlow);
	H->colp = malloc(((size_t)H->ncol + 1) * sizeof *H->colp);
	H->nblock = (int)np + nf;
	H->base = malloc(3 * (size_t)H->nblock * sizeof *H->base);
	H->isdiag = calloc((size_t)H->nblock, 1);
	H->diag_blk = malloc((size_t)nf * sizeof *H->diag_blk);
	if (!nlow || !H->colp || !H->base || !H->isdiag || !H->diag_blk) {
		free(v);
		free(nlow);
		goto nomem;
	}
	for (long k = 0; k < np; k++)
		nlow[v[k].q]++;
	H->colp[0] = 0;
	for (int q = 0; q < nf; q++)
		for (int c = 0; c < 3; c++)
			H->colp[3 * q + c + 1] = H->colp[3 * q + c] + 3L * nlow[q] + c + 1;
	H->nnz = H->colp[H->ncol];
	H->rowi = malloc((size_t)H->nnz * sizeof *H->rowi);
	H->val = calloc((size_t)H->nnz, sizeof *H->val);
	if (!H->rowi || !H->val) {
		free(v);
		free(nlow);
		goto nomem;
	}
	/* rows and block bases, column block by column block */
	long k = 0;
	for (int q = 0; q < nf; q++) {
		int r = 0;
		for (; k < np && v[k].q == q; k++, r++) {
			for (int c = 0; c < 3; c++) {
				long at = H->colp[3 * q + c] + 3L * r;
				for (int a = 0; a < 3; a++)
					H->rowi[at + a] = 3 * v[k].p + a;
				H->base[3 * k + c] = at;
			}
		}
		int db = (int)np + q;
		H->diag_blk[q] = db;
		H->isdiag[db] = 1;
		for (int c = 0; c < 3; c++) {
			long at = H->colp[3 * q + c] + 3L * nlow[q];
			for (int a = 0; a <= c; a++)
				H->rowi[at + a] = 3 * q + a;
			H->base[3 * db + c] = at;
		}
	}
	free(nlow);
	H->bond_slot = malloc(3 * (size_t)(s->bonds.n > 0 ? s->bonds.n : 1) * sizeof(int));
	H->trip_slot = malloc(6 * (size_t)(s->trip.n > 0 ? s->trip.n : 1) * sizeof(int));
	if (!H->bond_slot || !H->trip_slot) {
		free(v);
		goto nomem;
	}
	for (int t = 0; t < s->bonds.n; t++) {
		int i = s->bonds.ij[2 * t], j = s->bonds.ij[2 * t + 1];
		H->bond_slot[3 * t] = slot_of(H, v, (int)np, i, i);
		H->bond_slot[3 * t + 1] = slot_of(H, v, (int)np, j, j);
		H->bond_slot[3 * t + 2] = slot_of(H, v, (int)np, i, j);
	}
	for (int t = 0; t < s->trip.n; t++) {
		int i = s->trip.ijk[3 * t], j = s->trip.ijk[3 * t + 1], l = s->trip.ijk[3 * t + 2];
		int *sl = H->trip_slot + 6 * t;
		sl[0] = slot_of(H, v, (int)np, i, i);
		sl[1] = slot_of(H, v, (int)np, j, j);
		sl[2] = slot_of(H, v, (int)np, l, l);
		sl[3] = slot_of(H, v, (int)np, i, j);
		sl[4] = slot_of(H, v, (int)np, j, l);
		sl[5] = slot_of(H, v, (int)np, i, l);
	}
	struct dc_hess_pair *vs = realloc(v, (size_t)(np > 0 ? np : 1) * sizeof *v);
	H->npair = (int)np;
	H->pair = vs ? vs : v;
	return DC_OK;
nomem:
	dc_hess_free(H);
	snprintf(err, DC_ERRLEN, "out of memory building the Hessian pattern");
	return DC_ENOMEM;
}

void dc_hess_free(struct dc_hess *H)
{
	free(H->dof);
	free(H->part);
	free(H->colp);
	free(H->rowi);
	free(H->val);
	free(H->base);
	free(H->isdiag);
	free(H->diag_blk);
	free(H->bond_slot);
	free(H->trip_slot);
	free(H->pair);
	memset(H, 0, sizeof *H);
}

int dc_hess_pair_slot(const struct dc_hess *H, int i, int j)
{
	return slot_of(H, H->pair, H->npair, i, j);
}

int dc_hess_has_pair(const struct dc_hess *H, int i, int j)
{
	const int a = H->dof[i], b = H->dof[j];
	return a < 0 || b < 0 || a == b ||
	       find_pair(H->pair, H->npair, a < b ? a : b, a < b ? b : a) >= 0;
}

void dc_hess_zero(struct dc_hess *H)
{
	memset(H->val, 0, (size_t)H->nnz * sizeof *H->val);
}

void dc_hess_add(struct dc_hess *H, int slot, const double B[9])
{
	if (slot == -1)
		return;
	int tr = slot < -1;
	int b = tr ? -2 - slot : slot;
	const long *base = H->base + 3 * b;
	double *val = H->val;
	if (H->isdiag[b]) {
		for (int c = 0; c < 3; c++)
			for (int a = 0; a <= c; a++)
				val[base[c] + a] += B[3 * a + c];
	} else if (!tr) {
		for (int c = 0; c < 3; c++)
			for (int a = 0; a < 3; a++)
				val[base[c] + a] += B[3 * a + c];
	} else {
		for (int c = 0; c < 3; c++)
			for (int a = 0; a < 3; a++)
				val[base[c] + a] += B[3 * c + a];
	}
}

void dc_hess_add_diag(struct dc_hess *H, int p, const double B[9])
{
	if (H->dof[p] < 0)
		return;
	dc_hess_add(H, H->diag_blk[H->dof[p]], B);
}

double dc_hess_get(const struct dc_hess *H, int r, int c)
{
	if (r > c) {
		int t = r;
		r = c;
		c = t;
	}
	for (long k = H->colp[c]; k < H->colp[c + 1]; k++)
		if (H->rowi[k] == r)
			return H->val[k];
	return 0.0;
}
