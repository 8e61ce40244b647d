/* Bordered solves and inverse iteration with an LDL' factor (bordered.h). */
#include <math.h>
#include <string.h>

#include "linalg/bordered.h"

int dc_bordered_solve(struct dc_whole *F, int n, const double *g, const double *g_d,
                      const double *t_x, double t_d, double w, double r, double *dx,
                      double *dd, double *b)
{
	memcpy(dx, g, (size_t)n * sizeof *dx);
	memcpy(b, g_d, (size_t)n * sizeof *b);
	if (dc_whole_solve(F, dx) != 0 || dc_whole_solve(F, b) != 0)
		return -1;
	const double piv = t_d - w * dc_dot(n, t_x, b);
	const double e = (w * dc_dot(n, t_x, dx) - r) / piv;
	if (!isfinite(e))
		return -1;
	for (int k = 0; k < n; k++)
		dx[k] = -dx[k] - e * b[k];
	*dd = e;
	return 0;
}

double dc_bordered_nearest_eig(struct dc_whole *F, const struct dc_csc *A, int iters,
                               double *u, double *w)
{
	const int n = A->ncol;
	double nu = sqrt(dc_dot(n, u, u));
	if (!(nu > 0.0)) {
		/* a start with a component along every eigenvector, almost surely */
		unsigned s = 12345u;
		for (int k = 0; k < n; k++) {
			s = s * 1103515245u + 12345u;
			u[k] = (double)(s >> 8) / 16777216.0 - 0.5;
		}
		nu = sqrt(dc_dot(n, u, u));
	}
	for (int k = 0; k < n; k++)
		u[k] /= nu;
	for (int it = 0; it < iters; it++) {
		if (dc_whole_solve(F, u) != 0)
			return NAN;
		nu = sqrt(dc_dot(n, u, u));
		if (!(nu > 0.0) || !isfinite(nu))
			return NAN;
		for (int k = 0; k < n; k++)
			u[k] /= nu;
	}
	dc_csc_mul(A, u, w);
	return dc_dot(n, u, w);
}
