/* Bounded reading of input files (src/io/input.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_INPUT_H
#define DCONE_IO_INPUT_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * Every reader of a file dcone takes as input (dumps, snapshots, the
 * checkpoint, steps.csv, cones.csv, CSV tables) opens it with
 * dc_io_open_input and reads text lines with dc_io_read_line, so that what
 * it reads is bounded by what the file can hold: a device (/dev/zero), a
 * FIFO or a directory is refused at once, and a line longer than its
 * format allows ends the read (docs/output.md, "Limits of the readers"). */

/* Opens path for reading ("rb") if it is a regular file (following
 * symlinks), without blocking on a FIFO; *size (may be NULL) gets its
 * size in bytes.  Else DC_EIO: "PATH is not a regular file (it is a
 * character device)", or the open's errno. */
int dc_io_open_input(const char *path, FILE **f, long long *size, char *err);

/* Reads the next line of f, without its '\n', into *buf (malloc'd, grown
 * as needed, NUL-terminated; *cap its size), *len its length.  Returns 1,
 * 0 at the end of the file, or minus an error code with err filled (path
 * and line, from 1, name the place): a line longer than max bytes ("PATH
 * line L is longer than MAX bytes", the rest of it left unread), a NUL
 * byte, a read error. */
int dc_io_read_line(FILE *f, const char *path, long line, size_t max, char **buf,
                    size_t *cap, size_t *len, char *err);

#endif /* DCONE_IO_INPUT_H */
