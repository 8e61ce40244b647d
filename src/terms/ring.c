/* Ring contact: frictionless repulsion between sheet particles and a rigid
 * torus about the z axis (centre-line radius R_t at height z_t).  With r the
 * distance of a particle from the centre-line and delta = reach - r > 0:
 *   Hooke:  E = (k/2) delta^2          [mJ], k in N/mm
 *   Hertz:  E = (2/5) k delta^(5/2)    [mJ], k in N/mm^1.5
 * Hooke with a ramp w > 0 (forces.h): the stiffness grows linearly from 0
 * to k over 0 < delta < w, so that it is continuous at first contact:
 *   delta < w:   E = k delta^3 / (6 w)
 *   delta >= w:  E = (k/2) (delta - w/2)^2 + k w^2 / 24 */
#include <math.h>

#include "core/parallel.h"
#include "terms/forces.h"

/* phi(delta) and its first two derivatives with respect to delta. */
static inline double contact_law(const struct dc_ring *r, double delta,
                                 double *d1, double *d2)
{
	if (r->law == DC_CONTACT_HERTZ) {
		double sq = sqrt(delta);
		*d1 = r->k * delta * sq;
		*d2 = 1.5 * r->k * sq;
		return 0.4 * r->k * delta * delta * sq;
	}
	const double w = r->ramp;
	if (w > 0.0) {
		if (delta < w) {
			*d1 = 0.5 * r->k * delta * delta / w;
			*d2 = r->k * delta / w;
			return r->k * delta * delta * delta / (6.0 * w);
		}
		const double e = delta - 0.5 * w;
		*d1 = r->k * e;
		*d2 = r->k;
		return 0.5 * r->k * e * e + r->k * w * w / 24.0;
	}
	*d1 = r->k * delta;
	*d2 = r->k;
	return 0.5 * r->k * delta * delta;
}

/* Geometry of one particle: s = in-plane radius, u = s - R_t, w = z - z_t,
 * dist = sqrt(u^2 + w^2).  Returns 0 if out of reach.  Most particles are
 * far from the ring: they are turned away on z and on s^2 before any square
 * root, by bounds widened by 1e-12 so that the exact tests below decide
 * every case near the edge (the result is that of the exact tests alone). */
static inline int ring_geom(const struct dc_ring *r, const double p[3], double *s,
                            double *u, double *w, double *dist)
{
	*w = p[2] - r->z_t;
	if (fabs(*w) >= r->reach)
		return 0;
	const double s2 = p[0] * p[0] + p[1] * p[1];
	const double lo = r->R_t - r->reach, hi = r->R_t + r->reach;
	if ((lo > 0.0 && s2 < lo * lo * (1.0 - 1e-12)) || s2 > hi * hi * (1.0 + 1e-12))
		return 0;
	*s = sqrt(s2);
	*u = *s - r->R_t;
	if (fabs(*u) >= r->reach)
		return 0;
	*dist = sqrt(*u * *u + *w * *w);
	return *dist < r->reach && *s > 0.0;
}

int dc_ring_normal(const struct dc_ring *r, const double p[3], double *dist, double n[3])
{
	double s, u, w, d;
	if (!ring_geom(r, p, &s, &u, &w, &d) || !(d > 0.0))
		return 0;
	*dist = d;
	if (n) {
		n[0] = u / d * p[0] / s;
		n[1] = u / d * p[1] / s;
		n[2] = w / d;
	}
	return 1;
}

void dc_ring_place(const struct dc_ring *r, double p[3], double dist)
{
	double s = sqrt(p[0] * p[0] + p[1] * p[1]);
	double u = s - r->R_t, w = p[2] - r->z_t;
	double d = sqrt(u * u + w * w);
	if (!(s > 0.0) || !(d > 0.0) || !(dist > 0.0))
		return;
	double g = dist / d, sn = r->R_t + g * u;
	p[0] *= sn / s;
	p[1] *= sn / s;
	p[2] = r->z_t + g * w;
}

double dc_ring_single(const struct dc_ring *r, const double p[3], double fp[3])
{
	double s, u, w, dist;
	if (!ring_geom(r, p, &s, &u, &w, &dist))
		return 0.0;
	double d1, d2;
	double E = contact_law(r, r->reach - dist, &d1, &d2);
	/* dE/dp = -phi'(delta) n, n = d(dist)/dp = (u/dist e_s, w/dist) */
	double cn = d1 / dist;
	fp[0] += cn * u * p[0] / s;
	fp[1] += cn * u * p[1] / s;
	fp[2] += cn * w;
	return E;
}

double dc_ring_range(const struct dc_ring *r, int lo, int hi, const double *restrict x,
                     double *restrict f, int *n_contact, double *max_pen)
{
	double E = 0.0, pen = 0.0;
	int nc = 0;
	for (int i = lo; i < hi; i++) {
		double s, u, w, dist;
		if (!ring_geom(r, x + 3 * i, &s, &u, &w, &dist))
			continue;
		double delta = r->reach - dist;
		double d1, d2;
		E += contact_law(r, delta, &d1, &d2);
		if (f) {
			double cn = d1 / dist;
			f[3 * i] += cn * u * x[3 * i] / s;
			f[3 * i + 1] += cn * u * x[3 * i + 1] / s;
			f[3 * i + 2] += cn * w;
		}
		nc++;
		if (delta > pen)
			pen = delta;
	}
	if (n_contact)
		*n_contact = nc;
	if (max_pen)
		*max_pen = pen;
	return E;
}

double dc_ring_compute(const struct dc_ring *r, int n, const double *restrict x,
                       double *restrict f, int *n_contact, double *max_pen)
{
	return dc_ring_range(r, 0, n, x, f, n_contact, max_pen);
}

/* E = phi(reach - dist(s(x, y), z)).  With n = grad dist,
 *   Hdist = J^T [[w^2, -u w], [-u w, u^2]] J / dist^3 + (u/dist) (I2 - e e^T)/s
 * (J maps (x, y, z) to (s, z), e the in-plane unit radial vector), and
 *   H = phi'' n n^T - phi' Hdist. */
void dc_ring_hessian(const struct dc_ring *r, int n, const double *x,
                     struct dc_hess *H)
{
#pragma omp parallel for schedule(static) if (n >= DC_PAR_MIN)
	for (int i = 0; i < n; i++) {
		if (H->dof[i] < 0)
			continue;
		const double *p = x + 3 * i;
		double s, u, w, dist;
		if (!ring_geom(r, p, &s, &u, &w, &dist))
			continue;
		double d1, d2;
		contact_law(r, r->reach - dist, &d1, &d2);
		double e[2] = { p[0] / s, p[1] / s };
		double nn[3] = { u / dist * e[0], u / dist * e[1], w / dist };
		double d3 = dist * dist * dist;
		/* (s, z) second derivatives of dist */
		double Hss = w * w / d3, Hsz = -u * w / d3, Hzz = u * u / d3;
		double J[2][3] = { { e[0], e[1], 0.0 }, { 0.0, 0.0, 1.0 } };
		double Hsz2[2][2] = { { Hss, Hsz }, { Hsz, Hzz } };
		double B[9];
		for (int a = 0; a < 3; a++)
			for (int c = 0; c < 3; c++) {
				double hd = 0.0;
				for (int m = 0; m < 2; m++)
					for (int q = 0; q < 2; q++)
						hd += J[m][a] * Hsz2[m][q] * J[q][c];
				if (a < 2 && c < 2)
					hd += (u / dist) * ((a == c) - e[a] * e[c]) / s;
				B[3 * a + c] = d2 * nn[a] * nn[c] - d1 * hd;
			}
		dc_hess_add_diag(H, i, B);
	}
}
