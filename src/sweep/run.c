/* Running the points of a sweep: one point in this process
 * (dc_sweep_run_point, what a forked child and a SLURM task do), and the
 * pool of forked children (dc_sweep_run; the processes themselves are
 * sweep/process.h's).  dcone/sweep.h.
 *
 * Why fork and not exec of 'dcone run --resume': a child runs the
 * library's dc_rundir directly, with the parameters the plan gives it, so
 * the sweep needs no path to its own executable, no command line to build
 * and parse again, and the child's outcome is a struct, not an exit status
 * to decode.  The parent runs no OpenMP region, CHOLMOD or PLplot before it
 * forks, so a child starts from a clean slate. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "io/atomic.h"
#include "io/outdir.h"
#include "dcone/params.h"
#include "dcone/rundir.h"
#include "dcone/sweep.h"
#include "sweep/process.h"

/* ---- one point --------------------------------------------------------------- */

static const char point_lock[] = "point.lock";

/* Takes DIR/pNNNN/point.lock (creating pdir), waiting while another process
 * holds it.  *fd gets the descriptor (the lock goes with it). */
static int lock_point(const char *pdir, const atomic_int *stop, int *fd,
                      char *err)
{
	int rc = dc_io_mkdirs(pdir, err);
	return rc == DC_OK ? dc_dirlock_take(pdir, point_lock, DC_LOCK_WAIT, stop, fd, err) : rc;
}

/* Why a run with steps that did not converge is not done. */
static void noconv_message(const struct dc_step *rows, int nrows, char *msg, size_t len)
{
	int bad = 0, first = -1;
	for (int i = 0; i < nrows; i++)
		if (!rows[i].converged) {
			bad++;
			if (first < 0)
				first = i;
		}
	if (first >= 0)
		snprintf(msg, len, "%d of %d steps did not converge (the first: step %d, eps %.6g)",
		         bad, nrows, rows[first].step, rows[first].eps);
}

/* The run of point k in pdir: *res gets its outcome; DC_EINTR if stopped. */
static int run_point_dir(const struct dc_plan *pl, const char *pdir, int k,
                         const atomic_int *stop, struct dc_point_result *res)
{
	struct dc_params p;
	struct dc_params_prov *prov = malloc(sizeof *prov);
	struct dc_rundir *rd = NULL;
	char ck[4300], command[4300], err[DC_ERRLEN];
	struct stat sb;

	res->status = DC_POINT_FAILED;
	if (!prov) {
		snprintf(res->message, sizeof res->message, "out of memory");
		return DC_OK;
	}
	int rc = dc_plan_point(pl, k, &p, prov, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(&p, prov, err);
	snprintf(ck, sizeof ck, "%s/checkpoint.bin", pdir);
	snprintf(command, sizeof command, "point %d of the sweep %.4000s", k, pl->path);
	/* the sweep's own files in the point's directory (sweep_io.c: point.json) */
	const char *const point_files[] = { point_lock, "point.json", NULL };
	struct dc_rundir_opts ro = {
		.dir = pdir,
		.mode = stat(ck, &sb) == 0 ? DC_RUNDIR_RESUME : DC_RUNDIR_FORCE,
		.command = command,
		.stop = stop,
		.caller_files = point_files,
	};
	if (rc == DC_OK)
		rc = dc_rundir_open(&rd, &ro, &p, prov, NULL, err);
	free(prov);
	if (rc == DC_OK && !dc_rundir_complete(rd))
		rc = dc_rundir_run(rd, err);
	if (rd) {
		int nrows;
		const struct dc_step *rows = dc_rundir_rows(rd, &nrows);
		if (rc == DC_OK && dc_rundir_all_converged(rd)) {
			res->status = DC_POINT_DONE;
		} else if (rc == DC_OK) {
			res->status = DC_POINT_NOCONV;
			noconv_message(rows, nrows, res->message, sizeof res->message);
		} else if (rc == DC_ENOCONV) {
			res->status = DC_POINT_NOCONV;
		} else if (rc == DC_EINTR) {
			res->status = DC_POINT_PENDING;
		}
		dc_rundir_log(rd, "sweep point %d: %s%s%s", k, dc_point_status_name(res->status),
		              rc != DC_OK ? ": " : "", rc != DC_OK ? err : "");
		char cerr[DC_ERRLEN];
		if (dc_rundir_close(rd, cerr) != DC_OK && rc == DC_OK) {
			res->status = DC_POINT_FAILED;
			memcpy(err, cerr, sizeof err);
			rc = DC_EIO;
		}
	}
	if (rc != DC_OK && res->message[0] == '\0')
		snprintf(res->message, sizeof res->message, "%s", err);
	return res->status == DC_POINT_PENDING ? DC_EINTR : DC_OK;
}

int dc_sweep_run_point(const struct dc_plan *pl, const char *dir, int k, int retry_failed,
                       const atomic_int *stop, struct dc_point_result *res,
                       char *err)
{
	char pdir[4200], path[4300], msg[DC_ERRLEN];
	int fd = -1;

	memset(res, 0, sizeof *res);
	if (k < 0 || k >= pl->npoints) {
		snprintf(err, DC_ERRLEN, "point %d is not in the sweep (points 0 to %d)", k,
		         pl->npoints - 1);
		return DC_EINVAL;
	}
	int rc = dc_sweep_point_dir(pdir, sizeof pdir, dir, k, err);
	if (rc == DC_OK)
		rc = lock_point(pdir, stop, &fd, err);
	if (rc != DC_OK)
		return rc;
	/* under the lock the point's files are this process's alone */
	if (dc_point_result_read(dir, k, res, msg) == DC_OK &&
	    (res->status == DC_POINT_DONE || res->status == DC_POINT_NOCONV ||
	     (res->status == DC_POINT_FAILED && !retry_failed))) {
		close(fd);
		return DC_OK;
	}
	memset(res, 0, sizeof *res);
	snprintf(path, sizeof path, "%s/point.json", pdir);
	if (remove(path) != 0 && errno != ENOENT) {
		rc = dc_io_errno(err, "cannot remove", path);
	} else {
		rc = run_point_dir(pl, pdir, k, stop, res);
		if (rc == DC_EINTR)
			snprintf(err, DC_ERRLEN, "point %d interrupted", k);
		else
			rc = dc_point_result_write(dir, k, res, err);
	}
	close(fd);
	return rc;
}

/* ---- the pool of children ------------------------------------------------------- */

/* Exit statuses of a child. */
enum { CHILD_RECORDED = 0, CHILD_ERROR = 1, CHILD_INTERRUPTED = 3 };

/* What a child runs: point k of the sweep in dir. */
struct point_job {
	const struct dc_plan *pl;
	const char *dir;
	const struct dc_sweep_opts *o;
	int k;
};

static int point_main(void *ctx)
{
	const struct point_job *j = ctx;
	const struct dc_sweep_opts *o = j->o;
	struct dc_point_result res;
	char err[DC_ERRLEN];
	if (o->child_start)
		o->child_start(o->ctx);
	int rc = dc_sweep_run_point(j->pl, j->dir, j->k, o->retry_failed, o->stop, &res, err);
	if (rc != DC_OK && rc != DC_EINTR && o->point_error)
		o->point_error(o->ctx, j->k, err);
	return rc == DC_OK ? CHILD_RECORDED : rc == DC_EINTR ? CHILD_INTERRUPTED : CHILD_ERROR;
}

/* A child that ended without recording its point (killed, crashed, or
 * failed to write point.json): the point fails, with the reason. */
static void record_lost(const char *dir, int k, const struct dc_proc_end *e)
{
	struct dc_point_result res = { DC_POINT_FAILED, "" };
	char err[DC_ERRLEN];
	if (e->signal)
		snprintf(res.message, sizeof res.message, "the point's process was killed by "
		         "signal %d (%s)", e->signal, strsignal(e->signal));
	else
		snprintf(res.message, sizeof res.message, "the point's process exited with status %d "
		         "without recording the point", e->status);
	dc_point_result_write(dir, k, &res, err);
}

/* Moves the first of the next points to run whose lock is free to
 * todo[next], keeping the others in order: a point that another process
 * runs (another dcone sweep on this directory, a SLURM task, a point of a
 * sweep that was killed) would only have its child wait for it.  If every
 * point looked at is held, todo[next] stays and its child waits.  At most
 * PICK_WINDOW points are looked at (held ones are at most the running
 * points of the other processes). */
enum { PICK_WINDOW = 256 };
static void pick_free_point(const char *dir, int *todo, int next, int ntodo)
{
	for (int i = next; i < ntodo && i < next + PICK_WINDOW; i++) {
		char pdir[4200], msg[DC_ERRLEN];
		if (dc_sweep_point_dir(pdir, sizeof pdir, dir, todo[i], msg) != DC_OK)
			return;
		if (!dc_dirlock_held(pdir, point_lock)) {
			int k = todo[i];
			memmove(&todo[next + 1], &todo[next], (size_t)(i - next) * sizeof *todo);
			todo[next] = k;
			return;
		}
	}
}

int dc_sweep_run(const struct dc_plan *pl, const char *dir, const struct dc_sweep_opts *o,
                 struct dc_sweep_counts *c, char *err)
{
	const int jobs = o->jobs > 0 ? o->jobs : 1;
	pid_t *pid = calloc((size_t)jobs, sizeof *pid);     /* a slot's child, 0: free */
	int *point = calloc((size_t)jobs, sizeof *point);   /* and its point */
	int *todo = malloc((size_t)pl->npoints * sizeof *todo);
	int ntodo = 0, next = 0, nrun = 0, rc = DC_OK, stopping = 0;

	if (!pid || !point || !todo) {
		free(pid);
		free(point);
		free(todo);
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	for (int k = 0; k < pl->npoints; k++) {
		struct dc_point_result res;
		char msg[DC_ERRLEN];
		int ended = dc_point_result_read(dir, k, &res, msg) == DC_OK &&
		            res.status != DC_POINT_PENDING &&
		            !(res.status == DC_POINT_FAILED && o->retry_failed);
		if (!ended)
			todo[ntodo++] = k;
	}
	rc = dc_sweep_collect(pl, dir, c, err);
	while (rc == DC_OK && (nrun > 0 || (next < ntodo && !stopping))) {
		if (o->poll)
			o->poll(o->ctx);
		if (!stopping && o->stop && atomic_load(o->stop)) {
			stopping = 1;
			for (int i = 0; i < jobs; i++)
				if (pid[i] > 0)
					dc_proc_stop(pid[i]);
		}
		/* start points while there is room */
		while (!stopping && nrun < jobs && next < ntodo) {
			int slot = 0;
			while (pid[slot] > 0)
				slot++;
			pick_free_point(dir, todo, next, ntodo);
			struct point_job job = { pl, dir, o, todo[next] };
			char msg[DC_ERRLEN];
			if (dc_proc_start(&pid[slot], point_main, &job, CHILD_INTERRUPTED, msg) != DC_OK) {
				pid[slot] = 0;
				snprintf(err, DC_ERRLEN, "cannot fork a process for point %d: %.400s",
				         todo[next], msg);
				rc = DC_EIO;
				break;
			}
			point[slot] = todo[next++];
			nrun++;
			c->running = nrun;
			if (o->progress)
				o->progress(o->ctx, c);
		}
		if (nrun == 0)
			break;
		/* polled, so that a stop (o->poll, *stop at the top of the loop)
		 * is seen within a tenth of a second */
		int slot;
		struct dc_proc_end end;
		char msg[DC_ERRLEN];
		if (dc_proc_reap(pid, jobs, &slot, &end, msg) != DC_OK) {
			snprintf(err, DC_ERRLEN, "cannot wait for the points' processes: %.400s", msg);
			rc = DC_EIO;
			break;
		}
		if (slot < 0) {
			struct timespec ts = { 0, 100000000 };
			nanosleep(&ts, NULL);
			continue;
		}
		int k = point[slot];
		pid[slot] = 0;
		nrun--;
		if (end.status != CHILD_RECORDED && end.status != CHILD_INTERRUPTED &&
		    !(stopping && dc_proc_stopped(&end)))
			record_lost(dir, k, &end);
		rc = dc_sweep_collect(pl, dir, c, err);
		c->running = nrun;
		if (end.status != CHILD_INTERRUPTED && o->point_end) {
			struct dc_point_result res;
			if (dc_point_result_read(dir, k, &res, msg) == DC_OK &&
			    res.status != DC_POINT_PENDING)
				o->point_end(o->ctx, k, &res);
		}
		if (o->progress)
			o->progress(o->ctx, c);
	}
	/* an error of the sweep itself: stop the points still running */
	if (nrun > 0) {
		for (int i = 0; i < jobs; i++)
			if (pid[i] > 0)
				dc_proc_stop(pid[i]);
		for (int i = 0; i < jobs; i++)
			if (pid[i] > 0)
				dc_proc_wait(pid[i]);
		char msg[DC_ERRLEN];
		dc_sweep_collect(pl, dir, c, msg);
	}
	c->running = 0;
	free(pid);
	free(point);
	free(todo);
	if (rc == DC_OK && stopping) {
		snprintf(err, DC_ERRLEN, "interrupted");
		rc = DC_EINTR;
	}
	return rc;
}
