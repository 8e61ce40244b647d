/* The binary checkpoint (src/io/checkpoint.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_CHECKPOINT_H
#define DCONE_IO_CHECKPOINT_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"

/*
 * A binary file (native byte order, which the header records) holding what
 * --resume needs to continue a run bit-identically:
 *   header:  "DCONECKP", format version (u32), byte-order mark 0x01020304
 *            (u32), payload length in bytes (u64)
 *   payload: n (i32), next_step (i32), d, d_prev (f64), the parameter
 *            fingerprint (u32 length + bytes), the step-column signature
 *            (u32 length + bytes, "step:i,eps:d,..."), nrows (i32), the rows
 *            (each column of dc_step_columns() as i32 or f64), x (3n f64),
 *            x_prev (3n f64), md_step (u64), has_v (i32, 0 or 1), and if
 *            has_v (protocol = damped) v (3n f64) and f (3n f64), then
 *            ncopy (u32) copies of files, each its name (u32 length +
 *            bytes) and its contents (u64 length + bytes)
 *   trailer: FNV-1a 64 (u64) of every byte before it.
 * Doubles are stored raw, so restoring is bit-exact.  Version 2 added the MD
 * state (and steps.csv's E_kin and time), version 3 the copies (a run
 * directory's steps.csv and cones.csv as they were when the step was
 * committed); older files are refused. */
enum { DC_CHECKPOINT_VERSION = 3 };

/* A file the checkpoint holds a copy of: its name and contents. */
struct dc_checkpoint_copy {
	char *name;
	unsigned char *data;
	size_t len;
};

/* st->x and st->x_prev have 3n values each, st->v and st->f too unless
 * st->v is NULL; fingerprint (NULL: "") is any
 * string that identifies the resolved parameters. */
int dc_checkpoint_write(const char *path, const struct dc_exp_state *st, int n,
                        const struct dc_step *rows, int nrows,
                        const char *fingerprint, char *err);
/* The same with copies of files (copy[ncopy], not modified). */
int dc_checkpoint_write_copies(const char *path, const struct dc_exp_state *st, int n,
                               const struct dc_step *rows, int nrows, const char *fingerprint,
                               const struct dc_checkpoint_copy *copy, int ncopy, char *err);

struct dc_checkpoint {
	int n;
	struct dc_exp_state st;  /* st.x, st.x_prev, st.v, st.f point into x,
	                            x_prev, v, f */
	double *x, *x_prev;      /* 3n each */
	double *v, *f;           /* 3n each, NULL unless the state had them */
	struct dc_step *rows;    /* nrows */
	int nrows;
	char *fingerprint;       /* NUL-terminated */
	struct dc_checkpoint_copy *copy;  /* ncopy */
	int ncopy;
};

/* Reads and validates a checkpoint: a regular file, truncation, magic,
 * version, byte order, checksum (DC_EIO), then, if n_expected >= 0, the
 * particle count, if max_rows >= 0 the number of step rows (at most
 * max_rows: the run's steps + 1), and, if fingerprint is not NULL, the
 * parameter fingerprint (DC_EINVAL, the message shows where the two first
 * differ).  With n_expected and max_rows given, a file larger than such a
 * checkpoint can be is refused from its size, before it is read.  On
 * success *ck owns its arrays (free with dc_checkpoint_free); on failure
 * *ck holds nothing. */
int dc_checkpoint_read(const char *path, int n_expected, int max_rows,
                       const char *fingerprint, struct dc_checkpoint *ck, char *err);
void dc_checkpoint_free(struct dc_checkpoint *ck);

#endif /* DCONE_IO_CHECKPOINT_H */
