/* Opening and reading dcone's input files within bounds (io.h, "input
 * files"): only regular files, lines up to a length the format allows. */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/atomic.h"
#include "io/input.h"

static const char *file_kind(mode_t m)
{
	return S_ISDIR(m) ? "a directory" : S_ISFIFO(m) ? "a FIFO" :
	       S_ISCHR(m) ? "a character device" : S_ISBLK(m) ? "a block device" :
	       S_ISSOCK(m) ? "a socket" : "not a file";
}

int dc_io_open_input(const char *path, FILE **f, long long *size, char *err)
{
	*f = NULL;
	if (size)
		*size = 0;
	/* O_NONBLOCK: opening a FIFO must not wait for a writer; the mode is
	 * cleared again for the regular file that is read */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0)
		return dc_io_errno(err, "cannot open", path);
	struct stat sb;
	if (fstat(fd, &sb) != 0) {
		int rc = dc_io_errno(err, "cannot stat", path);
		close(fd);
		return rc;
	}
	if (!S_ISREG(sb.st_mode)) {
		close(fd);
		errno = EINVAL;   /* not ENOENT: the file is there */
		if (err)
			snprintf(err, DC_ERRLEN, "%.400s is not a regular file (it is %s)", path,
			         file_kind(sb.st_mode));
		return DC_EIO;
	}
	int fl = fcntl(fd, F_GETFL);
	if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0 || !(*f = fdopen(fd, "rb"))) {
		int rc = dc_io_errno(err, "cannot open", path);
		close(fd);
		return rc;
	}
	if (size)
		*size = (long long)sb.st_size;
	return DC_OK;
}

int dc_io_read_line(FILE *f, const char *path, long line, size_t max, char **buf,
                    size_t *cap, size_t *len, char *err)
{
	size_t n = 0;
	int c, rc = 1;
	*len = 0;
	flockfile(f);
	while ((c = getc_unlocked(f)) != EOF && c != '\n') {
		if (c == '\0' || n == max) {
			if (err && c == '\0')
				snprintf(err, DC_ERRLEN, "%.400s line %ld, column %zu: a NUL byte (this "
				         "is not a text file)", path, line, n + 1);
			else if (err)
				snprintf(err, DC_ERRLEN, "%.400s line %ld is longer than %zu bytes, the "
				         "most a line of this file holds", path, line, max);
			rc = -DC_EIO;
			break;
		}
		if (n + 1 >= *cap) {
			size_t nc = *cap ? 2 * *cap : 256;
			char *b = realloc(*buf, nc);
			if (!b) {
				if (err)
					snprintf(err, DC_ERRLEN, "out of memory reading %.400s", path);
				rc = -DC_ENOMEM;
				break;
			}
			*buf = b;
			*cap = nc;
		}
		(*buf)[n++] = (char)c;
	}
	const int read_error = c == EOF && ferror(f);
	funlockfile(f);
	if (rc < 0)
		return rc;
	if (read_error)
		return -dc_io_errno(err, "cannot read", path);
	if (c == EOF && n == 0)
		return 0;
	if (!*buf) {
		*buf = malloc(1);
		if (!*buf) {
			if (err)
				snprintf(err, DC_ERRLEN, "out of memory reading %.400s", path);
			return -DC_ENOMEM;
		}
		*cap = 1;
	}
	(*buf)[n] = '\0';
	*len = n;
	return 1;
}
