/* Parameter sweeps (docs/sweep.md): a plan names base parameters and the
 * swept ones; each point of the plan is an ordinary run directory
 * DIR/pNNNN (dcone/rundir.h), run in parallel by forked processes or by the
 * tasks of a SLURM job array, resumable point by point; DIR/sweep.csv is
 * built from what the points wrote.
 *
 * A sweep directory DIR holds
 *   plan.ini     the plan, byte for byte as given (what a resume, a SLURM
 *                task and --collect read: they need nothing else)
 *   points.csv   point,dir and the swept keys' values, one row per point
 *   pNNNN/       point N's run directory, and pNNNN/point.json its outcome
 *   sweep.csv    one row per point: parameters, status, summary observables
 *   sweep.lock   taken while DIR is prepared and while sweep.csv is written
 *   slurm/       sweep.sbatch and the tasks' output (with --slurm)
 *
 * Typical use (what dcone sweep does):
 *	dc_plan_load(&pl, "plan.ini", err);                 writes nothing
 *	dc_sweep_prepare(&pl, dir, &resumed, err);          DIR, plan.ini, points.csv
 *	dc_sweep_run(&pl, dir, &opts, &counts, err);        the points, sweep.csv
 */
#ifndef DCONE_SWEEP_H
#define DCONE_SWEEP_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/fit.h"
#include "dcone/params.h"

/* ---- the plan ---------------------------------------------------------------
 * An INI file.  [base] (or keys before any section): one value per key, as
 * in a case file.  [sweep]: every key is an axis of its own; the points are
 * all combinations of the axes.  [zip] or [zip NAME]: the keys of one such
 * section are one axis, varied together (lists of equal length).  Values of
 * a swept key:
 *   v1, v2, v3            a list (numbers, or names for keys that take one)
 *   lin(FIRST, LAST, N)   N values evenly spaced from FIRST to LAST
 *   log(FIRST, LAST, N)   N values in equal ratios from FIRST to LAST (> 0)
 *   range(FIRST, LAST, STEP)   FIRST, FIRST + STEP, ... up to LAST
 * (for an integer key, a generated value that misses an integer by the
 * generator's round-off only is that integer: lin(1, 50, 50) is 1, ..., 50)
 * [sbatch]: options of the SLURM batch script, `KEY = VALUE` for
 * `#SBATCH --KEY=VALUE` (dc_sbatch_check).  A parameter may be set once in a plan.  Point k
 * takes axis values in reading order with the last axis varying fastest
 * (nested loops in the order the axes appear). */
enum { DC_PLAN_MAX_POINTS = 100000 };

struct dc_plan_key {
	int param;             /* its row in the parameter table (params.h) */
	int axis;              /* the axis it belongs to */
	int line;              /* its line in the plan */
	int nval;
	char **val;            /* the values as text: a list's as written, lin/log/range's
	                          the shortest text that reads back to the value */
};

struct dc_plan_opt {       /* one [sbatch] option */
	char *key, *value;
	int line;
};

struct dc_plan {
	char *path;
	char *text;            /* the plan's bytes (NUL-terminated), len of them */
	size_t len;
	struct dc_params base; /* the defaults and [base], not resolved */
	struct dc_params_prov prov;
	int nkey;
	struct dc_plan_key *key;   /* the swept keys, in file order */
	int naxis;
	int *axis_len;         /* values per axis */
	int npoints;           /* product of axis_len (1 without axes) */
	int nsbatch;
	struct dc_plan_opt *sbatch;
};

/* Reads and checks a plan: every value must be one its key accepts
 * (dc_params_set), the rules between keys are left to each point (a point
 * that breaks one fails, the others run).  Errors name the file, line, key
 * and value: "plan.ini line 7: h = 'log(0.05, 0.2)': log() takes 3
 * arguments (FIRST, LAST, N), got 2".  On error *pl holds nothing. */
int dc_plan_load(struct dc_plan *pl, const char *path, char *err);
/* The same, reading path but naming the plan name in its sources and
 * messages (pl->path = name). */
int dc_plan_load_as(struct dc_plan *pl, const char *path, const char *name, char *err);
void dc_plan_free(struct dc_plan *pl);

/* Index into key j's values at point k. */
int dc_plan_value_index(const struct dc_plan *pl, int k, int j);

/* The parameters of point k (base and its values, sources "PLAN line N"),
 * not resolved.  prov may be NULL. */
int dc_plan_point(const struct dc_plan *pl, int k, struct dc_params *p,
                  struct dc_params_prov *prov, char *err);

/* DC_OK if plans a and b have the same points with the same parameters
 * (the fingerprints of dc_params_fingerprint, point by point; comments,
 * layout and [sbatch] may differ), else DC_EINVAL with the first
 * difference: "point 3 has R_r = 30 in a.ini (line 8), 31 in b.ini (line 8)". */
int dc_plan_same(const struct dc_plan *a, const struct dc_plan *b, char *err);

/* ---- the points ------------------------------------------------------------- */

enum dc_point_status {
	DC_POINT_PENDING = 0,  /* not run, or interrupted: the next run resumes it */
	DC_POINT_DONE,         /* every step done, every step converged */
	DC_POINT_NOCONV,       /* a step did not converge (on_fail = stop: the run stopped there) */
	DC_POINT_FAILED        /* the point could not run: bad parameters, an error */
};
/* "pending", "done", "not-converged", "failed". */
const char *dc_point_status_name(int status);

struct dc_point_result {
	int status;               /* enum dc_point_status */
	char message[DC_ERRLEN];  /* why, for not-converged and failed ("" else) */
};

/* "DIR/p0003" for point 3 (four digits at least).  DC_EINVAL if it does
 * not fit. */
int dc_sweep_point_dir(char *buf, size_t len, const char *dir, int k, char *err);

/* DIR/pNNNN/point.json: the outcome of point k, written atomically when
 * the point ends; read back with dc_point_result_read (DC_EIO with errno
 * ENOENT, and res pending, if there is none). */
int dc_point_result_write(const char *dir, int k, const struct dc_point_result *res,
                          char *err);
int dc_point_result_read(const char *dir, int k, struct dc_point_result *res, char *err);

/* Runs (or resumes, or skips) point k of the sweep in DIR, in this
 * process: takes the point's lock (DIR/pNNNN/point.lock, waiting while
 * another process holds it), then skips a point that has ended (done and
 * not-converged always, failed unless retry_failed), resumes one that has a
 * checkpoint, and starts the others afresh; records the outcome in
 * point.json.  *res gets it.  Returns DC_OK when the outcome is recorded
 * (whatever it is), DC_EINTR when *stop stopped the point (it stays
 * pending), another code if the outcome could not be recorded. */
int dc_sweep_run_point(const struct dc_plan *pl, const char *dir, int k, int retry_failed,
                       const atomic_int *stop, struct dc_point_result *res,
                       char *err);

/* ---- the sweep directory ------------------------------------------------------ */

/* A new sweep: creates DIR (absent or empty), writes DIR/points.csv and
 * then DIR/plan.ini (the plan's bytes), under DIR/sweep.lock; *resumed =
 * 0.  An existing sweep: DIR must hold a plan.ini with the same points
 * (dc_plan_same), else DC_EINVAL "the plan changed: ..."; writes nothing;
 * *resumed = 1.  Of several processes preparing one new DIR at once, the
 * first to take the lock writes the plan and the others find it: an
 * existing sweep to them.  A DIR that is not empty and holds no plan.ini
 * (nor what an interrupted preparation leaves: sweep.lock, points.csv):
 * DC_EEXIST.  A DIR with a control character: DC_EINVAL. */
int dc_sweep_prepare(const struct dc_plan *pl, const char *dir, int *resumed, char *err);

/* Points added to the sweep in DIR: if pl has every point of DIR's plan,
 * with the same parameters in the same order (dc_params_fingerprint), and
 * more after them, DIR/points.csv and then DIR/plan.ini become pl's, under
 * DIR/sweep.lock, and *extended = 1 (the ended points stay as they are;
 * dc_sweep_run runs the new ones).  Else nothing is written and *extended
 * = 0 (a DIR without a plan, or another plan: dc_sweep_prepare says why).
 * A process already running the sweep in DIR goes on with the old points. */
int dc_sweep_extend(const struct dc_plan *pl, const char *dir, int *extended, char *err);

/* The plan of the sweep in DIR (DIR/plan.ini); its path is then
 * "plan.ini", so that the sources of the points' values (in their case.ini
 * and messages) do not depend on where DIR is. */
int dc_sweep_load_plan(const char *dir, struct dc_plan *pl, char *err);

struct dc_sweep_counts {
	int total, done, noconv, failed, pending;
	int running;              /* points being run now (dc_sweep_run) */
};

/* Builds DIR/sweep.csv from the points' point.json and summary.json
 * (docs/sweep.md lists its columns) and counts the statuses.  The same
 * points give the same file, whoever ran them (forked processes, SLURM
 * tasks) and however often they were interrupted, but for the last
 * column, wall_seconds.  Written under DIR/sweep.lock, one writer at a
 * time (several processes may work on one sweep). */
int dc_sweep_collect(const struct dc_plan *pl, const char *dir,
                     struct dc_sweep_counts *counts, char *err);

struct dc_sweep_opts {
	int jobs;                 /* points run at once (>= 1) */
	int retry_failed;         /* run failed points again */
	const atomic_int *stop;   /* nonzero: stop (the running points stop after
	                             their step, stay pending) */
	/* While the points run, at least every 0.1 s (NULL: none): where the
	 * dcone program takes the signals that came (cli/cli_stop.h). */
	void (*poll)(void *ctx);
	/* In each point's process, right after the fork, before the point runs
	 * (NULL: none): where the dcone program starts the child's own signal
	 * thread. */
	void (*child_start)(void *ctx);
	/* After every change (a point started or ended; NULL: none). */
	void (*progress)(void *ctx, const struct dc_sweep_counts *c);
	/* When point k has ended (NULL: none). */
	void (*point_end)(void *ctx, int k, const struct dc_point_result *res);
	/* In point k's process, when the point could not be run or recorded
	 * (err: why; NULL: none): the sweep then records it as failed, with
	 * the process's exit status. */
	void (*point_error)(void *ctx, int k, const char *err);
	void *ctx;
};

/* Runs every point of the prepared sweep in DIR that has not ended, each
 * in a forked child process (dc_sweep_run_point), at most o->jobs at once;
 * a point that fails is recorded and the others go on.  A point whose lock
 * another process holds (another dcone sweep on DIR, a SLURM task) is put
 * off while others are free, then waited for.  Rewrites
 * DIR/sweep.csv whenever a point ends and at the end.  The children are
 * sent SIGTERM if this process dies (Linux) or *stop is set, and finish
 * their step.  Returns DC_OK when every point has ended (look at *c for
 * failures), DC_EINTR when stopped, or an error of the sweep itself (a
 * fork, sweep.csv). */
int dc_sweep_run(const struct dc_plan *pl, const char *dir, const struct dc_sweep_opts *o,
                 struct dc_sweep_counts *c, char *err);

/* ---- SLURM ------------------------------------------------------------------------
 * DIR/slurm/sweep.sbatch: a job array with one task per point in todo
 * (ntodo of them; all points if todo is NULL), at most max_parallel at
 * once (0: no limit), each task running `DCONE --point $SLURM_ARRAY_TASK_ID
 * DIR` (DCONE and DIR absolute, each in single quotes), with the plan's
 * [sbatch] options and then opts (nopt "KEY=VALUE", "--KEY=VALUE" or
 * "--KEY" texts, later ones winning), the tasks' output in
 * DIR/slurm/pNNNN.out.  A value (and the --output path) with a blank, a
 * quote, a backslash or a # is written in double quotes as sbatch reads
 * them, each % of DIR as %% in --output.  script (len bytes) gets its
 * path.  DC_EINVAL (nothing written) for what dc_sweep_slurm_check
 * refuses, or a DCONE with a control character. */
int dc_sweep_write_sbatch(const struct dc_plan *pl, const char *dir, const char *dcone,
                          const char *const *opts, int nopt, int max_parallel,
                          const int *todo, int ntodo, char *script, size_t len, char *err);

/* DC_OK if the sweep in dir (relative to the working directory, or
 * absolute) can be written as a batch script with the command line's
 * sbatch options opts: dir holds no control character, no backslash
 * (SLURM would not replace %4a in its output file names) and neither
 * "hetjob" nor "packjob" (sbatch reads them in any #SBATCH line as the
 * start of another job); every option passes dc_sbatch_check.  Else
 * DC_EINVAL: "--sbatch 'bad key=1': 'bad key' is not an sbatch option
 * name (...)".  What dcone sweep --slurm checks before it writes DIR. */
int dc_sweep_slurm_check(const char *dir, const char *const *opts, int nopt, char *err);

/* DC_OK if --KEY (klen bytes of key) with value (NULL: none) can be an
 * option of the batch script: the name is letters, digits, '-' and '_',
 * starting with a letter or digit, and not one that dcone sweep sets
 * itself (array, output, error, wait, parsable); neither name nor value
 * holds a control character, "hetjob" or "packjob".  Else DC_EINVAL with
 * err saying which, without where it came from (the caller's prefix):
 * the one check of a plan's [sbatch] and of --sbatch. */
int dc_sbatch_check(const char *key, size_t klen, const char *value, char *err);

/* DC_OK if s holds no control character (a byte below 0x20, or 0x7f),
 * else DC_EINVAL with err "WHAT 'TEXT' holds a control character: ...",
 * TEXT escaped (\n, \t, \r, \xNN, \\).  The sweep's paths (the plan,
 * the directory) go into messages, scripts and commands. */
int dc_sweep_check_text(const char *what, const char *s, char *err);

/* Writes s to f as one word for a POSIX shell: in single quotes, each '
 * as '\''.  1 on success, 0 on a write error. */
int dc_shell_quote(FILE *f, const char *s);

/* ---- fits ---------------------------------------------------------------------------
 * dcone fit DIR: log-log fits (dcone/fit.h) of relations between the columns
 * of DIR/sweep.csv, over the rows whose status is done and whose x and y
 * are finite and > 0; a per_point relation is fitted once for every done
 * point, over the rows of DIR/<its dir>/steps.csv whose x and y are finite
 * and > 0.  A fit is skipped, with the reason, when fewer than 3 such rows
 * remain, when x takes one value, or when a column it holds fixed takes
 * several. */
struct dc_fit_result {
	struct dc_relation rel;   /* what was fitted (its texts are the caller's) */
	char name[96];            /* the fit's name: rel.name, or rel.name-pNNNN per point */
	char table[128];          /* the rows' table: "sweep.csv" or "pNNNN/steps.csv" */
	int of_point;             /* per point: the point's number; else -1 */
	int ok;                   /* 1 fitted, 0 skipped */
	char why[DC_ERRLEN];      /* skipped: why */
	struct dc_fit fit;
	int n, dropped;           /* rows fitted; done rows left out (x or y not > 0) */
	int *point;               /* n: their point numbers */
	double *x, *y;            /* n */
	char figure[160];         /* the figure, relative to DIR ("" if none) */
};

/* Fits the nrel relations to DIR/sweep.csv (conf: e.g. 0.95), writes
 * DIR/fits.json (docs/output.md) and, if figures, DIR/fits/NAME.png for
 * every fit made (NAME the result's name).  *res (free with
 * dc_fit_results_free) gets *nres results: one per relation, in order, a
 * per_point relation giving one per done point instead.  DC_EINVAL: an
 * expression names no column of its table (err says which), DC_EIO: a
 * table cannot be read or an output written. */
int dc_sweep_fit(const char *dir, const struct dc_relation *rel, int nrel, double conf,
                 int figures, struct dc_fit_result **res, int *nres, char *err);
void dc_fit_results_free(struct dc_fit_result *res, int n);

#endif /* DCONE_SWEEP_H */
