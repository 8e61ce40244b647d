/* log.txt (src/io/log.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_LOG_H
#define DCONE_IO_LOG_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * A log sink: DIR/log.txt opened for appending, line-buffered, one
 * timestamped line per message line:
 *   2026-12-15T03:40:00Z message
 * (UTC, seconds).  Not written atomically: it only ever grows by whole
 * lines. */
struct dc_log;

int dc_log_open(struct dc_log **log, const char *dir, char *err);
/* Also copies every line to f (e.g. stderr); NULL stops that. */
void dc_log_echo(struct dc_log *log, FILE *f);
/* Writes the message (a trailing newline is optional; each line of a
 * multi-line message gets its own timestamp).  log NULL: does nothing.
 * Returns DC_OK, or DC_EIO with the reason in dc_log_errmsg. */
int dc_log_printf(struct dc_log *log, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
const char *dc_log_errmsg(const struct dc_log *log);
/* Closes the log (NULL is fine); DC_EIO if the last writes failed. */
int dc_log_close(struct dc_log *log, char *err);

#endif /* DCONE_IO_LOG_H */
