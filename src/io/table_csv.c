/* CSV tables with a header, fields as text (io.h): what dcone fit reads
 * sweep.csv with. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "io/input.h"
#include "io/table_csv.h"

struct buf {
	char *s;
	size_t n, cap;
};

static int buf_put(struct buf *b, char c)
{
	if (b->n + 1 >= b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 64;
		char *s = realloc(b->s, cap);
		if (!s)
			return 0;
		b->s = s;
		b->cap = cap;
	}
	b->s[b->n++] = c;
	b->s[b->n] = '\0';
	return 1;
}

struct fields {
	int n, cap;
	char **v;
};

static int fields_push(struct fields *f, struct buf *b)
{
	if (f->n == f->cap) {
		int cap = f->cap ? 2 * f->cap : 16;
		char **v = realloc(f->v, (size_t)cap * sizeof *v);
		if (!v)
			return 0;
		f->v = v;
		f->cap = cap;
	}
	f->v[f->n] = b->s ? b->s : calloc(1, 1);
	if (!f->v[f->n])
		return 0;
	f->n++;
	memset(b, 0, sizeof *b);
	return 1;
}

/* Reads one record into *rec; *got = 0 at the end of the file. */
static int read_record(FILE *fp, const char *path, long *line, struct fields *rec, int *got,
                       char *err)
{
	struct buf b = { 0 };
	int c, quoted = 0, any = 0, start_line;
	size_t bytes = 0;
	rec->n = 0;
	*got = 0;
	start_line = (int)++*line;
	for (;;) {
		c = fgetc(fp);
		if (c != EOF && ++bytes > DC_CSV_RECORD_MAX) {
			free(b.s);
			snprintf(err, DC_ERRLEN, "%.300s line %d: a record longer than %d bytes, the "
			         "most a line of a table holds", path, start_line, DC_CSV_RECORD_MAX);
			return DC_EIO;
		}
		if (c == EOF) {
			if (quoted) {
				free(b.s);
				snprintf(err, DC_ERRLEN, "%.300s line %d: a quoted field does not end", path,
				         start_line);
				return DC_EIO;
			}
			if (!any) {
				free(b.s);
				return DC_OK;
			}
			break;
		}
		any = 1;
		if (quoted) {
			if (c == '"') {
				int d = fgetc(fp);
				if (d == '"') {
					if (!buf_put(&b, '"'))
						goto nomem;
					continue;
				}
				quoted = 0;
				if (d == EOF)
					break;
				c = d;
			} else {
				if (c == '\n')
					++*line;
				if (!buf_put(&b, (char)c))
					goto nomem;
				continue;
			}
		}
		if (c == '"' && b.n == 0) {
			quoted = 1;
		} else if (c == ',') {
			if (!fields_push(rec, &b))
				goto nomem;
		} else if (c == '\n') {
			break;
		} else if (c != '\r') {
			if (!buf_put(&b, (char)c))
				goto nomem;
		}
	}
	if (!fields_push(rec, &b))
		goto nomem;
	*got = 1;
	return DC_OK;
nomem:
	free(b.s);
	snprintf(err, DC_ERRLEN, "out of memory reading %.300s", path);
	return DC_ENOMEM;
}

void dc_csv_table_free(struct dc_csv_table *t)
{
	for (int c = 0; c < t->ncol; c++)
		free(t->name ? t->name[c] : NULL);
	for (long i = 0; t->cell && i < (long)t->nrow * t->ncol; i++)
		free(t->cell[i]);
	free(t->name);
	free(t->cell);
	memset(t, 0, sizeof *t);
}

int dc_csv_table_read(const char *path, struct dc_csv_table *t, char *err)
{
	struct fields rec = { 0 };
	long line = 0;
	int got, rc, cap = 0;

	memset(t, 0, sizeof *t);
	FILE *fp;
	rc = dc_io_open_input(path, &fp, NULL, err);
	if (rc != DC_OK)
		return rc;
	rc = read_record(fp, path, &line, &rec, &got, err);
	if (rc == DC_OK && !got) {
		snprintf(err, DC_ERRLEN, "%.300s is empty: expected a header line", path);
		rc = DC_EIO;
	}
	if (rc == DC_OK) {
		t->ncol = rec.n;
		t->name = rec.v;
		memset(&rec, 0, sizeof rec);
	}
	while (rc == DC_OK) {
		rc = read_record(fp, path, &line, &rec, &got, err);
		if (rc != DC_OK || !got)
			break;
		if (rec.n != t->ncol) {
			snprintf(err, DC_ERRLEN, "%.300s line %ld: %d fields, the header has %d", path,
			         line, rec.n, t->ncol);
			rc = DC_EIO;
			break;
		}
		if (t->nrow == cap) {
			cap = cap ? 2 * cap : 16;
			char **cell = realloc(t->cell, (size_t)cap * (size_t)t->ncol * sizeof *cell);
			if (!cell) {
				snprintf(err, DC_ERRLEN, "out of memory reading %.300s", path);
				rc = DC_ENOMEM;
				break;
			}
			t->cell = cell;
		}
		memcpy(t->cell + (size_t)t->nrow * (size_t)t->ncol, rec.v, (size_t)t->ncol * sizeof *rec.v);
		t->nrow++;
		rec.n = 0;
	}
	for (int i = 0; i < rec.n; i++)
		free(rec.v[i]);
	free(rec.v);
	if (rc == DC_OK && ferror(fp))
		rc = dc_io_errno(err, "cannot read", path);
	fclose(fp);
	if (rc != DC_OK)
		dc_csv_table_free(t);
	return rc;
}

int dc_csv_table_column(const struct dc_csv_table *t, const char *name)
{
	for (int c = 0; c < t->ncol; c++)
		if (strcmp(t->name[c], name) == 0)
			return c;
	return -1;
}
