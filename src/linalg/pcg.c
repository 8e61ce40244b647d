/* Preconditioned conjugate gradients (pcg.h). */
#include <math.h>
#include <string.h>

#include "linalg/pcg.h"

int dc_pcg(struct dc_chol *c, const struct dc_csc *A, const double *g, double *p, int maxit,
           double tol, double *work, int *its)
{
	const int nc = A->ncol;
	double *r = work, *d = r + nc, *q = d + nc, *z = q + nc;
	const double gn = sqrt(dc_dot(nc, g, g));
	memset(p, 0, (size_t)nc * sizeof *p);
	*its = 0;
	if (gn == 0.0)
		return 1;
	memcpy(r, g, (size_t)nc * sizeof *r);
	memcpy(z, r, (size_t)nc * sizeof *z);
	if (dc_chol_solve(c, z) < 0)
		return -1;
	memcpy(d, z, (size_t)nc * sizeof *d);
	double rz = dc_dot(nc, r, z);
	for (int k = 1; k <= maxit; k++) {
		*its = k;
		dc_csc_mul(A, d, q);
		const double dq = dc_dot(nc, d, q);
		if (!(dq > 0.0))
			return 0;
		const double a = rz / dq;
		for (int i = 0; i < nc; i++) {
			p[i] += a * d[i];
			r[i] -= a * q[i];
		}
		if (sqrt(dc_dot(nc, r, r)) <= tol * gn)
			return 1;
		memcpy(z, r, (size_t)nc * sizeof *z);
		if (dc_chol_solve(c, z) < 0)
			return -1;
		const double rz1 = dc_dot(nc, r, z);
		const double beta = rz1 / rz;
		rz = rz1;
		for (int i = 0; i < nc; i++)
			d[i] = z[i] + beta * d[i];
	}
	return 0;
}
