/* Negative curvature and the escape along it (negcurv.h). */
#include <math.h>
#include <string.h>

#include "core/rng.h"
#include "solve/negcurv.h"

double dc_negcurv_direction(struct dc_chol *c, const struct dc_csc *H, double *dir,
                            double *tmp, double *b, int from_dir, unsigned long *rng)
{
	const int nc = H->ncol;
	if (!from_dir || !(dc_dot(nc, dir, dir) > 0.0))
		for (int k = 0; k < nc; k++)
			dir[k] = dc_rng_uniform(rng) - 0.5;
	double nrm = sqrt(dc_dot(nc, dir, dir));
	for (int k = 0; k < nc; k++)
		dir[k] /= nrm;
	double est_prev = 0.0;
	for (int it = 0; it < 40; it++) {
		memcpy(b, dir, (size_t)nc * sizeof *b);
		if (dc_chol_solve(c, b) < 0)
			return 0.0;
		const double rho = dc_dot(nc, dir, b);
		nrm = sqrt(dc_dot(nc, b, b));
		for (int k = 0; k < nc; k++)
			dir[k] = b[k] / nrm;
		const double est = 1.0 / rho - dc_chol_shift(c);
		if (it >= 3 && est < 0.0 && fabs(est - est_prev) <= 0.01 * fabs(est))
			break;
		est_prev = est;
	}
	dc_csc_mul(H, dir, tmp);
	return dc_dot(nc, dir, tmp);
}

/* d turned so that g does not oppose it. */
static void along(double *d, const double *g, int nc)
{
	if (dc_dot(nc, g, d) < 0.0)
		for (int k = 0; k < nc; k++)
			d[k] = -d[k];
}

int dc_negcurv_escape(const struct dc_line *l, double *d, const double *g, int nc, double md,
                      double max_step, double e0)
{
	along(d, g, nc);
	const double tmax = max_step / md;
	double best = 0.0;
	for (double t = tmax / 1073741824.0; t <= tmax * (1.0 + 1e-12); t *= 2.0) {
		double e, push;
		if (l->at(l->ctx, t, &e, &push) != 0)
			break;
		if (!(push > 0.0) || e > e0 + 1e-12 * fabs(e0))
			break;
		best = t;
	}
	if (best == 0.0)
		return 0;
	double e;
	return l->at(l->ctx, best, &e, NULL) == 0;
}

int dc_negcurv_leave(const struct dc_line *l, double *d, const double *g, int nc, double md,
                     double max_step, double e0)
{
	along(d, g, nc);
	for (double step = max_step; step > 1e-6 * max_step; step *= 0.5)
		for (int sgn = 1; sgn >= -1; sgn -= 2) {
			double e;
			if (l->at(l->ctx, sgn * step / md, &e, NULL) == 0 &&
			    e < e0 - 1e-12 * fabs(e0))
				return 1;
		}
	return dc_negcurv_escape(l, d, g, nc, md, max_step, e0);
}
