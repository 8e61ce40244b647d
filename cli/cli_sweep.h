/* Running a prepared sweep directory from a command (dcone sweep, dcone
 * converge): the signals (cli_stop.h), the progress line, one line per
 * point that ends badly, and the counts on stdout. */
#ifndef DCONE_CLI_SWEEP_H
#define DCONE_CLI_SWEEP_H

#include "dcone/sweep.h"

struct cli_sweep_run {
	const char *cmd;         /* "sweep": the messages' "dcone sweep: " */
	const char *what;        /* "sweep": "resuming the sweep in DIR" */
	const char *shown_dir;   /* DIR as given, for the messages */
	int jobs, retry_failed, quiet, resumed;
};

/* Runs the points of the sweep prepared in absdir (its plan pl read back
 * from absdir) as dcone sweep does: points at once, SIGINT/SIGTERM/SIGHUP
 * stop them after their step, the counts printed at the end.  *c gets the
 * counts.  Returns CLI_OK (every point done), CLI_FAIL (a point failed or
 * did not converge, or the sweep itself failed), or 128 + the signal. */
int cli_sweep_execute(const struct cli_sweep_run *r, const struct dc_plan *pl,
                      const char *absdir, struct dc_sweep_counts *c);

/* "points       N: ... pending" and "table        DIR/sweep.csv". */
void cli_sweep_print_counts(const char *dir, const struct dc_sweep_counts *c);

#endif /* DCONE_CLI_SWEEP_H */
