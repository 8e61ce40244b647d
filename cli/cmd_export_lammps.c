/* dcone export-lammps: writes the experiment as a LAMMPS data file and input
 * deck (src/lammps/lammps_export.c), from the same resolved parameters as
 * `dcone run` (defaults, then -c CASE.ini, then KEY=VALUE). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "io/atomic.h"
#include "lammps/lammps.h"
#include "dcone/params.h"
#include "setup/setup.h"

#include "cli_params.h"
#include "cli_util.h"
#include "commands.h"

static const char cmd[] = "export-lammps";

static const char usage[] =
	"usage: dcone export-lammps [-c CASE.ini] [KEY=VALUE ...] -o DIR\n"
	"                           [--protocol damped|fire] [--pull-speed V]\n"
	"                           [--damping-time T] [--density RHO] [--dt DT] [--force]\n"
	"\n"
	"Writes the experiment as LAMMPS input: DIR/data.dcone (the flat sheet at the\n"
	"offset from the ring axis: atoms 1..n in dcone's particle order, type 1 free\n"
	"and 2 held by the support, a bond for every dcone bond and an angle for every\n"
	"collinear triplet), DIR/in.dcone (the deck) and DIR/case.ini (the parameters).\n"
	"Parameters are resolved exactly as by 'dcone run': the defaults, then those of\n"
	"CASE.ini, then KEY=VALUE.  Run the deck in DIR:\n"
	"\n"
	"  cd DIR && lmp -in in.dcone [-var protocol fire] [-var NAME VALUE ...]\n"
	"  cd DIR && mpirun -np 2 lmp -in in.dcone\n"
	"\n"
	"Protocols (the deck has both; --protocol sets its default):\n"
	"  damped  damped dynamics: fix nve and fix viscous on the free atoms, the clamp\n"
	"          moved up at the pull speed (fix move); writes damped.txt, damped.dump\n"
	"  fire    quasi-static: per load step the clamp is raised by d_max/steps\n"
	"          (displace_atoms) and min_style fire relaxes the sheet to ftol\n"
	"          (largest force on an atom) within fire_max_iter iterations; writes\n"
	"          fire.txt, snapshots/step_NNNNNN.dump\n"
	"Model: bond_style harmonic K = (sqrt 3/4) E h, angle_style cosine\n"
	"K = E h^3/(8 sqrt 3) (times stretch_factor, bend_factor), no pair style; the\n"
	"ring is dcone's torus and contact law, applied by fix addforce (docs/lammps.md).\n"
	"\n"
	"  -c, --case CASE.ini     read parameters from an INI file\n"
	"  -o, --output DIR        the directory to write (created if missing; its\n"
	"                          parent must exist)\n"
	"      --protocol NAME     the deck's default protocol: damped or fire\n"
	"                          (default damped); it sets the parameter protocol\n"
	"                          (damped or quasistatic), so that the auto values\n"
	"                          below and contact_ramp are those 'dcone run' uses\n"
	"      --pull-speed V      damped: clamp speed [mm/ms = m/s] (default: the\n"
	"                          parameter pull_speed)\n"
	"      --damping-time T    damped: velocity relaxation time m/gamma of fix\n"
	"                          viscous [ms] (default: 1/md_damping)\n"
	"      --density RHO       the sheet's density [g/mm^3]: mass per atom =\n"
	"                          RHO h (sqrt 3/2) q0^2 (default: the parameter md_mass)\n"
	"      --dt DT             time step [ms] (default: md_dt); lowered so that a\n"
	"                          whole number of MD steps spans one load step\n"
	"      --force             overwrite data.dcone, in.dcone and case.ini in DIR\n"
	"  -h, --help              show this help\n"
	"\n"
	"Units: LAMMPS 'lj' units read as mm, g, ms and mJ, so forces are in N.\n"
	"Exit status: 0 written, 1 the files could not be written, 2 a bad command\n"
	"line or parameter.\n"
	"\n"
	"Parameters (docs/parameters.md explains them):\n";

struct export_opts {
	const char *case_path;
	const char *dir;
	int force;
	char **assign;
	int nassign;
	struct dc_lammps_opts lo;
};

/* A positive finite number from option opt, or a usage error. */
static int parse_positive(const char *opt, const char *text, double *v)
{
	char *end;
	errno = 0;
	double x = strtod(text, &end);
	if (end == text || *end != '\0' || errno == ERANGE || !isfinite(x))
		return cli_usage_error(cmd, "%s = '%s' is not a number", opt, text);
	if (!(x > 0))
		return cli_usage_error(cmd, "%s = %s must be > 0", opt, text);
	*v = x;
	return CLI_OK;
}

static int parse_options(int argc, char **argv, struct export_opts *o, int *done)
{
	enum { OPT_PROTOCOL = 256, OPT_PULL, OPT_DAMP, OPT_DENSITY, OPT_DT, OPT_FORCE };
	static const struct option opts[] = {
		{ "case", required_argument, NULL, 'c' },
		{ "output", required_argument, NULL, 'o' },
		{ "protocol", required_argument, NULL, OPT_PROTOCOL },
		{ "pull-speed", required_argument, NULL, OPT_PULL },
		{ "damping-time", required_argument, NULL, OPT_DAMP },
		{ "density", required_argument, NULL, OPT_DENSITY },
		{ "dt", required_argument, NULL, OPT_DT },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int c, st;

	*done = 0;
	dc_lammps_opts_defaults(&o->lo);
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:o:h", opts, NULL)) != -1) {
		st = CLI_OK;
		switch (c) {
		case 'c': o->case_path = optarg; break;
		case 'o': o->dir = optarg; break;
		case OPT_PROTOCOL: {
			int k = -1;
			for (int i = 0; dc_lammps_protocol_names[i]; i++)
				if (strcmp(optarg, dc_lammps_protocol_names[i]) == 0)
					k = i;
			if (k < 0)
				return cli_usage_error(cmd, "--protocol = '%s' must be damped or fire",
				                       optarg);
			o->lo.protocol = k;
			break;
		}
		case OPT_PULL: st = parse_positive("--pull-speed", optarg, &o->lo.pull_speed); break;
		case OPT_DAMP: st = parse_positive("--damping-time", optarg, &o->lo.damping_time); break;
		case OPT_DENSITY: st = parse_positive("--density", optarg, &o->lo.density); break;
		case OPT_DT: st = parse_positive("--dt", optarg, &o->lo.dt); break;
		case OPT_FORCE: o->force = 1; break;
		case 'h':
			fputs(usage, stdout);
			dc_params_print_help(stdout);
			*done = 1;
			return CLI_OK;
		default:
			return cli_getopt_error(cmd, c, argv, opts);
		}
		if (st != CLI_OK)
			return st;
	}
	o->assign = argv + optind;
	o->nassign = argc - optind;
	if (cli_params_check_assign(cmd, o->assign, o->nassign) != CLI_OK)
		return CLI_USAGE;
	if (!o->dir)
		return cli_usage_error(cmd, "-o DIR is required. See 'dcone export-lammps -h'.");
	if (o->dir[0] == '\0')
		return cli_usage_error(cmd, "-o needs a directory name, got ''");
	return CLI_OK;
}

static int resolve_params(const struct export_opts *o, struct dc_params *p,
                          struct dc_params_prov *prov, char *err)
{
	dc_params_defaults(p);
	dc_params_prov_init(prov);
	int rc = cli_params_apply(p, prov, o->case_path, o->assign, o->nassign, err);
	if (rc != DC_OK)
		return rc;
	/* the deck's protocol is the run's: its auto values (md_*, pull_speed,
	 * contact_ramp) are those of 'dcone run' with the same protocol, and
	 * case.ini runs the same experiment in dcone */
	const int want = o->lo.protocol == DC_LAMMPS_DAMPED ? DC_PROTOCOL_DAMPED
	                                                   : DC_PROTOCOL_QUASISTATIC;
	const int ip = dc_params_index("protocol");
	if (prov->where[ip][0] != '\0' && p->protocol != want) {
		snprintf(err, DC_ERRLEN, "protocol = %s (from %s) contradicts the deck's protocol "
		         "%s (--protocol): quasistatic goes with fire, damped with damped",
		         p->protocol == DC_PROTOCOL_DAMPED ? "damped" : "quasistatic",
		         prov->where[ip], dc_lammps_protocol_names[o->lo.protocol]);
		return DC_EINVAL;
	}
	if (prov->where[ip][0] == '\0')
		snprintf(prov->where[ip], DC_WHERE_LEN, "option --protocol");
	p->protocol = want;
	rc = dc_params_resolve(p, prov, err);
	/* the deck holds both protocols (-var protocol): the damped one's
	 * values also for a fire deck */
	return rc == DC_OK ? dc_params_resolve_damped(p, prov, err) : rc;
}

/* DIR exists (or is created) and holds none of our files unless --force. */
static int prepare_dir(const struct export_opts *o, char *err)
{
	static const char *const ours[] = { dc_lammps_data_file, dc_lammps_deck_file,
	                                     "case.ini" };
	struct stat sb;
	char path[4200];

	if (stat(o->dir, &sb) != 0) {
		if (errno != ENOENT)
			return dc_io_errno(err, "cannot stat", o->dir);
		return dc_io_mkdir(o->dir, err);
	}
	if (!S_ISDIR(sb.st_mode)) {
		snprintf(err, DC_ERRLEN, "cannot write into %.300s: it exists and is not a "
		         "directory", o->dir);
		return DC_EEXIST;
	}
	for (size_t i = 0; !o->force && i < sizeof ours / sizeof ours[0]; i++) {
		snprintf(path, sizeof path, "%s/%s", o->dir, ours[i]);
		if (stat(path, &sb) == 0) {
			snprintf(err, DC_ERRLEN, "%.300s exists: add --force to overwrite it", path);
			return DC_EEXIST;
		}
	}
	return DC_OK;
}

int cmd_export_lammps(int argc, char **argv)
{
	struct export_opts o = { 0 };
	struct dc_params p;
	struct dc_params_prov *prov;
	struct dc_setup su = { 0 };
	struct dc_lammps_derived dv;
	char err[DC_ERRLEN], path[4200];
	int done, status, rc;

	status = parse_options(argc, argv, &o, &done);
	if (status != CLI_OK || done)
		return status;
	prov = malloc(sizeof *prov);
	if (!prov)
		return cli_error(cmd, "out of memory");
	rc = resolve_params(&o, &p, prov, err);
	if (rc != DC_OK) {
		free(prov);
		return rc == DC_EINVAL ? cli_usage_error(cmd, "%s", err) : cli_error(cmd, "%s", err);
	}
	rc = dc_setup_build(&su, &p, err);
	if (rc != DC_OK) {
		free(prov);
		return rc == DC_EINVAL ? cli_usage_error(cmd, "%s", err) : cli_error(cmd, "%s", err);
	}
	/* the options' own checks, before anything is written */
	rc = dc_lammps_derive(&p, &su.sheet, &su.ring, &o.lo, &dv,
	                      err);
	if (rc != DC_OK) {
		status = cli_usage_error(cmd, "%s", err);
		goto out;
	}
	rc = prepare_dir(&o, err);
	if (rc == DC_OK)
		rc = dc_lammps_export(o.dir, &su, &o.lo, err);
	snprintf(path, sizeof path, "%s/case.ini", o.dir);
	if (rc == DC_OK)
		rc = dc_params_write_ini(path, &p, prov, err);
	if (rc != DC_OK) {
		status = rc == DC_EEXIST ? cli_usage_error(cmd, "%s", err) : cli_error(cmd, "%s", err);
		goto out;
	}
	const struct dc_sheet *s = &su.sheet;
	printf("wrote %s/{%s,%s,case.ini}: %d atoms, %d bonds, %d angles, %d %s\n", o.dir,
	       dc_lammps_data_file, dc_lammps_deck_file, s->n, s->bonds.n, s->trip.n,
	       su.support.n_fixed, su.support.ops->held);
	printf("damped: dt %.6g ms, %ld MD steps (%ld per load step) at %g mm/ms to d = %g mm\n",
	       dv.dt, dv.md_steps, dv.md_per_step, dv.pull_speed, dv.d_max);
	printf("run:    cd %s && lmp -in %s [-var protocol damped|fire]\n", o.dir,
	       dc_lammps_deck_file);
	status = CLI_OK;
out:
	dc_setup_free(&su);
	free(prov);
	return status;
}
