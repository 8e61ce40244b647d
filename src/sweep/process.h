/* The sweep's child processes (process.c): the one place in the library
 * that forks, waits for, signals and ends processes.
 *
 *	pid_t pid;
 *	dc_proc_start(&pid, point_main, &point, ORPHAN, err);   in a child of its own
 *	...
 *	dc_proc_reap(pids, n, &i, &end, err);     has one of them ended? how?
 *	dc_proc_stop(pid); dc_proc_wait(pid);     ask one to stop, wait for it
 *
 * Only the children started here are waited for (never waitpid(-1)), so a
 * host program's own children keep their exit statuses. */
#ifndef DCONE_SWEEP_PROCESS_H
#define DCONE_SWEEP_PROCESS_H

#include <sys/types.h>

/* How a child ended. */
struct dc_proc_end {
	int status;   /* its exit status, -1 if a signal killed it */
	int signal;   /* the signal that killed it, 0 if it exited */
};

/* Runs fn(ctx) in a forked child; *pid gets the child's pid.  In the
 * child: a process group of its own (a Ctrl-C at the terminal reaches the
 * parent alone, which passes it on once); SIGTERM when the parent dies
 * (Linux), and exit status orphan at once if it has died already; the exit
 * status is fn's return value, after stdout and stderr are flushed, with
 * _exit (the parent's atexit handlers and stdio buffers are the parent's).
 * stdout and stderr are flushed before the fork, so nothing the parent has
 * buffered is written twice.  DC_EIO if the fork fails (err says why). */
int dc_proc_start(pid_t *pid, int (*fn)(void *ctx), void *ctx, int orphan, char *err);

/* Of the children pid[0 .. n-1] (a pid <= 0 is skipped), one that has
 * ended, without waiting: *which gets its index (its pid is reaped) and *e
 * how it ended; *which = -1 if none has ended yet.  DC_EIO if one cannot
 * be waited for (err says why). */
int dc_proc_reap(const pid_t *pid, int n, int *which, struct dc_proc_end *e, char *err);

/* Asks child pid to stop (SIGTERM); dc_proc_stopped says whether e is the
 * end that asks for. */
void dc_proc_stop(pid_t pid);
int dc_proc_stopped(const struct dc_proc_end *e);

/* Waits until child pid has ended (its status is dropped). */
void dc_proc_wait(pid_t pid);

#endif
