/* Atomic file output: PATH.tmp, fflush, fsync, rename, fsync of the
 * directory.  Every writer of src/io goes through dc_atomic_write. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/atomic.h"
#include "io/input.h"

int dc_io_errno(char *err, const char *what, const char *path)
{
	int e = errno;
	if (err)
		snprintf(err, DC_ERRLEN, "%s %s: %s", what, path, strerror(e));
	return DC_EIO;
}

int dc_io_mkdir(const char *path, char *err)
{
	if (mkdir(path, 0777) == 0)
		return DC_OK;
	if (errno == EEXIST) {
		struct stat sb;
		if (stat(path, &sb) != 0)
			return dc_io_errno(err, "cannot stat", path);
		if (S_ISDIR(sb.st_mode))
			return DC_OK;
		if (err)
			snprintf(err, DC_ERRLEN, "cannot create directory %s: a file of "
			         "that name exists", path);
		return DC_EIO;
	}
	return dc_io_errno(err, "cannot create directory", path);
}

int dc_io_dir_has_entries_but(const char *dir, const char *except)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int found = 0;

	if (!d)
		return -1;
	while (!found && (e = readdir(d)))
		found = strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0 &&
		        (!except || strcmp(e->d_name, except) != 0);
	closedir(d);
	return found;
}

int dc_io_dir_has_entries(const char *dir)
{
	return dc_io_dir_has_entries_but(dir, NULL);
}

int dc_io_read_file(const char *path, size_t max, unsigned char **buf, size_t *len, char *err)
{
	*buf = NULL;
	*len = 0;
	FILE *f;
	long long size;
	int orc = dc_io_open_input(path, &f, &size, err);   /* a regular file only */
	if (orc != DC_OK)
		return orc;
	if ((unsigned long long)size > max) {
		fclose(f);
		if (err)
			snprintf(err, DC_ERRLEN, "%.300s is larger than %zu bytes", path, max);
		return DC_EIO;
	}
	size_t cap = 4096, n = 0;
	unsigned char *b = malloc(cap + 1);
	int rc = b ? DC_OK : DC_ENOMEM;
	while (rc == DC_OK) {
		if (n == cap) {
			unsigned char *t = cap <= max ? realloc(b, 2 * cap + 1) : NULL;
			if (!t) {
				rc = DC_ENOMEM;
				break;
			}
			b = t;
			cap *= 2;
		}
		size_t got = fread(b + n, 1, cap - n, f);
		n += got;
		if (n > max) {
			if (err)
				snprintf(err, DC_ERRLEN, "%.300s is larger than %zu bytes", path, max);
			rc = DC_EIO;
		} else if (got == 0) {
			if (ferror(f))
				rc = dc_io_errno(err, "cannot read", path);
			break;
		}
	}
	if (rc == DC_ENOMEM && err)
		snprintf(err, DC_ERRLEN, "out of memory reading %.300s", path);
	if (fclose(f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot close", path);
	if (rc != DC_OK) {
		free(b);
		return rc;
	}
	b[n] = '\0';
	*buf = b;
	*len = n;
	return DC_OK;
}

int dc_io_mkdirs(const char *path, char *err)
{
	char buf[4096];
	size_t len = strlen(path);

	if (len >= sizeof buf) {
		if (err)
			snprintf(err, DC_ERRLEN, "path too long: %.300s", path);
		return DC_EINVAL;
	}
	memcpy(buf, path, len + 1);
	for (size_t i = 1; i <= len; i++) {
		if ((buf[i] != '/' && buf[i] != '\0') || buf[i - 1] == '/')
			continue;
		char c = buf[i];
		buf[i] = '\0';
		int rc = dc_io_mkdir(buf, err);
		buf[i] = c;
		if (rc != DC_OK)
			return rc;
	}
	return DC_OK;
}

int dc_io_sync_parent(const char *path, char *err)
{
	const char *slash = strrchr(path, '/');
	size_t len = slash ? (size_t)(slash - path) : 1;
	if (slash == path)
		len = 1; /* "/file": the root */
	char *dir = malloc(len + 1);
	if (!dir) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory writing %s", path);
		return DC_ENOMEM;
	}
	if (slash)
		memcpy(dir, path, len);
	else
		dir[0] = '.';
	dir[len] = '\0';
	int rc = DC_OK;
	int fd = open(dir, O_RDONLY);
	if (fd < 0) {
		rc = dc_io_errno(err, "cannot open directory", dir);
	} else {
		if (fsync(fd) != 0 && errno != EINVAL)
			rc = dc_io_errno(err, "cannot sync directory", dir);
		if (close(fd) != 0 && rc == DC_OK)
			rc = dc_io_errno(err, "cannot close directory", dir);
	}
	free(dir);
	return rc;
}

int dc_atomic_write(const char *path, dc_write_fn fn, void *ctx, char *err)
{
	if (!path || !*path || !fn) {
		if (err)
			snprintf(err, DC_ERRLEN, "dc_atomic_write: no %s given",
			         fn ? "path" : "writer");
		return DC_EINVAL;
	}
	size_t len = strlen(path);
	char *tmp = malloc(len + 5);
	if (!tmp) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory writing %s", path);
		return DC_ENOMEM;
	}
	memcpy(tmp, path, len);
	memcpy(tmp + len, ".tmp", 5);

	int rc = DC_OK;
	int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
	if (fd < 0) {
		rc = dc_io_errno(err, "cannot create", tmp);
		free(tmp);
		return rc;
	}
	FILE *f = fdopen(fd, "wb");
	if (!f) {
		rc = dc_io_errno(err, "cannot open", tmp);
		close(fd);
		goto fail;
	}
	/* Failures name PATH, the file the caller asked for (PATH.tmp is gone
	 * when the caller sees the message): "cannot write PATH: No space left
	 * on device", or "File too large" past ulimit -f (EFBIG: the CLI
	 * ignores SIGXFSZ). */
	rc = fn(f, path, ctx, err);
	if (rc == DC_OK && ferror(f)) {
		/* a write inside fn failed unchecked: flushing again gives its
		 * errno back (ENOSPC, EFBIG) where the cause is still there */
		errno = 0;
		if (fflush(f) == 0 || errno == 0)
			errno = EIO;
		rc = dc_io_errno(err, "cannot write", path);
	}
	if (rc == DC_OK && fflush(f) != 0)
		rc = dc_io_errno(err, "cannot write", path);
	if (rc == DC_OK && fsync(fileno(f)) != 0)
		rc = dc_io_errno(err, "cannot write", path);
	if (fclose(f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot write", path);
	if (rc != DC_OK)
		goto fail;
	if (rename(tmp, path) != 0) {
		int e = errno;
		if (err)
			snprintf(err, DC_ERRLEN, "cannot rename %s to %s: %s", tmp, path,
			         strerror(e));
		rc = DC_EIO;
		goto fail;
	}
	free(tmp);
	return dc_io_sync_parent(path, err);

fail:
	remove(tmp); /* best effort: the error that matters is already in err */
	free(tmp);
	return rc;
}

struct data_ctx {
	const void *data;
	size_t len;
};

static int write_data(FILE *f, const char *path, void *ctx, char *err)
{
	const struct data_ctx *d = ctx;
	if (d->len && fwrite(d->data, 1, d->len, f) != d->len)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

int dc_atomic_write_data(const char *path, const void *data, size_t len,
                         char *err)
{
	if (len && !data) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: no data given", path);
		return DC_EINVAL;
	}
	struct data_ctx d = { data, len };
	return dc_atomic_write(path, write_data, &d, err);
}
