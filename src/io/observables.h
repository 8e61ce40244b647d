/* cones.csv, events.csv, summary.json and the profiles (src/io/observables.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_OBSERVABLES_H
#define DCONE_IO_OBSERVABLES_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/observe.h"
#include "analysis/branches.h"

/*
 * src/io/observables.c; docs/output.md describes every column.
 *
 * cones.csv: one line per lifted arc per recorded step,
 *   step,eps,index,centre,half_angle,major,lift,lo,hi
 * (angles [rad] about the ring axis, lift [mm], major 1 or 0), %.17g. */
int dc_cones_csv_write(const char *path, const struct dc_obs_series *s, char *err);

struct dc_cone_row {
	int step, index;
	double eps;
	struct dc_cone c;
};
/* Reads a cones.csv back (exactly: %.17g round-trips); *rows malloc'd.  At
 * most max_rows lines (< 0: any number): a run of S steps has at most
 * S * DC_OBS_CONE_CAP. */
int dc_cones_csv_read(const char *path, int max_rows, struct dc_cone_row **rows, int *nrows,
                      char *err);

/* events.csv: one line per change of n_cones,
 *   step,eps,force_before,force_after,n_before,n_cones,n_new,centre,theta_c */
int dc_events_csv_write(const char *path, const struct dc_event *ev, int nev, char *err);

static const char dc_barriers_csv[] = "barriers.csv";
/* barriers.csv (protocol = continuation): one line per row of each
 * unstable segment followed from a fold of the stable path,
 *   fold_step,step,d,eps,E_S,E_A,E_B,barrier_form,barrier_back,err_A,err_B
 * (analysis/branches.h), %.17g, nan where a branch does not span d. */
int dc_barriers_csv_write(const char *path, const struct dc_barrier *b, int nb,
                          const struct dc_step *rows, char *err);

/* The convergence verdict of a run, from its rows. */
struct dc_run_verdict {
	int steps, converged_steps, all_converged;
	int unstable_steps;       /* steps whose final Hessian was not positive definite */
	long total_iterations;
	double wall_seconds;      /* sum of the steps' seconds */
	/* a hold (damped protocol): the first row whose clamp height equals the
	 * previous row's while its time is later; hold_step -1 when none */
	int hold_step;
	double hold_eps, hold_time;       /* eps of the held clamp, the hold's length [ms] */
	double hold_F_before, hold_F_after;  /* force at the hold's start and end [N] */
	double hold_change;               /* (after - before) / |before| */
	/* protocol = continuation (its rows have an arclength s > 0; else
	 * rows is NULL): the rows, whose folds, bifurcations and jumps
	 * summary.json lists (docs/output.md) */
	const struct dc_step *cont_rows;
	int cont_nrows;
	/* what analysis/branches.h reads from them, filled by the caller
	 * (dc_obs_out_write_tables; row -1 and none when not): the critical
	 * point of the first cone and the energy barriers of the snaps */
	struct dc_cone_fold cont_cone;
	const struct dc_barrier *cont_barriers;
	int cont_nbarriers;
};
void dc_run_verdict_from_rows(const struct dc_step *rows, int nrows,
                              struct dc_run_verdict *v);

/* summary.json: the summary's numbers (NAN and unknown counts as null), the
 * events, (v not NULL) the verdict and the hold ("hold": null without
 * one), and (pv not NULL) the "provenance" object; atomic. */
struct dc_provenance;
int dc_summary_json_write(const char *path, const struct dc_summary *s,
                          const struct dc_event *ev, int nev,
                          const struct dc_run_verdict *v, const struct dc_provenance *pv,
                          char *err);

/* profiles/circ_step_NNNNNN.csv (phi,z) and radial_step_NNNNNN.csv
 * (r,z_k0,...): z holds nray columns of nr values, column-major. */
int dc_profile_circ_write(const char *path, int nphi, const double *phi,
                          const double *z, char *err);
int dc_profile_radial_write(const char *path, int nr, const double *r, int nray,
                            const double *z, char *err);

#endif /* DCONE_IO_OBSERVABLES_H */
