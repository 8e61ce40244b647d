/* dcone run: runs the confinement experiment into a directory.
 *
 * Parameters: the defaults, then the case file (-c), then KEY=VALUE, then
 * -j; every error about them is one line naming the key, the value and
 * where it came from, and exits 2 before anything is written.  The run
 * directory itself (its files, the checkpoint, the resume) is the
 * library's (dcone/rundir.h): this file parses the command line, stops
 * the run on SIGINT/SIGTERM/SIGHUP (cli_stop.h), and prints the progress (an
 * updating line on a terminal, a line every --progress-every seconds
 * elsewhere), the messages and the summary with the run's headline results. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dcone/analysis.h"
#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/params.h"
#include "dcone/rundir.h"

#include "cli_params.h"
#include "cli_stop.h"
#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone run [-c CASE.ini] [KEY=VALUE ...] [-o DIR] [-j THREADS] [--resume]\n"
	"                 [--force] [-q] [--progress-every S]\n"
	"\n"
	"Runs the experiment: the sheet, held at its centre by its support (support =\n"
	"clamp, the default; pin; indent: a free sheet pushed by an indenter), is pulled\n"
	"through the ring in 'steps' load steps from eps = 0 to eps_max, each relaxed to\n"
	"equilibrium.\n"
	"Parameters are the defaults, then those of CASE.ini, then KEY=VALUE (the last\n"
	"one given wins).  DIR receives case.ini (the parameters; those derived as\n"
	"'auto', so that '-c DIR/case.ini KEY=VALUE' derives them anew), params.json,\n"
	"steps.csv, snapshots/step_NNNNNN.dump, checkpoint.bin, log.txt, the\n"
	"observables cones.csv, events.csv and summary.json, profiles/ and figures/,\n"
	"and (vtk=on, the default) vtk/step_NNNNNN.vtu next to every snapshot with\n"
	"vtk/series.pvd, their ParaView series with eps as time (docs/output.md).\n"
	"\n"
	"  -c, --case CASE.ini   read parameters from an INI file ('KEY = VALUE' lines)\n"
	"  -o, --output DIR      the run directory (default: runs/default)\n"
	"  -j, --threads N       OpenMP threads, the same as threads=N (default 1; 0: all cores)\n"
	"      --resume          continue the interrupted run in DIR, with its parameters;\n"
	"                        steps.csv and cones.csv as the checkpoint committed them\n"
	"      --force           replace the run in DIR if DIR is not empty: only the\n"
	"                        files dcone writes are removed, never through a link\n"
	"  -q, --quiet           no progress line\n"
	"      --progress-every S\n"
	"                        when stderr is not a terminal (nohup, SLURM, a file):\n"
	"                        a progress line (step, eps, force, ETA) at the end of a\n"
	"                        step, at most one every S seconds (default 10; 0: every\n"
	"                        step); on a terminal the line updates in place instead\n"
	"  -h, --help            show this help\n"
	"\n"
	"At the end the summary on stdout gives the steps, the times and the headline\n"
	"results n_w, F_c at eps_c, N_max and theta_c (as in DIR/summary.json).\n"
	"params.json, summary.json and log.txt record the build (commit, compiler, flags,\n"
	"CHOLMOD, OpenBLAS, PLplot) and the machine (CPU, host, threads) that made the\n"
	"run (docs/output.md, \"Provenance\").\n"
	"\n"
	"A run holds DIR/run.lock while it goes on: another run, resume or analysis of\n"
	"DIR exits 2 meanwhile (docs/output.md).\n"
	"\n"
	"Exit status: 0 every step converged, 1 a step did not converge or the run\n"
	"failed (also a file that could not be written: a full disk or ulimit -f; the\n"
	"error names the file), 2 a bad command line or parameter, or DIR in use,\n"
	"130/143/129 interrupted by SIGINT/SIGTERM/SIGHUP, after the step it was in\n"
	"(continue with --resume).\n"
	"\n"
	"Parameters (docs/parameters.md explains them):\n";

static const char default_dir[] = "runs/default";
static const char jopt_where[] = "option -j";

static const char stop_msg[] =
	"\ndcone run: finishing the current step (press Ctrl-C again to stop at once)\n";

struct run_opts {
	const char *case_path;
	const char *dir;
	const char *threads;
	int resume, force, quiet;
	double progress_every;   /* [s] between progress lines off a terminal */
	char **assign;           /* KEY=VALUE operands */
	int nassign;
};

/* What the callbacks of the run need: the progress line's state. */
struct run_ui {
	const char *dir;
	const struct cli_stop *stop;
	int progress;            /* 1: an updating line on stderr */
	int progress_shown;      /* 1: that line is on screen now */
	int batch;               /* 1: a line every `every` seconds (stderr no terminal) */
	double every;            /* [s] */
	double t_start, t_line;  /* the start, the last batch line (monotonic clock) */
};

/* DIR as the user can paste it back into a shell. */
static void shell_quote(const char *s, char *buf, size_t len)
{
	if (s[strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
	               "0123456789_./-+,:=@%")] == '\0' && s[0] != '\0') {
		snprintf(buf, len, "%s", s);
		return;
	}
	size_t o = 0;
	if (len < 3) {
		buf[0] = '\0';
		return;
	}
	buf[o++] = '\'';
	for (; *s && o + 6 < len; s++) {
		if (*s == '\'') {
			memcpy(buf + o, "'\\''", 4);
			o += 4;
		} else {
			buf[o++] = *s;
		}
	}
	buf[o++] = '\'';
	buf[o] = '\0';
}

/* ---- progress and messages ------------------------------------------------ */

static void progress_clear(struct run_ui *u)
{
	if (u->progress_shown) {
		fputs("\r\033[K", stderr);
		u->progress_shown = 0;
	}
}

static void on_progress(void *ctx, const struct dc_step *st, int first_step, int last)
{
	struct run_ui *u = ctx;
	char el[32], eta[32];
	double elapsed = dc_now_seconds() - u->t_start;
	int done = st->step - first_step + 1;
	int left = last - st->step;

	if (!u->progress && !u->batch)
		return;
	cli_fmt_clock(elapsed, el, sizeof el);
	cli_fmt_clock(done > 0 ? elapsed / done * left : 0, eta, sizeof eta);
	if (u->batch) {
		/* one whole line, no carriage return, at most one per `every` s */
		if (elapsed - u->t_line < u->every)
			return;
		u->t_line = elapsed;
		fprintf(stderr, "dcone run: step %d/%d eps %.4g force %.4g N, %s elapsed, ETA %s\n",
		        st->step, last, st->eps, st->force + 0.0, el, eta);
		fflush(stderr);
		return;
	}
	fprintf(stderr, "\r\033[Kstep %d/%d  eps %.3f  F %.4g N  it %d  %s elapsed  ETA %s",
	        st->step, last, st->eps, st->force + 0.0, st->iterations, el, eta);
	fflush(stderr);
	u->progress_shown = 1;
}

/* A line on stderr: "dcone run: ..." (the library has logged it). */
static void on_message(void *ctx, const char *msg)
{
	struct run_ui *u = ctx;
	progress_clear(u);
	fprintf(stderr, "dcone run: %s\n", msg);
}

/* ---- options and parameters ----------------------------------------------- */

static int parse_options(int argc, char **argv, struct run_opts *o, int *done)
{
	enum { OPT_RESUME = 256, OPT_FORCE, OPT_PROGRESS };
	static const struct option opts[] = {
		{ "case", required_argument, NULL, 'c' },
		{ "output", required_argument, NULL, 'o' },
		{ "threads", required_argument, NULL, 'j' },
		{ "resume", no_argument, NULL, OPT_RESUME },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "quiet", no_argument, NULL, 'q' },
		{ "progress-every", required_argument, NULL, OPT_PROGRESS },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int c;

	*done = 0;
	o->dir = default_dir;
	o->progress_every = 10;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:o:j:qh", opts, NULL)) != -1) {
		switch (c) {
		case 'c': o->case_path = optarg; break;
		case 'o': o->dir = optarg; break;
		case 'j': o->threads = optarg; break;
		case 'q': o->quiet = 1; break;
		case OPT_RESUME: o->resume = 1; break;
		case OPT_FORCE: o->force = 1; break;
		case OPT_PROGRESS: {
			char *end;
			o->progress_every = strtod(optarg, &end);
			if (end == optarg || *end != '\0' || !isfinite(o->progress_every) ||
			    o->progress_every < 0)
				return cli_usage_error("run", "--progress-every needs a number of seconds "
				                       ">= 0, got '%s'", optarg);
			break;
		}
		case 'h':
			fputs(usage, stdout);
			dc_params_print_help(stdout);
			*done = 1;
			return CLI_OK;
		default:
			return cli_getopt_error("run", c, argv, opts);
		}
	}
	/* getopt_long has moved the operands to the end */
	o->assign = argv + optind;
	o->nassign = argc - optind;
	if (cli_params_check_assign("run", o->assign, o->nassign) != CLI_OK)
		return CLI_USAGE;
	if (o->resume && o->force)
		return cli_usage_error("run", "--resume and --force cannot be used together: "
		                       "--resume continues the run in %s, --force replaces it",
		                       o->dir);
	if (o->dir[0] == '\0')
		return cli_usage_error("run", "-o needs a directory name, got ''");
	return CLI_OK;
}

/* Applies -c, KEY=VALUE and -j on top of p.  DC_OK or a message. */
static int apply_sources(const struct run_opts *o, struct dc_params *p,
                         struct dc_params_prov *prov, char *err)
{
	int rc = cli_params_apply(p, prov, o->case_path, o->assign, o->nassign, err);
	if (rc != DC_OK)
		return rc;
	if (o->threads) {
		rc = dc_params_set(p, prov, "threads", o->threads, jopt_where, err);
		if (rc != DC_OK)
			return rc;
	}
	return DC_OK;
}

static int file_exists(const char *path)
{
	struct stat sb;
	return stat(path, &sb) == 0;
}

/* For --resume: the parameters of DIR/case.ini, with the command line's on
 * top, which must not change any of them. */
static int resume_params(const struct run_opts *o, struct dc_params *p,
                         struct dc_params_prov *prov, char *err)
{
	struct dc_params base;
	struct dc_params_prov *bprov = malloc(sizeof *bprov);
	char q[4200], ck[4200];
	int rc;

	if (!bprov) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	shell_quote(o->dir, q, sizeof q);
	snprintf(ck, sizeof ck, "%s/checkpoint.bin", o->dir);
	if (!file_exists(o->dir)) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.200s does not exist (start the run "
		         "with 'dcone run -o %.200s')", o->dir, q);
		rc = DC_EINVAL;
	} else if (!file_exists(ck)) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.200s has no checkpoint.bin, so there is "
		         "nothing to resume (start a run with 'dcone run -o %.200s --force')",
		         o->dir, q);
		rc = DC_EINVAL;
	} else {
		rc = dc_rundir_load_params(o->dir, &base, bprov, err);
	}
	if (rc == DC_OK) {
		*p = base;
		*prov = *bprov;
		rc = apply_sources(o, p, prov, err);
	}
	if (rc == DC_OK)
		rc = dc_params_resolve(p, prov, err);
	for (int i = 0; rc == DC_OK && i < dc_params_count(); i++) {
		char now[64], was[64], src_now[DC_WHERE_LEN + 32], src_was[DC_WHERE_LEN + 32];
		if (!dc_params_differs(p, &base, i))
			continue;
		dc_params_format_value(p, i, now, sizeof now);
		dc_params_format_value(&base, i, was, sizeof was);
		dc_params_source(prov, i, src_now, sizeof src_now);
		dc_params_source(bprov, i, src_was, sizeof src_was);
		snprintf(err, DC_ERRLEN,
		         "cannot resume with %s = %.24s (%.100s): the run in %.120s has %s = %.24s "
		         "(%.100s); a resumed run keeps its parameters",
		         dc_params_info(i)->key, now, src_now, o->dir, dc_params_info(i)->key, was,
		         src_was);
		rc = DC_EINVAL;
	}
	free(bprov);
	return rc;
}

/* The resolved parameters of the command line (a new run) or of the run
 * in DIR (--resume). */
static int run_params(const struct run_opts *o, struct dc_params *p,
                      struct dc_params_prov *prov, char *err)
{
	if (o->resume)
		return resume_params(o, p, prov, err);
	dc_params_defaults(p);
	dc_params_prov_init(prov);
	int rc = apply_sources(o, p, prov, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(p, prov, err);
	return rc;
}

/* The command line as one string, for the log. */
static void join_args(int argc, char **argv, char *line, size_t len)
{
	size_t used = (size_t)snprintf(line, len, "%s", argc > 0 ? argv[0] : "");
	for (int i = 1; i < argc && used < len; i++)
		used += (size_t)snprintf(line + used, len - used, " %s", argv[i]);
}

/* ---- the summary ------------------------------------------------------------ */

/* The headline results, as summary.json has them (docs/output.md). */
static void print_results(const struct dc_rundir *rd)
{
	struct dc_summary s;
	char err[DC_ERRLEN];

	if (dc_rundir_summary(rd, &s, err) != DC_OK) {
		printf("results      none: %s\n", err);
		return;
	}
	const int cone = s.first_step >= 0;
	if (s.n_w_onset >= 0)
		printf("n_w          %d, at the last step before the first cone (the first cone: "
		       "step %d)\n", s.n_w_onset, s.first_step);
	else
		printf("n_w          none: %s\n", cone ? "no wrinkles were measured before the "
		       "first cone" : "no cone has formed (n_w is counted just before the first)");
	if (s.w_step >= 0)
		printf("wrinkles     from eps = %.6g (step %d)\n", s.eps_w, s.w_step);
	if (isfinite(s.F_c))
		printf("F_c          %.6g N at eps_c = %.6g (step %d), the largest force before the "
		       "first cone\n", s.F_c, s.eps_c, s.F_c_step);
	else
		printf("F_c          none: %s\n", cone ? "the first cone came at the first load step"
		       : "no cone has formed (F_c and eps_c come with the first)");
	printf("N_max        %d major cone%s (%d at the last step)\n", s.N_max,
	       s.N_max == 1 ? "" : "s", s.n_cones_end);
	if (isfinite(s.theta_c))
		printf("theta_c      %.6g rad, the major cones' mean half-angle at the last step\n",
		       s.theta_c);
	else
		printf("theta_c      none: no cone at the last step\n");
}

static void print_summary(const struct dc_rundir *rd, const struct run_ui *u)
{
	const struct dc_params *p = dc_rundir_params(rd);
	int nrows, conv = 0;
	const struct dc_step *rows = dc_rundir_rows(rd, &nrows);
	long iters = 0;
	char wall[32];

	for (int i = 0; i < nrows; i++) {
		conv += rows[i].converged != 0;
		iters += rows[i].iterations;
	}
	cli_fmt_clock(dc_now_seconds() - u->t_start, wall, sizeof wall);
	const int nlast = dc_experiment_last_step(p), kh = dc_experiment_hold_step(p);
	if (p->protocol == DC_PROTOCOL_CONTINUATION)
		/* the path ends where it reaches eps_max: cont_points + 1 is a cap */
		printf("rows         %d done (0 to %d; at most cont_points + 1 = %d), %d "
		       "converged\n", nrows, nrows - 1, nlast + 1, conv);
	else
		printf("steps        %d of %d done (0 to %d), %d converged\n", nrows, nlast + 1,
		       nlast, conv);
	if (kh >= 0 && nrows > kh + 1)
		printf("hold         F %.6g -> %.6g N during %.6g ms at eps = %.6g\n",
		       rows[kh].force + 0.0, rows[kh + 1].force + 0.0,
		       rows[kh + 1].time - rows[kh].time, rows[kh].eps);
	printf("iterations   %ld\n", iters);
	char phases[512];
	dc_rundir_phase_times(rd, phases, sizeof phases);
	printf("time         %s%s\n", phases, dc_rundir_first_step(rd) > 0 ? " (this session)" : "");
	if (dc_rundir_first_step(rd) > 0)
		printf("wall time    %s (this session, resumed at step %d)\n", wall,
		       dc_rundir_first_step(rd));
	else
		printf("wall time    %s\n", wall);
	if (nrows > 0) {
		const struct dc_step *last = &rows[nrows - 1];
		printf("final force  %.6g N at step %d, eps = %.6g\n", last->force + 0.0, last->step,
		       last->eps);
	}
	print_results(rd);
	printf("run dir      %s\n", u->dir);
}

/* ---- the command ------------------------------------------------------------- */

/* The exit status of a run that returned rc (dc_rundir_run). */
static int run_status(struct dc_rundir *rd, int rc, const char *err, struct run_ui *u)
{
	char q[4200];

	if (rc == DC_OK)
		return dc_rundir_all_converged(rd) ? CLI_OK : CLI_FAIL;
	progress_clear(u);
	if (rc == DC_EINTR) {
		shell_quote(u->dir, q, sizeof q);
		fprintf(stderr, "dcone run: %s; resume with: dcone run --resume -o %s\n", err, q);
		dc_rundir_log(rd, "%s received", cli_stop_name(u->stop));
		return cli_stop_status(u->stop);
	}
	fprintf(stderr, "dcone run: %s\n", err);
	return CLI_FAIL;
}

/* The command once its options are parsed, with SIGINT, SIGTERM and SIGHUP taken
 * by stop's thread. */
static int run_job(int argc, char **argv, struct run_opts *po, struct cli_stop *stop)
{
	struct run_opts o = *po;
	struct run_ui u = { 0 };
	struct dc_params p;
	struct dc_params_prov *prov;
	struct dc_rundir *rd;
	char err[DC_ERRLEN], q[4200], command[2048];
	int status, rc, input_error = 1;

	u.dir = o.dir;
	u.stop = stop;
	u.t_start = dc_now_seconds();
	prov = malloc(sizeof *prov);
	if (!prov)
		return cli_error("run", "out of memory");

	join_args(argc, argv, command, sizeof command);
	struct dc_rundir_opts ro = {
		.dir = o.dir,
		.mode = o.resume ? DC_RUNDIR_RESUME : o.force ? DC_RUNDIR_FORCE : DC_RUNDIR_NEW,
		.command = command,
		.stop = &stop->sig,
		.progress = on_progress,
		.message = on_message,
		.ctx = &u,
	};
	rc = run_params(&o, &p, prov, err);
	if (rc == DC_OK)
		rc = dc_rundir_open(&rd, &ro, &p, prov, &input_error, err);
	free(prov);
	if (rc == DC_EEXIST) {
		shell_quote(o.dir, q, sizeof q);
		return cli_usage_error("run", "%s: add --force to replace the run in it, or --resume "
		                       "to continue it ('dcone run --resume -o %s')", err, q);
	}
	if (rc != DC_OK)
		return input_error ? cli_usage_error("run", "%s", err) : cli_error("run", "%s", err);
	if (dc_rundir_complete(rd)) {
		printf("the run in %s is complete: nothing to resume\n", o.dir);
		print_summary(rd, &u);
		status = dc_rundir_all_converged(rd) ? CLI_OK : CLI_FAIL;
		dc_rundir_close(rd, err);
		return status;
	}
	if (dc_rundir_stopped_on_fail(rd) >= 0) {
		dc_rundir_run(rd, err);   /* writes nothing, says why */
		fprintf(stderr, "dcone run: %s\n", err);
		dc_rundir_close(rd, err);
		return CLI_FAIL;
	}
	u.progress = !o.quiet && isatty(STDERR_FILENO);
	u.batch = !o.quiet && !u.progress;
	u.every = o.progress_every;

	rc = dc_rundir_run(rd, err);
	progress_clear(&u);

	status = run_status(rd, rc, err, &u);
	dc_rundir_log(rd, "done: exit status %d", status);
	print_summary(rd, &u);
	if (dc_rundir_close(rd, err) != DC_OK) {
		fprintf(stderr, "dcone run: %s\n", err);
		if (status == CLI_OK)
			status = CLI_FAIL;
	}
	return status;
}

int cmd_run(int argc, char **argv)
{
	struct run_opts o = { 0 };
	struct cli_stop stop;
	int done, status;

	status = parse_options(argc, argv, &o, &done);
	if (status != CLI_OK || done)
		return status;
	/* before anything starts a thread (cli_stop.h) */
	status = cli_stop_start(&stop, "run", stop_msg);
	if (status != CLI_OK)
		return status;
	status = run_job(argc, argv, &o, &stop);
	cli_stop_end(&stop);
	return status;
}
