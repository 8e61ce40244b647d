/* Reading CSV tables (src/io/table_csv.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_TABLE_CSV_H
#define DCONE_IO_TABLE_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/*
 * A comma-separated table with a header line (sweep.csv): fields as text,
 * RFC 4180 quoting ("a, b" and "" for a quote), \n or \r\n line ends.  Every
 * line must have as many fields as the header, and a record (with its
 * quoted line breaks) holds at most DC_CSV_RECORD_MAX bytes. */
enum { DC_CSV_RECORD_MAX = 1 << 20 };
struct dc_csv_table {
	int ncol, nrow;
	char **name;           /* ncol */
	char **cell;           /* nrow * ncol, row-major: row r, column c at r * ncol + c */
};
int dc_csv_table_read(const char *path, struct dc_csv_table *t, char *err);
void dc_csv_table_free(struct dc_csv_table *t);
/* Index of the column name, or -1. */
int dc_csv_table_column(const struct dc_csv_table *t, const char *name);

#endif /* DCONE_IO_TABLE_CSV_H */
