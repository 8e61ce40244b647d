/* dcone plot: redraws the figures of a run directory (DIR/figures/) from
 * its files: case.ini, steps.csv, cones.csv and snapshots/ (a run's, or an
 * analysis directory written by dcone analyze, whose snapshots are those
 * of the run it analysed: --snapshots). */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "io/dump.h"
#include "io/outdir.h"
#include "plot/plot.h"
#include "dcone/params.h"
#include "setup/setup.h"

#include "cli_util.h"
#include "commands.h"
#include "run/obs_out.h"

static const char usage[] =
	"usage: dcone plot DIR [--run RUNDIR] [--format png|pdf|svg] [--per-panel]\n"
	"\n"
	"Redraws DIR/figures/ (force, energy, top_height, top_S_pp, profiles, sheet3d)\n"
	"from DIR/steps.csv, DIR/cones.csv and the snapshots, each figure as NAME.png\n"
	"(or pdf, svg) with NAME.py beside it: a matplotlib script that redraws it\n"
	"from the same files, to restyle it (docs/output.md, \"Figures\"); the 3-D\n"
	"view sheet3d is a PNG whatever the format (its script: any).  DIR is a run\n"
	"directory, or the output of 'dcone analyze RUNDIR' (then give --run RUNDIR:\n"
	"the parameters and snapshots are the run's).  A figure that cannot be written\n"
	"(a full disk) keeps its old file; the error names it (exit 1).  While a run\n"
	"or an analysis goes on in DIR (its run.lock is held) nothing is drawn (exit 2).\n"
	"\n"
	"      --run RUNDIR     parameters (case.ini) and snapshots from RUNDIR (default DIR)\n"
	"      --format FMT     png (default), pdf or svg\n"
	"      --per-panel      each panel of a top view its own colour range and bar\n"
	"                       (default: one range shared by the panels)\n"
	"  -h, --help           show this help\n";

struct plot_ctx {
	const char *run;
	int n;
	double max_coord;    /* dc_dump_coord_max of the sheet [mm] */
};

static int positions(void *ctx, int step, double *x, char *err)
{
	struct plot_ctx *P = ctx;
	return dc_snapshot_read(P->run, step, P->n, P->max_coord, x, err);
}

int cmd_plot(int argc, char **argv)
{
	enum { OPT_RUN = 256, OPT_FORMAT, OPT_PER_PANEL };
	static const struct option opts[] = {
		{ "run", required_argument, NULL, OPT_RUN },
		{ "format", required_argument, NULL, OPT_FORMAT },
		{ "per-panel", no_argument, NULL, OPT_PER_PANEL },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	const char *run = NULL;
	char err[DC_ERRLEN], ini[4200];
	int c, format = DC_PLOT_PNG, per_panel = 0;

	opterr = 0;
	while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
		switch (c) {
		case OPT_RUN: run = optarg; break;
		case OPT_FORMAT:
			format = dc_plot_format_parse(optarg);
			if (format < 0)
				return cli_usage_error("plot", "--format %s: expected png, pdf or svg",
				                       optarg);
			break;
		case OPT_PER_PANEL: per_panel = 1; break;
		case 'h': fputs(usage, stdout); return CLI_OK;
		default: return cli_getopt_error("plot", c, argv, opts);
		}
	}
	if (argc - optind != 1)
		return cli_usage_error("plot", "expected one directory. See 'dcone plot -h'.");
	const char *dir = argv[optind];
	const char *run_given = run;
	if (!run)
		run = dir;

	/* DIR's figures are a run's files: none is drawn while a run or an
	 * analysis goes on in it (its lock, when DIR is a run directory: one
	 * that has run.lock; an analysis' output has none) */
	int lock_fd = -1;
	snprintf(ini, sizeof ini, "%s/%s", dir, dc_run_lock);
	if (access(ini, F_OK) == 0 &&
	    dc_dirlock_take(dir, dc_run_lock, DC_LOCK_FAIL, NULL, &lock_fd, err) == DC_EBUSY)
		return cli_usage_error("plot", "%s", err);

	struct dc_params p;
	struct dc_setup su = { 0 };
	struct dc_obs_out o;
	struct dc_step *rows = NULL;
	int nrows = 0, ready = 0;
	dc_params_defaults(&p);
	snprintf(ini, sizeof ini, "%s/case.ini", run);
	int rc = dc_params_load_ini(&p, NULL, ini, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(&p, NULL, err);
	if (rc == DC_OK)
		rc = dc_setup_build(&su, &p, err);
	if (rc == DC_OK)
		rc = dc_obs_out_init(&o, &su, 1, err);
	ready = rc == DC_OK;
	if (ready) {
		o.fig_format = (enum dc_plot_format)format;
		o.per_panel = per_panel;
		o.run_dir = run_given;
	}
	if (rc == DC_OK)
		rc = dc_obs_out_load(&o, dir, &rows, &nrows, err);
	if (rc == DC_OK) {
		/* the steps with a snapshot */
		int *avail = malloc((size_t)(nrows > 0 ? nrows : 1) * sizeof *avail), na = 0;
		char path[4200];
		for (int k = 0; avail && k < nrows; k++) {
			/* access, not fopen: opening a FIFO would wait for a writer */
			if (dc_snapshot_path(path, sizeof path, run, rows[k].step, err) == DC_OK &&
			    access(path, F_OK) == 0)
				avail[na++] = rows[k].step;
		}
		const struct dc_sheet *sh = &su.sheet;
		struct plot_ctx P = { run, sh->n, dc_dump_coord_max(sh->p.R_p) };
		rc = avail ? dc_obs_out_write_figures(&o, dir, rows, nrows, avail, na, positions, &P, err)
		           : DC_ENOMEM;
		if (!avail)
			snprintf(err, DC_ERRLEN, "out of memory");
		free(avail);
	}
	free(rows);
	if (ready)
		dc_obs_out_free(&o);
	dc_setup_free(&su);
	if (lock_fd >= 0)
		close(lock_fd);
	if (rc != DC_OK)
		return cli_error("plot", "%s", err);
	printf("figures written to %s/figures (%s, with a script NAME.py each)\n", dir,
	       dc_plot_format_name((enum dc_plot_format)format));
	return CLI_OK;
}
