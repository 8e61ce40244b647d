/* The set-up of an experiment, built from resolved parameters without a
 * solver: the sheet, the ring, where the sheet's centre sits in the ring's
 * frame (the offset), its support, and the positions a run starts from
 * (the flat sheet at load 0), and the gauge of the support's rigid modes.  The experiment (dc_experiment_create) is
 * built on one; what only needs the geometry (dcone plot, analyze,
 * export-lammps) builds a set-up alone. */
#ifndef DCONE_SETUP_H
#define DCONE_SETUP_H

#include "dcone/params.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"
#include "support/support.h"

struct dc_setup {
	struct dc_params p;           /* resolved */
	struct dc_sheet sheet;
	struct dc_ring ring;
	double off[2];                /* sheet centre in the ring frame [mm] */
	struct dc_support support;
	struct dc_gauge gauge;        /* of the support's rigid modes, at x */
	double *x;                    /* 3n: the flat sheet at load 0, ring frame */
};

/* Builds the set-up of p: its sheet, ring and offset, and the support p->support names. */
int dc_setup_build(struct dc_setup *su, const struct dc_params *p, char *err);
void dc_setup_free(struct dc_setup *su);

/* Reference position of particle i in the ring frame, lifted to height z. */
static inline void dc_setup_place(const struct dc_setup *su, int i, double z, double *xi)
{
	xi[0] = su->sheet.x0[3 * i] + su->off[0];
	xi[1] = su->sheet.x0[3 * i + 1] + su->off[1];
	xi[2] = z;
}

/* The fraction of the ring's circumference over which the flat sheet
 * reaches the circle where it meets the ring's lip (radius R_t about the
 * ring's centre): in each of the arcs of length about q0 of that circle,
 * whether a particle lies at a radius >= R_t.  Where it does not, the sheet
 * ends inside the ring's contact circle: it is held there by its edge
 * only, and the gap profile sees that arc lifted on the flat sheet. */
double dc_setup_rest_fraction(const struct dc_setup *su);

/* Adds the initial out-of-plane noise (noise, seed) to the free particles
 * of x: the same draws for every run of one seed. */
void dc_setup_add_noise(const struct dc_setup *su, double *x);

#endif /* DCONE_SETUP_H */
