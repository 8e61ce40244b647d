/* The dcone program's subcommands (git's builtin table).  Each command lives
 * in its own cli/cmd_<name>.c, parses its own options (getopt_long), prints
 * its own usage for -h, and returns the process exit status: 0 success,
 * 1 failure, 2 usage error (see cli_util.h).  argv[0] is the command name. */
#ifndef DCONE_CLI_COMMANDS_H
#define DCONE_CLI_COMMANDS_H

#include <stdio.h>

struct dc_command {
	const char *name;               /* as typed: "run" */
	int (*fn)(int argc, char **argv);
	const char *summary;            /* one line for 'dcone help' */
};

/* The table, in main.c; it ends with a row of NULLs. */
extern const struct dc_command dc_commands[];

/* The row named name, or NULL. */
const struct dc_command *dc_command_find(const char *name);

/* cmd_help.c: the overview (usage line and the command list) that
 * 'dcone help' prints to stdout and a bare 'dcone' to stderr. */
void cmd_help_overview(FILE *out);

int cmd_help(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_converge(int argc, char **argv);
int cmd_fit(int argc, char **argv);
int cmd_export_lammps(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_movie(int argc, char **argv);
int cmd_version(int argc, char **argv);

#endif /* DCONE_CLI_COMMANDS_H */
