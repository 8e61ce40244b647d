/* dcone sweep: runs the points of a plan as run directories, in parallel
 * processes or as a SLURM job array, and builds DIR/sweep.csv.  The plan,
 * the points, their runs and the table are the library's (dcone/sweep.h);
 * this file parses the command line, owns the signal handler and prints. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/params.h"
#include "dcone/sweep.h"

#include "cli_stop.h"
#include "cli_sweep.h"
#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone sweep PLAN.ini -o DIR [-j N] [--retry-failed] [-q]\n"
	"       dcone sweep PLAN.ini -o DIR --slurm [--sbatch OPT ...] [-j N] [--retry-failed]\n"
	"       dcone sweep --collect DIR\n"
	"       dcone sweep --point K DIR\n"
	"       dcone sweep --list PLAN.ini\n"
	"\n"
	"Runs every point of the plan (base parameters and the swept ones: lists,\n"
	"lin/log/range, zipped lists; docs/sweep.md) as an ordinary run directory\n"
	"DIR/pNNNN, and writes DIR/plan.ini, DIR/points.csv and DIR/sweep.csv (one row\n"
	"per point: its parameters, status and summary observables).  Run again with\n"
	"the same plan, it resumes: ended points are skipped, interrupted ones resumed.\n"
	"A point that fails is recorded and the others go on.  Several dcone sweep may\n"
	"work on one DIR at once (started together, or on machines sharing it): each\n"
	"point runs in one of them, and each ends with the whole table.  DIR and the\n"
	"plan's path may not hold a control character.\n"
	"\n"
	"  -o, --output DIR      the sweep directory (required with PLAN.ini)\n"
	"  -j, --jobs N          points run at once, each in its own process (default 1);\n"
	"                        with --slurm, the most array tasks at once (default: no limit)\n"
	"      --retry-failed    run the points that failed again\n"
	"      --slurm           do not run: write DIR/slurm/sweep.sbatch, a job array of one\n"
	"                        task per point not yet ended, and print the sbatch command\n"
	"                        (shell-quoted; DIR may not hold a backslash, hetjob or packjob)\n"
	"      --sbatch OPT      an sbatch option for the script, as KEY=VALUE, --KEY=VALUE\n"
	"                        or --KEY (repeatable; wins over the plan's [sbatch]; checked\n"
	"                        as [sbatch] is: letters, digits, '-', not one dcone sets)\n"
	"      --collect DIR     build DIR/sweep.csv from what the points wrote\n"
	"      --point K DIR     run point K of the sweep in DIR (what an array task runs)\n"
	"      --list PLAN.ini   check the plan and print its points; writes nothing\n"
	"  -q, --quiet           no progress line (failed points are still reported)\n"
	"  -h, --help            show this help\n"
	"\n"
	"Exit status: 0 every point done, 1 a point failed or did not converge (or the\n"
	"sweep itself failed), 2 a bad command line, plan or directory, 130/143/129\n"
	"interrupted by SIGINT/SIGTERM/SIGHUP (run the same command again to resume).\n";

struct sweep_opts {
	const char *plan, *dir, *collect, *list;
	int point;               /* --point K, -1 if not */
	int jobs, jobs_given, retry, slurm, quiet;
	const char **sbatch;
	int nsbatch;
};

static int parse_int(const char *s, int lo, int *v)
{
	char *end;
	errno = 0;
	long l = strtol(s, &end, 10);
	if (end == s || *end != '\0' || errno || l < lo || l > INT_MAX)
		return 0;
	*v = (int)l;
	return 1;
}

static int parse_options(int argc, char **argv, struct sweep_opts *o, int *done)
{
	enum { OPT_RETRY = 256, OPT_SLURM, OPT_SBATCH, OPT_COLLECT, OPT_POINT, OPT_LIST };
	static const struct option opts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "jobs", required_argument, NULL, 'j' },
		{ "retry-failed", no_argument, NULL, OPT_RETRY },
		{ "slurm", no_argument, NULL, OPT_SLURM },
		{ "sbatch", required_argument, NULL, OPT_SBATCH },
		{ "collect", required_argument, NULL, OPT_COLLECT },
		{ "point", required_argument, NULL, OPT_POINT },
		{ "list", required_argument, NULL, OPT_LIST },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int c;

	*done = 0;
	o->point = -1;
	o->jobs = 1;
	o->sbatch = calloc((size_t)argc + 1, sizeof *o->sbatch);
	if (!o->sbatch)
		return cli_error("sweep", "out of memory");
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:j:qh", opts, NULL)) != -1) {
		switch (c) {
		case 'o': o->dir = optarg; break;
		case 'j':
			if (!parse_int(optarg, 1, &o->jobs))
				return cli_usage_error("sweep", "-j needs a whole number >= 1, got '%s'",
				                       optarg);
			o->jobs_given = 1;
			break;
		case 'q': o->quiet = 1; break;
		case OPT_RETRY: o->retry = 1; break;
		case OPT_SLURM: o->slurm = 1; break;
		case OPT_SBATCH: o->sbatch[o->nsbatch++] = optarg; break;
		case OPT_COLLECT: o->collect = optarg; break;
		case OPT_LIST: o->list = optarg; break;
		case OPT_POINT:
			if (!parse_int(optarg, 0, &o->point))
				return cli_usage_error("sweep", "--point needs a point number >= 0, got '%s'",
				                       optarg);
			break;
		case 'h':
			fputs(usage, stdout);
			*done = 1;
			return CLI_OK;
		default:
			return cli_getopt_error("sweep", c, argv, opts);
		}
	}
	int nop = argc - optind;
	int modes = (o->collect != NULL) + (o->point >= 0) + (o->list != NULL);
	if (modes > 1)
		return cli_usage_error("sweep", "--collect, --point and --list go alone. See 'dcone "
		                       "sweep -h'.");
	if (o->collect || o->list) {
		if (nop != 0 || o->dir || o->slurm)
			return cli_usage_error("sweep", "--%s takes no other argument. See 'dcone sweep -h'.",
			                       o->collect ? "collect" : "list");
		return CLI_OK;
	}
	if (o->point >= 0) {
		if (nop != 1 || o->slurm)
			return cli_usage_error("sweep", "--point K takes the sweep directory: dcone sweep "
			                       "--point K DIR");
		o->dir = argv[optind];
		return CLI_OK;
	}
	if (nop != 1)
		return cli_usage_error("sweep", nop == 0 ? "expected a plan: dcone sweep PLAN.ini -o DIR"
		                                         : "expected one plan, got %d arguments", nop);
	o->plan = argv[optind];
	if (!o->dir || o->dir[0] == '\0')
		return cli_usage_error("sweep", "-o DIR is required: the sweep directory");
	if (o->nsbatch > 0 && !o->slurm)
		return cli_usage_error("sweep", "--sbatch goes with --slurm");
	return CLI_OK;
}

/* ---- the modes -------------------------------------------------------------------- */

static int do_list(const char *path)
{
	struct dc_plan pl;
	char err[DC_ERRLEN];
	struct dc_params_prov *prov = malloc(sizeof *prov);
	if (!prov)
		return cli_error("sweep", "out of memory");
	if (dc_plan_load(&pl, path, err) != DC_OK) {
		free(prov);
		return cli_usage_error("sweep", "%s", err);
	}
	fputs("point,dir", stdout);
	for (int j = 0; j < pl.nkey; j++)
		printf(",%s", dc_params_info(pl.key[j].param)->key);
	puts("");
	int bad = 0;
	for (int k = 0; k < pl.npoints; k++) {
		struct dc_params p;
		printf("%d,p%04d", k, k);
		for (int j = 0; j < pl.nkey; j++)
			printf(",%s", pl.key[j].val[dc_plan_value_index(&pl, k, j)]);
		puts("");
		if (dc_plan_point(&pl, k, &p, prov, err) == DC_OK &&
		    dc_params_resolve(&p, prov, err) != DC_OK) {
			fprintf(stderr, "dcone sweep: warning: point %d will fail: %s\n", k, err);
			bad++;
		}
	}
	fprintf(stderr, "dcone sweep: %s: %d points, %d of them with parameters that do not "
	        "resolve\n", path, pl.npoints, bad);
	dc_plan_free(&pl);
	free(prov);
	return CLI_OK;
}

static int do_collect(const char *dir)
{
	struct dc_plan pl;
	struct dc_sweep_counts c;
	char err[DC_ERRLEN];
	if (dc_sweep_load_plan(dir, &pl, err) != DC_OK)
		return cli_usage_error("sweep", "%s", err);
	int rc = dc_sweep_collect(&pl, dir, &c, err);
	dc_plan_free(&pl);
	if (rc != DC_OK)
		return cli_error("sweep", "%s", err);
	cli_sweep_print_counts(dir, &c);
	return CLI_OK;
}

static int do_point(const char *dir, int k, int retry)
{
	struct dc_plan pl;
	struct dc_point_result res;
	struct cli_stop stop;
	char err[DC_ERRLEN];
	if (dc_sweep_load_plan(dir, &pl, err) != DC_OK)
		return cli_usage_error("sweep", "%s", err);
	if (k >= pl.npoints) {
		int n = pl.npoints;
		dc_plan_free(&pl);
		return cli_usage_error("sweep", "point %d is not in the sweep in %s (points 0 to %d)",
		                       k, dir, n - 1);
	}
	int status = cli_stop_start(&stop, "sweep", "\ndcone sweep: the point finishes its "
	                            "step (again to stop at once)\n");
	if (status != CLI_OK) {
		dc_plan_free(&pl);
		return status;
	}
	int rc = dc_sweep_run_point(&pl, dir, k, retry, &stop.sig, &res, err);
	cli_stop_end(&stop);
	dc_plan_free(&pl);
	if (rc == DC_EINTR) {
		fprintf(stderr, "dcone sweep: point %d interrupted; it resumes when run again\n", k);
		return cli_stop_status(&stop);
	}
	if (rc != DC_OK)
		return cli_error("sweep", "point %d: %s", k, err);
	printf("point %d (p%04d): %s%s%s\n", k, k, dc_point_status_name(res.status),
	       res.message[0] ? ": " : "", res.message);
	return res.status == DC_POINT_DONE ? CLI_OK : CLI_FAIL;
}

/* The absolute path of this program, for the batch script. */
static int self_path(char *buf, size_t len)
{
	ssize_t n = readlink("/proc/self/exe", buf, len - 1);
	if (n <= 0)
		return 0;
	buf[n] = '\0';
	return 1;
}

static int do_slurm(const struct sweep_opts *o, const struct dc_plan *pl, const char *dir)
{
	char err[DC_ERRLEN], self[PATH_MAX], script[PATH_MAX + 64];
	int *todo = malloc((size_t)pl->npoints * sizeof *todo), ntodo = 0;
	if (!todo)
		return cli_error("sweep", "out of memory");
	if (!self_path(self, sizeof self)) {
		free(todo);
		return cli_error("sweep", "cannot find the path of this program: %s", strerror(errno));
	}
	for (int k = 0; k < pl->npoints; k++) {
		struct dc_point_result res;
		char msg[DC_ERRLEN];
		if (dc_point_result_read(dir, k, &res, msg) != DC_OK ||
		    res.status == DC_POINT_PENDING || (res.status == DC_POINT_FAILED && o->retry))
			todo[ntodo++] = k;
	}
	if (ntodo == 0) {
		free(todo);
		printf("every point of the sweep in %s has ended: nothing to submit\n", dir);
		return do_collect(dir);
	}
	int rc = dc_sweep_write_sbatch(pl, dir, self, o->sbatch, o->nsbatch,
	                               o->jobs_given ? o->jobs : 0, todo, ntodo, script,
	                               sizeof script, err);
	free(todo);
	if (rc != DC_OK)
		return rc == DC_EINVAL ? cli_usage_error("sweep", "%s", err) : cli_error("sweep", "%s", err);
	/* the commands in shell quotes, to be pasted as they are */
	printf("wrote %s: %d array task(s) of %d points\n", script, ntodo, pl->npoints);
	printf("submit it with:\nsbatch ");
	dc_shell_quote(stdout, script);
	printf("\nthen build the table with:\ndcone sweep --collect ");
	dc_shell_quote(stdout, dir);
	putchar('\n');
	return CLI_OK;
}

int cmd_sweep(int argc, char **argv)
{
	struct sweep_opts o = { 0 };
	struct dc_plan pl;
	char err[DC_ERRLEN], absdir[PATH_MAX];
	int done, resumed;

	int status = parse_options(argc, argv, &o, &done);
	if (status != CLI_OK || done) {
		free(o.sbatch);
		return status;
	}
	if (o.list || o.collect || o.point >= 0) {
		status = o.list ? do_list(o.list) : o.collect ? do_collect(o.collect)
		                                            : do_point(o.dir, o.point, o.retry);
		free(o.sbatch);
		return status;
	}
	/* everything about the input is checked before DIR is touched */
	if (dc_plan_load(&pl, o.plan, err) != DC_OK ||
	    (o.slurm && dc_sweep_slurm_check(o.dir, o.sbatch, o.nsbatch, err) != DC_OK)) {
		if (pl.path)
			dc_plan_free(&pl);
		free(o.sbatch);
		return cli_usage_error("sweep", "%s", err);
	}
	int rc = dc_sweep_prepare(&pl, o.dir, &resumed, err);
	dc_plan_free(&pl);
	if (rc != DC_OK) {
		free(o.sbatch);
		return rc == DC_EINVAL || rc == DC_EEXIST ? cli_usage_error("sweep", "%s", err)
		                                          : cli_error("sweep", "%s", err);
	}
	/* from here on the plan is DIR/plan.ini, as for a SLURM task */
	if (!realpath(o.dir, absdir) || dc_sweep_load_plan(absdir, &pl, err) != DC_OK) {
		free(o.sbatch);
		return cli_error("sweep", "cannot read the sweep back from %s: %s", o.dir,
		                 errno ? strerror(errno) : err);
	}
	if (o.slurm) {
		status = do_slurm(&o, &pl, absdir);
		dc_plan_free(&pl);
		free(o.sbatch);
		return status;
	}
	struct cli_sweep_run r = { "sweep", "sweep", o.dir, o.jobs, o.retry, o.quiet, resumed };
	struct dc_sweep_counts c;
	status = cli_sweep_execute(&r, &pl, absdir, &c);
	dc_plan_free(&pl);
	free(o.sbatch);
	return status;
}
