/* The discrete sheet: a triangular lattice filling a disk, its bonds, its
 * collinear triplets and its clamped particles. */
#ifndef DCONE_SHEET_H
#define DCONE_SHEET_H

#include "dcone/dcone.h"
#include "dcone/params.h"

/* Nearest-neighbour bonds.  Stretching energy (paper's Eq. 1):
 *   E_s = k * sum_b (|x_i - x_j| - q0)^2,   k = (sqrt(3)/4) E h  [N/mm]. */
struct dc_bonds {
	int n;          /* number of bonds */
	int *ij;        /* 2n particle indices */
	double k;       /* stiffness [N/mm] (no 1/2 in front) */
	double q0;      /* rest length [mm] */
	int ncolor;     /* bonds sorted by colour: no two bonds of one colour */
	int *color_start; /* share a particle; colour c is [start[c], start[c+1]) */
	int *ij_forces; /* the same bonds in the force kernels' order (see
	                   dc_force_order); NULL: ij's */
};

/* Collinear triplets (i, j, k), j the middle particle.  Bending energy:
 *   E_b = kb * sum_t (1 + cos theta_ijk),  kb = E h^3 / (8 sqrt(3))  [mJ],
 * theta the angle at j between x_i - x_j and x_k - x_j (pi when flat). */
struct dc_triplets {
	int n;
	int *ijk;       /* 3n particle indices, middle one second */
	double k;       /* prefactor [mJ] */
	int ncolor;
	int *color_start;
	int *ijk_forces; /* the same triplets in the force kernels' order; NULL: ijk's */
};

/* Geometry of the lattice. */
struct dc_sheet_params {
	double R_p;     /* sheet radius [mm] */
	double q0;      /* lattice spacing [mm] */
	double R_c;     /* clamp radius [mm]; 0 = centre particle only */
	double E;       /* Young's modulus [MPa] */
	double h;       /* thickness [mm] */
	double stretch_factor; /* multiplies the Eq. 1 stretching constant (1) */
	double bend_factor;    /* multiplies the Eq. 1 bending constant (1) */
};

struct dc_sheet {
	int n;              /* particles */
	double *x0;         /* reference positions, 3n, sheet centre at origin, z = 0 */
	double *r0;         /* reference radius from the sheet centre [mm], n */
	double *phi0;       /* reference polar angle [rad], n */
	int *ia, *ib;       /* lattice coordinates: x = (ia + ib/2) q0, y = ib sqrt(3)/2 q0 */
	unsigned char *clamped; /* 1 for clamped particles, n */
	int n_clamped;
	int centre;         /* index of the centre particle */
	struct dc_bonds bonds;
	struct dc_triplets trip;
	struct dc_sheet_params p;
};

/* The largest R_p/q0 that dc_sheet_build takes: DC_SHEET_RATIO_MAX
 * (dcone/params.h, whose rules refuse a larger one). */

/* Builds the lattice of every site with |site| <= R_p (1e-9 q0 slack), one
 * lattice direction along +x, a particle at the origin.  Clamped: every site
 * with |site| <= R_c (the centre alone when R_c = 0).  Returns DC_EINVAL
 * with a message for a bad geometry. */
int dc_sheet_build(struct dc_sheet *s, const struct dc_sheet_params *p, char *err);
void dc_sheet_free(struct dc_sheet *s);

/* The lattice's triangles: every three particles that are pairwise
 * nearest neighbours, (ia, ib) (ia+1, ib) (ia, ib+1) pointing up and
 * (ia, ib) (ia, ib+1) (ia-1, ib+1) pointing down, each counterclockwise
 * seen from +z in the reference sheet (normal +z), in the order of their
 * lowest vertex (the first).
 * *tri (3 * *ntri particle indices, malloc'd, free()) and *ntri get them;
 * DC_ENOMEM with a message if memory runs out. */
int dc_sheet_triangles(const struct dc_sheet *s, int **tri, int *ntri, char *err);

/* Greedy colouring of terms (each a tuple of `arity` particle indices) so
 * that no two terms of one colour share a particle; reorders idx in place
 * by colour and returns the colour starts (ncolor + 1 entries, malloc'd). */
int dc_color_terms(int *idx, int nterm, int arity, int npart,
                   int *ncolor, int **color_start);

/* The force kernels' order of terms (each a tuple of `arity` particle
 * indices; key particle: the lower of a bond's two, a triplet's middle one):
 * by key particle, ties in idx's order.  The lattice numbers particles row
 * by row, so consecutive terms touch nearby particles and a contiguous
 * share of the terms (a thread's) touches about its own share of the
 * particles; the colour order makes every colour sweep all of them.
 * Measured (bench_kernels, docs/performance.md): 134-137 -> 36-48 ms per
 * evaluation on a sheet of 1e6 particles, the default sheet's unchanged
 * within the noise; damped MD on 2 threads 1.37 -> 1.68 times one (medians
 * of 3).  *out: a malloc'd copy. */
int dc_force_order(const int *idx, int nterm, int arity, int **out);

#endif /* DCONE_SHEET_H */
