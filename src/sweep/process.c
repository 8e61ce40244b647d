/* Child processes: fork, the child's set-up and _exit, waiting, SIGTERM
 * (sweep/process.h). */
#include "sweep/process.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include "dcone/dcone.h"

static _Noreturn void child(int (*fn)(void *ctx), void *ctx, int orphan, pid_t parent)
{
	setpgid(0, 0);
#ifdef __linux__
	/* if the parent dies, the child is sent SIGTERM */
	prctl(PR_SET_PDEATHSIG, SIGTERM);
	if (getppid() != parent)
		_exit(orphan);
#else
	(void)parent;
	(void)orphan;
#endif
	int status = fn(ctx);
	fflush(stdout);
	fflush(stderr);
	_exit(status);
}

int dc_proc_start(pid_t *pid, int (*fn)(void *ctx), void *ctx, int orphan, char *err)
{
	const pid_t parent = getpid();
	fflush(stdout);
	fflush(stderr);
	*pid = fork();
	if (*pid < 0) {
		snprintf(err, DC_ERRLEN, "%s", strerror(errno));
		return DC_EIO;
	}
	if (*pid == 0)
		child(fn, ctx, orphan, parent);
	return DC_OK;
}

int dc_proc_reap(const pid_t *pid, int n, int *which, struct dc_proc_end *e, char *err)
{
	*which = -1;
	for (int i = 0; i < n; i++) {
		if (pid[i] <= 0)
			continue;
		int wstatus;
		pid_t r = waitpid(pid[i], &wstatus, WNOHANG);
		if (r == 0 || (r < 0 && errno == EINTR))
			continue;
		if (r < 0) {
			snprintf(err, DC_ERRLEN, "%s", strerror(errno));
			return DC_EIO;
		}
		*which = i;
		e->status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
		e->signal = WIFSIGNALED(wstatus) ? WTERMSIG(wstatus) : 0;
		return DC_OK;
	}
	return DC_OK;
}

void dc_proc_stop(pid_t pid)
{
	kill(pid, SIGTERM);
}

int dc_proc_stopped(const struct dc_proc_end *e)
{
	return e->signal == SIGTERM;
}

void dc_proc_wait(pid_t pid)
{
	while (waitpid(pid, NULL, 0) < 0 && errno == EINTR)
		;
}
