/* The observables' outputs that dcone run, dcone analyze and dcone plot
 * share: the per-step series, cones.csv, events.csv, summary.json,
 * profiles/ and figures/ of a run directory (docs/output.md). */
#ifndef DCONE_OBS_OUT_H
#define DCONE_OBS_OUT_H

#include "dcone/experiment.h"
#include "io/column.h"
#include "io/outdir.h"
#include "io/steps_csv.h"
#include "plot/plot.h"
#include "dcone/observe.h"

struct dc_provenance;
struct dc_setup;
struct dc_support;

struct dc_obs_out {
	const struct dc_sheet *sheet;
	const struct dc_support *support;   /* the set-up's: the 3-D view draws it */
	double R_r;                  /* the ring's innermost radius, drawn in the figures [mm] */
	int steps;                   /* rows a run of these parameters has (last step + 1):
	                                what dc_obs_out_load reads at most */
	struct dc_observer ob;
	struct dc_obs_series ser;
	struct dc_cone cone[DC_OBS_CONE_CAP];
	double *S_rr, *S_pp, *S_rp, *e_bend_density;   /* n: snapshot columns */
	double *phi, *z_circ;        /* ob.wo.nphi */
	int nr;
	double *r, *z_rad;           /* nr, 12 nr */
	enum dc_plot_format fig_format;  /* of the figures written (0: PNG) */
	int per_panel;               /* 1: each top-view panel its own colour range */
	const char *run_dir;         /* the run whose snapshots/ the top views' scripts read:
	                                NULL: the directory written; "": none (no scripts for
	                                the top views) */
};

/* For the sheet and ring of set-up su (src/setup/setup.h, which must
 * outlive o), the cones read with its parameters' cone_touch and
 * cone_angle; cap: steps of the series. */
int dc_obs_out_init(struct dc_obs_out *o, const struct dc_setup *su, int cap, char *err);
void dc_obs_out_free(struct dc_obs_out *o);

/* Observes positions x of a step and appends them to the series. */
int dc_obs_out_step(struct dc_obs_out *o, int step, double eps, double force, const double *x,
                    char *err);

/* The steps.csv extra columns of the series (col: DC_OBS_NCOL entries). */
void dc_obs_out_columns(const struct dc_obs_out *o, struct dc_column *col);

/* Per-particle fields of x into S_rr, S_pp, S_rp, e_bend_density. */
void dc_obs_out_fields(struct dc_obs_out *o, const double *x);

/* DIR/profiles/circ_step_NNNNNN.csv and radial_step_NNNNNN.csv of x. */
int dc_obs_out_write_profiles(struct dc_obs_out *o, const char *dir, int step, const double *x,
                              char *err);

/* DIR/cones.csv, DIR/events.csv, DIR/summary.json (rows: the verdict, NULL
 * for none; pv: its "provenance", NULL for none).  *sum (may be NULL) gets
 * the summary. */
int dc_obs_out_write_tables(struct dc_obs_out *o, const char *dir, const struct dc_step *rows,
                            int nrows, const struct dc_provenance *pv,
                            struct dc_summary *sum, char *err);

/* Positions of a step for the figures: DC_OK, or an error. */
typedef int (*dc_obs_out_positions_fn)(void *ctx, int step, double *x, char *err);

/* DIR/figures/: force, energy, top_height, top_S_pp, profiles, each as
 * NAME.EXT in o->fig_format (png, pdf, svg) with NAME.py beside it, the
 * script that redraws it with matplotlib from the run's files.  rows: every step (eps, force, energies); avail: the steps
 * whose positions get() can return, ascending. */
/* The states the panels of the figures show, at most 3, chosen from the
 * events among the steps with positions (avail, navail, ascending):
 * just before the first cone (its step k1 - 1 if available, else the last
 * available step before k1), just after it (k1, else the first available
 * one after), and the last available step; without a cone the available
 * step of largest A_w instead of the first two.  A state equal to the last
 * is left out.  st gets the steps, what their names ("before the first
 * cone", ...); returns their count. */
enum { DC_OBS_PANEL_MAX = 3 };
int dc_obs_panel_states(const struct dc_obs_out *o, const struct dc_summary *sum,
                        const int *avail, int navail, int st[DC_OBS_PANEL_MAX],
                        const char *what[DC_OBS_PANEL_MAX]);

int dc_obs_out_write_figures(struct dc_obs_out *o, const char *dir, const struct dc_step *rows,
                             int nrows, const int *avail, int navail,
                             dc_obs_out_positions_fn get, void *ctx, char *err);

/* Removes what dcone writes into an analysis directory, or the observables'
 * part of a run directory: in DIR/SUB (SUB NULL: DIR) cones.csv,
 * events.csv, summary.json, barriers.csv and more[nmore] (the caller's own files), and
 * dcone's files in profiles/ and figures/, by the rules of dc_out_clear
 * (io.h): nothing through a symbolic link, anything else passed to kept,
 * but DIR/SUB's entries named in skip (NULL-terminated, may be NULL). */
int dc_obs_out_clear(const char *dir, const char *sub, const struct dc_out_name *more,
                     int nmore, const char *const *skip, dc_kept_fn kept, void *ctx, char *err);

/* DC_EINVAL with a message if DIR/SUB (SUB NULL: DIR), its profiles/ or
 * figures/ is a symbolic link (what dc_obs_out_clear refuses). */
int dc_obs_out_check_links(const char *dir, const char *sub, char *err);

/* The observables' columns (dc_obs_column_name) among the extra columns ex
 * of a steps.csv of nrows rows: v[c] gets column c (nrows values).
 * Returns -1 if ex has them all, else the first c it lacks. */
int dc_obs_out_find_columns(const struct dc_steps_extra *ex, int nrows,
                            const double *v[DC_OBS_NCOL]);

/* The observables of row k from the columns dc_obs_out_find_columns() found
 * (n_arcs 0: the arcs are in cones.csv). */
struct dc_step_obs dc_obs_out_row(const double *const v[DC_OBS_NCOL], int k);

/* Reads DIR/steps.csv (with the observables' columns) and DIR/cones.csv
 * back into o->ser; *rows (malloc'd) gets the rows. */
int dc_obs_out_load(struct dc_obs_out *o, const char *dir, struct dc_step **rows, int *nrows,
                    char *err);

/* mkdir DIR/sub. */
int dc_obs_out_mkdir(const char *dir, const char *sub, char *err);

#endif /* DCONE_OBS_OUT_H */
