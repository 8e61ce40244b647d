/* Convergence in the lattice spacing (dcone converge, docs/convergence.md):
 * a case run at a sequence of lattice spacings q0 with the ring's physical
 * geometry held fixed, as a sweep with one axis (q0), and the observables
 * of its levels extrapolated to q0 -> 0 (fit/converge.h).
 *
 * A convergence directory DIR is a sweep directory (dcone/sweep.h: plan.ini,
 * points.csv, pNNNN/ one level each, coarse to fine, sweep.csv) and
 *   converge.csv   one row per observable per level, and its extrapolated row
 *   converge.json  per observable: p, f0, GCI, spread, the quoted
 *                  uncertainty, the flags, the levels' values
 *   converge.png   each observable against q0 with the extrapolation
 *   converge.py    the script that redraws converge.png from converge.json
 *
 * Typical use (what dcone converge does):
 *	dc_converge_parse_levels("10h,7h,5h", h, lv, &n, err);
 *	dc_converge_plan(&p, &prov, lv, n, &pl, err);     the plan (no file in DIR)
 *	dc_converge_check(&pl, err);                      every level resolves
 *	dc_sweep_prepare / dc_sweep_run                   as dcone sweep
 *	dc_converge_report(&pl, dir, &o, &res, err);      converge.csv/json/png */
#ifndef DCONE_SWEEP_CONVERGE_H
#define DCONE_SWEEP_CONVERGE_H

#include "dcone/params.h"
#include "dcone/sweep.h"
#include "fit/converge.h"

enum { DC_CONVERGE_MAX_LEVELS = 32, DC_CONVERGE_MAX_FORCE_AT = 16,
       DC_CONVERGE_MAX_OBS = 4 + DC_CONVERGE_MAX_FORCE_AT };

struct dc_converge_level {
	double q0;            /* [mm] */
	char text[40];        /* as given: "10h" or "1.27" */
};

/* Reads LIST, comma-separated spacings, each an absolute value [mm] or a
 * multiple of h ("10h", "3.5h"): at most DC_CONVERGE_MAX_LEVELS, at least
 * two, strictly decreasing (coarse to fine).  DC_EINVAL with the item. */
int dc_converge_parse_levels(const char *list, double h, struct dc_converge_level *lv, int *n,
                             char *err);

/* The plan of the levels: [base] every parameter set in prov (by a case
 * file or the command line; `auto` kept as auto) and, unless contact_radius
 * is set there, contact_radius = h/2 (the sheet's half-thickness, the same
 * on every level); [sweep] q0 = the levels.  q0 set in p's sources is
 * DC_EINVAL (it is the axis).  *text (malloc'd) gets the plan's bytes. */
int dc_converge_plan_text(const struct dc_params *p, const struct dc_params_prov *prov,
                          const struct dc_converge_level *lv, int n, char **text, char *err);
/* The same, loaded as a plan (named "plan.ini"). */
int dc_converge_plan(const struct dc_params *p, const struct dc_params_prov *prov,
                     const struct dc_converge_level *lv, int n, struct dc_plan *pl, char *err);

/* DC_OK if every level's parameters resolve; else DC_EINVAL naming the
 * first level that does not and why.  For the lattice's constraint
 * reach = ring_lip + contact_radius > q0/sqrt(3) the message gives the
 * values and the ways out (a larger ring_lip, or no level coarser than
 * sqrt(3) reach). */
int dc_converge_check(const struct dc_plan *pl, char *err);

struct dc_converge_opts {
	const char *obs[4];      /* summary.json observables ("F_c", "eps_c", "n_w",
	                            "theta_c_first"), nobs of them */
	int nobs;
	double force_at[DC_CONVERGE_MAX_FORCE_AT];   /* eps values: the force there, linear
	                                                between the steps around it */
	int nforce;
	struct dc_conv_opts est;
	int figure;              /* write converge.png and converge.py */
};

/* The summary observables dcone converge knows, NULL-ended. */
extern const char *const dc_converge_observables[];

struct dc_converge_obs {
	char name[48];           /* "F_c", "force_at_0.1" */
	int n;                   /* levels */
	double q0[DC_CONVERGE_MAX_LEVELS];
	double h;                /* the sheet's thickness (the same on every level) */
	double value[DC_CONVERGE_MAX_LEVELS];   /* NAN: the level did not end done, or the
	                                           observable is not defined there */
	char status[DC_CONVERGE_MAX_LEVELS][16];   /* the level's status (dcone/sweep.h) */
	struct dc_conv est;
};

/* The levels' values (DIR/pNNNN/summary.json and steps.csv of the levels
 * whose point.json says done; NAN for the others), the estimate of each
 * observable, and DIR/converge.csv, converge.json and (o->figure)
 * converge.png and converge.py.  *res (free()) gets *nres observables. */
int dc_converge_report(const struct dc_plan *pl, const char *dir,
                       const struct dc_converge_opts *o, struct dc_converge_obs **res,
                       int *nres, char *err);

/* Empties DIR for a fresh start (dcone converge --force): only a directory
 * whose plan.ini dcone converge wrote (DC_EEXIST otherwise, nothing
 * removed), and only while no process holds its sweep.lock or a level's
 * point.lock or run.lock (DC_EBUSY).  DIR itself stays. */
int dc_converge_clear(const char *dir, char *err);

#endif /* DCONE_SWEEP_CONVERGE_H */
