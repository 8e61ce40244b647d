/* Keeping particles on the ring's lip while they slide over it.
 *
 * A particle in contact with the torus (forces.h) carries a penetration of
 * order 1e-4 mm on the default experiment (contact_k = 3000 N/mm), while it
 * slides tangentially over the lip by 0.01-0.1 mm in a load step or a
 * Newton step.  A straight-line move of length t over a tube of radius
 * r_c lifts it off by t^2 / (2 r_c) (0.08 mm: 5e-3 mm), dozens of times
 * its penetration, so a secant predictor or a Newton step takes almost
 * every contact off the ring; the sheet, held up by the ring, then has an
 * indefinite Hessian there, and Newton needs 10-30 shifted, short steps to
 * bring the contacts back one batch at a time.  These helpers move a
 * particle along the normal of the tube instead, to a given distance from
 * its centre-line, which is a move along the surface to second order. */
#ifndef DCONE_RING_TRACK_H
#define DCONE_RING_TRACK_H

#include <math.h>

#include "dcone/forces.h"

/* Distance of p from the ring's centre-line [mm], and its outward unit
 * normal n (may be NULL); returns 0 if p is out of reach (no contact). */
static inline int dc_ring_track_normal(const struct dc_ring *r, const double p[3],
                                       double *dist, double n[3])
{
	double s = sqrt(p[0] * p[0] + p[1] * p[1]);
	double u = s - r->R_t, w = p[2] - r->z_t;
	double d = sqrt(u * u + w * w);
	if (!(d < r->reach) || !(s > 0.0) || !(d > 0.0))
		return 0;
	*dist = d;
	if (n) {
		n[0] = u / d * p[0] / s;
		n[1] = u / d * p[1] / s;
		n[2] = w / d;
	}
	return 1;
}

/* Moves p along the tube's normal through p to distance dist [mm] > 0
 * from the centre-line. */
static inline void dc_ring_track_place(const struct dc_ring *r, double p[3], double dist)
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

#endif /* DCONE_RING_TRACK_H */
