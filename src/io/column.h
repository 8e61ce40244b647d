/* Named columns of per-particle values (src/io/column.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_COLUMN_H
#define DCONE_IO_COLUMN_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * An extra column of a table: steps.csv's further per-step quantities, or a
 * snapshot's per-particle quantities.  v has one value per row (per step,
 * per particle).  Names are non-empty and contain no whitespace, commas or
 * quotes. */
struct dc_column {
	const char *name;
	const double *v;
};

/* 1 if name is usable as a column name (the rule above), else 0. */
int dc_column_name_ok(const char *name);

#endif /* DCONE_IO_COLUMN_H */
