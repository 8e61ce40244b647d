/* dcone converge: runs a case at a sequence of lattice spacings with the
 * ring's physical geometry held fixed, as a sweep with one axis (q0), and
 * extrapolates its observables to q0 -> 0.  The plan, its check, the runs
 * and the report are the library's (sweep/converge.h, fit/converge.h); this
 * file parses the command line and prints. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/dcone.h"
#include "dcone/params.h"
#include "dcone/sweep.h"
#include "io/atomic.h"
#include "sweep/converge.h"

#include "cli_params.h"
#include "cli_sweep.h"
#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone converge [CASE.ini] [KEY=VALUE ...] --q0 LIST -o DIR [-j N]\n"
	"                      [--observables LIST] [--force-at LIST] [--order P]\n"
	"                      [--retry-failed] [--force] [-q]\n"
	"\n"
	"Runs the case (the defaults, then CASE.ini, then KEY=VALUE) at each lattice\n"
	"spacing of LIST, coarse to fine, as the points of a sweep (DIR/pNNNN, one level\n"
	"each: resumable, parallel with -j, stopped by SIGINT; docs/sweep.md), with the\n"
	"ring's physical geometry held fixed: unless contact_radius is set, it is h/2 on\n"
	"every level (not q0/2).  Every level must satisfy reach = ring_lip +\n"
	"contact_radius > q0/sqrt(3): one that does not is refused before anything runs.\n"
	"Then extrapolates each observable to q0 -> 0 (Richardson, the order observed from\n"
	"the three finest levels; Roache's grid convergence index; docs/convergence.md)\n"
	"and writes DIR/converge.csv, converge.json, converge.png and converge.py, and a\n"
	"table on stdout.  Run again with the same arguments, it resumes; with finer\n"
	"levels after the others in LIST, it adds them and keeps the levels it has.\n"
	"\n"
	"  --q0 LIST             the spacings, coarse to fine: mm, or multiples of h\n"
	"                        (\"10h,7h,5h,3.5h\"); at least 3 for an observed order\n"
	"  -o, --output DIR      the convergence directory (required)\n"
	"  -j, --jobs N          levels run at once, each in its own process (default 1)\n"
	"      --observables LIST  of F_c, eps_c, n_w, theta_c_first (summary.json: n_w at\n"
	"                        the last step before the first cone, theta_c_first at the\n"
	"                        first cone); default all four\n"
	"      --force-at LIST   eps values: the force there too, linear between the load\n"
	"                        steps around each (exact on a step)\n"
	"      --order P         the order assumed with two levels (default: none, no\n"
	"                        estimate from two levels)\n"
	"      --retry-failed    run the levels that failed again\n"
	"      --force           DIR holds a convergence of other levels or parameters:\n"
	"                        remove it and start afresh (only a directory dcone\n"
	"                        converge wrote, and only when nothing runs in it)\n"
	"  -q, --quiet           no progress line\n"
	"  -h, --help            show this help\n"
	"\n"
	"Exit status: 0 every level done, 1 a level failed or did not converge (the\n"
	"report is written with the level left out and flagged), 2 a bad command line,\n"
	"level or directory, 130/143/129 interrupted (run the same command to resume).\n";

struct conv_opts {
	const char *q0, *dir, *case_path, *observables, *force_at;
	char **assign;
	int nassign;
	int jobs, retry, force, quiet;
	double order;
};

static int parse_options(int argc, char **argv, struct conv_opts *o, int *done)
{
	enum { OPT_Q0 = 256, OPT_OBS, OPT_FORCE_AT, OPT_ORDER, OPT_RETRY, OPT_FORCE };
	static const struct option opts[] = {
		{ "q0", required_argument, NULL, OPT_Q0 },
		{ "output", required_argument, NULL, 'o' },
		{ "jobs", required_argument, NULL, 'j' },
		{ "observables", required_argument, NULL, OPT_OBS },
		{ "force-at", required_argument, NULL, OPT_FORCE_AT },
		{ "order", required_argument, NULL, OPT_ORDER },
		{ "retry-failed", no_argument, NULL, OPT_RETRY },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int c;
	char *end;
	*done = 0;
	o->jobs = 1;
	o->order = NAN;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:j:qh", opts, NULL)) != -1) {
		switch (c) {
		case OPT_Q0: o->q0 = optarg; break;
		case 'o': o->dir = optarg; break;
		case 'j': {
			errno = 0;
			long l = strtol(optarg, &end, 10);
			if (end == optarg || *end || errno || l < 1 || l > INT_MAX)
				return cli_usage_error("converge", "-j needs a whole number >= 1, got '%s'",
				                       optarg);
			o->jobs = (int)l;
			break;
		}
		case OPT_OBS: o->observables = optarg; break;
		case OPT_FORCE_AT: o->force_at = optarg; break;
		case OPT_ORDER:
			o->order = strtod(optarg, &end);
			if (end == optarg || *end || !(o->order > 0) || !isfinite(o->order))
				return cli_usage_error("converge", "--order needs a number > 0, got '%s'",
				                       optarg);
			break;
		case OPT_RETRY: o->retry = 1; break;
		case OPT_FORCE: o->force = 1; break;
		case 'q': o->quiet = 1; break;
		case 'h':
			fputs(usage, stdout);
			*done = 1;
			return CLI_OK;
		default:
			return cli_getopt_error("converge", c, argv, opts);
		}
	}
	/* getopt_long has moved the operands to the end: CASE.ini (no '=') first */
	o->assign = argv + optind;
	o->nassign = argc - optind;
	if (o->nassign > 0 && !strchr(o->assign[0], '=')) {
		o->case_path = o->assign[0];
		o->assign++;
		o->nassign--;
	}
	if (cli_params_check_assign("converge", o->assign, o->nassign) != CLI_OK)
		return CLI_USAGE;
	if (!o->q0)
		return cli_usage_error("converge", "--q0 LIST is required: the lattice spacings, "
		                       "coarse to fine (\"10h,7h,5h\")");
	if (!o->dir || !o->dir[0])
		return cli_usage_error("converge", "-o DIR is required: the convergence directory");
	return CLI_OK;
}

/* --observables and --force-at into the report's options. */
static int parse_report(const struct conv_opts *co, struct dc_converge_opts *ro)
{
	memset(ro, 0, sizeof *ro);
	ro->est = dc_conv_opts_default();
	ro->est.p_assumed = co->order;
	ro->figure = 1;
	const char *list = co->observables ? co->observables : "F_c,eps_c,n_w,theta_c_first";
	for (const char *s = list; *s;) {
		size_t len = strcspn(s, ",");
		int found = -1;
		for (int k = 0; dc_converge_observables[k]; k++)
			if (strlen(dc_converge_observables[k]) == len &&
			    strncmp(dc_converge_observables[k], s, len) == 0)
				found = k;
		if (found < 0 || ro->nobs >= 4)
			return cli_usage_error("converge", "--observables: '%.*s' is not one of F_c, eps_c, "
			                       "n_w, theta_c_first (or is given twice)", (int)len, s);
		for (int k = 0; k < ro->nobs; k++)
			if (ro->obs[k] == dc_converge_observables[found])
				return cli_usage_error("converge", "--observables: '%.*s' is given twice",
				                       (int)len, s);
		ro->obs[ro->nobs++] = dc_converge_observables[found];
		s += len + (s[len] == ',');
	}
	for (const char *s = co->force_at; s && *s;) {
		char *end;
		double v = strtod(s, &end);
		if (end == s || (*end && *end != ',') || !(v >= 0) || !isfinite(v) ||
		    ro->nforce >= DC_CONVERGE_MAX_FORCE_AT)
			return cli_usage_error("converge", "--force-at '%s': a list of at most %d values of "
			                       "eps >= 0", co->force_at, DC_CONVERGE_MAX_FORCE_AT);
		ro->force_at[ro->nforce++] = v;
		s = end + (*end == ',');
	}
	if (ro->nobs + ro->nforce == 0)
		return cli_usage_error("converge", "no observable to report");
	return CLI_OK;
}

static void print_table(const struct dc_converge_obs *res, int nres)
{
	if (nres < 1)
		return;
	printf("\n%-16s", "level");
	for (int k = 0; k < res[0].n; k++)
		printf("  p%04d       ", k);
	printf("  %-12s  %-9s  %-10s  %-10s  %-10s  %s\n", "f0", "u", "GCI", "spread", "p", "flags");
	printf("%-16s", "q0 [mm]");
	for (int k = 0; k < res[0].n; k++)
		printf("  %-12.6g", res[0].q0[k]);
	printf("\n%-16s", "q0/h");
	for (int k = 0; k < res[0].n; k++)
		printf("  %-12.4g", res[0].q0[k] / res[0].h);
	putchar('\n');
	for (int j = 0; j < nres; j++) {
		char flags[160];
		printf("%-16s", res[j].name);
		for (int k = 0; k < res[j].n; k++)
			printf("  %-12.6g", res[j].value[k]);
		dc_conv_flags_text(res[j].est.flags, flags, sizeof flags);
		printf("  %-12.6g  %-9.3g  %-10.3g  %-10.3g  %-10.4g  %s\n", res[j].est.f0, res[j].est.u,
		       res[j].est.gci, res[j].est.spread, res[j].est.p, flags[0] ? flags : "-");
	}
	for (int j = 0; j < nres; j++)
		if (res[j].est.message[0])
			printf("%s: %s\n", res[j].name, res[j].est.message);
}

/* A DIR that holds a convergence of another plan: cleared with --force,
 * else left for dc_sweep_prepare to refuse. */
static int clear_if_forced(const struct conv_opts *o, const struct dc_plan *pl)
{
	struct dc_plan old;
	char err[DC_ERRLEN];
	if (!o->force || dc_io_dir_has_entries(o->dir) != 1)
		return CLI_OK;
	if (dc_sweep_load_plan(o->dir, &old, err) == DC_OK) {
		int same = dc_plan_same(pl, &old, err) == DC_OK;
		dc_plan_free(&old);
		if (same)
			return CLI_OK;
	}
	int rc = dc_converge_clear(o->dir, err);
	if (rc != DC_OK)
		return cli_usage_error("converge", "%s", err);
	if (!o->quiet)
		fprintf(stderr, "dcone converge: --force: cleared %s to start afresh\n", o->dir);
	return CLI_OK;
}

int cmd_converge(int argc, char **argv)
{
	struct conv_opts o = { 0 };
	struct dc_converge_opts ro;
	struct dc_converge_level lv[DC_CONVERGE_MAX_LEVELS];
	struct dc_params p;
	struct dc_plan pl;
	char err[DC_ERRLEN], absdir[PATH_MAX];
	int done, n, resumed;

	int status = parse_options(argc, argv, &o, &done);
	if (status != CLI_OK || done)
		return status;
	if ((status = parse_report(&o, &ro)) != CLI_OK)
		return status;
	struct dc_params_prov *prov = malloc(sizeof *prov);
	if (!prov)
		return cli_error("converge", "out of memory");
	dc_params_defaults(&p);
	dc_params_prov_init(prov);
	/* everything about the input and every level is checked before DIR is touched */
	int rc = cli_params_apply(&p, prov, o.case_path, o.assign, o.nassign, err);
	if (rc == DC_OK)
		rc = dc_converge_parse_levels(o.q0, p.h, lv, &n, err);
	if (rc == DC_OK)
		rc = dc_converge_plan(&p, prov, lv, n, &pl, err);
	free(prov);
	if (rc != DC_OK)
		return cli_usage_error("converge", "%s", err);
	if (dc_converge_check(&pl, err) != DC_OK || dc_sweep_check_text("the directory", o.dir,
	                                                                err) != DC_OK) {
		dc_plan_free(&pl);
		return cli_usage_error("converge", "%s", err);
	}
	if ((status = clear_if_forced(&o, &pl)) != CLI_OK) {
		dc_plan_free(&pl);
		return status;
	}
	/* finer levels after those of an existing DIR: added, the others kept */
	int extended = 0;
	if (dc_io_dir_has_entries(o.dir) == 1 &&
	    (rc = dc_sweep_extend(&pl, o.dir, &extended, err)) != DC_OK) {
		dc_plan_free(&pl);
		return cli_error("converge", "%s", err);
	}
	if (extended && !o.quiet)
		fprintf(stderr, "dcone converge: adding levels to %s (its levels are kept)\n", o.dir);
	rc = dc_sweep_prepare(&pl, o.dir, &resumed, err);
	dc_plan_free(&pl);
	if (rc != DC_OK)
		return rc == DC_EINVAL ? cli_usage_error("converge", "%s; or --force to start it "
		                                         "afresh", err)
		       : rc == DC_EEXIST ? cli_usage_error("converge", "%s", err)
		                         : cli_error("converge", "%s", err);
	if (!realpath(o.dir, absdir) || dc_sweep_load_plan(absdir, &pl, err) != DC_OK)
		return cli_error("converge", "cannot read the levels back from %s: %s", o.dir,
		                 errno ? strerror(errno) : err);
	struct cli_sweep_run r = { "converge", "convergence", o.dir, o.jobs, o.retry, o.quiet,
	                           resumed };
	struct dc_sweep_counts c;
	status = cli_sweep_execute(&r, &pl, absdir, &c);
	if (status != CLI_OK && status != CLI_FAIL) {   /* interrupted: no report yet */
		dc_plan_free(&pl);
		return status;
	}
	struct dc_converge_obs *res;
	int nres;
	rc = dc_converge_report(&pl, absdir, &ro, &res, &nres, err);
	dc_plan_free(&pl);
	if (rc != DC_OK)
		return cli_error("converge", "%s", err);
	print_table(res, nres);
	printf("report       %s/converge.csv, converge.json, converge.png\n", o.dir);
	free(res);
	return status;
}
