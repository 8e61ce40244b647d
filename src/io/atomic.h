/* Atomic writes and small file-system helpers (src/io/atomic.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_ATOMIC_H
#define DCONE_IO_ATOMIC_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * A file is written to PATH.tmp, flushed, fsync'ed, closed and renamed onto
 * PATH (then PATH's directory is fsync'ed), so PATH always holds either its
 * old contents or the complete new ones, never half a file.  On any failure
 * PATH.tmp is removed and PATH is left as it was.  (A process killed while
 * writing can leave a stale PATH.tmp behind; the next write replaces it.)
 * Every writer in this header goes through dc_atomic_write. */

/* Writes the contents of the file to f; path is the target (for messages).
 * Returns DC_OK or an error code with err filled. */
typedef int (*dc_write_fn)(FILE *f, const char *path, void *ctx, char *err);

int dc_atomic_write(const char *path, dc_write_fn fn, void *ctx, char *err);

/* Writes len bytes of data to path atomically (e.g. a JSON text). */
int dc_atomic_write_data(const char *path, const void *data, size_t len,
                         char *err);

/* fsync of the directory holding path, so that a rename onto path is
 * durable.  File systems that cannot sync a directory (EINVAL) are let
 * pass. */
int dc_io_sync_parent(const char *path, char *err);

/* Fills err with "<what> <path>: <strerror(errno)>" and returns DC_EIO:
 * the one wording of every I/O failure. */
int dc_io_errno(char *err, const char *what, const char *path);

/* Creates directory path (mode 0777 & ~umask); an existing directory is
 * fine.  Does not create parents. */
int dc_io_mkdir(const char *path, char *err);
/* The same with every missing parent (mkdir -p). */
int dc_io_mkdirs(const char *path, char *err);

/* 1 if directory dir has an entry other than . and .., 0 if not, -1 (errno
 * set) if it cannot be read. */
int dc_io_dir_has_entries(const char *dir);
/* The same, not counting an entry named except (NULL: none). */
int dc_io_dir_has_entries_but(const char *dir, const char *except);

/* Reads the whole file path into *buf (malloc'd, free(); NUL-terminated
 * past *len).  A file of more than max bytes is DC_EIO ("larger than"). */
int dc_io_read_file(const char *path, size_t max, unsigned char **buf, size_t *len, char *err);

#endif /* DCONE_IO_ATOMIC_H */
