/* SIGINT, SIGTERM and SIGHUP taken by a thread of their own (cli_stop.h). */
#include "cli_stop.h"

#include <string.h>
#include <unistd.h>

#include "cli_util.h"

/* The signals taken: SIGINT, SIGTERM, and SIGHUP unless it is ignored
 * (nohup): a blocked signal is kept pending even where its action is to
 * ignore it, so sigwait would take the hangup that nohup asked to ignore. */
static void stop_signals(sigset_t *set)
{
	struct sigaction hup;
	sigemptyset(set);
	sigaddset(set, SIGINT);
	sigaddset(set, SIGTERM);
	if (sigaction(SIGHUP, NULL, &hup) != 0 || hup.sa_handler != SIG_IGN)
		sigaddset(set, SIGHUP);
}

/* Signal sig has come: the first sets s->sig (and says so); a second one
 * is given its default action at once (unblocked in this thread and
 * raised). */
static void take(struct cli_stop *s, int sig)
{
	int none = 0;
	if (atomic_compare_exchange_strong(&s->sig, &none, sig)) {
		/* write(2), not stdio: the job's threads print to stderr too, and
		 * one line must not wait for their lock */
		if (s->msg && write(STDERR_FILENO, s->msg, strlen(s->msg)) < 0) {
			/* stderr is gone: the stop goes on without the line */
		}
		return;
	}
	struct sigaction dfl;
	memset(&dfl, 0, sizeof dfl);
	dfl.sa_handler = SIG_DFL;
	sigemptyset(&dfl.sa_mask);
	sigaction(sig, &dfl, NULL);
	sigset_t one;
	sigemptyset(&one);
	sigaddset(&one, sig);
	pthread_sigmask(SIG_UNBLOCK, &one, NULL);
	raise(sig);
	_exit(128 + sig);   /* not reached: the default action ends the process */
}

static void *wait_signals(void *arg)
{
	struct cli_stop *s = arg;
	for (;;) {
		int sig;
		if (sigwait(&s->set, &sig) == 0)
			take(s, sig);
	}
	return NULL;
}

static int cannot(const char *cmd, int e)
{
	return cli_error(cmd, "cannot take SIGINT, SIGTERM and SIGHUP in a thread of their own: %s",
	                 strerror(e));
}

static int start_waiter(struct cli_stop *s, const char *cmd)
{
	int e = pthread_create(&s->waiter, NULL, wait_signals, s);
	if (e != 0)
		return cannot(cmd, e);
	s->started = 1;
	return CLI_OK;
}

int cli_stop_block(struct cli_stop *s, const char *cmd, const char *msg)
{
	stop_signals(&s->set);
	atomic_init(&s->sig, 0);
	s->msg = msg;
	s->started = 0;
	int e = pthread_sigmask(SIG_BLOCK, &s->set, &s->old);
	return e == 0 ? CLI_OK : cannot(cmd, e);
}

int cli_stop_start(struct cli_stop *s, const char *cmd, const char *msg)
{
	int rc = cli_stop_block(s, cmd, msg);
	if (rc == CLI_OK && (rc = start_waiter(s, cmd)) != CLI_OK)
		pthread_sigmask(SIG_SETMASK, &s->old, NULL);
	return rc;
}

void cli_stop_poll(struct cli_stop *s)
{
	const struct timespec now = { 0, 0 };
	int sig;
	while ((sig = sigtimedwait(&s->set, NULL, &now)) > 0)
		take(s, sig);
}

int cli_stop_start_in_child(struct cli_stop *s, const char *cmd)
{
	atomic_store(&s->sig, 0);
	s->msg = NULL;
	s->started = 0;
	return start_waiter(s, cmd);
}

void cli_stop_end(struct cli_stop *s)
{
	if (s->started) {
		pthread_cancel(s->waiter);   /* sigwait is a cancellation point */
		pthread_join(s->waiter, NULL);
		s->started = 0;
	}
	pthread_sigmask(SIG_SETMASK, &s->old, NULL);
}

int cli_stop_status(const struct cli_stop *s)
{
	const int sig = atomic_load(&s->sig);
	return 128 + (sig ? sig : SIGTERM);
}

const char *cli_stop_name(const struct cli_stop *s)
{
	switch (atomic_load(&s->sig)) {
	case SIGINT: return "SIGINT";
	case SIGHUP: return "SIGHUP";
	default: return "SIGTERM";
	}
}
