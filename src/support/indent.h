/* The rigid, frictionless indenter of support = indent (indent.c) and its
 * contact law, which the indenter's energy term (src/terms/indenter.c) sums
 * over the sheet and the support reads its force from.
 *
 * A sphere of radius R [mm] on the ring's axis, its top at the travel d
 * [mm]: centre C = (0, 0, d - R) in the ring frame, so the flat sheet at
 * z = 0 touches it at d = 0 and it pushes the sheet up through the ring as
 * d grows.  A particle at distance r < R from C is in contact, its
 * penetration delta = R - r, and (LAMMPS's fix indent, sphere style, with
 * its K):
 *   E = (K/3) delta^3        [mJ], K [N/mm^2],
 * a force K delta^2 along the outward normal.  R = 0 is a point indenter:
 * a force on the sheet's centre particle alone, along z, delta = d - z_c
 * (LAMMPS: fix indent, plane style, on that particle's group), the bonds
 * free to bend through it. */
#ifndef DCONE_SUPPORT_INDENT_H
#define DCONE_SUPPORT_INDENT_H

#include <math.h>

struct dc_indenter {
	double R;          /* radius [mm]; 0: a point force on particle centre */
	double K;          /* stiffness [N/mm^2] */
	double d;          /* travel [mm] */
	int centre;        /* the sheet's centre particle */
};

/* The energy of a particle at p (3) [mJ], 0 out of contact; into g its
 * force -dE/dp added, into *dEdd the energy's derivative with respect to
 * the travel [N] (the force the particle puts on the indenter), into *pen
 * its penetration [mm].  For the point indenter p is the centre particle. */
static inline double dc_indenter_single(const struct dc_indenter *in, const double p[3],
                                        double g[3], double *dEdd, double *pen)
{
	*dEdd = 0.0;
	*pen = 0.0;
	if (in->R == 0.0) {
		const double del = in->d - p[2];
		if (!(del > 0.0))
			return 0.0;
		g[2] += in->K * del * del;
		*dEdd = in->K * del * del;
		*pen = del;
		return in->K * del * del * del / 3.0;
	}
	const double u[3] = { p[0], p[1], p[2] - (in->d - in->R) };
	const double r2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
	if (!(r2 < in->R * in->R))
		return 0.0;
	const double r = sqrt(r2), del = in->R - r;
	if (!(r > 0.0))
		return in->K * del * del * del / 3.0;   /* at the centre: no direction */
	const double fn = in->K * del * del / r;
	for (int a = 0; a < 3; a++)
		g[a] += fn * u[a];
	*dEdd = fn * u[2];
	*pen = del;
	return in->K * del * del * del / 3.0;
}

/* Its Hessian block d2E/dp2 (row-major 3x3) at p, zero out of contact:
 * K (2 delta n n^T - delta^2 (I - n n^T) / r) for the sphere (n = u / r),
 * 2 K delta e_z e_z^T for the point. */
static inline void dc_indenter_block(const struct dc_indenter *in, const double p[3],
                                     double B[9])
{
	for (int k = 0; k < 9; k++)
		B[k] = 0.0;
	if (in->R == 0.0) {
		const double del = in->d - p[2];
		if (del > 0.0)
			B[8] = 2.0 * in->K * del;
		return;
	}
	const double u[3] = { p[0], p[1], p[2] - (in->d - in->R) };
	const double r2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
	if (!(r2 < in->R * in->R))
		return;
	const double r = sqrt(r2), del = in->R - r;
	if (!(r > 0.0))
		return;
	const double a = 2.0 * in->K * del, b = in->K * del * del / r;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			const double nn = u[i] * u[j] / r2;
			B[3 * i + j] = a * nn - b * ((i == j) - nn);
		}
}

#endif /* DCONE_SUPPORT_INDENT_H */
