/* log.txt: a run's diary, appended to line by line, each line stamped with
 * the UTC time:  2026-12-15T03:40:00Z message */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "io/atomic.h"
#include "io/log.h"

struct dc_log {
	FILE *f;
	FILE *echo;
	char *path;
	int failed;           /* a write failed: reported again by close */
	char err[DC_ERRLEN];
};

int dc_log_open(struct dc_log **log, const char *dir, char *err)
{
	*log = NULL;
	struct dc_log *L = calloc(1, sizeof *L);
	size_t len = strlen(dir) + sizeof "/log.txt";
	char *path = malloc(len);
	if (!L || !path) {
		free(L);
		free(path);
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory opening %s/log.txt", dir);
		return DC_ENOMEM;
	}
	snprintf(path, len, "%s/log.txt", dir);
	L->path = path;
	L->f = fopen(path, "a");
	if (!L->f) {
		int rc = dc_io_errno(err, "cannot open", path);
		free(path);
		free(L);
		return rc;
	}
	if (setvbuf(L->f, NULL, _IOLBF, BUFSIZ) != 0) {
		int rc = dc_io_errno(err, "cannot set line buffering of", path);
		fclose(L->f);
		free(path);
		free(L);
		return rc;
	}
	*log = L;
	return DC_OK;
}

void dc_log_echo(struct dc_log *log, FILE *f)
{
	if (log)
		log->echo = f;
}

const char *dc_log_errmsg(const struct dc_log *log)
{
	return log && log->failed ? log->err : "";
}

static int log_fail(struct dc_log *L, const char *what)
{
	dc_io_errno(L->err, what, L->path);
	L->failed = 1;
	return DC_EIO;
}

int dc_log_printf(struct dc_log *log, const char *fmt, ...)
{
	if (!log)
		return DC_OK;
	char stamp[32];
	time_t now = time(NULL);
	struct tm tm;
	if (now == (time_t)-1 || !gmtime_r(&now, &tm) ||
	    strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
		snprintf(stamp, sizeof stamp, "0000-00-00T00:00:00Z");

	char small[512], *msg = small;
	va_list ap;
	va_start(ap, fmt);
	int len = vsnprintf(small, sizeof small, fmt, ap);
	va_end(ap);
	if (len < 0) {
		errno = EINVAL;
		return log_fail(log, "cannot format a message for");
	}
	if ((size_t)len >= sizeof small) {
		msg = malloc((size_t)len + 1);
		if (!msg) {
			errno = ENOMEM;
			return log_fail(log, "cannot format a message for");
		}
		va_start(ap, fmt);
		vsnprintf(msg, (size_t)len + 1, fmt, ap);
		va_end(ap);
	}
	int rc = DC_OK;
	/* one stamped line per line of the message; a final newline is optional */
	char *p = msg;
	do {
		char *nl = strchr(p, '\n');
		int l = nl ? (int)(nl - p) : (int)strlen(p);
		if (fprintf(log->f, "%s %.*s\n", stamp, l, p) < 0) {
			rc = log_fail(log, "cannot write");
			break;
		}
		if (log->echo)
			fprintf(log->echo, "%s %.*s\n", stamp, l, p); /* best effort */
		p = nl ? nl + 1 : p + l;
	} while (*p);
	if (rc == DC_OK && fflush(log->f) != 0)
		rc = log_fail(log, "cannot write");
	if (msg != small)
		free(msg);
	return rc;
}

int dc_log_close(struct dc_log *log, char *err)
{
	if (!log)
		return DC_OK;
	int rc = DC_OK;
	if (log->failed) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s", log->err);
		rc = DC_EIO;
	}
	if (fclose(log->f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot close", log->path);
	free(log->path);
	free(log);
	return rc;
}
