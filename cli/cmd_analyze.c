/* dcone analyze: recomputes every observable of a run from its snapshots,
 * or of LAMMPS dumps written by another program (the analysis itself:
 * src/run/analyze.c).
 *
 *   dcone analyze DIR [-o OUT]
 *     the parameters from DIR/case.ini (only the analysis' own may be
 *     given again); OUT defaults to DIR/analysis.
 *
 *   dcone analyze --dump FILE_OR_GLOB [--data FILE] [KEY=VALUE ...] -o OUT
 *     the geometry from KEY=VALUE (the parameters of dcone run); the
 *     reference centre is the offset (if given) or the first frame's
 *     centroid. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "io/atomic.h"
#include "io/outdir.h"
#include "run/obs_out.h"
#include "dcone/params.h"
#include "run/analyze.h"

#include "cli_params.h"
#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone analyze DIR [-o OUT] [--force] [cone_touch=VALUE] [cone_angle=ring|sheet]\n"
	"       dcone analyze --dump FILE_OR_GLOB [--data LAMMPS.data] [KEY=VALUE ...] -o OUT\n"
	"                     [--force]\n"
	"\n"
	"Recomputes the observables (n_w, A_w, n_cones, n_narrow, theta_c, the cones,\n"
	"the events, the summary, the profiles and the figures) from the snapshots of\n"
	"the run in DIR, into OUT (default DIR/analysis), or from LAMMPS text dumps of\n"
	"the same kind of sheet written by another program: KEY=VALUE give its\n"
	"parameters as for 'dcone run' (R_p, R_r, R_c, h, q0, ring_lip,\n"
	"contact_radius, offset, ...); atoms are matched to the lattice sites by their\n"
	"reference positions, from the first frame (the flat sheet) or from --data.\n"
	"cone_touch=VALUE [mm] and cone_angle=ring|sheet re-read the cones with another\n"
	"touching threshold or in the flat sheet's angles (docs/parameters.md); the\n"
	"run's other parameters come from DIR/case.ini.\n"
	"Steps are load steps (a dump's TIMESTEP) everywhere: events and the summary's\n"
	"steps are resolved to the snapshot interval only (docs/output.md).\n"
	"\n"
	"  -o, --output OUT      where to write (required with --dump): a new or empty\n"
	"                        directory, or DIR/analysis; never another run's directory\n"
	"      --force           OUT may hold an earlier analysis: the files dcone analyze\n"
	"                        writes are replaced, any others are left alone\n"
	"      --dump PATTERN    LAMMPS text dump(s): a file or a quoted glob; frames in\n"
	"                        timestep order\n"
	"      --data FILE       reference positions from a LAMMPS data file's Atoms\n"
	"  -h, --help            show this help\n"
	"\n"
	"Exit status: 0 done, 1 the analysis failed, 2 a bad command line, parameter or\n"
	"OUT, or DIR is in use by a run.\n";

static void on_kept(void *ctx, const char *path)
{
	fprintf(stderr, "dcone analyze: --force left %s/%s (not written by dcone)\n",
	        (const char *)ctx, path);
}

/* 1 if a and b are the same existing directory. */
static int same_dir(const char *a, const char *b)
{
	struct stat sa, sb;
	return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
	       sa.st_ino == sb.st_ino;
}

/* Where the analysis of dir (NULL: of dumps) may go: a new or empty OUT,
 * dir/analysis, or (force) a directory holding no run, after the files
 * dcone analyze writes are removed from it.  CLI_OK or the exit status. */
static int prepare_out(const char *dir, const char *out, int force)
{
	static const struct dc_out_name steps = { "steps.csv", "", 0 };
	char own[4200], err[DC_ERRLEN];
	const char *what = NULL;
	struct stat sb;

	if (stat(out, &sb) != 0)
		return CLI_OK;   /* absent: created; another error is the writer's to report */
	if (!S_ISDIR(sb.st_mode))
		return cli_usage_error("analyze", "-o %s: it exists and is not a directory", out);
	snprintf(own, sizeof own, "%s/analysis", dir ? dir : "");
	int is_own = dir && same_dir(out, own);
	if (!is_own && dc_out_is_rundir(out, &what))
		return cli_usage_error("analyze", "-o %s holds a dcone run (it has %s): an analysis "
		                       "goes into a new or empty directory, or into the run's own "
		                       "DIR/analysis, never into another run's directory", out,
		                       what);
	int has = dc_io_dir_has_entries(out);
	if (has < 0)
		return cli_error("analyze", "cannot read directory %s: %s", out, strerror(errno));
	if (!has || (is_own && !force))
		return CLI_OK;
	if (!force)
		return cli_usage_error("analyze", "-o %s is not empty: add --force to replace the "
		                       "analysis in it (only the files dcone analyze writes are "
		                       "removed)", out);
	int rc = dc_obs_out_clear(out, NULL, &steps, 1, NULL, on_kept, (void *)out, err);
	if (rc == DC_EINVAL)
		return cli_usage_error("analyze", "%s", err);
	return rc == DC_OK ? CLI_OK : cli_error("analyze", "%s", err);
}

int cmd_analyze(int argc, char **argv)
{
	enum { OPT_DUMP = 256, OPT_DATA, OPT_FORCE };
	static const struct option opts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "dump", required_argument, NULL, OPT_DUMP },
		{ "data", required_argument, NULL, OPT_DATA },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	const char *out = NULL, *pattern = NULL, *data = NULL;
	char err[DC_ERRLEN], outbuf[4200], ini[4200];
	int c, rc, force = 0, lock_fd = -1;

	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:h", opts, NULL)) != -1) {
		switch (c) {
		case 'o': out = optarg; break;
		case OPT_DUMP: pattern = optarg; break;
		case OPT_DATA: data = optarg; break;
		case OPT_FORCE: force = 1; break;
		case 'h': fputs(usage, stdout); return CLI_OK;
		default: return cli_getopt_error("analyze", c, argv, opts);
		}
	}
	struct {
		struct dc_params p;
		struct dc_params_prov *prov;
		const char *dir;
	} A = { 0 };
	A.prov = malloc(sizeof *A.prov);
	if (!A.prov)
		return cli_error("analyze", "out of memory");
	dc_params_defaults(&A.p);
	dc_params_prov_init(A.prov);
	rc = DC_OK;
	if (!pattern) {
		if (data) {
			free(A.prov);
			return cli_usage_error("analyze", "--data goes with --dump");
		}
		if (argc - optind < 1 || strchr(argv[optind], '=')) {
			free(A.prov);
			return cli_usage_error("analyze", "expected one run directory (or --dump). See "
			                       "'dcone analyze -h'.");
		}
		A.dir = argv[optind];
		if (!out) {
			snprintf(outbuf, sizeof outbuf, "%s/analysis", A.dir);
			out = outbuf;
		}
		snprintf(ini, sizeof ini, "%s/case.ini", A.dir);
		rc = dc_params_load_ini(&A.p, A.prov, ini, err);
		/* the analysis' own parameters may change; the run's may not (the
		 * snapshots are of that sheet, ring and load) */
		static const char *const analysis_keys[] = { "cone_touch", "cone_angle" };
		for (int i = optind + 1; rc == DC_OK && i < argc; i++) {
			const char *eq = strchr(argv[i], '=');
			size_t len = eq ? (size_t)(eq - argv[i]) : 0;
			int ok = 0;
			for (size_t k = 0; k < sizeof analysis_keys / sizeof analysis_keys[0]; k++)
				ok |= len == strlen(analysis_keys[k]) &&
				      strncmp(argv[i], analysis_keys[k], len) == 0;
			if (!ok) {
				free(A.prov);
				return cli_usage_error("analyze", "'%s' (from the command line): after a run "
				                       "directory only the analysis parameters (cone_touch, "
				                       "cone_angle) "
				                       "may be given as KEY=VALUE; the run's own come from "
				                       "its case.ini", argv[i]);
			}
			rc = cli_params_assign(&A.p, A.prov, argv[i], err);
			if (rc != DC_OK) {
				free(A.prov);
				return cli_usage_error("analyze", "%s", err);  /* a bad value: the user's */
			}
		}
	} else {
		if (!out) {
			free(A.prov);
			return cli_usage_error("analyze", "--dump needs -o OUT");
		}
		for (int i = optind; rc == DC_OK && i < argc; i++) {
			const char *eq = strchr(argv[i], '=');
			if (!eq || eq == argv[i] || (size_t)(eq - argv[i]) >= CLI_PARAMS_KEY_MAX) {
				free(A.prov);
				return cli_usage_error("analyze", "expected KEY=VALUE, got '%s' (from the "
				                       "command line)", argv[i]);
			}
			rc = cli_params_assign(&A.p, A.prov, argv[i], err);
		}
		if (rc != DC_OK) {
			free(A.prov);
			return cli_usage_error("analyze", "%s", err);
		}
	}
	if (rc == DC_OK && dc_params_resolve(&A.p, A.prov, err) != DC_OK) {
		free(A.prov);
		return cli_usage_error("analyze", "%s", err);   /* a bad value: the user's */
	}
	/* a live run, or another analysis of it, holds DIR's lock */
	if (rc == DC_OK && A.dir) {
		rc = dc_dirlock_take(A.dir, dc_run_lock, DC_LOCK_FAIL, NULL, &lock_fd, err);
		if (rc == DC_EBUSY) {
			free(A.prov);
			return cli_usage_error("analyze", "%s", err);
		}
	}
	if (rc == DC_OK) {
		int st = prepare_out(A.dir, out, force);
		if (st != CLI_OK) {
			if (lock_fd >= 0)
				close(lock_fd);
			free(A.prov);
			return st;
		}
	}
	int nsnap = 0;
	if (rc == DC_OK) {
		const struct dc_analyze_opts ao = {
			.dir = A.dir, .dump = pattern, .data = data,
			.offset_given = A.prov->where[dc_params_index("offset")][0] != '\0',
		};
		rc = dc_analyze(&A.p, &ao, out, &nsnap, err);
	}
	free(A.prov);
	if (lock_fd >= 0)
		close(lock_fd);
	if (rc != DC_OK)
		return cli_error("analyze", "%s", err);
	printf("analysed %d snapshots into %s\n", nsnap, out);
	return CLI_OK;
}
