/* Analysis of equilibrium shapes: wrinkles, profiles, cones and the events
 * of a run.  Every function is pure: it reads flat arrays (x is the current
 * 3n positions, in the lab frame: ring axis = z axis, sheet centre offset in
 * the plane), writes caller-provided buffers or structs, never prints.
 *
 * Frames.  Wrinkles and profiles are measured in the sheet's reference polar
 * frame (r0, phi0 of struct dc_sheet, about the sheet centre): the height of
 * the material point that sat at (r cos phi, r sin phi) in the flat sheet.
 * Cones are measured about the ring axis (the angle atan2(y, x) of current
 * positions), because the ring is what a cone lifts off. */
#ifndef DCONE_ANALYSIS_H
#define DCONE_ANALYSIS_H

#include "dcone/params.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"

/* ---- the reference triangulation --------------------------------------
 * Lattice coordinates (ia, ib) -> particle index, so that a field can be
 * interpolated at any reference point.  The only allocating object here:
 * build it once per sheet. */
struct dc_lattice_map {
	int ia_min, ib_min, na, nb; /* box of lattice coordinates */
	int *id;                    /* na*nb, particle index or -1 */
	double q0;                  /* lattice spacing [mm] */
};
int dc_lattice_map_build(struct dc_lattice_map *m, const struct dc_sheet *s, char *err);
void dc_lattice_map_free(struct dc_lattice_map *m);

/* Current position (3 components, from x, 3n) of the material point at the
 * reference point (px, py) [mm, sheet frame], by barycentric (linear)
 * interpolation on the reference lattice triangle that contains it.  Linear
 * interpolation is exact for affine fields and errs by at most
 * M q0^2 / 6 for a field whose second derivatives are bounded by M (the
 * largest of sum_i w_i |p - v_i|^2 over an equilateral triangle of side q0
 * is q0^2/3, at the centroid), with no bias from the lattice's 6-fold
 * arrangement of sites, unlike averaging the particles of a thin annulus.
 * Returns 0, or -1 (out untouched) if a vertex of that triangle is not in
 * the sheet (p within about q0 of the edge or outside). */
int dc_interp_position(const struct dc_lattice_map *m, const double *x, double px,
                       double py, double out[3]);

/* Circumferential profile: z[k] = height at reference radius r [mm] and
 * angle phi_k = -pi + 2 pi k / nphi.  Radial profile: z[k] = height along
 * the reference ray phi [rad] at r_k = r_lo + (r_hi - r_lo) k / (nr - 1)
 * (r_k = r_lo if nr = 1).  Points outside the sheet get NAN.  Both return
 * the number of NAN samples (0 when the curve lies inside R_p - q0). */
int dc_profile_circle(const struct dc_lattice_map *m, const double *x, double r,
                      int nphi, double *z);
int dc_profile_ray(const struct dc_lattice_map *m, const double *x, double phi,
                   double r_lo, double r_hi, int nr, double *z);

/* ---- wrinkles ----------------------------------------------------------
 * z(phi) on the reference circle of radius r, sampled at nphi equally spaced
 * angles (dc_profile_circle), and its discrete Fourier amplitudes
 *   A_n = |(2/nphi) sum_k z_k exp(i n phi_k)|,  n = 1..n_max,
 *   A_0 = mean z.
 * z = A cos(n phi + c) gives A_n = A exactly while nphi > 2 n.
 * n_w is the n in 2..n_max with the largest A_n, or 0 when that A_n is below
 * amp_min.  Excluded: n = 0 (the axisymmetric deflection, the largest part
 * of z) and n = 1 (the tilt: the sheet centre is offset from the ring axis,
 * so the height on a circle about the sheet centre has a first harmonic of
 * order offset * dz/dr without any wrinkle).
 * amp_min = h/10: above the floor of the modes n >= 2 in the axisymmetric
 * state (default case, eps <= 0.015: at most 0.0031 mm = h/24, mostly
 * n = 2), well below the amplitudes at which wrinkles matter (the first
 * wrinkles reach h/10 at eps = 0.02 there and about h by eps = 0.05), so
 * the onset is delayed by at most a load step or two; the spectrum is
 * returned for any other choice. */
struct dc_wrinkle_opts {
	double r;       /* reference radius of the circle [mm]; default 2 R_p / 3 (paper's Fig. 4a) */
	int nphi;       /* samples on the circle; default ceil(4 pi r / q0) (2 per lattice spacing), at least 64 */
	int n_max;      /* largest mode; default floor(2 pi r / (4 q0)): a wave needs >= 4 lattice spacings */
	double amp_min; /* smallest A_n that counts as wrinkles [mm]; default h / 10 */
};
void dc_wrinkle_opts_default(struct dc_wrinkle_opts *o, double R_p, double q0, double h);

struct dc_wrinkles {
	int n_w;        /* dominant mode in 2..n_max, 0 if its amplitude < amp_min */
	int n_dom;      /* dominant mode in 2..n_max whatever its amplitude */
	double amp;     /* A_{n_dom} [mm] */
	double mean;    /* A_0: mean height on the circle [mm] */
	double tilt;    /* A_1 [mm] */
};

/* spectrum (n_max + 1 doubles, may be NULL) receives A_0..A_n_max; work
 * holds nphi doubles.  Returns DC_EINVAL with a message for bad options or
 * a circle that leaves the sheet. */
int dc_wrinkles_measure(const struct dc_lattice_map *m, const double *x,
                        const struct dc_wrinkle_opts *o, double *work,
                        double *spectrum, struct dc_wrinkles *w, char *err);

/* The same analysis of given samples z[0..nphi-1] at phi_k = -pi + 2 pi k/nphi. */
int dc_wrinkles_spectrum(int nphi, const double *z, const struct dc_wrinkle_opts *o,
                         double *spectrum, struct dc_wrinkles *w, char *err);

/* ---- cones ---------------------------------------------------------------
 * A cone is an arc of the ring that the sheet has lifted off; its half-angle
 * is theta_c = (angular width of the arc) / 2 (the paper: 2 theta_c = 2 s_c / r,
 * measured "between particles that contact the ring").  Angles about the
 * ring axis, in [-pi, pi).
 *
 * Two ways to find the touching points:
 *
 *  dc_cones_from_contacts: the paper's literal rule, from a boolean per
 *    particle (dc_ring_contact_mask).  On a lattice the contact set is
 *    sparse: only particles within sqrt(2 reach delta) of the tangency line
 *    touch, so early in a run (eps = 0.005, default case) 22 particles touch
 *    with gaps of up to 12.8 q0/R_t between them although the sheet is
 *    axisymmetric.  Use it with a contact tolerance (tol > 0 widens the
 *    band), or only when the contact line is dense.
 *
 *  dc_ring_gap_profile + dc_cones_from_gap (recommended): the separation
 *    g(phi) between the ring's surface and the sheet's triangulated
 *    mid-surface, sampled on every triangle near the ring, so it does not
 *    depend on where the lattice sites fall.  The sheet touches where
 *    g <= touch; a lifted arc is a run of bins with g > touch whose largest
 *    g exceeds lift_min (hysteresis: the arc's ends are where the sheet
 *    touches again, its existence is decided by its depth).
 *
 * Measured (default case, eps = 0.005 .. 0.05, axisymmetric then wrinkled
 * with n_w = 4 and amplitude up to about h): the gap profile stays within
 * [-0.014, +0.003] mm, every bin touching, no arc; the literal contact rule
 * with tol = 0 finds 14-23 spurious "cones" at every step, with tol = h/3
 * 4, with tol >= 2h/3 none.
 *
 * Wrinkles do not lift the sheet off the ring: the wrinkled state keeps a
 * full contact circle (the wrinkles live in the free annulus outside the
 * ring, with a node at the contact line; the line load is modulated but
 * stays positive).  What a wrinkle can do on the lattice is take a few
 * particles out of contact or lift the surface by a fraction of h where the
 * line load is low; lift_min = h (a cone's lifted arc is deeper than the
 * sheet is thick) keeps that out of the gap profile, and contact_gap_min
 * keeps gaps of one or two missing particles out of the contact count.
 *
 * Major cones and narrow sectors: a lifted arc is narrow when its half-angle
 * is below narrow_frac times the largest half-angle in the same state, or
 * below narrow_abs.  The major cones of one state have similar sizes (the
 * paper: additional cones adopt the size of the first); the narrow sectors
 * that open between them at large eps (the paper's "additional, smaller
 * cones", PHYSICS-NOTES) are much smaller and shallower.  Measured on the
 * default case (docs/validation.md, a run with a snapshot at every step,
 * eps 0 to 1): no narrow arc before eps = 0.73; from there on arcs of
 * half-angle 0.060-0.144 rad, lifted 0.076-0.34 mm, open between the major
 * cones; in every state the narrow arcs are at most 0.36 of the largest
 * and the major cones at least 0.74 of it.  narrow_frac = 1/2 sits between
 * with a factor of 1.4 either way (the earlier 1/4 counted some of those
 * sectors as cones, N_max 6).  narrow_abs defaults to 0
 * (set it to 0.1 rad, say, to force an absolute cut).  A
 * single lifted arc is always major. */
struct dc_cone_opts {
	double contact_gap_min; /* dc_cones_from_contacts: smallest lifted arc [rad]; default 3 q0 / R_t */
	double gap_min;     /* dc_cones_from_gap: smallest lifted arc [rad]; default q0 / R_t */
	double touch;       /* gap profile: the sheet touches where g <= touch [mm]; default h/4 */
	double lift_min;    /* gap profile: a lifted arc's largest g must exceed this [mm]; default h */
	double narrow_frac; /* narrow if half-angle < narrow_frac * largest; default 1/2 */
	double narrow_abs;  /* narrow if half-angle < narrow_abs [rad]; default 0 */
};
/* q0 lattice spacing, R_t the ring's centre-line radius [mm], h thickness.
 * contact_gap_min = 3 q0 / R_t: neighbouring touching particles along a
 * dense contact line are about q0 / R_t apart (one lattice spacing), so a
 * gap of more than 3 spacings means at least two particles in a row left
 * the ring.  gap_min = q0 / R_t: the gap profile does not depend on where
 * the sites fall (its floor is set by touch and lift_min), so it resolves
 * arcs down to about a lattice spacing; that keeps the narrow sectors
 * (half-angles of a few hundredths of a radian, i.e. 1-3 q0 / R_t wide)
 * visible, which 3 q0 / R_t would drop. */
void dc_cone_opts_default(struct dc_cone_opts *o, double q0, double R_t, double h);

struct dc_cone {
	double centre;     /* angle of the arc's middle about the ring axis [rad] */
	double half_angle; /* theta_c [rad] */
	double lo, hi;     /* the touching angles that bound the arc (hi may exceed pi) [rad] */
	double lift;       /* largest separation from the ring in the arc [mm] (INFINITY: the
	                      sheet is farther than the search band; NAN: not measured) */
	int major;         /* 1 major cone, 0 narrow sector */
};

struct dc_cone_set {
	int n_touch;       /* touching particles or touching bins */
	int n_arcs;        /* lifted arcs found (all stored only if <= cap) */
	int n_major;       /* = n_cones */
	int n_narrow;
	double theta_mean; /* mean half-angle of the major cones (NAN if none) [rad] */
	double theta_max;  /* largest half-angle (NAN if none) [rad] */
};

/* contact[i] = 1 if particle i is within reach + tol of the ring's
 * centre-line (tol = 0: exactly the particles to which dc_ring_single gives
 * a nonzero energy).  Returns the count. */
int dc_ring_contact_mask(const struct dc_ring *r, int n, const double *x, double tol,
                         unsigned char *contact);

/* Lifted arcs from touching particles.  work: n doubles.  Arcs are stored
 * in cone[0..min(n_arcs, cap)-1], ordered by centre.  No touching particle,
 * or a gapless contact line: no cone.  A single touching particle: one arc
 * of width 2 pi (half-angle pi) centred opposite it. */
int dc_cones_from_contacts(int n, const double *x, const unsigned char *contact,
                           const struct dc_cone_opts *o, double *work,
                           struct dc_cone *cone, int cap, struct dc_cone_set *res,
                           char *err);

/* g[b] for nbin bins of angle about the ring axis, bin b = [-pi + 2 pi b/nbin,
 * -pi + 2 pi (b+1)/nbin): the smallest separation (distance to the ring's
 * centre-line minus reach, negative = penetration) [mm] over points of the
 * sheet's triangulated mid-surface in that bin, sampled at spacing q0/4 on
 * each lattice triangle with a vertex within reach + 2 q0 of the
 * centre-line; INFINITY for a bin with no such point.  Default nbin:
 * ceil(4 pi R_t / q0) (bins of q0/2 at the ring).
 *
 * The angle that bins a sample is its angle about the ring's axis in x
 * (x_ref NULL), or, with x_ref the reference positions (3n, the flat sheet,
 * centre at the origin), the polar angle of the same material point in the
 * flat sheet: where marks made at the contact line fall once the sheet is
 * flattened again, the measure of the paper's experiments (2 theta_c =
 * 2 s_c / r on the flattened sheet).  The two differ by the sheet's
 * in-plane motion: a rigid rotation shifts the first and not the second,
 * and the material drawn inward towards the ring spreads over a wider
 * material angle in a lifted arc than it spans at the ring (the two:
 * enum dc_cone_angle, dcone/params.h). */
int dc_ring_gap_profile(const struct dc_lattice_map *m, const struct dc_ring *r,
                        const double *x, const double *x_ref, int nbin, double *g,
                        char *err);

/* Lifted arcs from a gap profile (see above).  All bins touching: no cone;
 * no bin touching: no cone either (the sheet is off the ring: n_touch = 0). */
int dc_cones_from_gap(int nbin, const double *g, const struct dc_cone_opts *o,
                      struct dc_cone *cone, int cap, struct dc_cone_set *res,
                      char *err);

/* ---- events of a run -------------------------------------------------------
 * Input per step k = 0..nstep-1: eps[k], force[k] [N], n_cones[k] (major
 * cones), optionally the cone lists (cone_start: nstep + 1 offsets into
 * cones[], major and narrow ones; NULL for none) and n_w[k] (NULL for none).
 * An event is every k >= 1 with n_cones[k] != n_cones[k-1].  The new cones
 * of an event are the major cones of step k not matched to a major cone of
 * step k-1; matching pairs cones greedily by increasing circular distance
 * of their centres, a pair being allowed while that distance is below the
 * larger of the two half-angles (each centre within the other's arc). */
struct dc_event {
	int step;                 /* k (the first step with the new count) */
	double eps;               /* eps[k] */
	double force_before;      /* force[k-1] [N] */
	double force_after;       /* force[k] [N] */
	int n_before, n_after;    /* n_cones[k-1], n_cones[k] */
	int n_new;                /* unmatched major cones of step k (-1 without lists) */
	double centre, theta_c;   /* the widest unmatched cone (NAN if none) [rad] */
	double eps_unstable;      /* eps at which the branch of step k-1 was lost,
	                             from the solver (NAN here; the caller fills it) */
};

/* First cone: k1 = first step with n_cones > 0.  F_c = the largest force
 * over steps 0..k1-1 (the peak the force reaches on the branch without a
 * cone; in a quasi-static run it is force[k1-1], the last equilibrium
 * before the snap), eps_c its eps.  eps_first = eps[k1] brackets the snap. */
struct dc_summary {
	int n_events;
	int first_step;           /* k1, -1 if no cone ever forms */
	double F_c, eps_c;        /* [N], [-]; NAN if no cone */
	int F_c_step;
	double eps_first;         /* eps[k1] */
	double drop_first;        /* force[k1-1] - force[k1] [N] */
	int N_max;                /* largest n_cones */
	int n_cones_end;          /* n_cones[nstep-1] */
	int w_step;               /* first step with n_w > 0, -1 if none (or no n_w) */
	double eps_w;             /* its eps, NAN if none */
	int n_w_onset;            /* n_w[k1-1] (last before the first cone), -1 if unknown */
	double theta_c_first;     /* mean half-angle of the major cones at k1 [rad] */
	double theta_c;           /* mean half-angle of the major cones at the last step [rad] */
	int n_narrow_max;         /* most narrow sectors at any step (-1 without lists) */
};

/* ev receives the first cap events (n_events counts them all). */
int dc_events_find(int nstep, const double *eps, const double *force,
                   const int *n_cones, const int *cone_start,
                   const struct dc_cone *cones, const int *n_w,
                   struct dc_event *ev, int cap, struct dc_summary *sum, char *err);

/* ---- the pass-through check ------------------------------------------
 * Whether the sheet passes through itself at positions x
 * (src/analysis/selfcheck.c): n_close counts the pairs of particles that
 * are not lattice neighbours (rest distance at least max(5 q0/2, r + q0),
 * the self-contact's rule) closer than radius r; n_cross the lattice edges
 * that pass strictly through a lattice triangle they share no particle
 * with (each such (edge, triangle) pair once; two triangles that cross
 * give two or more).  The flat sheet has neither.  O(n) time and memory
 * (a cell grid); the object holds the sheet's triangles and the grid. */
struct dc_selfcheck;
struct dc_selfcheck_result {
	int n_close;
	int n_cross;
};
int dc_selfcheck_create(struct dc_selfcheck **c, const struct dc_sheet *s, double radius,
                        char *err);
int dc_selfcheck_run(struct dc_selfcheck *c, const double *x, struct dc_selfcheck_result *res,
                     char *err);
void dc_selfcheck_destroy(struct dc_selfcheck *c);

#endif /* DCONE_ANALYSIS_H */
