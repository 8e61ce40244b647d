/* Running a prepared sweep directory from a command (cli_sweep.h). */
#include "cli_sweep.h"

#include <stdio.h>
#include <unistd.h>

#include "dcone/dcone.h"

#include "cli_stop.h"
#include "cli_util.h"

struct ui {
	int tty, quiet, shown;
	double t0;
	const char *cmd;
	struct cli_stop *stop;
};

/* In a point's process: a thread for its signals (the sweep's own is not
 * in the fork).  Without one the point would not stop on SIGTERM: it ends
 * rather than run on unstoppable. */
static void poll_signals(void *ctx)
{
	struct ui *u = ctx;
	cli_stop_poll(u->stop);
}

static void child_start(void *ctx)
{
	struct ui *u = ctx;
	if (cli_stop_start_in_child(u->stop, u->cmd) != CLI_OK)
		_exit(CLI_FAIL);
}

/* In a point's process: the point could not be run or recorded. */
static void on_point_error(void *ctx, int k, const char *err)
{
	struct ui *u = ctx;
	fprintf(stderr, "dcone %s: point %d: %s\n", u->cmd, k, err);
}

static void progress_clear(struct ui *u)
{
	if (u->shown) {
		fputs("\r\033[K", stderr);
		u->shown = 0;
	}
}

static void on_progress(void *ctx, const struct dc_sweep_counts *c)
{
	struct ui *u = ctx;
	char el[32];
	if (u->quiet || !u->tty)
		return;
	cli_fmt_clock(dc_now_seconds() - u->t0, el, sizeof el);
	int ended = c->done + c->noconv + c->failed;
	fprintf(stderr, "\r\033[K%s: %d/%d points ended (%d failed, %d not converged), "
	        "%d running  %s elapsed", u->cmd, ended, c->total, c->failed, c->noconv, c->running,
	        el);
	fflush(stderr);
	u->shown = 1;
}

static void on_point_end(void *ctx, int k, const struct dc_point_result *res)
{
	struct ui *u = ctx;
	char el[32];
	if (res->status == DC_POINT_DONE && (u->quiet || u->tty))
		return;
	progress_clear(u);
	cli_fmt_clock(dc_now_seconds() - u->t0, el, sizeof el);
	if (res->status == DC_POINT_DONE)
		fprintf(stderr, "dcone %s: point %d done (%s elapsed)\n", u->cmd, k, el);
	else
		fprintf(stderr, "dcone %s: point %d %s: %s\n", u->cmd, k,
		        dc_point_status_name(res->status), res->message);
}

void cli_sweep_print_counts(const char *dir, const struct dc_sweep_counts *c)
{
	printf("points       %d: %d done, %d not converged, %d failed, %d pending\n", c->total,
	       c->done, c->noconv, c->failed, c->pending);
	printf("table        %s/sweep.csv\n", dir);
}

int cli_sweep_execute(const struct cli_sweep_run *r, const struct dc_plan *pl,
                      const char *absdir, struct dc_sweep_counts *c)
{
	/* SIGINT, SIGTERM and SIGHUP: the sweep polls for them and stays
	 * single-threaded, each forked point takes them in a thread of its own
	 * (child_start) and stays silent (cli_stop.h says why). */
	char stop_msg[128], err[DC_ERRLEN];
	snprintf(stop_msg, sizeof stop_msg, "\ndcone %s: stopping: the running points finish "
	         "their step (again to stop at once)\n", r->cmd);
	struct cli_stop stop;
	struct ui u = { isatty(STDERR_FILENO), r->quiet, 0, dc_now_seconds(), r->cmd, &stop };
	struct dc_sweep_opts so = {
		.jobs = r->jobs, .retry_failed = r->retry_failed, .stop = &stop.sig,
		.poll = poll_signals, .child_start = child_start, .progress = on_progress,
		.point_end = on_point_end, .point_error = on_point_error,
		.ctx = &u,
	};
	if (r->resumed && !r->quiet)
		fprintf(stderr, "dcone %s: resuming the %s in %s\n", r->cmd, r->what, r->shown_dir);
	int status = cli_stop_block(&stop, r->cmd, stop_msg);
	if (status != CLI_OK)
		return status;
	int rc = dc_sweep_run(pl, absdir, &so, c, err);
	cli_stop_end(&stop);
	progress_clear(&u);
	if (rc == DC_EINTR) {
		cli_sweep_print_counts(r->shown_dir, c);
		fprintf(stderr, "dcone %s: interrupted; run the same command again to resume\n", r->cmd);
		return cli_stop_status(&stop);
	}
	if (rc != DC_OK)
		return cli_error(r->cmd, "%s", err);
	cli_sweep_print_counts(r->shown_dir, c);
	return c->done == c->total ? CLI_OK : CLI_FAIL;
}
