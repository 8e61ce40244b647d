/* Helpers every dcone command shares, so that all of them word their
 * errors the same way:
 *   dcone run: unknown option '--foo'. See 'dcone run -h'.
 *   dcone run: R_c = 16 must be smaller than R_r = 15 (from case.ini line 4)
 * Each prints one line to stderr and returns the exit status to use.
 * cmd NULL means the program itself ("dcone: ..."). */
#ifndef DCONE_CLI_UTIL_H
#define DCONE_CLI_UTIL_H

#include <stddef.h>

struct option;

/* Exit statuses of the program and of every command. */
enum cli_status {
	CLI_OK = 0,
	CLI_FAIL = 1,    /* the job failed (bad input file, no convergence, I/O) */
	CLI_USAGE = 2    /* the command line was wrong */
};

/* "dcone CMD: <msg>", returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* "dcone CMD: <msg>", returns CLI_FAIL: for errors of the job itself, e.g.
 * the message a library call filled in. */
int cli_error(const char *cmd, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* "dcone CMD: unknown option 'OPT'. See 'dcone CMD -h'.", returns
 * CLI_USAGE.  A value attached with '=' is left out of the message. */
int cli_unknown_option(const char *cmd, const char *opt);

/* For the '?' and ':' cases of a getopt_long loop: words the error getopt
 * found (unknown or ambiguous option, missing value, value given to a flag)
 * the same way for every command and returns CLI_USAGE.  longopts is the
 * table given to getopt_long (NULL if none).  For it to tell a missing value
 * from an unknown option, set opterr = 0 and start the optstring with ':'
 * (or "+:" to stop at the first operand):
 *
 *	opterr = 0;
 *	while ((c = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1) {
 *		switch (c) {
 *		case 'h': ...
 *		default: return cli_getopt_error("run", c, argv, opts);
 *		}
 *	}
 */
int cli_getopt_error(const char *cmd, int c, char **argv,
                     const struct option *longopts);


/* s seconds as "mm:ss", or "h:mm:ss" from an hour on. */
void cli_fmt_clock(double s, char *buf, size_t len);

#endif /* DCONE_CLI_UTIL_H */
