/* The cell grid (core/grid.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/grid.h"
#include "dcone/dcone.h"

void dc_grid_cell_of(const struct dc_grid *g, const double p[3], int c[3])
{
	for (int a = 0; a < 3; a++) {
		/* positions of a sheet are far inside the int range of cells */
		const double q = floor(p[a] / g->h);
		c[a] = q > 1e9 ? 1000000000 : q < -1e9 ? -1000000000 : (int)q;
	}
}

int dc_grid_build(struct dc_grid *g, int n, const double *x, double h, char *err)
{
	unsigned nb = 1;
	while (nb < 2u * (unsigned)(n > 0 ? n : 1))
		nb *= 2;
	if (n > g->cap_n) {
		int *idx = realloc(g->idx, (size_t)n * sizeof *idx);
		if (idx)
			g->idx = idx;
		int *cell = realloc(g->cell, 3 * (size_t)n * sizeof *cell);
		if (cell)
			g->cell = cell;
		if (!idx || !cell)
			goto nomem;
		g->cap_n = n;
	}
	if ((int)nb + 1 > g->cap_b) {
		int *start = realloc(g->start, ((size_t)nb + 1) * sizeof *start);
		if (!start)
			goto nomem;
		g->start = start;
		g->cap_b = (int)nb + 1;
	}
	g->h = h;
	g->n = n;
	g->nb = nb;
	for (unsigned b = 0; b <= nb; b++)
		g->start[b] = 0;
	for (int i = 0; i < n; i++) {
		dc_grid_cell_of(g, x + 3 * i, g->cell + 3 * i);
		g->start[dc_grid_bucket(g, g->cell + 3 * i)]++;
	}
	/* start[b]: the end of bucket b, then (filled from its end, i
	 * descending: ascending within it) its beginning */
	for (unsigned b = 1; b < nb; b++)
		g->start[b] += g->start[b - 1];
	g->start[nb] = n;
	for (int i = n - 1; i >= 0; i--)
		g->idx[--g->start[dc_grid_bucket(g, g->cell + 3 * i)]] = i;
	return DC_OK;
nomem:
	if (err)
		snprintf(err, DC_ERRLEN, "out of memory for the cell grid of %d points", n);
	return DC_ENOMEM;
}

void dc_grid_free(struct dc_grid *g)
{
	free(g->start);
	free(g->idx);
	free(g->cell);
	*g = (struct dc_grid){ 0 };
}
