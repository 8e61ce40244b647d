/* The sweep's child processes (sweep/process.h): a child's exit status is
 * its function's return value; a child asked to stop ends by the stop's
 * signal; and only the children asked about are reaped, so a child the
 * host process started itself keeps its exit status for the host. */
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "dcone/dcone.h"
#include "sweep/process.h"

static int returns(void *ctx)
{
	return *(const int *)ctx;
}

static int sleeps(void *ctx)
{
	(void)ctx;
	for (int i = 0; i < 100; i++)
		sleep(1);
	return 0;
}

/* Polls the children pid[0..n-1] until one has ended (at most 10 s). */
static int reap(const pid_t *pid, int n, struct dc_proc_end *e)
{
	char err[DC_ERRLEN];
	for (int t = 0; t < 1000; t++) {
		int which;
		assert_int_equal(dc_proc_reap(pid, n, &which, e, err), DC_OK);
		if (which >= 0)
			return which;
		struct timespec ts = { 0, 10000000 };
		nanosleep(&ts, NULL);
	}
	fail_msg("no child ended within 10 s");
	return -1;
}

static void test_exit_status_and_stop(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	int code = 5;
	pid_t pid[2] = { 0, 0 };
	struct dc_proc_end e;
	assert_int_equal(dc_proc_start(&pid[1], returns, &code, 3, err), DC_OK);
	assert_int_equal(reap(pid, 2, &e), 1);
	assert_int_equal(e.status, 5);
	assert_int_equal(e.signal, 0);
	assert_false(dc_proc_stopped(&e));

	assert_int_equal(dc_proc_start(&pid[0], sleeps, NULL, 3, err), DC_OK);
	pid[1] = 0;
	dc_proc_stop(pid[0]);
	assert_int_equal(reap(pid, 2, &e), 0);
	assert_int_equal(e.status, -1);
	assert_int_equal(e.signal, SIGTERM);
	assert_true(dc_proc_stopped(&e));
}

static void test_host_child_kept(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	pid_t host = fork();
	assert_true(host >= 0);
	if (host == 0)
		_exit(7);
	int code = 0;
	pid_t pid;
	struct dc_proc_end e;
	assert_int_equal(dc_proc_start(&pid, returns, &code, 3, err), DC_OK);
	/* the host's child has ended before ours is reaped */
	struct timespec ts = { 0, 200000000 };
	nanosleep(&ts, NULL);
	assert_int_equal(reap(&pid, 1, &e), 0);
	assert_int_equal(e.status, 0);
	int wstatus;
	assert_int_equal(waitpid(host, &wstatus, 0), host);
	assert_true(WIFEXITED(wstatus));
	assert_int_equal(WEXITSTATUS(wstatus), 7);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_exit_status_and_stop),
		cmocka_unit_test(test_host_child_kept),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
