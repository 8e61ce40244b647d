/* A cell grid over points (the neighbour search of the self-contact and of
 * the pass-through check): cubic cells of side h, hashed into a table of
 * about 2n buckets, so its memory is O(n) whatever the points' extent.
 * Points are sorted into buckets (a counting sort: O(n)); a bucket may hold
 * points of several cells, so a search compares each point's own cell with
 * the one it looks for (dc_grid_in_cell), and visits every point of the 27
 * cells around a point exactly once.  Every pair closer than h is found
 * that way. */
#ifndef DCONE_CORE_GRID_H
#define DCONE_CORE_GRID_H

struct dc_grid {
	double h;          /* cell side [mm] */
	int n;             /* points */
	unsigned nb;       /* buckets (a power of 2) */
	int *start;        /* nb + 1: bucket b's points are idx[start[b] .. start[b + 1]) */
	int *idx;          /* n: point indices, by bucket, ascending within one */
	int *cell;         /* 3n: each point's cell */
	int cap_n, cap_b;  /* allocated */
};

/* Sorts the n points x (3n) into cells of side h > 0, reusing g's arrays
 * (g zeroed before the first build).  DC_OK, or DC_ENOMEM with err. */
int dc_grid_build(struct dc_grid *g, int n, const double *x, double h, char *err);
void dc_grid_free(struct dc_grid *g);

/* The cell of point p. */
void dc_grid_cell_of(const struct dc_grid *g, const double p[3], int c[3]);

/* The bucket of cell c. */
static inline unsigned dc_grid_bucket(const struct dc_grid *g, const int c[3])
{
	const unsigned hsh = (unsigned)c[0] * 73856093u ^ (unsigned)c[1] * 19349663u ^
	                     (unsigned)c[2] * 83492791u;
	return hsh & (g->nb - 1);
}

/* 1 if point j lies in cell c. */
static inline int dc_grid_in_cell(const struct dc_grid *g, int j, const int c[3])
{
	const int *cj = g->cell + 3 * j;
	return cj[0] == c[0] && cj[1] == c[1] && cj[2] == c[2];
}

/* The points of the 27 cells around cell c, each once:
 *   struct dc_grid_iter it;
 *   dc_grid_iter_init(&it, g, c);
 *   for (int j; (j = dc_grid_next(&it)) >= 0;) ...           */
struct dc_grid_iter {
	const struct dc_grid *g;
	int c0[3], c[3];
	int k;           /* the cell visited: 0 .. 26 */
	int q, end;      /* its bucket's range still to visit */
};

static inline void dc_grid_iter_init(struct dc_grid_iter *it, const struct dc_grid *g,
                                     const int c[3])
{
	*it = (struct dc_grid_iter){ .g = g, .c0 = { c[0], c[1], c[2] }, .k = -1 };
}

static inline int dc_grid_next(struct dc_grid_iter *it)
{
	for (;;) {
		while (it->q < it->end) {
			const int j = it->g->idx[it->q++];
			if (dc_grid_in_cell(it->g, j, it->c))
				return j;
		}
		if (++it->k == 27)
			return -1;
		it->c[0] = it->c0[0] + it->k % 3 - 1;
		it->c[1] = it->c0[1] + it->k / 3 % 3 - 1;
		it->c[2] = it->c0[2] + it->k / 9 - 1;
		const unsigned b = dc_grid_bucket(it->g, it->c);
		it->q = it->g->start[b];
		it->end = it->g->start[b + 1];
	}
}

#endif /* DCONE_CORE_GRID_H */
