/* The branches of a continuation's path: critical points of the stable
 * path, the first cone's, and the energy barriers of the snaps
 * (analysis/branches.h). */
#include <math.h>

#include "analysis/branches.h"

double dc_branch_energy(const struct dc_step *r)
{
	double e = 0.0;
	for (int t = 0; t < DC_NTERMS; t++)
		e += r->E[t];
	return e;
}

int dc_branch_is_fold(const struct dc_step *r)
{
	return r->point == DC_CONT_FOLD || r->point == DC_CONT_FOLD_UNREFINED;
}

int dc_branch_is_critical(const struct dc_step *rows, int k)
{
	return k >= 1 && rows[k - 1].n_neg == 0 &&
	       (dc_branch_is_fold(&rows[k]) || rows[k].point == DC_CONT_BIFURCATION);
}

int dc_branch_rejoin(const struct dc_step *rows, int nrows, int c)
{
	int k = c + 1;
	while (k < nrows && rows[k].n_neg != 0)
		k++;
	return k;
}

int dc_branch_critical_of(const struct dc_step *rows, int nrows, int k)
{
	/* the last critical row before k, if k is within its snap */
	for (int c = k - 1; c >= 1; c--)
		if (dc_branch_is_critical(rows, c))
			return k <= dc_branch_rejoin(rows, nrows, c) ? c : -1;
	return -1;
}

void dc_branch_first_cone(const struct dc_step *rows, int nrows, const int *n_cones,
                          struct dc_cone_fold *cf)
{
	cf->row = cf->cone_row = -1;
	cf->n_cones = 0;
	for (int k = 0; k < nrows; k++)
		if (n_cones[k] > 0) {
			cf->cone_row = k;
			cf->n_cones = n_cones[k];
			cf->row = dc_branch_critical_of(rows, nrows, k);
			return;
		}
}

/* The secant slope of the force on rows i, i + 1 [N/mm]. */
static double slope(const struct dc_step *rows, int i)
{
	return (rows[i + 1].force - rows[i].force) / (rows[i + 1].d - rows[i].d);
}

/* The energy of the branch rows[lo..hi] at load d (cubic Hermite in d
 * with E and dE/dd = F at the two rows either side; the pair nearest
 * rows[from], from lo or hi, where several span d) and its error bound
 * (branches.h) into *err; NAN (both) where no pair spans d. */
static double branch_energy_at(const struct dc_step *rows, int lo, int hi, int from, double d,
                               double *err)
{
	*err = NAN;
	const int step = from == hi ? -1 : 1;
	for (int i = from == hi ? hi - 1 : lo; i >= lo && i < hi; i += step) {
		const struct dc_step *a = &rows[i], *b = &rows[i + 1];
		const double h = b->d - a->d;
		if (h == 0.0 || (d - a->d) * (d - b->d) > 0.0)
			continue;
		const double t = (d - a->d) / h, u = 1.0 - t;
		const double E = (1.0 + 2.0 * t) * u * u * dc_branch_energy(a) +
		                 (3.0 - 2.0 * t) * t * t * dc_branch_energy(b) +
		                 h * t * u * (u * a->force - t * b->force);
		double w = NAN;
		const double s = slope(rows, i);
		if (i > lo)
			w = fabs(s - slope(rows, i - 1));
		if (i + 1 < hi)
			w = isnan(w) ? fabs(slope(rows, i + 1) - s) : fmax(w, fabs(slope(rows, i + 1) - s));
		*err = 3.0 / 8.0 * h * h * w;
		return E;
	}
	return NAN;
}

int dc_branch_barriers(const struct dc_step *rows, int nrows, struct dc_barrier *b)
{
	int nb = 0;
	for (int f = 1; f < nrows; f++) {
		if (!dc_branch_is_critical(rows, f) || !dc_branch_is_fold(&rows[f]))
			continue;
		/* A: rows[a0..f] */
		int a0 = f;
		while (a0 > 0 && rows[a0 - 1].n_neg == 0 && rows[a0 - 1].branch == rows[f].branch)
			a0--;
		/* S: rows[f + 1 .. s1 - 1] */
		int s1 = f + 1;
		while (s1 < nrows && rows[s1].n_neg >= 1 && rows[s1].point != DC_CONT_JUMP) {
			s1++;
			if (dc_branch_is_fold(&rows[s1 - 1]))
				break;
		}
		/* B: rows[b0..b1], from the jump after S */
		int b0 = s1;
		while (b0 < nrows && rows[b0].point != DC_CONT_JUMP && !dc_branch_is_critical(rows, b0))
			b0++;
		int b1 = b0;
		if (b0 < nrows && rows[b0].point == DC_CONT_JUMP)
			while (b1 + 1 < nrows && rows[b1 + 1].n_neg == 0 &&
			       rows[b1 + 1].branch == rows[b0].branch) {
				b1++;
				if (dc_branch_is_fold(&rows[b1]))
					break;
			}
		else
			b0 = b1 = -1;
		for (int k = f + 1; k < s1; k++) {
			struct dc_barrier *q = &b[nb++];
			q->fold = f;
			q->row = k;
			q->fold_step = rows[f].step;
			q->d = rows[k].d;
			q->eps = rows[k].eps;
			q->E_S = dc_branch_energy(&rows[k]);
			q->E_A = branch_energy_at(rows, a0, f, f, q->d, &q->err_A);
			q->E_B = NAN;
			q->err_B = NAN;
			if (b0 >= 0)
				q->E_B = branch_energy_at(rows, b0, b1, b0, q->d, &q->err_B);
			q->form = q->E_S - q->E_A;
			q->back = q->E_S - q->E_B;
		}
	}
	return nb;
}
