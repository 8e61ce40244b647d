/* Export to LAMMPS (src/lammps/lammps_export.c): a data file of the sheet and an
 * input deck that runs the experiment in LAMMPS, the code the paper's
 * authors used.  docs/lammps.md is the user's guide.
 *
 * Units: LAMMPS's `units lj` read as mm (length), g (mass), ms (time) and
 * mJ = N mm (energy), so forces are in N, velocities in mm/ms = m/s and a
 * viscous damping coefficient in g/ms = N/(m/s): the same numbers as dcone.
 *
 * Eq. 1 maps onto LAMMPS styles without a conversion factor:
 *   bond_style harmonic  E = K (r - r0)^2      K = dcone's bonds.k
 *                        (= stretch_factor (sqrt 3/4) E h; no 1/2 in either)
 *   angle_style cosine   E = K (1 + cos theta) K = dcone's trip.k
 *                        (= bend_factor E h^3 / (8 sqrt 3))
 * The ring is dcone's torus itself: fix addforce with atom-style variables
 * that evaluate dcone's contact law (Hooke or Hertz) and its energy, so the
 * minimizer and the thermo output see the same energy as dcone. */
#ifndef DCONE_LAMMPS_H
#define DCONE_LAMMPS_H

#include "dcone/experiment.h"
#include "terms/forces.h"
#include "dcone/sheet.h"

/* Writes a LAMMPS data file (atom_style angle: atom-ID molecule-ID type x y
 * z) of the sheet of support sup at positions x (3n): atoms 1..n in dcone's
 * particle order, type 1 free and 2 the support's (its fixed mask: the
 * clamped disk, the pinned circle), both of mass `mass` [g]; bond type 1
 * for every dcone bond (in dcone's order), angle type 1 for every
 * collinear triplet with the middle particle second; box = xlo xhi ylo yhi
 * zlo zhi [mm], meant for `boundary f f f`.  No coefficients: the deck sets them.  Atomic. */
struct dc_support;
int dc_lammps_write_data(const char *path, const struct dc_support *sup,
                         const double *x, double mass, const double box[6],
                         char *err);

/* The deck's two protocols, chosen at run time with -var protocol NAME. */
enum dc_lammps_protocol { DC_LAMMPS_DAMPED = 0, DC_LAMMPS_FIRE = 1 };

/* The names "damped" and "fire" by value, NULL-ended. */
extern const char *const dc_lammps_protocol_names[];

/* What LAMMPS needs beyond dcone's parameters (a run of dcone has no mass
 * and no time).  Zero in a field marked auto means: derive it. */
struct dc_lammps_opts {
	int protocol;          /* enum dc_lammps_protocol: the deck's default */
	/* each 0 by default: the value of dcone's damped protocol */
	double density;        /* sheet's mass density [g/mm^3] (0: md_mass) */
	double pull_speed;     /* damped: clamp speed [mm/ms = m/s] (0: pull_speed) */
	double damping_time;   /* damped: m / gamma of fix viscous [ms] (0: 1/md_damping) */
	double dt;             /* time step [ms] (0: md_dt), then lowered so that a
	                          whole number of MD steps spans one dcone load step,
	                          as dcone's damped protocol does */
	const char *data_name; /* the data file as the deck reads it ("data.dcone") */
};

void dc_lammps_opts_defaults(struct dc_lammps_opts *o);

/* Everything the deck states, derived from resolved parameters p, the sheet
 * s and the ring of the experiment. */
struct dc_lammps_derived {
	double mass;           /* per particle: density h (sqrt 3/2) q0^2 [g] */
	double K_bond, r0;     /* bond_coeff [N/mm], [mm] */
	double K_angle;        /* angle_coeff [mJ] */
	double omega_max;      /* bound on the highest angular frequency [1/ms]:
	                          dc_md_omega_max (params.h) for this mass */
	double dt;             /* time step [ms] */
	double gamma;          /* fix viscous [g/ms] */
	double pull_speed;     /* clamp speed [mm/ms] */
	double span;           /* R_r - R_c [mm] */
	double d_max;          /* eps_max (R_r - R_c) [mm] */
	double dd;             /* d_max / steps: one load step [mm] */
	long md_per_step;      /* damped: MD steps per load step */
	long md_steps;         /* damped: md_per_step * steps */
	long dump_every;       /* damped: MD steps between frames (dcone's dump_every
	                          load steps, or every steps/10 if that is 0) */
	double comm_cutoff;    /* ghost-atom cutoff, 3 q0 [mm] */
	double skin;           /* neighbour skin, q0/2 [mm] */
	double box[6];         /* the data file's box [mm] */
};

/* DC_EINVAL with a message for a bad option (naming it). */
int dc_lammps_derive(const struct dc_params *p, const struct dc_sheet *s,
                     const struct dc_ring *ring, const struct dc_lammps_opts *o,
                     struct dc_lammps_derived *dv, char *err);

/* Writes the input deck (atomic) of support sup's sheet: the support's
 * atoms (type 2) are the group named as the support (clamp, pin), moved
 * rigidly in z.  Every number it uses is an index variable at its top,
 * which `-var NAME VALUE` on lmp's command line overrides. */
int dc_lammps_write_deck(const char *path, const struct dc_params *p,
                         const struct dc_support *sup, const struct dc_ring *ring,
                         const struct dc_lammps_opts *o,
                         const struct dc_lammps_derived *dv, char *err);

/* The files dc_lammps_export writes into its directory. */
extern const char dc_lammps_data_file[];  /* "data.dcone" */
extern const char dc_lammps_deck_file[];  /* "in.dcone" */

/* Writes DIR/data.dcone (the set-up's initial positions: the flat sheet,
 * offset from the ring axis) and DIR/in.dcone for set-up su
 * (src/setup/setup.h).  DIR must exist. */
struct dc_setup;
int dc_lammps_export(const char *dir, const struct dc_setup *su,
                     const struct dc_lammps_opts *o, char *err);

#endif /* DCONE_LAMMPS_H */
