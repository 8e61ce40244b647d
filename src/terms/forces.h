/* Energy terms.  Each *_compute adds -dE/dx into f (never zeroes it) and
 * returns E; each *_hessian adds d2E/dx2 into H; each *_single evaluates one
 * element.  x and f are flat double[3N].  All are pure: no globals, no I/O,
 * no allocation. */
#ifndef DCONE_FORCES_H
#define DCONE_FORCES_H

#include <math.h>

#include "dcone/ring.h"
#include "dcone/sheet.h"
#include "linalg/hessian.h"

/* The *_range kernels work in blocks of this many terms (forces.c files). */
enum { DC_TERM_BLOCK = 64 };

/* ---- stretching: E = k sum (q - q0)^2 ---------------------------------- */
double dc_stretch_compute(const struct dc_bonds *b, const double *restrict x,
                          double *restrict f);
/* The bonds [lo, hi) of b's storage order only (dc_model_eval gives each
 * thread a range and its own f). */
double dc_stretch_range(const struct dc_bonds *b, int lo, int hi,
                        const double *restrict x, double *restrict f);
/* One bond, d = x_i - x_j: returns k (|d| - q0)^2, sets g = dE/dx_i. */
double dc_stretch_single(double k, double q0, const double d[3], double g[3]);
/* The *_hessian kernels run their parallel loops on nthreads threads
 * (<= 0: OpenMP's default). */
void dc_stretch_hessian(const struct dc_bonds *b, const double *x,
                        struct dc_hess *H, int nthreads);
/* Adds each particle's stretching energy (half of each bond to each end)
 * into e[n] (never zeroes it). */
void dc_stretch_per_particle(const struct dc_bonds *b, const double *x, double *e);

/* ---- bending: E = kb sum (1 + cos theta) ------------------------------- */
double dc_bend_compute(const struct dc_triplets *t, const double *restrict x,
                       double *restrict f);
/* The triplets [lo, hi) only. */
double dc_bend_range(const struct dc_triplets *t, int lo, int hi,
                     const double *restrict x, double *restrict f);
/* One triplet, a = x_i - x_j, b = x_k - x_j: returns kb (1 + cos theta),
 * sets ga = dE/da, gb = dE/db (so dE/dx_j = -ga - gb). */
double dc_bend_single(double kb, const double a[3], const double b[3],
                      double ga[3], double gb[3]);
void dc_bend_hessian(const struct dc_triplets *t, const double *x,
                     struct dc_hess *H, int nthreads);
/* Adds each particle's bending energy (the whole triplet to its middle
 * particle) into e[n] (never zeroes it). */
void dc_bend_per_particle(const struct dc_triplets *t, const double *x, double *e);

/* ---- the contact law (the ring's and the self-contact's) --------------- */
/* phi(delta) of a penetration delta > 0 [mm] and its first two derivatives:
 *   Hooke:  phi = (k/2) delta^2                      k [N/mm]
 *   Hertz:  phi = (2/5) k delta^(5/2)                k [N/mm^1.5]
 * Hooke with a ramp w > 0: the stiffness grows linearly from 0 to k over
 * 0 < delta < w, so that it is continuous at first contact:
 *   delta < w:   phi = k delta^3 / (6 w)
 *   delta >= w:  phi = (k/2) (delta - w/2)^2 + k w^2 / 24 */
static inline double dc_contact_phi(enum dc_contact_law law, double k, double ramp,
                                    double delta, double *d1, double *d2)
{
	if (law == DC_CONTACT_HERTZ) {
		double sq = sqrt(delta);
		*d1 = k * delta * sq;
		*d2 = 1.5 * k * sq;
		return 0.4 * k * delta * delta * sq;
	}
	const double w = ramp;
	if (w > 0.0) {
		if (delta < w) {
			*d1 = 0.5 * k * delta * delta / w;
			*d2 = k * delta / w;
			return k * delta * delta * delta / (6.0 * w);
		}
		const double e = delta - 0.5 * w;
		*d1 = k * e;
		*d2 = k;
		return 0.5 * k * e * e + k * w * w / 24.0;
	}
	*d1 = k * delta;
	*d2 = k;
	return 0.5 * k * delta * delta;
}

/* ---- self-contact (terms/self.c) --------------------------------------- */
/* Pairs of particles whose rest distance is below this [mm] are lattice
 * neighbours, never in self-contact (lattice spacing q0, contact radius r:
 * docs/model.md, "Self-contact"). */
static inline double dc_self_exclusion(double q0, double r)
{
	return fmax(2.5 * q0, r + q0);
}

/* ---- ring contact (the ring's geometry and law: dcone/ring.h) ---------- */
/* Also reports, if not NULL, the number of particles in contact and the
 * largest penetration [mm].  f may be NULL: energy only. */
double dc_ring_compute(const struct dc_ring *r, int n, const double *restrict x,
                       double *restrict f, int *n_contact, double *max_pen);
/* The particles [lo, hi) only (counts and penetration of those). */
double dc_ring_range(const struct dc_ring *r, int lo, int hi, const double *restrict x,
                     double *restrict f, int *n_contact, double *max_pen);
/* One particle: returns its contact energy, adds -dE/dp into fp. */
double dc_ring_single(const struct dc_ring *r, const double p[3], double fp[3]);
void dc_ring_hessian(const struct dc_ring *r, int n, const double *x,
                     struct dc_hess *H, int nthreads);

/* ---- the ring as particles (terms/ring_particles.c) --------------------- */
/* The number of particles of spacing `spacing` [mm] on r's centre-line
 * (ceil(2 pi R_t / spacing), at least 3; 0 for spacing <= 0), and the
 * position of particle j of m. */
int dc_ring_particles_count(const struct dc_ring *r, double spacing);
void dc_ring_particle_pos(const struct dc_ring *r, int m, int j, double c[3]);
/* One sheet particle against the m particles: returns its contact energy,
 * adds -dE/dp into fp. */
double dc_ring_particles_single(const struct dc_ring *r, int m, const double p[3],
                                double fp[3]);

/* Keeping particles on the lip while they slide over it.  A particle in
 * contact carries a penetration of order 1e-4 mm on the default experiment
 * (contact_k = 3000 N/mm) while it slides over the lip by 0.01-0.1 mm in a
 * load step or a Newton step; a straight-line move of length t over a tube
 * of radius r_c lifts it off by t^2 / (2 r_c) (0.08 mm: 5e-3 mm), dozens of
 * times its penetration, so a secant predictor or a Newton step would take
 * almost every contact off the ring, and the sheet, no longer held up, has
 * an indefinite Hessian there (10-30 shifted, short Newton steps to bring
 * the contacts back).  The solver moves such a particle along the tube's
 * normal instead, a move along the surface to second order.
 *
 * dc_ring_normal: the distance of p from the centre-line [mm] and its
 * outward unit normal n (may be NULL); returns 0 if p is out of reach. */
int dc_ring_normal(const struct dc_ring *r, const double p[3], double *dist, double n[3]);
/* Moves p along the tube's normal through p to distance dist > 0 [mm] from
 * the centre-line. */
void dc_ring_place(const struct dc_ring *r, double p[3], double dist);

#endif /* DCONE_FORCES_H */
