/* dcone run: runs the confinement experiment into a directory.
 *
 * Parameters: the defaults, then the case file (-c), then KEY=VALUE, then
 * -j; every error about them is one line naming the key, the value and
 * where it came from, and exits 2 before anything is written.  The run
 * directory holds (one list, run_files[] below):
 *   case.ini        the resolved parameters (what --resume reads back)
 *   params.json     the same, with the size of the sheet
 *   steps.csv       one row per load step, rewritten whole after each step
 *   snapshots/      step_NNNNNN.dump every dump_every steps, first and last
 *   checkpoint.bin  the state after the last step (for --resume)
 *   log.txt         timestamped log lines
 *   cones.csv, events.csv, summary.json   the observables (obs_out.h)
 *   profiles/       z(phi) and z(r) at every snapshot step
 *   figures/        PNG figures, drawn at the end and at an interruption
 * Every file but log.txt is written atomically, so an interrupted run
 * leaves each of them whole. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/forces.h"
#include "dcone/io.h"
#include "dcone/params.h"

#include "cli_params.h"
#include "cli_util.h"
#include "commands.h"
#include "obs_out.h"

static const char usage[] =
	"usage: dcone run [-c CASE.ini] [KEY=VALUE ...] [-o DIR] [-j THREADS] [--resume]\n"
	"                 [--force] [-q]\n"
	"\n"
	"Runs the experiment: the sheet, clamped at its centre, is pulled through the\n"
	"ring in 'steps' load steps from eps = 0 to eps_max, each relaxed to equilibrium.\n"
	"Parameters are the defaults, then those of CASE.ini, then KEY=VALUE (the last\n"
	"one given wins).  DIR receives case.ini (the resolved parameters), params.json,\n"
	"steps.csv, snapshots/step_NNNNNN.dump, checkpoint.bin, log.txt, the\n"
	"observables cones.csv, events.csv and summary.json, profiles/ and figures/\n"
	"(docs/output.md).\n"
	"\n"
	"  -c, --case CASE.ini   read parameters from an INI file ('KEY = VALUE' lines)\n"
	"  -o, --output DIR      the run directory (default: runs/default)\n"
	"  -j, --threads N       OpenMP threads, the same as threads=N (default 1; 0: all cores)\n"
	"      --resume          continue the interrupted run in DIR, with its parameters\n"
	"      --force           replace the run in DIR if DIR is not empty\n"
	"  -q, --quiet           no progress line\n"
	"  -h, --help            show this help\n"
	"\n"
	"Exit status: 0 every step converged, 1 a step did not converge or the run\n"
	"failed, 2 a bad command line or parameter, 130/143 interrupted by\n"
	"SIGINT/SIGTERM (continue with --resume).\n"
	"\n"
	"Parameters (docs/parameters.md explains them):\n";

static const char default_dir[] = "runs/default";
static const char jopt_where[] = "option -j";

/* The files a run writes, relative to DIR: paths are built from this list
 * and --force clears exactly these (and snapshots/step_*.dump). */
enum run_file { RF_CASE, RF_JSON, RF_STEPS, RF_CHECKPOINT, RF_LOG, RF_CONES, RF_EVENTS,
                RF_SUMMARY, RF_COUNT };
static const char *const run_files[RF_COUNT] = {
	[RF_CASE] = "case.ini",
	[RF_JSON] = "params.json",
	[RF_STEPS] = "steps.csv",
	[RF_CHECKPOINT] = "checkpoint.bin",
	[RF_LOG] = "log.txt",
	[RF_CONES] = "cones.csv",
	[RF_EVENTS] = "events.csv",
	[RF_SUMMARY] = "summary.json",
};
static const char snapshot_dir[] = "snapshots";

/* The signal that asked the run to stop (0: none).  A signal handler gets
 * no pointer to pass state through, so the one flag it sets has to be in
 * static storage; volatile sig_atomic_t is the only type it may write.
 * Everything else lives in struct run. */
static volatile sig_atomic_t stop_signal;

static void on_signal(int sig)
{
	static const char msg[] =
		"\ndcone run: finishing the current step (press Ctrl-C again to stop at once)\n";
	stop_signal = sig;
	/* write(2) is async-signal-safe; its result cannot be acted on here */
	if (write(STDERR_FILENO, msg, sizeof msg - 1) < 0)
		stop_signal = sig;
}

struct run_opts {
	const char *case_path;
	const char *dir;
	const char *threads;
	int resume, force, quiet;
	char **assign;           /* KEY=VALUE operands */
	int nassign;
};

/* Where a session's wall time went [s]: the solver's phases (summed over
 * the steps' dc_step.t) and the output written after every step. */
struct phase_times {
	struct dc_newton_times solver;
	long factorizations;
	double steps;            /* dc_experiment_next, all of it */
	double bisect;           /* the stability bisections after snaps */
	long bisect_factorizations;
	double observe;          /* obs_step: wrinkles, cones, events */
	double write;            /* steps.csv, tables, snapshots, checkpoint */
	double figures;          /* the PNG figures at the end */
};

struct run {
	const struct run_opts *o;
	char path[RF_COUNT][4096];
	struct dc_params p;
	struct dc_params_prov *prov;
	char fingerprint[DC_PARAMS_FINGERPRINT_LEN];
	struct dc_experiment *ex;
	struct dc_step *rows;    /* steps + 1 */
	int nrows;
	int first_step;          /* first step of this session */
	struct dc_log *log;
	double *f_contact, *e_stretch, *e_bend;  /* n: snapshot columns */
	struct obs_out obs;      /* the observables of every step so far */
	int obs_ready;
	int progress;            /* 1: an updating line on stderr */
	int progress_shown;      /* 1: that line is on screen now */
	double t_start;
	struct phase_times pt;   /* this session's wall time by phase */
};

static double now_seconds(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* "mm:ss", or "h:mm:ss" from an hour on. */
static void fmt_clock(double s, char *buf, size_t len)
{
	long t = s > 0 && s < 1e9 ? (long)(s + 0.5) : 0;
	if (t >= 3600)
		snprintf(buf, len, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
	else
		snprintf(buf, len, "%02ld:%02ld", t / 60, t % 60);
}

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

static void progress_clear(struct run *r)
{
	if (r->progress_shown) {
		fputs("\r\033[K", stderr);
		r->progress_shown = 0;
	}
}

static void progress_show(struct run *r, const struct dc_step *st)
{
	char el[32], eta[32];
	double elapsed = now_seconds() - r->t_start;
	int done = st->step - r->first_step + 1;
	const int last = dc_experiment_last_step(&r->p);
	int left = last - st->step;

	if (!r->progress)
		return;
	fmt_clock(elapsed, el, sizeof el);
	fmt_clock(done > 0 ? elapsed / done * left : 0, eta, sizeof eta);
	fprintf(stderr, "\r\033[Kstep %d/%d  eps %.3f  F %.4g N  it %d  %s elapsed  ETA %s",
	        st->step, last, st->eps, st->force + 0.0, st->iterations, el, eta);
	fflush(stderr);
	r->progress_shown = 1;
}

/* A line on stderr ("dcone run: ...") that also goes to the log. */
static void say(struct run *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(struct run *r, const char *fmt, ...)
{
	char msg[2 * DC_ERRLEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	progress_clear(r);
	fprintf(stderr, "dcone run: %s\n", msg);
	dc_log_printf(r->log, "%s", msg);
}

/* ---- options and parameters ----------------------------------------------- */

static int parse_options(int argc, char **argv, struct run_opts *o, int *done)
{
	enum { OPT_RESUME = 256, OPT_FORCE };
	static const struct option opts[] = {
		{ "case", required_argument, NULL, 'c' },
		{ "output", required_argument, NULL, 'o' },
		{ "threads", required_argument, NULL, 'j' },
		{ "resume", no_argument, NULL, OPT_RESUME },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int c;

	*done = 0;
	o->dir = default_dir;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:o:j:qh", opts, NULL)) != -1) {
		switch (c) {
		case 'c': o->case_path = optarg; break;
		case 'o': o->dir = optarg; break;
		case 'j': o->threads = optarg; break;
		case 'q': o->quiet = 1; break;
		case OPT_RESUME: o->resume = 1; break;
		case OPT_FORCE: o->force = 1; break;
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

static int dir_has_entries(const char *dir);

static int file_exists(const char *path)
{
	struct stat sb;
	return stat(path, &sb) == 0;
}

/* For --resume: the parameters of DIR/case.ini, with the command line's on
 * top, which must not change any of them. */
static int resume_params(struct run *r, char *err)
{
	const struct run_opts *o = r->o;
	struct dc_params base;
	struct dc_params_prov *bprov = malloc(sizeof *bprov);
	char q[4200];
	int rc;

	if (!bprov) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	shell_quote(o->dir, q, sizeof q);
	if (!file_exists(o->dir)) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.200s does not exist (start the run "
		         "with 'dcone run -o %.200s')", o->dir, q);
		rc = DC_EINVAL;
	} else if (!file_exists(r->path[RF_CHECKPOINT])) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.200s has no %s, so there is nothing "
		         "to resume (start a run with 'dcone run -o %.200s%s')", o->dir,
		         run_files[RF_CHECKPOINT], q, dir_has_entries(o->dir) > 0 ? " --force" : "");
		rc = DC_EINVAL;
	} else {
		dc_params_defaults(&base);
		dc_params_prov_init(bprov);
		rc = dc_params_load_ini(&base, bprov, r->path[RF_CASE], err);
		if (rc == DC_OK)
			rc = dc_params_resolve(&base, bprov, err);
	}
	if (rc == DC_OK) {
		r->p = base;
		*r->prov = *bprov;
		rc = apply_sources(o, &r->p, r->prov, err);
	}
	if (rc == DC_OK)
		rc = dc_params_resolve(&r->p, r->prov, err);
	for (int i = 0; rc == DC_OK && i < dc_params_count(); i++) {
		char now[64], was[64], src_now[DC_WHERE_LEN + 32], src_was[DC_WHERE_LEN + 32];
		if (!dc_params_differs(&r->p, &base, i))
			continue;
		dc_params_format_value(&r->p, i, now, sizeof now);
		dc_params_format_value(&base, i, was, sizeof was);
		dc_params_source(r->prov, i, src_now, sizeof src_now);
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

/* ---- the run directory ---------------------------------------------------- */

/* 1 if dir has an entry other than . and .., 0 if not, -1 on error. */
static int dir_has_entries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int found = 0;

	if (!d)
		return -1;
	while (!found && (e = readdir(d)))
		found = strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
	closedir(d);
	return found;
}

/* For a new run: DIR must be absent, empty, or (with --force) a run to replace. */
static int check_new_dir(const struct run_opts *o, char *err)
{
	struct stat sb;
	char q[4200];

	if (stat(o->dir, &sb) != 0)
		return errno == ENOENT ? DC_OK : dc_io_errno(err, "cannot stat", o->dir);
	if (!S_ISDIR(sb.st_mode)) {
		snprintf(err, DC_ERRLEN, "cannot write the run into %.300s: it exists and is not "
		         "a directory", o->dir);
		return DC_EEXIST;
	}
	int has = dir_has_entries(o->dir);
	if (has < 0)
		return dc_io_errno(err, "cannot read directory", o->dir);
	if (has && !o->force) {
		shell_quote(o->dir, q, sizeof q);
		snprintf(err, DC_ERRLEN, "%.200s is not empty: add --force to replace the run in "
		         "it, or --resume to continue it ('dcone run --resume -o %.200s')",
		         o->dir, q);
		return DC_EEXIST;
	}
	return DC_OK;
}

/* mkdir -p */
static int make_dirs(const char *path, char *err)
{
	char buf[4096];
	size_t len = strlen(path);

	if (len >= sizeof buf) {
		snprintf(err, DC_ERRLEN, "path too long: %.300s", path);
		return DC_EINVAL;
	}
	memcpy(buf, path, len + 1);
	for (size_t i = 1; i <= len; i++) {
		if (buf[i] != '/' && buf[i] != '\0')
			continue;
		if (buf[i - 1] == '/')
			continue;
		char c = buf[i];
		buf[i] = '\0';
		int rc = dc_io_mkdir(buf, err);
		buf[i] = c;
		if (rc != DC_OK)
			return rc;
	}
	return DC_OK;
}

/* Removes DIR/SUB/PREFIX*SUFFIX and PREFIX*SUFFIX.tmp. */
static int clear_files(const char *dir, const char *sub, const char *prefix,
                       const char *suffix, char *err)
{
	char path[4200], tsuf[32];
	snprintf(path, sizeof path, "%s/%s", dir, sub);
	snprintf(tsuf, sizeof tsuf, "%s.tmp", suffix);
	DIR *d = opendir(path);
	if (!d)
		return errno == ENOENT ? DC_OK : dc_io_errno(err, "cannot read directory", path);
	struct dirent *e;
	int rc = DC_OK;
	size_t lp = strlen(prefix), ls = strlen(suffix), lt = strlen(tsuf);
	while (rc == DC_OK && (e = readdir(d))) {
		size_t n = strlen(e->d_name);
		int ours = strncmp(e->d_name, prefix, lp) == 0 &&
		           ((n > lp + ls && strcmp(e->d_name + n - ls, suffix) == 0) ||
		            (n > lp + lt && strcmp(e->d_name + n - lt, tsuf) == 0));
		if (!ours)
			continue;
		char file[sizeof path + sizeof e->d_name + 2];
		snprintf(file, sizeof file, "%s/%s", path, e->d_name);
		if (remove(file) != 0)
			rc = dc_io_errno(err, "cannot remove", file);
	}
	closedir(d);
	return rc;
}

/* --force: removes what an earlier run wrote, and only that. */
static int clear_run(const struct run *r, char *err)
{
	char path[4200];

	for (int f = 0; f < RF_COUNT; f++) {
		const char *names[2] = { r->path[f], path };
		snprintf(path, sizeof path, "%s.tmp", r->path[f]);
		for (int k = 0; k < 2; k++)
			if (remove(names[k]) != 0 && errno != ENOENT)
				return dc_io_errno(err, "cannot remove", names[k]);
	}
	int rc = clear_files(r->o->dir, snapshot_dir, "step_", ".dump", err);
	if (rc == DC_OK)
		rc = clear_files(r->o->dir, "profiles", "circ_step_", ".csv", err);
	if (rc == DC_OK)
		rc = clear_files(r->o->dir, "profiles", "radial_step_", ".csv", err);
	if (rc == DC_OK)
		rc = clear_files(r->o->dir, "figures", "", ".png", err);
	return rc;
}

/* ---- one step's output ---------------------------------------------------- */

static int has_snapshot(const struct dc_params *p, int step)
{
	const int kh = dc_experiment_hold_step(p);
	return step == 0 || step == dc_experiment_last_step(p) || (kh >= 0 && step == kh + 1) ||
	       (p->dump_every > 0 && step % p->dump_every == 0);
}

static int write_snapshot(struct run *r, int step, char *err)
{
	const struct dc_sheet *s = dc_experiment_sheet(r->ex);
	const struct dc_ring *ring = dc_experiment_ring(r->ex);
	const double *x = dc_experiment_positions(r->ex);
	char path[4200];
	const int n = s->n;

	int rc = dc_snapshot_path(path, sizeof path, r->o->dir, step, err);
	if (rc != DC_OK)
		return rc;
	memset(r->e_stretch, 0, (size_t)n * sizeof *r->e_stretch);
	memset(r->e_bend, 0, (size_t)n * sizeof *r->e_bend);
	dc_stretch_per_particle(&s->bonds, x, r->e_stretch);
	dc_bend_per_particle(&s->trip, x, r->e_bend);
	for (int i = 0; i < n; i++) {
		double fp[3] = { 0, 0, 0 };
		dc_ring_single(ring, x + 3 * i, fp);
		r->f_contact[i] = sqrt(fp[0] * fp[0] + fp[1] * fp[1] + fp[2] * fp[2]);
	}
	obs_fields(&r->obs, x);
	const struct dc_column cols[] = {
		{ "f_contact", r->f_contact },   /* |ring contact force| [N] */
		{ "e_stretch", r->e_stretch },   /* [mJ], half of each bond */
		{ "e_bend", r->e_bend },         /* [mJ], triplet to its middle */
		{ "S_rr", r->obs.S_rr },         /* 2PK stress, reference polar frame [N/mm] */
		{ "S_pp", r->obs.S_pp },
		{ "S_rp", r->obs.S_rp },
		{ "e_bend_density", r->obs.e_bend_density },  /* e_bend / A_0 [mJ/mm^2] */
	};
	rc = dc_dump_write(path, step, n, x, s->clamped, NULL, cols,
	                   (int)(sizeof cols / sizeof cols[0]), err);
	if (rc == DC_OK)
		rc = obs_write_profiles(&r->obs, r->o->dir, step, x, err);
	return rc;
}

static int write_step(struct run *r, const struct dc_step *st, char *err)
{
	const struct dc_params *p = &r->p;
	struct dc_exp_state es;
	int rc;

	struct dc_column extra[DC_OBS_NCOL];
	obs_columns(&r->obs, extra);
	rc = dc_steps_csv_write(r->path[RF_STEPS], r->rows, r->nrows, extra, DC_OBS_NCOL, err);
	if (rc == DC_OK)
		rc = obs_write_tables(&r->obs, r->o->dir, r->rows, r->nrows, NULL, err);
	if (rc == DC_OK && has_snapshot(p, st->step))
		rc = write_snapshot(r, st->step, err);
	if (rc == DC_OK) {
		/* last: the checkpoint commits the step */
		dc_experiment_get_state(r->ex, &es);
		rc = dc_checkpoint_write(r->path[RF_CHECKPOINT], &es,
		                         dc_experiment_sheet(r->ex)->n, r->rows, r->nrows,
		                         r->fingerprint, err);
	}
	return rc;
}

static void log_step(struct run *r, const struct dc_step *st)
{
	dc_log_printf(r->log,
	              "step %d/%d eps %.6g d %.6g mm F %.9g N E_s %.6g E_b %.6g E_c %.6g mJ "
	              "contacts %d residual %.3g N iterations %d %s stable %d shifted %d "
	              "%.3f s",
	              st->step, dc_experiment_last_step(&r->p), st->eps, st->d, st->force, st->E_stretch,
	              st->E_bend, st->E_contact, st->n_contact, st->residual, st->iterations,
	              st->converged ? "converged" : "NOT-CONVERGED", st->stable, st->n_shifted,
	              st->seconds);
	if (r->p.protocol == DC_PROTOCOL_DAMPED)
		dc_log_printf(r->log, "step %d: t %.9g ms E_kin %.6g mJ", st->step, st->time,
		              st->E_kin);
	else if (r->p.solver == DC_SOLVER_NEWTON && st->step > 0)
		dc_log_printf(r->log, "step %d: time by phase: %d evaluations %.3f s, %d Hessians "
		              "%.3f s, %d factorizations %.3f s, %d solves %.3f s; %d iterations on "
		              "an earlier factorization; %.3g mm from the initial guess%s", st->step,
		              st->t.n_eval, st->t.eval, st->t.n_hessian, st->t.hessian,
		              st->factorizations, st->t.factor, st->t.n_solve, st->t.solve,
		              st->n_reused, st->correction, st->snap ? " (a snap)" : "");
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
	pt->solver.eval += st->t.eval;
	pt->solver.hessian += st->t.hessian;
	pt->solver.factor += st->t.factor;
	pt->solver.solve += st->t.solve;
	pt->solver.n_eval += st->t.n_eval;
	pt->solver.n_hessian += st->t.n_hessian;
	pt->solver.n_solve += st->t.n_solve;
	pt->factorizations += st->factorizations;
	pt->steps += st->seconds;
	pt->bisect += st->t_bisect_wall;
	pt->bisect_factorizations += st->factorizations_bisect;
}

/* The session's time by phase, as one line (log.txt and the summary). */
static void fmt_phase_times(const struct run *r, char *buf, size_t len)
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

/* ---- the run -------------------------------------------------------------- */

static void print_summary(const struct run *r)
{
	int conv = 0;
	long iters = 0;
	char wall[32];

	for (int i = 0; i < r->nrows; i++) {
		conv += r->rows[i].converged != 0;
		iters += r->rows[i].iterations;
	}
	fmt_clock(now_seconds() - r->t_start, wall, sizeof wall);
	const int nlast = dc_experiment_last_step(&r->p), kh = dc_experiment_hold_step(&r->p);
	printf("steps        %d of %d done (0 to %d), %d converged\n", r->nrows,
	       nlast + 1, nlast, conv);
	if (kh >= 0 && r->nrows > kh + 1)
		printf("hold         F %.6g -> %.6g N during %.6g ms at eps = %.6g\n",
		       r->rows[kh].force + 0.0, r->rows[kh + 1].force + 0.0,
		       r->rows[kh + 1].time - r->rows[kh].time, r->rows[kh].eps);
	printf("iterations   %ld\n", iters);
	char phases[512];
	fmt_phase_times(r, phases, sizeof phases);
	printf("time         %s%s\n", phases, r->first_step > 0 ? " (this session)" : "");
	if (r->first_step > 0)
		printf("wall time    %s (this session, resumed at step %d)\n", wall, r->first_step);
	else
		printf("wall time    %s\n", wall);
	if (r->nrows > 0) {
		const struct dc_step *last = &r->rows[r->nrows - 1];
		printf("final force  %.6g N at step %d, eps = %.6g\n", last->force + 0.0, last->step,
		       last->eps);
	}
	printf("run dir      %s\n", r->o->dir);
}

static int all_converged(const struct run *r)
{
	for (int i = 0; i < r->nrows; i++)
		if (!r->rows[i].converged)
			return 0;
	return 1;
}

/* --resume: the observables of the steps the checkpoint holds, read back
 * from steps.csv and cones.csv (written before the checkpoint, with %.17g,
 * so they hold those steps exactly; the positions of earlier steps are not
 * in the checkpoint, so they cannot be recomputed). */
static int restore_obs(struct run *r, char *err)
{
	struct dc_step *rows = NULL;
	struct dc_steps_extra ex = { 0 };
	struct dc_cone_row *cr = NULL;
	int nrows = 0, ncr = 0, miss;
	const double *v[DC_OBS_NCOL];
	char cones_path[4200];
	snprintf(cones_path, sizeof cones_path, "%s", r->path[RF_CONES]);
	int rc = dc_steps_csv_read(r->path[RF_STEPS], &rows, &nrows, &ex, err);
	if (rc == DC_OK && nrows < r->nrows) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.300s has %d steps, the checkpoint %d",
		         r->path[RF_STEPS], nrows, r->nrows);
		rc = DC_EINVAL;
	}
	if (rc == DC_OK && (miss = obs_find_columns(&ex, nrows, v)) >= 0) {
		snprintf(err, DC_ERRLEN, "cannot resume: %.300s has no column '%s'",
		         r->path[RF_STEPS], dc_obs_column_name(miss));
		rc = DC_EINVAL;
	}
	if (rc == DC_OK)
		rc = dc_cones_csv_read(cones_path, &cr, &ncr, err);
	int j = 0;
	for (int k = 0; rc == DC_OK && k < r->nrows; k++) {
		struct dc_step_obs so = obs_row(v, k);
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

/* Positions for the figures: the current step from memory, others from
 * their snapshots. */
static int run_positions(void *ctx, int step, double *x, char *err)
{
	struct run *r = ctx;
	const int n = dc_experiment_sheet(r->ex)->n;
	if (r->nrows > 0 && step == r->rows[r->nrows - 1].step) {
		memcpy(x, dc_experiment_positions(r->ex), 3 * (size_t)n * sizeof *x);
		return DC_OK;
	}
	char path[4200];
	struct dc_dump_frame *fr = NULL;
	int nfr = 0;
	int rc = dc_snapshot_path(path, sizeof path, r->o->dir, step, err);
	if (rc == DC_OK)
		rc = dc_dump_read(path, &fr, &nfr, err);
	if (rc == DC_OK && (nfr < 1 || fr[0].n != n)) {
		snprintf(err, DC_ERRLEN, "%.300s does not hold the %d particles of the run", path, n);
		rc = DC_EIO;
	}
	if (rc == DC_OK)
		memcpy(x, fr[0].x, 3 * (size_t)n * sizeof *x);
	dc_dump_frames_free(fr, nfr);
	return rc;
}

/* DIR/figures/ from the steps so far (at the end and at an interruption). */
static int write_figures(struct run *r)
{
	char err[DC_ERRLEN];
	int *avail = malloc((size_t)(r->nrows > 0 ? r->nrows : 1) * sizeof *avail);
	int na = 0;
	if (!avail || r->nrows < 1) {
		free(avail);
		return r->nrows < 1 ? DC_OK : DC_ENOMEM;
	}
	for (int k = 0; k < r->nrows; k++)
		if (has_snapshot(&r->p, r->rows[k].step) || k == r->nrows - 1)
			avail[na++] = r->rows[k].step;
	int rc = obs_write_figures(&r->obs, r->o->dir, r->rows, r->nrows, avail, na,
	                           run_positions, r, err);
	free(avail);
	if (rc != DC_OK)
		say(r, "error: figures: %s", err);
	else
		dc_log_printf(r->log, "figures written to %s/figures", r->o->dir);
	return rc;
}

/* Everything that can go wrong with the input, checked before DIR is
 * touched: parameters, the directory, the sheet, the checkpoint. */
static int prepare(struct run *r, struct dc_checkpoint *ck, char *err, int *status)
{
	const struct run_opts *o = r->o;
	int rc;

	*status = CLI_USAGE;
	for (int f = 0; f < RF_COUNT; f++)
		if (snprintf(r->path[f], sizeof r->path[f], "%s/%s", o->dir, run_files[f]) >=
		    (int)sizeof r->path[f]) {
			snprintf(err, DC_ERRLEN, "run directory name too long: %.300s", o->dir);
			return DC_EINVAL;
		}
	if (o->resume) {
		rc = resume_params(r, err);
	} else {
		dc_params_defaults(&r->p);
		dc_params_prov_init(r->prov);
		rc = apply_sources(o, &r->p, r->prov, err);
		if (rc == DC_OK)
			rc = dc_params_resolve(&r->p, r->prov, err);
		if (rc == DC_OK)
			rc = check_new_dir(o, err);
	}
	if (rc != DC_OK)
		return rc;
	rc = dc_params_fingerprint(&r->p, r->fingerprint, sizeof r->fingerprint);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "the parameter fingerprint does not fit");
		*status = CLI_FAIL;
		return rc;
	}
	rc = dc_experiment_create(&r->ex, &r->p, err);
	if (rc != DC_OK) {
		if (rc != DC_EINVAL)
			*status = CLI_FAIL;
		return rc;
	}
	const int n = dc_experiment_sheet(r->ex)->n;
	if (o->resume) {
		rc = dc_checkpoint_read(r->path[RF_CHECKPOINT], n, r->fingerprint, ck, err);
		if (rc == DC_OK && ck->nrows != ck->st.next_step) {
			snprintf(err, DC_ERRLEN, "%.300s holds %d steps but continues at step %d",
			         r->path[RF_CHECKPOINT], ck->nrows, ck->st.next_step);
			rc = DC_EINVAL;
		}
		if (rc == DC_OK)
			rc = dc_experiment_set_state(r->ex, &ck->st, err);
		if (rc != DC_OK)
			return rc;
	}
	*status = CLI_FAIL;
	r->rows = calloc((size_t)dc_experiment_last_step(&r->p) + 1, sizeof *r->rows);
	r->f_contact = malloc((size_t)n * sizeof *r->f_contact);
	r->e_stretch = malloc((size_t)n * sizeof *r->e_stretch);
	r->e_bend = malloc((size_t)n * sizeof *r->e_bend);
	if (!r->rows || !r->f_contact || !r->e_stretch || !r->e_bend) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
		return DC_ENOMEM;
	}
	rc = obs_init(&r->obs, dc_experiment_sheet(r->ex), dc_experiment_ring(r->ex),
	              dc_experiment_last_step(&r->p) + 1, err);
	if (rc != DC_OK)
		return rc;
	r->obs_ready = 1;
	if (o->resume) {
		memcpy(r->rows, ck->rows, (size_t)ck->nrows * sizeof *r->rows);
		r->nrows = ck->nrows;
		rc = restore_obs(r, err);
		if (rc != DC_OK)
			return rc;
	}
	*status = CLI_OK;
	return DC_OK;
}

/* The first writes: DIR, case.ini, params.json, the log. */
static int open_dir(struct run *r, char *err)
{
	const struct run_opts *o = r->o;
	char sub[4200];
	int rc;

	rc = make_dirs(o->dir, err);
	if (rc == DC_OK && o->force && !o->resume)
		rc = clear_run(r, err);
	snprintf(sub, sizeof sub, "%s/%s", o->dir, snapshot_dir);
	if (rc == DC_OK)
		rc = dc_io_mkdir(sub, err);
	if (rc == DC_OK && !o->resume)
		rc = dc_params_write_ini(r->path[RF_CASE], &r->p, r->prov, err);
	if (rc == DC_OK)
		rc = dc_params_write_json(r->path[RF_JSON], &r->p, dc_experiment_sheet(r->ex), err);
	if (rc == DC_OK)
		rc = dc_log_open(&r->log, o->dir, err);
	return rc;
}

static void log_start(struct run *r, int argc, char **argv)
{
	char line[2048];
	size_t used = 0;
	const struct dc_sheet *s = dc_experiment_sheet(r->ex);

	used += (size_t)snprintf(line, sizeof line, "dcone %s:", dc_version());
	for (int i = 0; i < argc && used < sizeof line; i++)
		used += (size_t)snprintf(line + used, sizeof line - used, " %s", argv[i]);
	dc_log_printf(r->log, "%s", line);
	if (r->first_step > 0)
		dc_log_printf(r->log, "resuming %s at step %d of %d", r->o->dir, r->first_step,
		              r->p.steps);
	else
		dc_log_printf(r->log, "new run in %s: %d load steps", r->o->dir, r->p.steps);
	for (int i = 0; i < dc_params_count(); i++) {
		char val[64], src[DC_WHERE_LEN + 32];
		dc_params_format_value(&r->p, i, val, sizeof val);
		dc_params_source(r->prov, i, src, sizeof src);
		dc_log_printf(r->log, "  %s = %s (%s)", dc_params_info(i)->key, val, src);
	}
	dc_log_printf(r->log, "sheet: %d particles, %d bonds, %d triplets, %d clamped", s->n,
	              s->bonds.n, s->trip.n, s->n_clamped);
}

static int run_steps(struct run *r)
{
	char err[DC_ERRLEN];
	const struct dc_params *p = &r->p;

	const int kh = dc_experiment_hold_step(p);
	while (dc_experiment_next_index(r->ex) <= dc_experiment_last_step(p)) {
		struct dc_step st;
		int rc = dc_experiment_next(r->ex, &st, err);
		if (rc != DC_OK) {
			say(r, "step %d failed: %s", dc_experiment_next_index(r->ex), err);
			return CLI_FAIL;
		}
		r->rows[r->nrows++] = st;
		add_phase_times(&r->pt, &st);
		double t0 = now_seconds();
		rc = obs_step(&r->obs, st.step, st.eps, st.force, dc_experiment_positions(r->ex), err);
		double t1 = now_seconds();
		r->pt.observe += t1 - t0;
		if (rc != DC_OK) {
			say(r, "step %d: observables: %s", st.step, err);
			return CLI_FAIL;
		}
		rc = write_step(r, &st, err);
		r->pt.write += now_seconds() - t1;
		if (rc != DC_OK) {
			say(r, "step %d: %s", st.step, err);
			return CLI_FAIL;
		}
		log_step(r, &st);
		if (kh >= 0 && st.step == kh + 1)
			say(r, "hold at eps %.6g for %.6g ms: F %.9g -> %.9g N (change %.3g N), "
			    "E_kin %.3g mJ", st.eps, st.time - r->rows[kh].time, r->rows[kh].force,
			    st.force, st.force - r->rows[kh].force, st.E_kin);
		if (!st.converged) {
			say(r, "warning: step %d (eps %.6g) did not converge: residual %.3g N > "
			    "ftol %.3g N after %d iterations", st.step, st.eps, st.residual,
			    p->ftol, st.iterations);
			if (p->on_fail == DC_ON_FAIL_STOP) {
				say(r, "stopped after step %d because on_fail = stop", st.step);
				return CLI_FAIL;
			}
		}
		progress_show(r, &st);
		if (stop_signal) {
			char q[4200];
			shell_quote(r->o->dir, q, sizeof q);
			dc_log_printf(r->log, "%s received", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
			say(r, "interrupted at step %d; resume with: dcone run --resume -o %s", st.step, q);
			return stop_signal == SIGINT ? 130 : 143;
		}
	}
	progress_clear(r);
	return CLI_OK;
}

static void run_free(struct run *r)
{
	dc_experiment_destroy(r->ex);
	free(r->rows);
	free(r->f_contact);
	free(r->e_stretch);
	free(r->e_bend);
	free(r->prov);
	if (r->obs_ready)
		obs_free(&r->obs);
}

int cmd_run(int argc, char **argv)
{
	struct run_opts o = { 0 };
	struct run r = { 0 };
	struct dc_checkpoint ck = { 0 };
	struct sigaction sa, old_int, old_term;
	char err[DC_ERRLEN];
	int done, status, rc;

	status = parse_options(argc, argv, &o, &done);
	if (status != CLI_OK || done)
		return status;
	r.o = &o;
	r.t_start = now_seconds();
	r.prov = malloc(sizeof *r.prov);
	if (!r.prov)
		return cli_error("run", "out of memory");

	rc = prepare(&r, &ck, err, &status);
	r.first_step = o.resume ? ck.st.next_step : 0;
	dc_checkpoint_free(&ck);
	if (rc != DC_OK) {
		run_free(&r);
		return status == CLI_USAGE ? cli_usage_error("run", "%s", err)
		                           : cli_error("run", "%s", err);
	}
	if (dc_experiment_next_index(r.ex) > dc_experiment_last_step(&r.p)) {
		printf("the run in %s is complete: nothing to resume\n", o.dir);
		print_summary(&r);
		status = all_converged(&r) ? CLI_OK : CLI_FAIL;
		run_free(&r);
		return status;
	}
	rc = open_dir(&r, err);
	if (rc != DC_OK) {
		run_free(&r);
		return cli_error("run", "%s", err);
	}
	log_start(&r, argc, argv);
	r.progress = !o.quiet && isatty(STDERR_FILENO);

	stop_signal = 0;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = SA_RESETHAND;  /* a second signal stops at once */
	sigaction(SIGINT, &sa, &old_int);
	sigaction(SIGTERM, &sa, &old_term);

	status = run_steps(&r);
	double t0 = now_seconds();
	if (write_figures(&r) != DC_OK && status == CLI_OK)
		status = CLI_FAIL;
	r.pt.figures = now_seconds() - t0;

	sigaction(SIGINT, &old_int, NULL);
	sigaction(SIGTERM, &old_term, NULL);

	if (status == CLI_OK && !all_converged(&r))
		status = CLI_FAIL;
	char phases[512];
	fmt_phase_times(&r, phases, sizeof phases);
	dc_log_printf(r.log, "time by phase%s: %s", r.first_step > 0 ? " (this session)" : "",
	              phases);
	dc_log_printf(r.log, "done: exit status %d", status);
	print_summary(&r);
	if (dc_log_close(r.log, err) != DC_OK) {
		fprintf(stderr, "dcone run: %s\n", err);
		if (status == CLI_OK)
			status = CLI_FAIL;
	}
	run_free(&r);
	return status;
}
