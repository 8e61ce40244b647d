/* The observables of a run, step by step: what dcone run records after
 * every converged load step and dcone analyze recomputes from snapshots.
 * Built from the analysis API (analysis.h) with its documented defaults:
 *
 *   n_w, A_w     dc_wrinkles_measure on the reference circle r = 2 R_p / 3:
 *                n_w the wrinkle number (0 below amp_min = h/10), A_w the
 *                amplitude of the dominant mode n in 2..n_max [mm] (also
 *                when it is below amp_min)
 *   cones        dc_ring_gap_profile + dc_cones_from_gap (the recommended
 *                detector): every lifted arc, major or narrow
 *   n_cones      major cones; n_narrow narrow sectors
 *   theta_c      mean half-angle of the major cones [rad]; NAN when there
 *                is none (written "nan" in steps.csv)
 *
 * A dc_observer is built once per sheet (it holds the lattice map and the
 * work buffers); dc_observe is then a pure function of the positions, so
 * the same positions give bit-identical observables in a run, a resumed
 * run and dcone analyze. */
#ifndef DCONE_OBSERVE_H
#define DCONE_OBSERVE_H

#include "dcone/analysis.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"

/* Most lifted arcs stored per step (more are counted, not stored). */
enum { DC_OBS_CONE_CAP = 64 };

struct dc_observer {
	const struct dc_sheet *sheet;
	struct dc_ring ring;
	struct dc_lattice_map map;
	struct dc_wrinkle_opts wo;
	struct dc_cone_opts co;
	int material;           /* cones in the flat sheet's angles (cone_angle = sheet) */
	int nbin;               /* bins of the gap profile */
	double *work;           /* wo.nphi */
	double *gap;            /* nbin */
};

/* How the cones are read (a run passes its cone_touch and cone_angle). */
struct dc_observe_opts {
	double cone_touch;      /* dc_cone_opts.touch [mm]; 0: its default, h/4 */
	int cone_angle;         /* enum dc_cone_angle: angles about the ring's axis, or
	                           of the material points in the flat sheet */
};

/* s and the ring must outlive the observer (the ring is copied); o NULL:
 * the defaults. */
int dc_observer_init(struct dc_observer *ob, const struct dc_sheet *s,
                     const struct dc_ring *ring, const struct dc_observe_opts *o, char *err);
void dc_observer_free(struct dc_observer *ob);

struct dc_step_obs {
	int n_w;
	double A_w;             /* [mm] */
	int n_cones, n_narrow;
	int n_arcs;             /* lifted arcs found; min(n_arcs, DC_OBS_CONE_CAP) stored */
	double theta_c;         /* [rad], NAN if no major cone */
};

/* cone receives DC_OBS_CONE_CAP arcs at most, ordered by centre. */
int dc_observe(struct dc_observer *ob, const double *x, struct dc_step_obs *o,
               struct dc_cone *cone, char *err);

/* ---- the series of a run ---------------------------------------------------
 * One entry per recorded step, in order, with its cone list. */
struct dc_obs_series {
	int n, cap;
	int *step;
	double *eps, *force;    /* force NAN when not known */
	int *n_w, *n_cones;
	double *v[5];           /* n_w, A_w, n_cones, n_narrow, theta_c as doubles:
	                           the extra columns of steps.csv (dc_obs_columns) */
	int *cone_start;        /* n + 1 offsets into cones */
	struct dc_cone *cones;
	int ncones, cap_cones;
};
enum { DC_OBS_NCOL = 5 };

int dc_obs_series_init(struct dc_obs_series *s, int cap, char *err);
/* Bytes dc_obs_series_init allocates per step of cap (the cones, which
 * grow with their count, apart). */
size_t dc_obs_series_step_bytes(void);
void dc_obs_series_free(struct dc_obs_series *s);
/* Appends one step; nc arcs of cone (n_major of them must be o->n_cones). */
int dc_obs_series_push(struct dc_obs_series *s, int step, double eps, double force,
                       const struct dc_step_obs *o, const struct dc_cone *cone,
                       int nc, char *err);
/* Drops every entry from index k on. */
void dc_obs_series_truncate(struct dc_obs_series *s, int k);

/* Name of v[c]: "n_w", "A_w", "n_cones", "n_narrow", "theta_c" (the extra
 * columns of steps.csv, in this order). */
const char *dc_obs_column_name(int c);

/* Events and summary over the whole series (dc_events_find); *ev is
 * malloc'd (free()), *nev its length.  Their steps (the events' step,
 * first_step, F_c_step, w_step) are the series' own s->step, the load
 * steps, not indices into the series: they differ where the series holds
 * only some steps (an analysis of snapshots written every dump_every). */
int dc_obs_events(const struct dc_obs_series *s, struct dc_event **ev, int *nev,
                  struct dc_summary *sum, char *err);

/* ---- per-particle fields ---------------------------------------------------
 * Second Piola-Kirchhoff stress of the bond network (src/analysis/stress.c).
 * For a pair potential phi(q) on the reference lattice, the stress at
 * particle i, averaged over its reference area A_0 = (sqrt 3 / 2) q0^2, is
 *   S_ab = (1 / (2 A_0)) sum_{bonds b of i} (phi'(q_b) / q_b) X_a X_b,
 * X the reference bond vector (in the plane), q_b the current bond length;
 * with Eq. 1, phi = k (q - q0)^2, phi' = 2 k (q - q0).  Summed over all
 * particles it is the virial of the network (each bond counted half at
 * each end).  Units: force per length of the reference sheet, N/mm (2D
 * stress, the integral over the thickness).  Tension is positive.  The
 * continuum limit: a uniform isotropic stretch q = (1 + e) q0 gives
 * S = Y e / ((1 - nu) (1 + e)) exactly (Y = E h, nu = 1/3); particles on
 * the sheet's edge have fewer bonds and show less stress than the
 * continuum would.  S_xx etc. in the reference Cartesian frame; the polar
 * version rotates to (r, phi) with each particle's reference polar angle
 * phi0 about the sheet centre. */
void dc_stress_2pk(const struct dc_sheet *s, const double *x, double *S_xx,
                   double *S_yy, double *S_xy);
void dc_stress_2pk_polar(const struct dc_sheet *s, const double *x, double *S_rr,
                         double *S_pp, double *S_rp);

#endif /* DCONE_OBSERVE_H */
