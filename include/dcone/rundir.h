/* A run directory (docs/output.md): the experiment for resolved parameters
 * run into DIR, step by step, with every file of the run written after
 * every step, or the interrupted run in DIR continued from its checkpoint.
 * What `dcone run` does, and what every point of `dcone sweep` does.
 *
 * The files, relative to DIR:
 *   case.ini        the resolved parameters (what a resume reads back)
 *   params.json     the same, with the size of the sheet
 *   steps.csv       one row per load step, rewritten whole after each step
 *   snapshots/      step_NNNNNN.dump every dump_every steps, first and last
 *   vtk/            step_NNNNNN.vtu next to every snapshot and series.pvd
 *                   (parameter vtk; src/io/vtu.h)
 *   checkpoint.bin  the state after the last step (for a resume)
 *   log.txt         timestamped log lines
 *   cones.csv, events.csv, summary.json   the observables (obs_out.h)
 *   profiles/       z(phi) and z(r) at every snapshot step
 *   figures/        PNG figures, drawn at the end and at an interruption
 *   run.lock        the lock, held from dc_rundir_open to dc_rundir_close
 * Every file but log.txt is written atomically and the checkpoint last, so
 * an interrupted run leaves each of them whole and covering at least the
 * steps of the checkpoint.
 *
 * Use:
 *	dc_rundir_open(&rd, &opts, &p, prov, &input_error, err);   takes the lock
 *	if (!dc_rundir_complete(rd)) rc = dc_rundir_run(rd, err);
 *	dc_rundir_close(rd, err);
 * There is no global state: the caller sets the flag that opts.stop points
 * to (from another thread), and the run stops after the step it is in.
 *
 * Signals: METIS, which CHOLMOD calls to order the Hessian, installs
 * handlers for SIGTERM and SIGABRT while it runs and fails the ordering
 * when one fires, so a caller that stops runs on SIGTERM should block it
 * in every thread and take it with sigwait in a thread of its own, as the
 * dcone program does (cli/cli_stop.h), not with a handler. */
#ifndef DCONE_RUNDIR_H
#define DCONE_RUNDIR_H

#include <stdatomic.h>

#include "dcone/experiment.h"
#include "dcone/params.h"

enum dc_rundir_mode {
	DC_RUNDIR_NEW,     /* DIR must be absent or empty */
	DC_RUNDIR_FORCE,   /* DIR may hold a run: the files a run writes (and an
	                      analysis in DIR/analysis) are removed by name, never
	                      through a symbolic link; any others are left alone */
	DC_RUNDIR_RESUME   /* continue the run in DIR from its checkpoint, whose
	                      parameter fingerprint must be that of p */
};

struct dc_rundir_opts {
	const char *dir;
	enum dc_rundir_mode mode;
	const char *command;                /* the command line, for log.txt (NULL: none) */
	const atomic_int *stop;  /* nonzero: stop after the current step (NULL: never) */
	/* After every step (NULL: none): st the step just done, the first step
	 * of this session and the last step of the run. */
	void (*progress)(void *ctx, const struct dc_step *st, int first_step, int last_step);
	/* A line for the user (a warning, the hold), already in log.txt (NULL:
	 * log.txt only). */
	void (*message)(void *ctx, const char *msg);
	void *ctx;
	/* Names of the caller's own files in DIR (a sweep's point.lock and
	 * point.json), NULL-terminated: mode FORCE neither removes nor reports
	 * them (NULL: none). */
	const char *const *caller_files;
};

struct dc_rundir;

/* Everything that can be wrong with the input, checked before the run
 * writes a file of its own: the directory (DC_EEXIST: mode NEW and DIR is
 * not empty; DC_EINVAL: mode FORCE and a subdirectory is a symbolic link),
 * its lock (DC_EBUSY: "DIR is in use by another dcone run (pid N)"), the
 * sheet of p (resolved parameters), and for a resume the checkpoint and the
 * snapshots of its steps.  Takes DIR/run.lock (creating DIR if absent) and
 * holds it until dc_rundir_close.  A resume writes steps.csv and cones.csv
 * again from the checkpoint's copies where they differ, a missing profile
 * or last snapshot, events.csv and summary.json (docs/output.md says what
 * it guarantees).  p and prov (NULL: every value counts as a default) are
 * copied.  On error *rd is NULL, the lock is released (and a DIR it made
 * removed), and *input_error (may be NULL) is 1 if the input is at fault
 * (parameters, DIR, its lock, its checkpoint), 0 if the job failed
 * (memory, the solver's set-up). */
int dc_rundir_open(struct dc_rundir **rd, const struct dc_rundir_opts *o,
                   const struct dc_params *p, const struct dc_params_prov *prov,
                   int *input_error, char *err);

/* 1 if every step of the run is done (a resumed run that had finished). */
int dc_rundir_complete(const struct dc_rundir *rd);

/* Writes DIR's first files (a resume keeps case.ini and log.txt), then
 * computes the steps left, writing every file after each, and draws the
 * figures at the end (also when stopped).  Returns
 *   DC_OK       the last step is done (whether every step converged:
 *               dc_rundir_all_converged)
 *   DC_EINTR    *stop was set: stopped after a step ("interrupted at step k")
 *   DC_ENOCONV  a step did not converge and on_fail = stop (also, at once
 *               and writing nothing, for a resumed run that ended so:
 *               dc_rundir_stopped_on_fail)
 *   other       the run failed (a step, a file), err says which.
 * err is also written to log.txt.  On a complete run it writes nothing. */
int dc_rundir_run(struct dc_rundir *rd, char *err);

/* The step at which the run ended because it did not converge and on_fail
 * = stop (the last row, not converged), or -1. */
int dc_rundir_stopped_on_fail(const struct dc_rundir *rd);

/* The rows of the steps done so far (the checkpoint's, then this session's). */
const struct dc_step *dc_rundir_rows(const struct dc_rundir *rd, int *nrows);
/* The first step of this session (0 for a new run). */
int dc_rundir_first_step(const struct dc_rundir *rd);
/* The summary of the steps so far, as summary.json has it (n_w, F_c,
 * eps_c, N_max, theta_c, ...).  DC_EINVAL before the first step. */
struct dc_summary;
int dc_rundir_summary(const struct dc_rundir *rd, struct dc_summary *sum, char *err);
const struct dc_params *dc_rundir_params(const struct dc_rundir *rd);
/* This session's wall time by phase as one line (the solver's phases,
 * observables, output, figures), as log.txt records it at the end. */
void dc_rundir_phase_times(const struct dc_rundir *rd, char *buf, size_t len);
/* 1 if every step done so far converged. */
int dc_rundir_all_converged(const struct dc_rundir *rd);

/* A line in DIR/log.txt (nothing before dc_rundir_run has opened it). */
void dc_rundir_log(struct dc_rundir *rd, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* Closes log.txt and frees rd (NULL is fine).  DC_EIO if writes to the log
 * failed. */
int dc_rundir_close(struct dc_rundir *rd, char *err);

/* The parameters of the run in DIR: the defaults, then DIR/case.ini,
 * resolved (prov may be NULL). */
int dc_rundir_load_params(const char *dir, struct dc_params *p,
                          struct dc_params_prov *prov, char *err);

#endif /* DCONE_RUNDIR_H */
