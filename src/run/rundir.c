/* A run directory: the experiment run into DIR, or resumed from DIR's
 * checkpoint (dcone/rundir.h, docs/output.md). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "terms/forces.h"
#include "io/atomic.h"
#include "io/checkpoint.h"
#include "io/column.h"
#include "io/dump.h"
#include "io/log.h"
#include "io/observables.h"
#include "io/outdir.h"
#include "io/steps_csv.h"
#include "io/vtu.h"
#include "solve/minimize.h"
#include "run/obs_out.h"
#include "dcone/params.h"
#include "dcone/provenance.h"
#include "dcone/rundir.h"
#include "terms/term.h"
#include "protocol/protocol.h"
#include "setup/setup.h"
#include "dcone/analysis.h"

/* The files a run writes, relative to DIR: paths are built from this list
 * and mode FORCE clears exactly these (and the numbered files below). */
enum run_file { RF_CASE, RF_JSON, RF_STEPS, RF_CHECKPOINT, RF_LOG, RF_CONES, RF_EVENTS,
                RF_SUMMARY, RF_BARRIERS, RF_COUNT };
static const char *const run_files[RF_COUNT] = {
	[RF_CASE] = "case.ini",
	[RF_JSON] = "params.json",
	[RF_STEPS] = "steps.csv",
	[RF_CHECKPOINT] = "checkpoint.bin",
	[RF_LOG] = "log.txt",
	[RF_CONES] = "cones.csv",
	[RF_EVENTS] = "events.csv",
	[RF_SUMMARY] = "summary.json",
	[RF_BARRIERS] = dc_barriers_csv,   /* protocol = continuation */
};
/* The files the checkpoint holds a copy of, as they were when it
 * committed its step: what a resume reads the observables back from. */
static const enum run_file copied_files[] = { RF_STEPS, RF_CONES };
enum { NCOPIED = sizeof copied_files / sizeof copied_files[0] };
static const char snapshot_dir[] = "snapshots", analysis_dir[] = "analysis";
static const struct dc_out_name snapshot_file = { "step_", ".dump", 1 };
/* DIR/vtk/ (parameter vtk): a .vtu next to every snapshot, and the series */
static const struct dc_out_name vtk_files[] = { { "step_", ".vtu", 1 },
                                                { dc_vtk_series, "", 0 } };
/* Where a session's wall time went [s]: the solver's phases (summed over
 * the steps' dc_step.t) and the output written after every step. */
struct phase_times {
	struct dc_newton_times solver;
	long factorizations;
	double steps;            /* dc_experiment_next, all of it */
	double bisect;           /* the stability bisections after snaps */
	long bisect_factorizations;
	double observe;          /* the observables: wrinkles, cones, events */
	double write;            /* steps.csv, tables, snapshots, checkpoint */
	double figures;          /* the PNG figures at the end */
};

struct dc_rundir {
	struct dc_rundir_opts o;
	struct phase_times pt;   /* this session's wall time by phase */
	char dir[4096];
	char path[RF_COUNT][4200];
	struct dc_params p;
	struct dc_params_prov *prov;
	char fingerprint[DC_PARAMS_FINGERPRINT_LEN];
	struct dc_experiment *ex;
	struct dc_step *rows;    /* last step + 1 */
	double *cont_col;        /* protocol = continuation: its columns (cont_columns) */
	int nrows;
	int first_step;          /* first step of this session */
	struct dc_log *log;
	double *term_col;      /* 2 DC_NTERMS n: the terms' snapshot columns */
	int *tri, ntri;          /* the lattice's triangles (parameter vtk) */
	double *x_last;          /* 3n: the positions of the last step written (the step
	                            before a first cone gets a snapshot from them) */
	int x_last_step;         /* its step, -1 if none */
	struct dc_obs_out obs;   /* the observables of every step so far */
	int obs_ready;
	struct dc_selfcheck *selfcheck;  /* the pass-through check of every step */
	int lock_fd;             /* DIR/run.lock, held from open to close (-1: none) */
	int made_dir;            /* 1: open created DIR */
	char notes[4][DC_ERRLEN];   /* what open and the clearing said, for the log */
	int nnotes;
	int nrestored;           /* files a resume wrote again from the checkpoint */
	char kept[DC_ERRLEN];    /* mode FORCE: the files left in DIR (not dcone's) */
	int nkept;
	/* the build and machine of this session, and of the run: the session
	 * that started it, whose provenance params.json and summary.json keep */
	struct dc_provenance pv_session, pv_run;
};

static int file_exists(const char *path)
{
	struct stat sb;
	return stat(path, &sb) == 0;
}

/* For a new run: DIR must be absent, empty (but for a lock), or (mode
 * FORCE) a directory whose subdirectories are no symbolic links. */
static int check_new_dir(const char *dir, enum dc_rundir_mode mode, char *err)
{
	struct stat sb;

	if (stat(dir, &sb) != 0)
		return errno == ENOENT ? DC_OK : dc_io_errno(err, "cannot stat", dir);
	if (!S_ISDIR(sb.st_mode)) {
		snprintf(err, DC_ERRLEN, "cannot write the run into %.300s: it exists and is not "
		         "a directory", dir);
		return DC_EINVAL;
	}
	int has = dc_io_dir_has_entries_but(dir, dc_run_lock);
	if (has < 0)
		return dc_io_errno(err, "cannot read directory", dir);
	if (has && mode == DC_RUNDIR_NEW) {
		snprintf(err, DC_ERRLEN, "%.300s is not empty", dir);
		return DC_EEXIST;
	}
	int rc = DC_OK;
	if (mode == DC_RUNDIR_FORCE) {
		rc = dc_out_check_not_link(dir, snapshot_dir, err);
		if (rc == DC_OK)
			rc = dc_out_check_not_link(dir, dc_vtk_dir, err);
		if (rc == DC_OK)
			rc = dc_obs_out_check_links(dir, NULL, err);
		if (rc == DC_OK)
			rc = dc_obs_out_check_links(dir, analysis_dir, err);
		if (rc != DC_OK)
			snprintf(err + strlen(err), DC_ERRLEN - strlen(err), "; --force replaces "
			         "only what dcone wrote in %.200s", dir);
	}
	return rc;
}

/* Takes DIR/run.lock, creating DIR if it is absent. */
static int lock_dir(struct dc_rundir *r, char *err)
{
	struct stat sb;
	int rc = DC_OK;
	if (stat(r->dir, &sb) != 0 && errno == ENOENT) {
		rc = dc_io_mkdirs(r->dir, err);
		r->made_dir = rc == DC_OK;
	}
	if (rc == DC_OK)
		rc = dc_dirlock_take(r->dir, dc_run_lock, DC_LOCK_FAIL, NULL, &r->lock_fd, err);
	return rc;
}

/* 1 if DIR has a lock that another process holds (err says which). */
static int held_by_other(struct dc_rundir *r, char *err)
{
	char path[4300], msg[DC_ERRLEN];
	int fd;
	snprintf(path, sizeof path, "%s/%s", r->dir, dc_run_lock);
	if (!file_exists(path))
		return 0;
	int rc = dc_dirlock_take(r->dir, dc_run_lock, DC_LOCK_FAIL, NULL, &fd, msg);
	if (fd >= 0)
		close(fd);
	if (rc == DC_EBUSY)
		memcpy(err, msg, DC_ERRLEN);
	return rc == DC_EBUSY;
}

/* Undoes lock_dir after a failed open: the lock, and DIR if open made it. */
static void unlock_dir(struct dc_rundir *r)
{
	char path[4300];
	if (r->lock_fd >= 0 && r->made_dir) {
		snprintf(path, sizeof path, "%s/%s", r->dir, dc_run_lock);
		if (remove(path) == 0)
			rmdir(r->dir);
	}
	if (r->lock_fd >= 0)
		close(r->lock_fd);
	r->lock_fd = -1;
}

/* A note for the user and for the log (kept until the log is open). */
static void note(struct dc_rundir *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void note(struct dc_rundir *r, const char *fmt, ...)
{
	char msg[DC_ERRLEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (r->nnotes < (int)(sizeof r->notes / sizeof r->notes[0]))
		memcpy(r->notes[r->nnotes++], msg, sizeof msg);
	if (r->o.message)
		r->o.message(r->o.ctx, msg);
}

static void on_kept(void *ctx, const char *path)
{
	struct dc_rundir *r = ctx;
	size_t used = strlen(r->kept);
	if (used + strlen(path) + 8 < sizeof r->kept)
		snprintf(r->kept + used, sizeof r->kept - used, "%s%s", used ? ", " : "", path);
	else if (used + 5 < sizeof r->kept && strcmp(r->kept + used - 3, "...") != 0)
		snprintf(r->kept + used, sizeof r->kept - used, ", ...");
	r->nkept++;
}

/* Mode FORCE: removes what an earlier run (and an analysis of it in
 * DIR/analysis) wrote, and only that, never through a symbolic link. */
static int clear_run(struct dc_rundir *r, char *err)
{
	enum { NSKIP = 16 };
	const char *skip[NSKIP] = { dc_run_lock, snapshot_dir, analysis_dir, dc_vtk_dir };
	int ns = 4;
	for (const char *const *c = r->o.caller_files; c && *c && ns < NSKIP - 1; c++)
		skip[ns++] = *c;
	skip[ns] = NULL;
	struct dc_out_name names[RF_COUNT];
	for (int f = 0; f < RF_COUNT; f++)
		names[f] = (struct dc_out_name){ run_files[f], "", 0 };
	int rc = dc_out_clear(r->dir, snapshot_dir, &snapshot_file, 1, NULL, on_kept, r, err);
	if (rc == DC_OK)
		rc = dc_out_clear(r->dir, dc_vtk_dir, vtk_files,
		                  (int)(sizeof vtk_files / sizeof vtk_files[0]), NULL, on_kept, r, err);
	if (rc == DC_OK)
		rc = dc_obs_out_clear(r->dir, analysis_dir, &names[RF_STEPS], 1, NULL, on_kept, r,
		                      err);
	if (rc == DC_OK)
		rc = dc_obs_out_clear(r->dir, NULL, names, RF_COUNT, skip, on_kept, r, err);
	return rc;
}

/* ---- one step's output ---------------------------------------------------- */

static int has_snapshot(const struct dc_params *p, int step)
{
	const int kh = dc_experiment_hold_step(p);
	return step == 0 || step == dc_experiment_last_step(p) || (kh >= 0 && step == kh + 1) ||
	       (p->dump_every > 0 && step % p->dump_every == 0);
}

/* A continuation's snapshots besides has_snapshot's: row k when it is a
 * fold, a bifurcation or a jump (the critical states), and the last row
 * of a path that has ended (its last step is a cap, rarely reached). */
static int cont_snapshot(const struct dc_rundir *r, int k)
{
	if (r->p.protocol != DC_PROTOCOL_CONTINUATION || k < 0 || k >= r->nrows)
		return 0;
	return r->rows[k].point != DC_CONT_REGULAR || (k == r->nrows - 1 && dc_rundir_complete(r));
}

/* DIR/vtk/series.pvd: the snapshot steps of the rows so far, eps as time. */
static int write_series(struct dc_rundir *r, char *err)
{
	char path[4300];
	int *steps = malloc((size_t)(r->nrows > 0 ? r->nrows : 1) * sizeof *steps);
	double *eps = malloc((size_t)(r->nrows > 0 ? r->nrows : 1) * sizeof *eps);
	int m = 0, rc = DC_OK;
	if (!steps || !eps) {
		snprintf(err, DC_ERRLEN, "out of memory for the list of %d steps", r->nrows);
		rc = DC_ENOMEM;
	}
	/* the scheduled snapshots and those of the first cone (write_step):
	 * every step whose .vtu is there */
	for (int k = 0; rc == DC_OK && k < r->nrows; k++) {
		struct stat sb;
		int on_disk = dc_vtu_path(path, sizeof path, r->dir, r->rows[k].step, err) == DC_OK &&
		              stat(path, &sb) == 0;
		if (has_snapshot(&r->p, r->rows[k].step) || cont_snapshot(r, k) || on_disk) {
			steps[m] = r->rows[k].step;
			eps[m++] = r->rows[k].eps;
		}
	}
	snprintf(path, sizeof path, "%s/%s/%s", r->dir, dc_vtk_dir, dc_vtk_series);
	if (rc == DC_OK)
		rc = dc_pvd_write(path, steps, eps, m, err);
	free(steps);
	free(eps);
	return rc;
}

/* DIR/vtk/step_NNNNNN.vtu of step (one of the rows) from positions x and
 * the snapshot's columns, then the series. */
static int write_vtu(struct dc_rundir *r, int step, const double *x,
                     const struct dc_column *cols, int ncols, char *err)
{
	const struct dc_sheet *s = dc_experiment_sheet(r->ex);
	char path[4300];
	int k = r->nrows - 1;
	while (k >= 0 && r->rows[k].step != step)
		k--;
	const struct dc_vtu_frame fr = { step, k >= 0 ? r->rows[k].eps : NAN, s->n, x,
	                                 dc_experiment_setup(r->ex)->support.fixed, r->ntri,
	                                 r->tri, cols, ncols };
	snprintf(path, sizeof path, "%s/%s", r->dir, dc_vtk_dir);
	int rc = dc_io_mkdir(path, err);   /* also for a resume that restores */
	if (rc == DC_OK)
		rc = dc_vtu_path(path, sizeof path, r->dir, step, err);
	if (rc == DC_OK)
		rc = dc_vtu_write(path, &fr, err);
	if (rc == DC_OK)
		rc = write_series(r, err);
	return rc;
}

/* The first step with a cone in the observables so far, -1 if none. */
static int first_cone_step(const struct dc_rundir *r)
{
	for (int i = 0; i < r->obs.ser.n; i++)
		if (r->obs.ser.n_cones[i] > 0)
			return r->obs.ser.step[i];
	return -1;
}

/* The snapshot columns of the experiment's terms at x into cols (their
 * values in r->term_col): first each term's per-particle force magnitude
 * (the ring: f_contact [N]), then each term's per-particle energy
 * (e_stretch: half of each bond to each end, e_bend: the triplet to its
 * middle [mJ]).  Returns their number. */
static int term_columns(struct dc_rundir *r, const double *x, struct dc_column *cols)
{
	const struct dc_term_src src = { dc_experiment_sheet(r->ex), dc_experiment_ring(r->ex),
	                                 &r->p, dc_experiment_model(r->ex)->state,
	                                 dc_experiment_model(r->ex)->load };
	const int n = src.sheet->n;
	struct dc_term t[DC_NTERMS];
	const int nt = dc_terms_bind(&src, t);
	dc_terms_prepare(src.state, n, x, 0);
	int nc = 0;
	for (int pass = 0; pass < 2; pass++)
		for (int k = 0; k < nt; k++) {
			const struct dc_term_ops *o = t[k].ops;
			const char *name = pass == 0 ? o->snap_force : o->snap_energy;
			if (!name)
				continue;
			double *v = r->term_col + (size_t)nc * (size_t)n;
			if (pass == 0) {
				o->particle_force(t[k].data, n, x, v);
			} else {
				memset(v, 0, (size_t)n * sizeof *v);
				o->per_particle(t[k].data, n, x, v);
			}
			cols[nc++] = (struct dc_column){ name, v };
		}
	return nc;
}

/* The snapshot of step at positions x. */
static int write_snapshot_of(struct dc_rundir *r, int step, const double *x, char *err)
{
	const struct dc_sheet *s = dc_experiment_sheet(r->ex);
	char path[4200];
	const int n = s->n;

	int rc = dc_snapshot_path(path, sizeof path, r->dir, step, err);
	if (rc != DC_OK)
		return rc;
	/* the terms' columns: each one's force magnitudes (f_NAME), then each
	 * one's energies (e_NAME) */
	struct dc_column cols[2 * DC_NTERMS + 4];
	int ncols = term_columns(r, x, cols);
	dc_obs_out_fields(&r->obs, x);
	const struct dc_column more[] = {
		{ "S_rr", r->obs.S_rr },         /* 2PK stress, reference polar frame [N/mm] */
		{ "S_pp", r->obs.S_pp },
		{ "S_rp", r->obs.S_rp },
		{ "e_bend_density", r->obs.e_bend_density },  /* e_bend / A_0 [mJ/mm^2] */
	};
	for (size_t c = 0; c < sizeof more / sizeof more[0]; c++)
		cols[ncols++] = more[c];
	rc = dc_dump_write(path, step, n, x, dc_experiment_setup(r->ex)->support.fixed, NULL,
	                   cols, ncols, err);
	if (rc == DC_OK && r->p.vtk)
		rc = write_vtu(r, step, x, cols, ncols, err);
	if (rc == DC_OK)
		rc = dc_obs_out_write_profiles(&r->obs, r->dir, step, x, err);
	return rc;
}

static int write_snapshot(struct dc_rundir *r, int step, char *err)
{
	return write_snapshot_of(r, step, dc_experiment_positions(r->ex), err);
}

/* The most bytes copied file f (steps.csv, cones.csv) of this run holds:
 * what its reader accepts for the run's steps. */
static size_t copied_max(const struct dc_rundir *r, enum run_file f)
{
	const int rows = dc_experiment_last_step(&r->p) + 1;
	return (size_t)(f == RF_STEPS ? dc_steps_csv_max_bytes(rows) : dc_cones_csv_max_bytes(rows));
}

/* The checkpoint of state es, with copies of the files just written
 * (copied_files, read back as they are on disk). */
static int write_checkpoint(struct dc_rundir *r, const struct dc_exp_state *es, char *err)
{
	struct dc_checkpoint_copy copy[NCOPIED] = { { 0 } };
	int rc = DC_OK;
	for (int k = 0; rc == DC_OK && k < NCOPIED; k++) {
		copy[k].name = (char *)run_files[copied_files[k]];
		rc = dc_io_read_file(r->path[copied_files[k]], copied_max(r, copied_files[k]),
		                     &copy[k].data, &copy[k].len, err);
	}
	if (rc == DC_OK)
		rc = dc_checkpoint_write_copies(r->path[RF_CHECKPOINT], es,
		                                dc_experiment_sheet(r->ex)->n, r->rows, r->nrows,
		                                r->fingerprint, copy, NCOPIED, err);
	for (int k = 0; k < NCOPIED; k++)
		free(copy[k].data);
	return rc;
}

/* The columns of protocol = continuation alone (docs/output.md), after the
 * observables': each row's arclength, dd/ds, branch, negative eigenvalues
 * and kind of point (enum dc_cont_point), from r->rows into r->cont_col. */
enum { NCONT_COL = 5 };
static int cont_columns(struct dc_rundir *r, struct dc_column *col, char *err)
{
	static const char *const names[NCONT_COL] = { "s", "dd_ds", "branch", "n_neg", "point" };
	const size_t rows = (size_t)dc_experiment_last_step(&r->p) + 1;
	if (!r->cont_col && !(r->cont_col = malloc(NCONT_COL * rows * sizeof *r->cont_col))) {
		snprintf(err, DC_ERRLEN, "out of memory for the continuation's columns");
		return DC_ENOMEM;
	}
	for (int k = 0; k < r->nrows; k++) {
		const struct dc_step *q = &r->rows[k];
		const double v[NCONT_COL] = { q->s, q->dd_ds, q->branch, q->n_neg, q->point };
		for (int c = 0; c < NCONT_COL; c++)
			r->cont_col[c * rows + (size_t)k] = v[c];
	}
	for (int c = 0; c < NCONT_COL; c++)
		col[c] = (struct dc_column){ names[c], r->cont_col + c * rows };
	return DC_OK;
}

static int write_step(struct dc_rundir *r, const struct dc_step *st, char *err)
{
	const struct dc_params *p = &r->p;
	struct dc_exp_state es;
	int rc;

	struct dc_column extra[DC_OBS_NCOL + NCONT_COL];
	dc_obs_out_columns(&r->obs, extra);
	int nextra = DC_OBS_NCOL;
	if (p->protocol == DC_PROTOCOL_CONTINUATION) {
		if ((rc = cont_columns(r, extra + nextra, err)) != DC_OK)
			return rc;
		nextra += NCONT_COL;
	}
	rc = dc_steps_csv_write(r->path[RF_STEPS], r->rows, r->nrows, extra, nextra, err);
	if (rc == DC_OK)
		rc = dc_obs_out_write_tables(&r->obs, r->dir, r->rows, r->nrows, &r->pv_run, NULL,
		                             err);
	/* the figures show the states just before and after the first cone:
	 * both get a snapshot when it forms */
	const int k1 = first_cone_step(r);
	if (rc == DC_OK &&
	    (has_snapshot(p, st->step) || cont_snapshot(r, r->nrows - 1) || st->step == k1))
		rc = write_snapshot(r, st->step, err);
	/* (a cone already on the flat sheet of step 0 has no step before) */
	if (rc == DC_OK && st->step == k1 && k1 > 0 && r->x_last_step == k1 - 1 &&
	    !has_snapshot(p, k1 - 1))
		rc = write_snapshot_of(r, k1 - 1, r->x_last, err);
	if (rc == DC_OK) {
		memcpy(r->x_last, dc_experiment_positions(r->ex),
		       3 * (size_t)dc_experiment_sheet(r->ex)->n * sizeof *r->x_last);
		r->x_last_step = st->step;
	}
	if (rc == DC_OK) {
		/* last: the checkpoint commits the step */
		dc_experiment_get_state(r->ex, &es);
		rc = write_checkpoint(r, &es, err);
	}
	return rc;
}

static void log_step(struct dc_rundir *r, const struct dc_step *st)
{
	/* each term's energy under its short name: "E_s 1.2 E_b 3.4 ..." */
	char energies[DC_NTERMS * 40] = "";
	size_t o = 0;
	for (int k = 0; k < DC_NTERMS && o < sizeof energies; k++)
		o += (size_t)snprintf(energies + o, sizeof energies - o, "%s%s %.6g", k ? " " : "",
		                      dc_term_registry[k]->log_name, st->E[k]);
	dc_log_printf(r->log,
	              "step %d/%d eps %.6g d %.6g mm F %.9g N %s mJ "
	              "contacts %d residual %.3g N iterations %d %s stable %d shifted %d "
	              "%.3f s",
	              st->step, dc_experiment_last_step(&r->p), st->eps, st->d, st->force, energies,
	              st->n_contact, st->residual, st->iterations,
	              st->converged ? "converged" : "NOT-CONVERGED", st->stable, st->n_shifted,
	              st->seconds);
	if (r->p.support == DC_SUPPORT_INDENT)
		dc_log_printf(r->log, "step %d: indenter: %d particles in contact, largest "
		              "penetration %.3g mm", st->step, st->n_indenter,
		              st->indenter_penetration);
	if (st->gauge_bound > 0.0)
		dc_log_printf(r->log, "step %d: gauge: reaction %.3g N, at most %.3g N without "
		              "work", st->step, st->gauge_reaction, st->gauge_bound);
	if (r->p.protocol == DC_PROTOCOL_DAMPED)
		dc_log_printf(r->log, "step %d: t %.9g ms E_kin %.6g mJ", st->step, st->time,
		              st->E_kin);
	else if (r->p.solver == DC_SOLVER_NEWTON && st->step > 0)
		dc_log_printf(r->log, "step %d: time by phase: %d evaluations %.3f s, %d Hessians "
		              "%.3f s, %d factorizations %.3f s, %d solves %.3f s; %d iterations on "
		              "an earlier factorization (%d conjugate-gradient iterations); %.3g mm "
		              "from the initial guess%s; %d contacts tracked%s", st->step,
		              st->t.n_eval, st->t.eval, st->t.n_hessian, st->t.hessian,
		              st->factorizations, st->t.factor, st->t.n_solve, st->t.solve,
		              st->n_reused, st->n_cg, st->correction, st->snap ? " (a snap)" : "",
		              st->n_tracked, st->redone ? ", done again from the plain secant" : "");
	if (st->snap)
		dc_log_printf(r->log, "step %d: snap: the branch of step %d was lost at eps %.6g "
		              "(%d bisections, %.3f s, %d factorizations)%s", st->step, st->step - 1,
		              st->eps_unstable, r->p.unstable_bisect, st->t_bisect_wall,
		              st->factorizations_bisect,
		              r->p.predictor == DC_PREDICTOR_GUARDED
		              ? "; the next step starts from this equilibrium" : "");
}

/* Adds step st's solver times to the session's. */
static void add_phase_times(struct phase_times *pt, const struct dc_step *st)
{
	dc_newton_times_add(&pt->solver, &st->t);
	pt->factorizations += st->factorizations;
	pt->steps += st->seconds;
	pt->bisect += st->t_bisect_wall;
	pt->bisect_factorizations += st->factorizations_bisect;
}

void dc_rundir_phase_times(const struct dc_rundir *r, char *buf, size_t len)
{
	const struct phase_times *pt = &r->pt;
	const struct dc_newton_times *t = &pt->solver;
	double rest = pt->steps - t->eval - t->hessian - t->factor - t->solve - pt->bisect;
	if (r->p.protocol == DC_PROTOCOL_QUASISTATIC && r->p.solver == DC_SOLVER_NEWTON)
		snprintf(buf, len, "solver %.2f s (evaluations %.2f s [%d], Hessians %.2f s [%d], "
		         "factorizations %.2f s [%ld], solves %.2f s [%d], stability bisections "
		         "%.2f s [%ld factorizations], rest %.2f s); observables %.2f s, output "
		         "%.2f s, figures %.2f s",
		         pt->steps, t->eval, t->n_eval, t->hessian, t->n_hessian, t->factor,
		         pt->factorizations, t->solve, t->n_solve, pt->bisect,
		         pt->bisect_factorizations, rest, pt->observe, pt->write, pt->figures);
	else
		snprintf(buf, len, "solver %.2f s; observables %.2f s, output %.2f s, figures %.2f s",
		         pt->steps, pt->observe, pt->write, pt->figures);
}

/* A line for the user, and for the log. */
static void say(struct dc_rundir *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(struct dc_rundir *r, const char *fmt, ...)
{
	char msg[2 * DC_ERRLEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	dc_log_printf(r->log, "%s", msg);
	if (r->o.message)
		r->o.message(r->o.ctx, msg);
}

/* ---- resume ---------------------------------------------------------------- */

/* The line (from 1) where a and b first differ. */
static long first_diff_line(const unsigned char *a, size_t la, const unsigned char *b, size_t lb)
{
	long line = 1;
	for (size_t i = 0; i < la && i < lb && a[i] == b[i]; i++)
		line += a[i] == '\n';
	return line;
}

/* DIR's steps.csv and cones.csv as the checkpoint committed them: a file
 * that differs from the checkpoint's copy (edited, damaged or missing) is
 * written again from the copy and the user is told which line differed.  A
 * file that goes on past the copy by whole lines (rows of a step after the
 * checkpoint's, written before a kill) is as it should be. */
static int restore_copies(struct dc_rundir *r, const struct dc_checkpoint *ck, char *err)
{
	int rc = DC_OK;
	for (int k = 0; rc == DC_OK && k < NCOPIED; k++) {
		const enum run_file f = copied_files[k];
		const struct dc_checkpoint_copy *cp = NULL;
		for (int j = 0; j < ck->ncopy; j++)
			if (strcmp(ck->copy[j].name, run_files[f]) == 0)
				cp = &ck->copy[j];
		if (!cp) {
			snprintf(err, DC_ERRLEN, "cannot resume: %.300s holds no copy of %s",
			         r->path[RF_CHECKPOINT], run_files[f]);
			return DC_EINVAL;
		}
		unsigned char *disk = NULL;
		size_t len = 0;
		char msg[DC_ERRLEN];
		int missing = dc_io_read_file(r->path[f], copied_max(r, f), &disk, &len, msg) != DC_OK;
		int same = !missing && len >= cp->len && memcmp(disk, cp->data, cp->len) == 0 &&
		           (len == cp->len || cp->len == 0 || cp->data[cp->len - 1] == '\n');
		long line = missing ? 0 : first_diff_line(disk, len, cp->data, cp->len);
		free(disk);
		if (same)
			continue;
		rc = dc_atomic_write_data(r->path[f], cp->data, cp->len, err);
		if (rc != DC_OK)
			break;
		r->nrestored++;
		if (missing)
			note(r, "%s could not be read (%.300s): written again from %s", r->path[f], msg,
			     run_files[RF_CHECKPOINT]);
		else
			note(r, "%s differs from what %s committed, from line %ld on (edited or "
			     "damaged): written again from the checkpoint", r->path[f],
			     run_files[RF_CHECKPOINT], line);
	}
	return rc;
}

/* The observables of the steps the checkpoint holds, read back from
 * steps.csv and cones.csv (written before the checkpoint, with %.17g, so
 * they hold those steps exactly; the positions of earlier steps are not in
 * the checkpoint, so they cannot be recomputed). */
static int restore_obs(struct dc_rundir *r, char *err)
{
	struct dc_step *rows = NULL;
	struct dc_steps_extra ex = { 0 };
	struct dc_cone_row *cr = NULL;
	int nrows = 0, ncr = 0, miss;
	const double *v[DC_OBS_NCOL];
	const int steps = dc_experiment_last_step(&r->p) + 1;
	int rc = dc_steps_csv_read(r->path[RF_STEPS], steps, &rows, &nrows, &ex, err);
	if (rc == DC_OK && nrows < r->nrows) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.300s has %d steps, the checkpoint %d",
		         r->path[RF_STEPS], nrows, r->nrows);
		rc = DC_EINVAL;
	}
	if (rc == DC_OK && (miss = dc_obs_out_find_columns(&ex, nrows, v)) >= 0) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.300s has no column '%s'",
		         r->path[RF_STEPS], dc_obs_column_name(miss));
		rc = DC_EINVAL;
	}
	if (rc == DC_OK)
		rc = dc_cones_csv_read(r->path[RF_CONES], steps * DC_OBS_CONE_CAP, &cr, &ncr, err);
	int j = 0;
	for (int k = 0; rc == DC_OK && k < r->nrows; k++) {
		struct dc_step_obs so = dc_obs_out_row(v, k);
		struct dc_cone cone[DC_OBS_CONE_CAP];
		int nc = 0, nmaj = 0;
		for (; j < ncr && cr[j].step == k; j++)
			if (nc < DC_OBS_CONE_CAP) {
				nmaj += cr[j].c.major;
				cone[nc++] = cr[j].c;
			}
		so.n_arcs = nc;
		if (rows[k].step != k || nmaj != so.n_cones ||
		    memcmp(&rows[k].eps, &r->rows[k].eps, sizeof rows[k].eps) != 0) {
			snprintf(err, DC_ERRLEN, "cannot resume: step %d of %.300s or %s does not match "
			         "the checkpoint", k, r->path[RF_STEPS], run_files[RF_CONES]);
			rc = DC_EINVAL;
			break;
		}
		rc = dc_obs_series_push(&r->obs.ser, k, r->rows[k].eps, r->rows[k].force, &so, cone,
		                        nc, err);
	}
	free(rows);
	free(cr);
	dc_steps_extra_free(&ex);
	return rc;
}

/* DIR/vtk/step_NNNNNN.vtu of step written again from its snapshot (which
 * holds every column of it). */
static int restore_vtu(struct dc_rundir *r, int step, const char *snap, char *err)
{
	const int n = dc_experiment_sheet(r->ex)->n;
	const struct dc_dump_limits lim = { n, dc_dump_coord_max(r->p.R_p), step };
	struct dc_dump_frame *fr = NULL;
	struct dc_column *cols = NULL;
	int nfr = 0;
	int rc = dc_dump_read_limited(snap, &lim, &fr, &nfr, err);
	if (rc == DC_OK && nfr != 1) {
		snprintf(err, DC_ERRLEN, "%.300s holds %d frames, not one", snap, nfr);
		rc = DC_EIO;
	}
	if (rc == DC_OK && !(cols = malloc((size_t)(fr->ncol > 0 ? fr->ncol : 1) * sizeof *cols))) {
		snprintf(err, DC_ERRLEN, "out of memory for the columns of %.300s", snap);
		rc = DC_ENOMEM;
	}
	for (int c = 0; rc == DC_OK && c < fr->ncol; c++)
		cols[c] = (struct dc_column){ fr->name[c], fr->v + (size_t)c * (size_t)n };
	if (rc == DC_OK)
		rc = write_vtu(r, step, fr->x, cols, fr->ncol, err);
	if (rc == DC_OK)
		note(r, "the VTK file of step %d was missing: written again from %s", step, snap);
	free(cols);
	dc_dump_frames_free(fr, nfr);
	return rc;
}

/* The snapshots and profiles of the checkpoint's steps: a missing profile
 * or VTK file is written again from its snapshot, a missing last snapshot
 * from the checkpoint; a missing earlier snapshot cannot be (its positions
 * are in no other file), so the resume is refused (DC_EINVAL). */
static int restore_snapshots(struct dc_rundir *r, char *err)
{
	const int n = dc_experiment_sheet(r->ex)->n;
	const int last = r->nrows > 0 ? r->rows[r->nrows - 1].step : -1;
	char path[4300], prof[2][4300];
	int rc = DC_OK;
	double *x = NULL;
	for (int k = 0; rc == DC_OK && k < r->nrows; k++) {
		const int step = r->rows[k].step;
		if (!has_snapshot(&r->p, step))
			continue;
		rc = dc_snapshot_path(path, sizeof path, r->dir, step, err);
		snprintf(prof[0], sizeof prof[0], "%s/profiles/circ_step_%06d.csv", r->dir, step);
		snprintf(prof[1], sizeof prof[1], "%s/profiles/radial_step_%06d.csv", r->dir, step);
		if (rc != DC_OK)
			break;
		if (!file_exists(path) && step == last) {
			rc = write_snapshot(r, step, err);
			if (rc == DC_OK)
				note(r, "%s was missing: written again from %s", path,
				     run_files[RF_CHECKPOINT]);
			continue;
		}
		if (!file_exists(path)) {
			snprintf(err, DC_ERRLEN, "cannot resume: %.300s is missing (the snapshot of "
			         "step %d; its positions are in no other file, so it cannot be written "
			         "again): put it back, or start the run again with --force", path, step);
			rc = DC_EINVAL;
			break;
		}
		if (r->p.vtk) {
			char vtu[4300];
			rc = dc_vtu_path(vtu, sizeof vtu, r->dir, step, err);
			if (rc == DC_OK && !file_exists(vtu))
				rc = restore_vtu(r, step, path, err);
			if (rc != DC_OK)
				break;
		}
		if (file_exists(prof[0]) && file_exists(prof[1]))
			continue;
		if (!x && !(x = malloc(3 * (size_t)n * sizeof *x))) {
			snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
			rc = DC_ENOMEM;
			break;
		}
		rc = dc_snapshot_read(r->dir, step, n, dc_dump_coord_max(r->p.R_p), x, err);
		if (rc == DC_OK)
			rc = dc_obs_out_write_profiles(&r->obs, r->dir, step, x, err);
		if (rc == DC_OK)
			note(r, "the profiles of step %d were missing: written again from %s", step,
			     path);
	}
	free(x);
	if (rc == DC_OK && r->p.vtk && r->nrows > 0)
		rc = write_series(r, err);   /* the series of the VTK files restored */
	return rc;
}

/* ---- figures ---------------------------------------------------------------- */

/* Positions for the figures: the current step from memory, others from
 * their snapshots. */
static int run_positions(void *ctx, int step, double *x, char *err)
{
	struct dc_rundir *r = ctx;
	const int n = dc_experiment_sheet(r->ex)->n;
	if (r->nrows > 0 && step == r->rows[r->nrows - 1].step) {
		memcpy(x, dc_experiment_positions(r->ex), 3 * (size_t)n * sizeof *x);
		return DC_OK;
	}
	return dc_snapshot_read(r->dir, step, n, dc_dump_coord_max(r->p.R_p), x, err);
}

/* DIR/figures/ from the steps so far (at the end and at an interruption). */
static int write_figures(struct dc_rundir *r, char *err)
{
	int *avail = malloc((size_t)(r->nrows > 0 ? r->nrows : 1) * sizeof *avail);
	int na = 0;
	if (!avail || r->nrows < 1) {
		free(avail);
		if (r->nrows < 1)
			return DC_OK;
		snprintf(err, DC_ERRLEN, "figures: out of memory");
		return DC_ENOMEM;
	}
	const int k1 = first_cone_step(r);
	for (int k = 0; k < r->nrows; k++) {
		const int step = r->rows[k].step;
		char path[4200];
		int event = k1 >= 0 && (step == k1 || step == k1 - 1) &&
		            dc_snapshot_path(path, sizeof path, r->dir, step, err) == DC_OK &&
		            file_exists(path);
		if (has_snapshot(&r->p, step) || cont_snapshot(r, k) || event || k == r->nrows - 1)
			avail[na++] = step;
	}
	char msg[DC_ERRLEN];
	int rc = dc_obs_out_write_figures(&r->obs, r->dir, r->rows, r->nrows, avail, na,
	                                  run_positions, r, msg);
	free(avail);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "figures: %.480s", msg);
		dc_log_printf(r->log, "error: %s", err);
	} else {
		dc_log_printf(r->log, "figures written to %s/figures", r->dir);
	}
	return rc;
}

/* ---- open ------------------------------------------------------------------ */

/* This session's provenance, and the run's: for a resume the one its
 * params.json holds (the build that started the run), unless it holds
 * none (a run of an older dcone, or a damaged file). */
static void run_provenance(struct dc_rundir *r)
{
	char msg[DC_ERRLEN];
	dc_provenance_collect(&r->pv_session, r->p.threads);
	r->pv_run = r->pv_session;
	if (r->o.mode != DC_RUNDIR_RESUME)
		return;
	if (dc_provenance_read_json(r->path[RF_JSON], &r->pv_run, msg) != DC_OK) {
		r->pv_run = r->pv_session;
		note(r, "%.400s: params.json and summary.json get this build's provenance", msg);
	}
}

int dc_rundir_load_params(const char *dir, struct dc_params *p,
                          struct dc_params_prov *prov, char *err)
{
	char ini[4200];
	if (snprintf(ini, sizeof ini, "%s/%s", dir, run_files[RF_CASE]) >= (int)sizeof ini) {
		snprintf(err, DC_ERRLEN, "run directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	dc_params_defaults(p);
	if (prov)
		dc_params_prov_init(prov);
	int rc = dc_params_load_ini(p, prov, ini, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(p, prov, err);
	return rc;
}

/* The checkpoint of a resume into r (after the experiment is built). */
static int load_checkpoint(struct dc_rundir *r, struct dc_checkpoint *ck, char *err)
{
	const int n = dc_experiment_sheet(r->ex)->n;
	int rc = dc_checkpoint_read(r->path[RF_CHECKPOINT], n, dc_experiment_last_step(&r->p) + 1,
	                            r->fingerprint, ck, err);
	if (rc == DC_OK && ck->nrows != ck->st.next_step) {
		snprintf(err, DC_ERRLEN, "%.300s holds %d steps but continues at step %d",
		         r->path[RF_CHECKPOINT], ck->nrows, ck->st.next_step);
		rc = DC_EINVAL;
	}
	if (rc == DC_OK)
		rc = dc_experiment_set_state(r->ex, &ck->st, err);
	return rc;
}

/* Bytes of the step records of a run of p (its rows and their observables,
 * kept in memory for the whole run), and per step. */
static double step_bytes(const struct dc_params *p, double *per)
{
	*per = (double)(sizeof(struct dc_step) + dc_obs_series_step_bytes());
	return ((double)dc_experiment_last_step(p) + 1.0) * *per;
}

/* "steps = N (from SOURCE) needs X GB (cont_points = N for a continuation) for the step records (B bytes a step)" */
static void steps_need(const struct dc_rundir *r, char *buf, size_t len)
{
	char src[DC_WHERE_LEN + 32];
	double per, need = step_bytes(&r->p, &per);
	/* the rows' count: cont_points for a continuation, steps otherwise */
	const int cont = r->p.protocol == DC_PROTOCOL_CONTINUATION;
	const char *key = cont ? "cont_points" : "steps";
	dc_params_source(r->prov, dc_params_index(key), src, sizeof src);
	snprintf(buf, len, "%s = %d (%.300s) needs %.3g GB for the step records (%.0f bytes "
	         "a step, kept for the whole run)", key, cont ? r->p.cont_points : r->p.steps, src,
	         need / 1e9, per);
}

/* The step records must fit in this machine's memory. */
static int check_step_memory(const struct dc_rundir *r, char *err)
{
	double per, need = step_bytes(&r->p, &per);
	const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
	const double have = (double)pages * (double)page;
	if (pages <= 0 || page <= 0 || need <= have)
		return DC_OK;   /* (an unknown size of memory: the allocation decides) */
	char what[DC_ERRLEN];
	steps_need(r, what, sizeof what);
	snprintf(err, DC_ERRLEN, "%.400s, more than this machine's %.3g GB of memory", what,
	         have / 1e9);
	return DC_EINVAL;
}

/* The buffers of the run and the observables; for a resume the rows and
 * observables of the checkpoint's steps. */
static int alloc_run(struct dc_rundir *r, const struct dc_checkpoint *ck, char *err)
{
	const int n = dc_experiment_sheet(r->ex)->n;
	r->rows = calloc((size_t)dc_experiment_last_step(&r->p) + 1, sizeof *r->rows);
	r->term_col = malloc(2 * DC_NTERMS * (size_t)n * sizeof *r->term_col);
	r->x_last = malloc(3 * (size_t)n * sizeof *r->x_last);
	r->x_last_step = -1;
	if (!r->rows || !r->term_col || !r->x_last) {
		char what[DC_ERRLEN];
		steps_need(r, what, sizeof what);
		snprintf(err, DC_ERRLEN, "out of memory for %d particles and the step records: %.400s",
		         n, what);
		return DC_ENOMEM;
	}
	int rc = r->p.vtk ? dc_sheet_triangles(dc_experiment_sheet(r->ex), &r->tri, &r->ntri, err)
	                  : DC_OK;
	if (rc != DC_OK)
		return rc;
	rc = dc_obs_out_init(&r->obs, dc_experiment_setup(r->ex), dc_experiment_last_step(&r->p) + 1, err);
	if (rc == DC_ENOMEM) {
		char what[DC_ERRLEN], why[DC_ERRLEN];
		steps_need(r, what, sizeof what);
		snprintf(why, sizeof why, "%s", err);
		snprintf(err, DC_ERRLEN, "%.100s (%.400s)", why, what);
	}
	if (rc != DC_OK)
		return rc;
	r->obs_ready = 1;
	rc = dc_selfcheck_create(&r->selfcheck, dc_experiment_sheet(r->ex),
	                         dc_params_self_radius(&r->p), err);
	if (rc != DC_OK)
		return rc;
	if (ck) {
		memcpy(r->rows, ck->rows, (size_t)ck->nrows * sizeof *r->rows);
		r->nrows = ck->nrows;
		r->first_step = ck->st.next_step;
	}
	return DC_OK;
}

static void rundir_free(struct dc_rundir *r)
{
	if (!r)
		return;
	dc_experiment_destroy(r->ex);
	free(r->rows);
	free(r->cont_col);
	free(r->term_col);
	free(r->tri);
	free(r->x_last);
	free(r->prov);
	if (r->obs_ready)
		dc_obs_out_free(&r->obs);
	dc_selfcheck_destroy(r->selfcheck);
	if (r->lock_fd >= 0)
		close(r->lock_fd);
	free(r);
}

int dc_rundir_open(struct dc_rundir **rd, const struct dc_rundir_opts *o,
                   const struct dc_params *p, const struct dc_params_prov *prov,
                   int *input_error, char *err)
{
	struct dc_checkpoint ck = { 0 };
	int bad = 1, rc = DC_OK;

	*rd = NULL;
	struct dc_rundir *r = calloc(1, sizeof *r);
	if (r)
		r->prov = malloc(sizeof *r->prov);
	if (!r || !r->prov) {
		rundir_free(r);
		if (input_error)
			*input_error = 0;
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	r->lock_fd = -1;
	r->o = *o;
	r->p = *p;
	if (prov)
		*r->prov = *prov;
	else
		dc_params_prov_init(r->prov);
	if (!o->dir || o->dir[0] == '\0' ||
	    snprintf(r->dir, sizeof r->dir, "%s", o->dir) >= (int)sizeof r->dir) {
		snprintf(err, DC_ERRLEN, "bad run directory name '%.300s'", o->dir ? o->dir : "");
		rc = DC_EINVAL;
	}
	r->o.dir = r->dir;
	for (int f = 0; rc == DC_OK && f < RF_COUNT; f++)
		if (snprintf(r->path[f], sizeof r->path[f], "%s/%s", r->dir, run_files[f]) >=
		    (int)sizeof r->path[f]) {
			snprintf(err, DC_ERRLEN, "run directory name too long: %.300s", r->dir);
			rc = DC_EINVAL;
		}
	if (rc == DC_OK && o->mode == DC_RUNDIR_RESUME) {
		if (!file_exists(r->dir)) {
			snprintf(err, DC_ERRLEN, "cannot resume: %.300s does not exist", r->dir);
			rc = DC_EINVAL;
		} else if (!file_exists(r->path[RF_CHECKPOINT])) {
			snprintf(err, DC_ERRLEN, "cannot resume: %.300s has no %s, so there is "
			         "nothing to resume", r->dir, run_files[RF_CHECKPOINT]);
			rc = DC_EINVAL;
		}
	} else if (rc == DC_OK) {
		rc = check_new_dir(r->dir, o->mode, err);
	}
	if (rc == DC_OK)
		rc = check_step_memory(r, err);   /* before the lock makes DIR */
	/* from here on DIR is this process's alone: no other run, resume or
	 * analysis starts in it, none of them is going on in it */
	if (rc == DC_OK) {
		rc = lock_dir(r, err);
	} else if (rc == DC_EEXIST && held_by_other(r, err)) {
		rc = DC_EBUSY;   /* not empty because a run is going on in it */
	}
	if (rc == DC_OK && o->mode != DC_RUNDIR_RESUME)
		rc = check_new_dir(r->dir, o->mode, err);   /* again, under the lock */
	if (rc == DC_OK)
		run_provenance(r);
	if (rc == DC_OK) {
		bad = 0;
		rc = dc_params_fingerprint(&r->p, r->fingerprint, sizeof r->fingerprint);
		if (rc != DC_OK)
			snprintf(err, DC_ERRLEN, "the parameter fingerprint does not fit");
	}
	if (rc == DC_OK && r->p.protocol == DC_PROTOCOL_CONTINUATION) {
		rc = dc_params_check_continuation(&r->p, r->prov, err);
		bad = rc == DC_EINVAL;
	}
	if (rc == DC_OK) {
		rc = dc_experiment_create(&r->ex, &r->p, err);
		bad = rc == DC_EINVAL;
	}
	if (rc == DC_OK && o->mode == DC_RUNDIR_RESUME) {
		rc = load_checkpoint(r, &ck, err);
		bad = rc != DC_OK;
	}
	if (rc == DC_OK) {
		/* from here on a failure is the job's: memory, or a steps.csv or
		 * cones.csv that disagrees with the checkpoint (a damaged run) */
		bad = 0;
		rc = alloc_run(r, o->mode == DC_RUNDIR_RESUME ? &ck : NULL, err);
		if (rc == DC_OK && o->mode == DC_RUNDIR_RESUME)
			rc = restore_copies(r, &ck, err);
		if (rc == DC_OK && o->mode == DC_RUNDIR_RESUME)
			rc = restore_obs(r, err);
		if (rc == DC_OK && o->mode == DC_RUNDIR_RESUME) {
			rc = restore_snapshots(r, err);
			bad = rc == DC_EINVAL;
		}
		/* events.csv and summary.json follow from the observables restored
		 * (and are written again after every step the resume computes) */
		if (rc == DC_OK && r->nrestored > 0 && r->nrows > 0)
			rc = dc_obs_out_write_tables(&r->obs, r->dir, r->rows, r->nrows, &r->pv_run,
			                             NULL, err);
	}
	dc_checkpoint_free(&ck);
	if (input_error)
		*input_error = rc != DC_OK && bad;
	if (rc != DC_OK) {
		unlock_dir(r);
		rundir_free(r);
		return rc;
	}
	*rd = r;
	return DC_OK;
}

/* ---- run ------------------------------------------------------------------- */

/* The first writes: DIR, case.ini, params.json, the log. */
static int open_dir(struct dc_rundir *r, char *err)
{
	const int resume = r->o.mode == DC_RUNDIR_RESUME;
	char sub[4200];

	int rc = dc_io_mkdirs(r->dir, err);
	if (rc == DC_OK && r->o.mode == DC_RUNDIR_FORCE)
		rc = clear_run(r, err);
	if (rc == DC_OK && r->nkept > 0)
		note(r, "--force left %d entr%s in %s that dcone did not write: %s", r->nkept,
		     r->nkept == 1 ? "y" : "ies", r->dir, r->kept);
	snprintf(sub, sizeof sub, "%s/%s", r->dir, snapshot_dir);
	if (rc == DC_OK)
		rc = dc_io_mkdir(sub, err);
	if (rc == DC_OK && !resume)
		rc = dc_params_write_ini(r->path[RF_CASE], &r->p, r->prov, err);
	if (rc == DC_OK)
		rc = dc_params_write_json(r->path[RF_JSON], &r->p, dc_experiment_sheet(r->ex),
		                          dc_experiment_setup(r->ex)->support.n_fixed, &r->pv_run,
		                          err);
	if (rc == DC_OK)
		rc = dc_log_open(&r->log, r->dir, err);
	return rc;
}

static void log_start(struct dc_rundir *r)
{
	const struct dc_sheet *s = dc_experiment_sheet(r->ex);

	char line[2048];

	if (r->o.command)
		dc_log_printf(r->log, "dcone %s: %s", dc_version(), r->o.command);
	dc_provenance_build_line(&r->pv_session, line, sizeof line);
	dc_log_printf(r->log, "%s", line);
	dc_provenance_machine_line(&r->pv_session, line, sizeof line);
	dc_log_printf(r->log, "%s", line);
	if (!dc_provenance_same_build(&r->pv_run, &r->pv_session)) {
		dc_provenance_build_line(&r->pv_run, line, sizeof line);
		dc_log_printf(r->log, "another build started this run (params.json and summary.json "
		              "keep its provenance): %s", line);
	}
	if (r->first_step > 0)
		dc_log_printf(r->log, "resuming %s at step %d of %d", r->dir, r->first_step,
		              r->p.steps);
	else
		dc_log_printf(r->log, "new run in %s: %d load steps", r->dir, r->p.steps);
	for (int i = 0; i < dc_params_count(); i++) {
		char val[64], src[DC_WHERE_LEN + 32];
		dc_params_format_value(&r->p, i, val, sizeof val);
		dc_params_source(r->prov, i, src, sizeof src);
		dc_log_printf(r->log, "  %s = %s (%s)", dc_params_info(i)->key, val, src);
	}
	const struct dc_support *sup = &dc_experiment_setup(r->ex)->support;
	dc_log_printf(r->log, "sheet: %d particles, %d bonds, %d triplets, %d %s", s->n,
	              s->bonds.n, s->trip.n, sup->n_fixed, sup->ops->held);
	for (int k = 0; k < r->nnotes; k++)
		dc_log_printf(r->log, "%s", r->notes[k]);
	const struct dc_setup *su = dc_experiment_setup(r->ex);
	const double rest = dc_setup_rest_fraction(su);
	if (rest < 1.0)
		say(r, "warning: the flat sheet reaches the circle where it meets the ring's lip "
		    "(R_r + ring_lip + contact_radius = %.6g mm about the ring's centre, the sheet's "
		    "centre %.3g mm off it) on %.0f %% of its circumference (R_p = %.6g mm, "
		    "q0 = %.6g mm): elsewhere its edge alone meets the ring, and the cone analysis "
		    "counts that arc as lifted from the start", su->ring.R_t,
		    hypot(su->off[0], su->off[1]), 100.0 * rest, r->p.R_p, r->p.q0);
}

/* The steps left.  DC_OK at the last step, else as dc_rundir_run. */
/* The pass-through check of the step just done (its row, the last, and
 * st get its counts), and a warning in the log where the sheet passes
 * through itself: an edge through a triangle, or, without self-contact,
 * particles closer than self_radius (with it, those are its contacts). */
static int check_pass_through(struct dc_rundir *r, struct dc_step *st, char *err)
{
	struct dc_selfcheck_result sc;
	int rc = dc_selfcheck_run(r->selfcheck, dc_experiment_positions(r->ex), &sc, err);
	if (rc != DC_OK)
		return rc;
	st->self_close = r->rows[r->nrows - 1].self_close = sc.n_close;
	st->self_cross = r->rows[r->nrows - 1].self_cross = sc.n_cross;
	if (sc.n_cross > 0 || (sc.n_close > 0 && !r->p.self_contact))
		say(r, "warning: step %d (eps %.6g): the sheet passes through itself: %d lattice "
		    "edges cross a lattice triangle, %d pairs of particles that are not lattice "
		    "neighbours are closer than self_radius = %.6g mm%s", st->step, st->eps,
		    sc.n_cross, sc.n_close, dc_params_self_radius(&r->p),
		    r->p.self_contact ? " (in self-contact)" : " (self_contact = off)");
	return DC_OK;
}

static int run_steps(struct dc_rundir *r, char *err)
{
	const struct dc_params *p = &r->p;
	char msg[DC_ERRLEN];

	const int kh = dc_experiment_hold_step(p), last = dc_experiment_last_step(p);
	while (dc_experiment_next_index(r->ex) <= last) {
		struct dc_step st;
		msg[0] = '\0';
		int rc = dc_experiment_next(r->ex, &st, msg);
		if (rc != DC_OK) {
			snprintf(err, DC_ERRLEN, "step %d failed: %.400s", dc_experiment_next_index(r->ex),
			         msg);
			return rc;
		}
		r->rows[r->nrows++] = st;
		add_phase_times(&r->pt, &st);
		double t0 = dc_now_seconds();
		rc = dc_obs_out_step(&r->obs, st.step, st.eps, st.force, dc_experiment_positions(r->ex),
		                     msg);
		if (rc == DC_OK)
			rc = check_pass_through(r, &st, msg);
		double t1 = dc_now_seconds();
		r->pt.observe += t1 - t0;
		if (rc != DC_OK) {
			snprintf(err, DC_ERRLEN, "step %d: observables: %.400s", st.step, msg);
			return rc;
		}
		rc = write_step(r, &st, msg);
		r->pt.write += dc_now_seconds() - t1;
		if (rc != DC_OK) {
			snprintf(err, DC_ERRLEN, "step %d: %.450s", st.step, msg);
			return rc;
		}
		log_step(r, &st);
		if (kh >= 0 && st.step == kh + 1)
			say(r, "hold at eps %.6g for %.6g ms: F %.9g -> %.9g N (change %.3g N), "
			    "E_kin %.3g mJ", st.eps, st.time - r->rows[kh].time, r->rows[kh].force,
			    st.force, st.force - r->rows[kh].force, st.E_kin);
		if (st.gauge_reaction > st.gauge_bound)
			say(r, "warning: step %d (eps %.6g): the gauge of the support's rigid modes "
			    "did work: reaction %.3g N > %.3g N, the most a mode without stiffness "
			    "leaves at the residual %.3g N", st.step, st.eps, st.gauge_reaction,
			    st.gauge_bound, st.residual);
		if (!st.converged) {
			say(r, "warning: step %d (eps %.6g) did not converge: residual %.3g N > "
			    "ftol %.3g N after %d iterations", st.step, st.eps, st.residual,
			    p->ftol, st.iterations);
			if (p->on_fail == DC_ON_FAIL_STOP) {
				snprintf(err, DC_ERRLEN, "stopped after step %d because on_fail = stop",
				         st.step);
				return DC_ENOCONV;
			}
		}
		if (r->o.progress)
			r->o.progress(r->o.ctx, &st, r->first_step, last);
		if (r->o.stop && atomic_load(r->o.stop)) {
			snprintf(err, DC_ERRLEN, "interrupted at step %d", st.step);
			return DC_EINTR;
		}
	}
	/* a continuation ends at its first stable point at eps_max, or at
	 * its cap of rows */
	const struct dc_step *end = r->nrows > 0 ? &r->rows[r->nrows - 1] : NULL;
	if (p->protocol == DC_PROTOCOL_CONTINUATION && r->nrows == last + 1 && end &&
	    !(end->stable && end->eps >= p->eps_max)) {
		char src[DC_WHERE_LEN + 32];
		dc_params_source(r->prov, dc_params_index("cont_points"), src, sizeof src);
		say(r, "warning: the path stopped at cont_points = %d (%.300s) rows after the flat "
		    "sheet, at eps %.6g before eps_max = %.6g: raise cont_points to go on",
		    p->cont_points, src, end->eps, p->eps_max);
	}
	return DC_OK;
}

int dc_rundir_run(struct dc_rundir *r, char *err)
{
	char ferr[DC_ERRLEN];

	if (dc_rundir_complete(r))
		return DC_OK;
	const int k = dc_rundir_stopped_on_fail(r);
	if (k >= 0) {
		/* resuming would compute the next step from an equilibrium that
		 * was not found, which is what on_fail = stop asked not to do */
		snprintf(err, DC_ERRLEN,
		         "step %d (eps %.6g) did not converge and on_fail = stop: the run ended "
		         "there, so there is nothing to resume (a resumed run keeps its "
		         "parameters; to go past step %d start a new run, e.g. with a smaller "
		         "load step, a larger max_iter or on_fail = continue)",
		         k, r->rows[r->nrows - 1].eps, k);
		return DC_ENOCONV;
	}
	int rc = open_dir(r, err);
	if (rc != DC_OK)
		return rc;
	log_start(r);
	rc = run_steps(r, err);
	if (rc != DC_OK)
		dc_log_printf(r->log, "%s", err);
	double t0 = dc_now_seconds();
	int frc = write_figures(r, ferr);
	r->pt.figures = dc_now_seconds() - t0;
	char phases[512];
	dc_rundir_phase_times(r, phases, sizeof phases);
	dc_log_printf(r->log, "time by phase%s: %s", r->first_step > 0 ? " (this session)" : "",
	              phases);
	if (frc != DC_OK && rc == DC_OK) {
		memcpy(err, ferr, DC_ERRLEN);
		rc = frc;
	}
	return rc;
}

int dc_rundir_complete(const struct dc_rundir *r)
{
	return dc_experiment_next_index(r->ex) > dc_experiment_last_step(&r->p);
}

const struct dc_step *dc_rundir_rows(const struct dc_rundir *r, int *nrows)
{
	*nrows = r->nrows;
	return r->rows;
}

int dc_rundir_first_step(const struct dc_rundir *r) { return r->first_step; }

int dc_rundir_summary(const struct dc_rundir *r, struct dc_summary *sum, char *err)
{
	struct dc_event *ev = NULL;
	int nev = 0;
	if (!r->obs_ready || r->obs.ser.n < 1) {
		snprintf(err, DC_ERRLEN, "no step has been done");
		return DC_EINVAL;
	}
	int rc = dc_obs_events(&r->obs.ser, &ev, &nev, sum, err);
	free(ev);
	return rc;
}

const struct dc_params *dc_rundir_params(const struct dc_rundir *r) { return &r->p; }

int dc_rundir_stopped_on_fail(const struct dc_rundir *r)
{
	if (r->p.on_fail != DC_ON_FAIL_STOP || r->nrows == 0 ||
	    r->rows[r->nrows - 1].converged)
		return -1;
	return r->rows[r->nrows - 1].step;
}

int dc_rundir_all_converged(const struct dc_rundir *r)
{
	for (int i = 0; i < r->nrows; i++)
		if (!r->rows[i].converged)
			return 0;
	return 1;
}

void dc_rundir_log(struct dc_rundir *r, const char *fmt, ...)
{
	char msg[2 * DC_ERRLEN];
	va_list ap;

	if (!r || !r->log)
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	dc_log_printf(r->log, "%s", msg);
}

int dc_rundir_close(struct dc_rundir *r, char *err)
{
	int rc = DC_OK;
	if (r && r->log)
		rc = dc_log_close(r->log, err);
	rundir_free(r);
	return rc;
}
