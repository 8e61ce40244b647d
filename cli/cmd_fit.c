/* dcone fit: log-log fits with confidence intervals of the relations of
 * the paper (or of any columns) over a sweep's sweep.csv; the fits are the
 * library's (dcone/sweep.h, dcone/fit.h), this file parses and prints. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/fit.h"
#include "dcone/sweep.h"

#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone fit DIR [--relation NAME ...] [--x EXPR --y EXPR [--name NAME]\n"
	"                 [--expect SLOPE] [--per-point] [--linear]] [--conf C] [--no-figures]\n"
	"       dcone fit --list\n"
	"\n"
	"Fits y = C x^b by least squares on ln y against ln x over the rows of\n"
	"DIR/sweep.csv whose status is done, with the confidence interval of b from\n"
	"Student's t, for the paper's relations (--list shows them) or for x and y of\n"
	"your own: expressions of sweep.csv's columns (+ - * / ^, parentheses, sqrt,\n"
	"ln, log10, exp, abs, and the constants nu = 1/3, theta_dcone = 1.21).  A\n"
	"per-point relation (thetac_eps, or --per-point) is fitted once for every done\n"
	"point, over the rows of its steps.csv: an observable against the load within\n"
	"each run.  Writes DIR/fits.json, DIR/fits/NAME.png and beside it NAME.py, a\n"
	"matplotlib script that redraws it from fits.json (docs/output.md).\n"
	"Without --relation and --x/--y, every built-in relation is tried; one the\n"
	"table cannot support is skipped with the reason.  --linear (and the relation\n"
	"thetac_h0) fits the straight line y = a + b x instead, reporting a, the\n"
	"extrapolation to x = 0, with its interval.\n"
	"\n"
	"      --relation NAME   fit this built-in relation (repeatable)\n"
	"      --x EXPR          x of a relation of your own (with --y)\n"
	"      --y EXPR          its y\n"
	"      --name NAME       its name (default: custom)\n"
	"      --expect SLOPE    the slope it should have (for the figure and fits.json)\n"
	"      --per-point       fit it per point, to the columns of each point's steps.csv\n"
	"      --linear          fit it as the straight line y = a + b x (x, y any finite\n"
	"                        values): a is its value at x = 0, with its interval\n"
	"      --conf C          confidence level, in (0, 1) (default 0.95)\n"
	"      --no-figures      write fits.json only\n"
	"      --list            list the built-in relations\n"
	"  -h, --help            show this help\n";

static int list_relations(void)
{
	int n;
	const struct dc_relation *r = dc_relations(&n);
	for (int k = 0; k < n; k++) {
		printf("%-12s y = %s\n%-12s x = %s\n", r[k].name, r[k].y, "", r[k].x);
		if (r[k].per_point)
			printf("%-12s per point, over the rows of its steps.csv\n", "");
		if (r[k].linear)
			printf("%-12s the straight line y = a + b x: a is the extrapolation to x = 0\n", "");
		if (isfinite(r[k].expected))
			printf("%-12s expected slope %g", "", r[k].expected);
		else
			printf("%-12s no expected slope", "");
		printf("%s%s\n%-12s %s\n", r[k].held[0] ? "; holds fixed: " : "", r[k].held, "",
		       r[k].doc);
	}
	return CLI_OK;
}

static int parse_double(const char *s, double *v)
{
	char *end;
	*v = strtod(s, &end);
	return end != s && *end == '\0' && isfinite(*v);
}

int cmd_fit(int argc, char **argv)
{
	enum { OPT_REL = 256, OPT_X, OPT_Y, OPT_NAME, OPT_EXPECT, OPT_PER, OPT_LINEAR, OPT_CONF,
	       OPT_NOFIG, OPT_LIST };
	static const struct option opts[] = {
		{ "relation", required_argument, NULL, OPT_REL },
		{ "x", required_argument, NULL, OPT_X },
		{ "y", required_argument, NULL, OPT_Y },
		{ "name", required_argument, NULL, OPT_NAME },
		{ "expect", required_argument, NULL, OPT_EXPECT },
		{ "per-point", no_argument, NULL, OPT_PER },
		{ "linear", no_argument, NULL, OPT_LINEAR },
		{ "conf", required_argument, NULL, OPT_CONF },
		{ "no-figures", no_argument, NULL, OPT_NOFIG },
		{ "list", no_argument, NULL, OPT_LIST },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int nbuiltin;
	const struct dc_relation *builtin = dc_relations(&nbuiltin);
	struct dc_relation *rel = calloc((size_t)(argc + nbuiltin + 1), sizeof *rel);
	struct dc_relation custom = { "custom", NULL, NULL, NAN, "", "your own relation", 0, NULL, NULL, 0 };
	double conf = 0.95;
	int nrel = 0, figures = 1, c, status = CLI_OK;

	if (!rel)
		return cli_error("fit", "out of memory");
	opterr = 0;
	while (status == CLI_OK && (c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
		switch (c) {
		case OPT_REL: {
			int found = -1;
			for (int k = 0; k < nbuiltin; k++)
				if (strcmp(builtin[k].name, optarg) == 0)
					found = k;
			if (found < 0)
				status = cli_usage_error("fit", "no relation '%s'. See 'dcone fit --list'.",
				                         optarg);
			else
				rel[nrel++] = builtin[found];
			break;
		}
		case OPT_X: custom.x = optarg; break;
		case OPT_Y: custom.y = optarg; break;
		case OPT_NAME: custom.name = optarg; break;
		case OPT_EXPECT:
			if (!parse_double(optarg, &custom.expected))
				status = cli_usage_error("fit", "--expect needs a number, got '%s'", optarg);
			break;
		case OPT_CONF:
			if (!parse_double(optarg, &conf) || !(conf > 0 && conf < 1))
				status = cli_usage_error("fit", "--conf needs a number in (0, 1), got '%s'",
				                         optarg);
			break;
		case OPT_PER: custom.per_point = 1; break;
		case OPT_LINEAR: custom.linear = 1; break;
		case OPT_NOFIG: figures = 0; break;
		case OPT_LIST:
			free(rel);
			return list_relations();
		case 'h':
			fputs(usage, stdout);
			free(rel);
			return CLI_OK;
		default:
			status = cli_getopt_error("fit", c, argv, opts);
		}
	}
	if (status == CLI_OK && argc - optind != 1)
		status = cli_usage_error("fit", "expected one sweep directory. See 'dcone fit -h'.");
	if (status == CLI_OK && (!custom.x) != (!custom.y))
		status = cli_usage_error("fit", "--x and --y go together");
	if (status == CLI_OK && custom.linear && !custom.x)
		status = cli_usage_error("fit", "--linear needs --x and --y (the built-in "
		                         "relations say themselves whether they are straight lines)");
	if (status == CLI_OK && custom.per_point && !custom.x)
		status = cli_usage_error("fit", "--per-point needs --x and --y (the built-in "
		                         "relations say themselves whether they are per point)");
	if (status == CLI_OK && custom.name[strspn(custom.name, "abcdefghijklmnopqrstuvwxyz"
	                                           "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")] != '\0')
		status = cli_usage_error("fit", "--name '%s': letters, digits, '_' and '-' only",
		                         custom.name);
	if (status != CLI_OK) {
		free(rel);
		return status;
	}
	if (custom.x)
		rel[nrel++] = custom;
	if (nrel == 0)
		for (int k = 0; k < nbuiltin; k++)
			rel[nrel++] = builtin[k];

	struct dc_fit_result *res;
	char err[DC_ERRLEN];
	const char *dir = argv[optind];
	char table[4200];
	snprintf(table, sizeof table, "%s/sweep.csv", dir);
	if (access(table, R_OK) != 0) {
		free(rel);
		return cli_usage_error("fit", "cannot read %s: %s (is %s a sweep directory? "
		                       "'dcone sweep --collect %s' builds the table)", table,
		                       strerror(errno), dir, dir);
	}
	int nres = 0;
	int rc = dc_sweep_fit(dir, rel, nrel, conf, figures, &res, &nres, err);
	free(rel);
	if (rc != DC_OK)
		return rc == DC_EINVAL ? cli_usage_error("fit", "%s", err) : cli_error("fit", "%s", err);
	for (int k = 0; k < nres; k++) {
		const struct dc_fit_result *r = &res[k];
		if (!r->ok) {
			printf("%-12s skipped: %s\n", r->name, r->why);
			continue;
		}
		printf("%-12s slope %.4g, %.0f %% CI [%.4g, %.4g], n = %d", r->name, r->fit.slope,
		       100 * conf, r->fit.slope_lo, r->fit.slope_hi, r->n);
		if (r->fit.linear)
			printf(", at x = 0: %.4g, %.0f %% CI [%.4g, %.4g]", r->fit.intercept, 100 * conf,
			       r->fit.intercept_lo, r->fit.intercept_hi);
		if (isfinite(r->rel.expected))
			printf(", expected %g (%s)", r->rel.expected,
			       r->rel.expected >= r->fit.slope_lo && r->rel.expected <= r->fit.slope_hi
			               ? "inside" : "outside");
		printf("\n");
	}
	int nfig = 0;
	for (int k = 0; k < nres; k++)
		nfig += res[k].figure[0] != '\0';
	printf("wrote %s/fits.json%s\n", dir, nfig ? " and the figures in fits/" : "");
	dc_fit_results_free(res, nres);
	return CLI_OK;
}
