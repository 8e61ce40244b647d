#ifndef DCONE_RING_H
#define DCONE_RING_H

#include "dcone/params.h"

/* The ring of the experiment: a rigid torus about the z axis: centre-line radius R_t in the
 * plane z = z_t, reach r_c = lip radius + particle contact radius.  A
 * particle at distance r from the centre-line penetrates delta = r_c - r.
 *   Hooke:  E = (k/2) delta^2          k [N/mm]
 *   Hertz:  E = (2/5) k delta^(5/2)    k [N/mm^1.5]
 * Hooke with ramp w > 0: E = k delta^3/(6w) for delta < w, then
 * (k/2)(delta - w/2)^2 + k w^2/24 (E, force and stiffness continuous).
 */
/* enum dc_contact_law: dcone/params.h */

struct dc_ring {
	double R_t;     /* centre-line radius [mm] */
	double z_t;     /* centre-line height [mm] */
	double reach;   /* lip radius + particle contact radius [mm] */
	double k;       /* stiffness, see law */
	enum dc_contact_law law;
	double ramp;    /* Hooke only: the stiffness ramps from 0 to k over
	                   0 < delta < ramp [mm] (0: a step at first contact) */
};

#endif /* DCONE_RING_H */
