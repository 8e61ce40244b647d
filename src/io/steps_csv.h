/* steps.csv, one row per load step (src/io/steps_csv.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_STEPS_CSV_H
#define DCONE_IO_STEPS_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "io/checkpoint.h"
#include "io/column.h"

/*
 * One header line, then one line per load step.  The columns are those of
 * dc_step_columns() in table order, except that the caller's extra columns
 * are inserted before the trailing ones (only "seconds", the wall time,
 * which differs from run to run, so comparisons can cut the last column).
 * A new per-step quantity is added either as a field of struct dc_step and
 * one row of the table in src/io/steps_csv.c (it then also goes into
 * checkpoints), or as an extra column the caller passes. */

enum dc_col_type { DC_COL_INT, DC_COL_DOUBLE };

struct dc_step_column {
	const char *name;      /* header name */
	const char *unit;      /* "mm", "N", ...; "" for a pure number */
	const char *doc;       /* one line for docs and help */
	enum dc_col_type type; /* int or double field */
	size_t offset;         /* offsetof(struct dc_step, field) */
	int trailing;          /* 1: written after the extra columns */
	int optional;          /* 1: a file without it reads as NAN, or -1 for an
	                          integer column (added later) */
};

/* The columns of struct dc_step, in file order; *ncol gets their count. */
const struct dc_step_column *dc_step_columns(int *ncol);

int dc_steps_csv_write(const char *path, const struct dc_step *rows, int nrows,
                       const struct dc_column *extra, int nextra, char *err);
/* The same text to an open stream (name is used in messages). */
int dc_steps_csv_fwrite(FILE *f, const char *name, const struct dc_step *rows,
                        int nrows, const struct dc_column *extra, int nextra,
                        char *err);

/* Columns of a steps.csv that are not fields of struct dc_step. */
struct dc_steps_extra {
	int ncol;
	char **name;           /* ncol */
	double *v;             /* ncol * nrows: column c of row r at v[c * nrows + r] */
};

/* The bounds of the CSV readers (steps.csv, cones.csv): a header line of
 * at most DC_CSV_HEADER_MAX bytes, and DC_CSV_FIELD_MAX bytes per column
 * of a data line (the longest number %.17g writes, '-2.2250738585072014e-308',
 * is 24 characters; 32 leaves room for a comma and padding). */
enum { DC_CSV_HEADER_MAX = 65536, DC_CSV_FIELD_MAX = 32 };
/* The most bytes a run's steps.csv (its dc_step columns and the
 * DC_OBS_NCOL observables) and cones.csv (DC_OBS_CONE_CAP arcs a step, 9
 * fields each) of max_rows steps hold within those bounds. */
unsigned long long dc_steps_csv_max_bytes(int max_rows);
unsigned long long dc_cones_csv_max_bytes(int max_rows);

/* Reads a steps.csv: the header must name every column of
 * dc_step_columns() exactly once (in any order); every line must have as
 * many fields as the header, each a number (an integer for the int
 * columns), and there are at most max_rows lines (< 0: any number; a
 * run's steps.csv holds at most steps + 1).  *rows (malloc'd, free()) gets
 * *nrows rows.  Other columns go to *extra if extra is not NULL (free with
 * dc_steps_extra_free), and are otherwise skipped.  Errors name the file,
 * line and column. */
int dc_steps_csv_read(const char *path, int max_rows, struct dc_step **rows, int *nrows,
                      struct dc_steps_extra *extra, char *err);
void dc_steps_extra_free(struct dc_steps_extra *e);

#endif /* DCONE_IO_STEPS_CSV_H */
