/* A directory dcone writes into: its lock and the clearing of its outputs (src/io/outdir.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_OUTDIR_H
#define DCONE_IO_OUTDIR_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * The lock: DIR/NAME (run.lock for a run directory, point.lock for a point
 * of a sweep), held with flock(LOCK_EX) on an open descriptor, so it goes
 * with the process however it ends (exit, a signal, SIGKILL) and is never
 * stale; the holder writes its pid into the file for the message of the
 * next one.  The file itself stays. */
enum { DC_LOCK_FAIL, DC_LOCK_WAIT };
static const char dc_run_lock[] = "run.lock";   /* the lock of a run directory */

/* Takes DIR/name (dir must exist).  DC_LOCK_FAIL: if another process holds
 * it, DC_EBUSY with "DIR is in use by another dcone run (pid N)".
 * DC_LOCK_WAIT: waits until it is free, or DC_EINTR once *stop (may be
 * NULL) is set.  *fd gets the descriptor (close it to release the lock);
 * -1 if dir is not writable and holds no lock file (no process can hold
 * one there then). */
int dc_dirlock_take(const char *dir, const char *name, int how, const atomic_int *stop,
                    int *fd, char *err);
/* 1 if another process holds DIR/name now, 0 if not or if it does not
 * exist (or cannot be opened). */
int dc_dirlock_held(const char *dir, const char *name);

/* The names dcone writes in one directory: "PREFIX" exactly (digits 0), or
 * PREFIX, one or more digits, SUFFIX (digits 1); either with ".tmp" after
 * it (an atomic write's temporary file). */
struct dc_out_name {
	const char *prefix, *suffix;
	int digits;
};

/* A file or directory found in a directory being cleared that dcone did
 * not write, and that is left alone (path relative to the top directory). */
typedef void (*dc_kept_fn)(void *ctx, const char *path);

/* Removes from DIR/SUB (SUB NULL or "": DIR itself) the entries that match
 * one of names[nnames] and are files or symbolic links (a link is removed
 * as a link, never followed); others are left and passed to kept (may be
 * NULL), except those named in skip (NULL-terminated, may be NULL: what the
 * caller handles itself).  DIR/SUB is opened without following a symbolic
 * link: a SUB that is one is an error (DC_EINVAL), and nothing is removed.
 * An absent DIR/SUB is fine.  If SUB is left empty it is removed. */
int dc_out_clear(const char *dir, const char *sub, const struct dc_out_name *names,
                 int nnames, const char *const *skip, dc_kept_fn kept, void *ctx,
                 char *err);

/* DC_EINVAL with a message if DIR/SUB is a symbolic link (what dc_out_clear
 * refuses), else DC_OK (also if it does not exist). */
int dc_out_check_not_link(const char *dir, const char *sub, char *err);

/* 1 if dir holds a run (case.ini, checkpoint.bin, run.lock, snapshots/ or
 * log.txt: what a run writes and an analysis never does) and *what gets
 * the name found; 0 if not. */
int dc_out_is_rundir(const char *dir, const char **what);

#endif /* DCONE_IO_OUTDIR_H */
