/* A directory dcone writes into: its lock, and removing what dcone wrote
 * there without following a symbolic link out of it (io/outdir.h). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "io/atomic.h"
#include "io/outdir.h"

/* ---- the lock ------------------------------------------------------------------ */

static void nap(long ns)
{
	struct timespec ts = { 0, ns };
	nanosleep(&ts, NULL);
}

/* The pid the holder of the lock on fd wrote, or -1 (it may not have
 * written it yet: it does so right after taking the lock). */
static long holder_pid(int fd)
{
	for (int tries = 0; tries < 50; tries++) {
		char buf[32];
		ssize_t got = pread(fd, buf, sizeof buf - 1, 0);
		if (got > 0) {
			buf[got] = '\0';
			char *end;
			long pid = strtol(buf, &end, 10);
			if (end != buf && *end == '\n' && pid > 0)
				return pid;
		}
		nap(10000000);
	}
	return -1;
}

/* Writes this process's pid into the lock file fd (held). */
static int write_pid(int fd, const char *path, char *err)
{
	char buf[32];
	int len = snprintf(buf, sizeof buf, "%ld\n", (long)getpid());
	if (ftruncate(fd, 0) != 0 || pwrite(fd, buf, (size_t)len, 0) != len)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

int dc_dirlock_take(const char *dir, const char *name, int how, const atomic_int *stop,
                    int *fd, char *err)
{
	char path[4300];
	int writable = 1;

	*fd = -1;
	if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path) {
		snprintf(err, DC_ERRLEN, "directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	*fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
	if (*fd < 0 && (errno == EACCES || errno == EROFS || errno == EPERM)) {
		/* a directory dcone cannot write: only an existing lock can be held */
		writable = 0;
		*fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
		if (*fd < 0 && errno == ENOENT)
			return DC_OK;
	}
	if (*fd < 0)
		return dc_io_errno(err, "cannot open the lock", path);
	/* polled, not a blocking flock: the dcone program blocks SIGINT and
	 * SIGTERM (cli/cli_stop.h), so no signal would interrupt the wait */
	int rc = DC_OK;
	while (flock(*fd, LOCK_EX | LOCK_NB) != 0) {
		if (errno != EWOULDBLOCK && errno != EINTR) {
			rc = dc_io_errno(err, "cannot lock", path);
		} else if (how == DC_LOCK_FAIL) {
			long pid = holder_pid(*fd);
			if (pid > 0)
				snprintf(err, DC_ERRLEN, "%.300s is in use by another dcone run (pid %ld)",
				         dir, pid);
			else
				snprintf(err, DC_ERRLEN, "%.200s is in use by another dcone run (its lock "
				         "%.200s is held)", dir, path);
			rc = DC_EBUSY;
		} else if (stop && atomic_load(stop)) {
			snprintf(err, DC_ERRLEN, "interrupted waiting for the lock %.300s", path);
			rc = DC_EINTR;
		} else {
			nap(50000000);
			continue;
		}
		break;
	}
	if (rc == DC_OK && writable)
		rc = write_pid(*fd, path, err);
	if (rc != DC_OK) {
		close(*fd);
		*fd = -1;
	}
	return rc;
}

int dc_dirlock_held(const char *dir, const char *name)
{
	char path[4300];
	if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
		return 0;
	int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
	if (fd < 0)
		return 0;
	int held = flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
	close(fd);   /* releases the lock if this took it */
	return held;
}

/* ---- what dcone wrote ------------------------------------------------------------ */

/* 1 if s is "" or ".tmp". */
static int tail_ok(const char *s)
{
	return s[0] == '\0' || strcmp(s, ".tmp") == 0;
}

static int name_matches(const struct dc_out_name *m, const char *s)
{
	size_t lp = strlen(m->prefix), ls = strlen(m->suffix);
	if (strncmp(s, m->prefix, lp) != 0)
		return 0;
	s += lp;
	if (m->digits) {
		size_t nd = strspn(s, "0123456789");
		if (nd == 0)
			return 0;
		s += nd;
	}
	return strncmp(s, m->suffix, ls) == 0 && tail_ok(s + ls);
}

static int in_list(const char *const *list, const char *s)
{
	for (; list && *list; list++)
		if (strcmp(*list, s) == 0)
			return 1;
	return 0;
}

static int link_error(const char *dir, const char *sub, char *err)
{
	snprintf(err, DC_ERRLEN, "%.200s/%.100s is a symbolic link: dcone does not remove "
	         "files through a link out of the run directory (remove the link, or move "
	         "what it points to into the directory)", dir, sub);
	return DC_EINVAL;
}

int dc_out_check_not_link(const char *dir, const char *sub, char *err)
{
	char path[4300];
	struct stat sb;
	snprintf(path, sizeof path, "%s/%s", dir, sub);
	if (lstat(path, &sb) != 0)
		return errno == ENOENT ? DC_OK : dc_io_errno(err, "cannot stat", path);
	return S_ISLNK(sb.st_mode) ? link_error(dir, sub, err) : DC_OK;
}

/* The entries of the open directory dfd (closed here) as dc_out_clear. */
static int clear_entries(int dfd, const char *path, const char *rel,
                         const struct dc_out_name *names, int nnames,
                         const char *const *skip, dc_kept_fn kept, void *ctx, char *err)
{
	DIR *d = fdopendir(dfd);
	if (!d) {
		close(dfd);
		return dc_io_errno(err, "cannot read directory", path);
	}
	int rc = DC_OK;
	while (rc == DC_OK) {
		errno = 0;
		struct dirent *e = readdir(d);
		if (!e) {
			if (errno != 0)
				rc = dc_io_errno(err, "cannot read directory", path);
			break;
		}
		const char *s = e->d_name;
		if (strcmp(s, ".") == 0 || strcmp(s, "..") == 0 || in_list(skip, s))
			continue;
		struct stat sb;
		int ours = 0;
		for (int k = 0; !ours && k < nnames; k++)
			ours = name_matches(&names[k], s);
		if (fstatat(dirfd(d), s, &sb, AT_SYMLINK_NOFOLLOW) != 0) {
			if (errno != ENOENT)
				rc = dc_io_errno(err, "cannot stat a file in", path);
			continue;
		}
		if (ours && (S_ISREG(sb.st_mode) || S_ISLNK(sb.st_mode))) {
			if (unlinkat(dirfd(d), s, 0) != 0 && errno != ENOENT) {
				char file[4600];
				snprintf(file, sizeof file, "%s/%s", path, s);
				rc = dc_io_errno(err, "cannot remove", file);
			}
		} else if (kept) {
			char file[4600];
			snprintf(file, sizeof file, "%s%s%s", rel, rel[0] ? "/" : "", s);
			kept(ctx, file);
		}
	}
	closedir(d);
	return rc;
}

int dc_out_clear(const char *dir, const char *sub, const struct dc_out_name *names,
                 int nnames, const char *const *skip, dc_kept_fn kept, void *ctx,
                 char *err)
{
	char path[4300];
	const int top = !sub || sub[0] == '\0';
	if (top)
		snprintf(path, sizeof path, "%s", dir);
	else
		snprintf(path, sizeof path, "%s/%s", dir, sub);
	/* DIR itself is the one the user named; below it nothing is followed */
	int pfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (pfd < 0)
		return errno == ENOENT ? DC_OK : dc_io_errno(err, "cannot open directory", dir);
	int dfd = top ? dup(pfd) : openat(pfd, sub, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
	int rc = DC_OK;
	if (dfd < 0) {
		struct stat sb;
		if (errno == ENOENT)
			rc = DC_OK;
		else if (fstatat(pfd, sub, &sb, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(sb.st_mode))
			rc = link_error(dir, sub, err);
		else
			rc = dc_io_errno(err, "cannot open directory", path);
		close(pfd);
		return rc;
	}
	rc = clear_entries(dfd, path, top ? "" : sub, names, nnames, skip, kept, ctx, err);
	if (rc == DC_OK && !top && unlinkat(pfd, sub, AT_REMOVEDIR) != 0 && errno != ENOTEMPTY &&
	    errno != EEXIST && errno != ENOENT)
		rc = dc_io_errno(err, "cannot remove directory", path);
	close(pfd);
	return rc;
}

int dc_out_is_rundir(const char *dir, const char **what)
{
	static const char *const marks[] = { "case.ini", "checkpoint.bin", dc_run_lock, "snapshots",
	                                     "log.txt" };
	char path[4300];
	struct stat sb;
	for (size_t k = 0; k < sizeof marks / sizeof marks[0]; k++) {
		snprintf(path, sizeof path, "%s/%s", dir, marks[k]);
		if (lstat(path, &sb) == 0) {
			if (what)
				*what = marks[k];
			return 1;
		}
	}
	return 0;
}
