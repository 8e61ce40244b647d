/* Stopping a long command (dcone run, dcone sweep) with SIGINT, SIGTERM or
 * SIGHUP (the terminal closed; not where nohup ignores it): the first
 * signal asks the job to stop after the step it is in, a second one ends
 * the process at once, as the signal's default action does.
 *
 * Why not a signal handler: METIS, which orders every Hessian CHOLMOD
 * analyses (src/linalg/whole.c, split.c), installs handlers of its own for
 * SIGTERM and SIGABRT while it runs and returns an error when one fires.
 * A SIGTERM that came then was lost (the run went on to its last step and
 * exited 0), and CHOLMOD fell back to another ordering, so the run's
 * numbers changed in their last digits (seen as a sweep point whose parent
 * had been killed, forces 4e-16 apart from the uninterrupted run's).  And a
 * signal taken by an OpenMP thread while METIS's handler is in place jumps
 * to the ordering thread's stack.  So cli_stop_start blocks both signals in
 * the calling thread before the job creates any thread (every thread
 * created afterwards inherits the mask, and no handler ever runs), and one
 * thread of its own takes them with sigwait.
 *
 * The sweep's parent process takes them by polling instead
 * (cli_stop_block, cli_stop_poll) and stays single-threaded: Linux sends a
 * child its parent-death signal (src/sweep/run.c) each time the thread it
 * hangs on exits and it is handed to another, so a dying parent with two
 * threads sent its points SIGTERM twice, and the second stopped a point at
 * once (seen: a point killed while drawing its figures after its last
 * step, then resumed past its on_fail = stop by the next sweep). */
#ifndef DCONE_CLI_STOP_H
#define DCONE_CLI_STOP_H

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>

struct cli_stop {
	atomic_int sig;     /* the signal that asked to stop (SIGINT, SIGTERM, SIGHUP),
	                       0: none; what the library's opts.stop points to */
	sigset_t set;       /* the signals taken (cli_stop.c: SIGHUP only where it
	                       is not ignored) */
	const char *msg;    /* written to stderr on the first signal (NULL: nothing) */
	sigset_t old;       /* the calling thread's mask before cli_stop_start */
	pthread_t waiter;
	int started;
};

/* Blocks SIGINT, SIGTERM and SIGHUP in the calling thread and starts the thread
 * that waits for them.  Call it before anything that may start a thread
 * (an OpenMP region, CHOLMOD, PLplot).  Returns CLI_OK, or says why not
 * ("dcone CMD: ...", cli_util.h) and returns CLI_FAIL with the mask as it
 * was. */
int cli_stop_start(struct cli_stop *s, const char *cmd, const char *msg);

/* The signals blocked in the calling thread as cli_stop_start does, but no
 * thread started: cli_stop_poll takes them.  Returns as cli_stop_start. */
int cli_stop_block(struct cli_stop *s, const char *cmd, const char *msg);

/* Takes the signals that came since the last call (after cli_stop_block):
 * the first sets s->sig, a second ends the process. */
void cli_stop_poll(struct cli_stop *s);

/* In a child forked after cli_stop_block (the sweep's points): the child
 * has the mask; starts the waiting thread for it, with s->sig cleared and
 * no message.  Returns as cli_stop_start. */
int cli_stop_start_in_child(struct cli_stop *s, const char *cmd);

/* Stops the waiting thread and restores the mask: a signal that comes
 * afterwards has its default action again. */
void cli_stop_end(struct cli_stop *s);

/* 128 + the signal (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP): the
 * exit status of an interrupted job. */
int cli_stop_status(const struct cli_stop *s);

/* "SIGINT", "SIGTERM" or "SIGHUP": the signal that stopped the job. */
const char *cli_stop_name(const struct cli_stop *s);

#endif /* DCONE_CLI_STOP_H */
