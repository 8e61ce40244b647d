/* dcone: the command-line program, a client of libdcone.  Dispatch only:
 * every command lives in its own cli/cmd_<name>.c. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli_quiet.h"
#include "cli_util.h"
#include "commands.h"

/* One row per command, in the order 'dcone help' lists them.  Each command
 * adds its own row (and its declaration in commands.h) when it lands. */
const struct dc_command dc_commands[] = {
	{ "help", cmd_help, "Show the commands, or the options of one" },
	{ "run", cmd_run, "Run the experiment: pull the sheet through the ring" },
	{ "sweep", cmd_sweep, "Run a plan of many runs: in parallel, resumable, or as a SLURM job array" },
	{ "converge", cmd_converge, "Run a case at a sequence of lattice spacings and extrapolate to q0 -> 0" },
	{ "fit", cmd_fit, "Fit power laws with confidence intervals to a sweep's table" },
	{ "export-lammps", cmd_export_lammps, "Write the experiment as a LAMMPS data file and input deck" },
	{ "analyze", cmd_analyze, "Recompute the observables of a run or of LAMMPS dumps" },
	{ "plot", cmd_plot, "Redraw the figures of a run directory" },
	{ "movie", cmd_movie, "Make an MP4 of a run's pull from its snapshots" },
	{ "version", cmd_version, "Print dcone's version" },
	{ NULL, NULL, NULL }
};

const struct dc_command *dc_command_find(const char *name)
{
	for (const struct dc_command *c = dc_commands; c->name; c++)
		if (strcmp(c->name, name) == 0)
			return c;
	return NULL;
}

int main(int argc, char **argv)
{
	const char *name;
	const struct dc_command *cmd;
	int status;

	/* A file that reaches the size limit (ulimit -f) must fail like a full
	 * disk, with the file named and no NAME.tmp left, not kill the process
	 * with SIGXFSZ: ignored, the write fails with EFBIG, which every writer
	 * reports ("cannot write FILE: File too large").  Forked sweep points
	 * inherit this. */
	if (signal(SIGXFSZ, SIG_IGN) == SIG_ERR) {
		fprintf(stderr, "dcone: cannot ignore SIGXFSZ: %s\n", strerror(errno));
		return CLI_FAIL;
	}
	cli_quiet_figures();
	if (argc < 2) {
		cmd_help_overview(stderr);
		return CLI_USAGE;
	}
	name = argv[1];
	if (strcmp(name, "--version") == 0)
		name = "version";
	else if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0)
		name = "help";
	else if (name[0] == '-')
		return cli_unknown_option(NULL, name);

	cmd = dc_command_find(name);
	if (!cmd)
		return cli_usage_error(NULL, "'%s' is not a dcone command. See 'dcone help'.",
		                       name);
	argv[1] = (char *)cmd->name;  /* argv[0] of the command is its name */
	status = cmd->fn(argc - 1, argv + 1);

	/* A full disk or a closed pipe must not pass for success. */
	if (fflush(stdout) != 0 || ferror(stdout)) {
		fprintf(stderr, "dcone %s: cannot write to standard output: %s\n",
		        cmd->name, strerror(errno));
		return status != CLI_OK ? status : CLI_FAIL;
	}
	return status;
}
