/* steps.csv: one row per load step.  The column table below is the one list
 * of the per-step record's columns; the writer, the reader and the
 * checkpoint's row format all come from it. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "io/atomic.h"
#include "io/checkpoint.h"
#include "io/column.h"
#include "io/input.h"
#include "dcone/observe.h"
#include "io/steps_csv.h"

#define STEP_COL(field, type, unit, doc, trailing) \
	{ #field, unit, doc, type, offsetof(struct dc_step, field), trailing, 0 }
#define STEP_COL_OPTIONAL(field, unit, doc) \
	{ #field, unit, doc, DC_COL_DOUBLE, offsetof(struct dc_step, field), 0, 1 }

enum { DC_TERMS_FIRST = 3 };

static const struct dc_step_column COLUMNS[] = {
	STEP_COL(step, DC_COL_INT, "", "load step, 0 is the flat sheet", 0),
	STEP_COL(eps, DC_COL_DOUBLE, "", "confinement eps = d / (R_r - R_c)", 0),
	STEP_COL(d, DC_COL_DOUBLE, "mm", "height of the clamp above the ring's plane of contact", 0),
	STEP_COL(force, DC_COL_DOUBLE, "N", "reaction on the clamp, dE/dd", 0),
	/* the energy terms' columns E_NAME (dcone/terms.h); those of terms
	 * added after the first DC_TERMS_FIRST (stretch, bend, contact) may
	 * be absent from a file written before them, which reads as NAN */
#define TERM_COL(name, title) \
	{ "E_" #name, "mJ", title, DC_COL_DOUBLE, offsetof(struct dc_step, E_##name), 0, \
	  (int)DC_TERM_##name >= (int)DC_TERMS_FIRST },
	DC_TERMS(TERM_COL)
#undef TERM_COL
	STEP_COL(n_contact, DC_COL_INT, "", "particles touching the ring", 0),
	STEP_COL(max_penetration, DC_COL_DOUBLE, "mm", "largest penetration into the ring", 0),
	STEP_COL(residual, DC_COL_DOUBLE, "N", "largest force on a free particle at the end", 0),
	STEP_COL(iterations, DC_COL_INT, "", "minimizer iterations (damped: MD steps since the previous row)", 0),
	STEP_COL(converged, DC_COL_INT, "", "1 if the minimizer met ftol, else 0 (damped: 1 while the dynamics stays finite)", 0),
	STEP_COL(stable, DC_COL_INT, "", "1 Hessian positive definite, 0 not, -1 unknown", 0),
	STEP_COL(n_shifted, DC_COL_INT, "", "Newton iterations with a shifted Hessian", 0),
	STEP_COL_OPTIONAL(eps_unstable, "", "at a snap: eps at which the previous step's branch was lost (nan elsewhere)"),
	STEP_COL(E_kin, DC_COL_DOUBLE, "mJ", "kinetic energy of the free particles (0 quasi-static)", 0),
	STEP_COL(time, DC_COL_DOUBLE, "ms", "MD time since the start (0 quasi-static)", 0),
	/* wall time differs between runs: last, so comparisons can cut it */
	STEP_COL(seconds, DC_COL_DOUBLE, "s", "wall time of the step", 1),
};
enum { NCOL = sizeof COLUMNS / sizeof COLUMNS[0] };

unsigned long long dc_steps_csv_max_bytes(int max_rows)
{
	return DC_CSV_HEADER_MAX +
	       (unsigned long long)max_rows * (NCOL + DC_OBS_NCOL) * DC_CSV_FIELD_MAX;
}

const struct dc_step_column *dc_step_columns(int *ncol)
{
	if (ncol)
		*ncol = NCOL;
	return COLUMNS;
}

/* ---- writing ------------------------------------------------------------ */

static int check_extra(const char *name, const struct dc_column *extra,
                       int nextra, int nrows, char *err)
{
	if (nextra < 0 || (nextra > 0 && !extra)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d extra columns but "
			         "no table", name, nextra);
		return DC_EINVAL;
	}
	for (int c = 0; c < nextra; c++) {
		const char *nm = extra[c].name;
		if (!dc_column_name_ok(nm)) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: extra column %d has "
				         "name '%s' (needs a non-empty name without "
				         "whitespace, commas or quotes)", name, c + 1,
				         nm ? nm : "(null)");
			return DC_EINVAL;
		}
		int dup = 0;
		for (int k = 0; k < NCOL; k++)
			dup |= strcmp(COLUMNS[k].name, nm) == 0;
		for (int k = 0; k < c; k++)
			dup |= strcmp(extra[k].name, nm) == 0;
		if (dup) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: column '%s' given "
				         "twice", name, nm);
			return DC_EINVAL;
		}
		if (nrows > 0 && !extra[c].v) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: extra column '%s' "
				         "has no values", name, nm);
			return DC_EINVAL;
		}
	}
	return DC_OK;
}

static int put_field(FILE *f, const struct dc_step_column *c,
                     const struct dc_step *row, int first)
{
	const char *p = (const char *)row + c->offset;
	const char *sep = first ? "" : ",";
	if (c->type == DC_COL_INT) {
		int v;
		memcpy(&v, p, sizeof v);
		return fprintf(f, "%s%d", sep, v);
	}
	double v;
	memcpy(&v, p, sizeof v);
	return fprintf(f, "%s%.17g", sep, v);
}

int dc_steps_csv_fwrite(FILE *f, const char *name, const struct dc_step *rows,
                        int nrows, const struct dc_column *extra, int nextra,
                        char *err)
{
	if (nrows < 0 || (nrows > 0 && !rows)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d rows but no table",
			         name, nrows);
		return DC_EINVAL;
	}
	int rc = check_extra(name, extra, nextra, nrows, err);
	if (rc != DC_OK)
		return rc;
	/* header, then rows; pass 0 writes the leading table columns, then the
	 * extras, pass 1 the trailing ones */
	for (int r = -1; r < nrows; r++) {
		int first = 1;
		for (int pass = 0; pass < 2; pass++) {
			for (int k = 0; k < NCOL; k++) {
				if (COLUMNS[k].trailing != pass)
					continue;
				int w = r < 0 ? fprintf(f, "%s%s", first ? "" : ",", COLUMNS[k].name)
				              : put_field(f, &COLUMNS[k], &rows[r], first);
				if (w < 0)
					return dc_io_errno(err, "cannot write", name);
				first = 0;
			}
			if (pass == 1)
				break;
			for (int c = 0; c < nextra; c++) {
				int w = r < 0 ? fprintf(f, "%s%s", first ? "" : ",", extra[c].name)
				              : fprintf(f, "%s%.17g", first ? "" : ",", extra[c].v[r]);
				if (w < 0)
					return dc_io_errno(err, "cannot write", name);
				first = 0;
			}
		}
		if (fputc('\n', f) == EOF)
			return dc_io_errno(err, "cannot write", name);
	}
	return DC_OK;
}

struct csv_ctx {
	const struct dc_step *rows;
	int nrows;
	const struct dc_column *extra;
	int nextra;
};

static int write_csv(FILE *f, const char *path, void *ctx, char *err)
{
	const struct csv_ctx *c = ctx;
	return dc_steps_csv_fwrite(f, path, c->rows, c->nrows, c->extra, c->nextra,
	                           err);
}

int dc_steps_csv_write(const char *path, const struct dc_step *rows, int nrows,
                       const struct dc_column *extra, int nextra, char *err)
{
	struct csv_ctx c = { rows, nrows, extra, nextra };
	/* check the arguments before creating anything */
	if (nrows < 0 || (nrows > 0 && !rows)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d rows but no table",
			         path, nrows);
		return DC_EINVAL;
	}
	int rc = check_extra(path, extra, nextra, nrows, err);
	if (rc != DC_OK)
		return rc;
	return dc_atomic_write(path, write_csv, &c, err);
}

/* ---- reading ------------------------------------------------------------ */

void dc_steps_extra_free(struct dc_steps_extra *e)
{
	if (!e)
		return;
	for (int c = 0; c < e->ncol; c++)
		free(e->name[c]);
	free(e->name);
	free(e->v);
	e->ncol = 0;
	e->name = NULL;
	e->v = NULL;
}

/* Splits line in place at its nf - 1 commas into nf fields. */
static void split_commas(char *line, char **field, int nf)
{
	char *p = line;
	for (int j = 0; j < nf; j++) {
		field[j] = p;
		char *q = strchr(p, ',');
		if (!q)
			break;
		*q = '\0';
		p = q + 1;
	}
}

static void chomp(char *s, size_t *len)
{
	while (*len > 0 && s[*len - 1] == '\r')
		s[--*len] = '\0';
}

/* Field-level parse: the whole field must be the number. */
static int parse_double(const char *s, double *v)
{
	if (!*s)
		return 0;
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	/* ERANGE on underflow still gives the nearest value (a subnormal or 0),
	 * which is what %.17g wrote; overflow cannot come from %.17g */
	return *end == '\0' && end != s && !(errno == ERANGE && isinf(*v));
}

static int parse_int(const char *s, int *v)
{
	if (!*s)
		return 0;
	char *end;
	errno = 0;
	long l = strtol(s, &end, 10);
	if (*end != '\0' || end == s || errno == ERANGE || l < INT_MIN || l > INT_MAX)
		return 0;
	*v = (int)l;
	return 1;
}

struct csv_reader {
	const char *path;
	FILE *f;
	char *line;
	size_t cap;
	long lineno;
	char **field;       /* ncol_file + 1 */
	int *map;           /* ncol_file: table column, or -1 - extra index, or INT_MIN to skip */
	int ncol_file;
	struct dc_step *rows;
	int nrows, cap_rows;
	int max_rows;       /* < 0: no bound */
	double *xv;         /* extra values row by row: nextra per row */
	int nextra;
	char **xname;
};

static int header(struct csv_reader *R, char *err)
{
	size_t len;
	int g = dc_io_read_line(R->f, R->path, 1, DC_CSV_HEADER_MAX, &R->line, &R->cap, &len, err);
	if (g < 0)
		return -g;
	if (g == 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s is empty: no header line", R->path);
		return DC_EIO;
	}
	R->lineno = 1;
	chomp(R->line, &len);
	int nf = 1;
	for (const char *p = R->line; *p; p++)
		nf += *p == ',';
	R->ncol_file = nf;
	R->field = malloc((size_t)(nf + 1) * sizeof *R->field);
	R->map = malloc((size_t)nf * sizeof *R->map);
	R->xname = calloc((size_t)nf, sizeof *R->xname);
	if (!R->field || !R->map || !R->xname) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory reading %s", R->path);
		return DC_ENOMEM;
	}
	split_commas(R->line, R->field, nf);
	int seen[NCOL] = { 0 };
	for (int j = 0; j < nf; j++) {
		const char *nm = R->field[j];
		if (!*nm) {
			if (err)
				snprintf(err, DC_ERRLEN, "%s line 1: column %d of the header has "
				         "no name", R->path, j + 1);
			return DC_EIO;
		}
		for (int k = 0; k < j; k++) {
			if (strcmp(R->field[k], nm) == 0) {
				char shown[80];
				if (err)
					snprintf(err, DC_ERRLEN, "%s line 1: column '%s' appears "
					         "twice in the header (columns %d and %d)", R->path,
					         dc_escape(shown, sizeof shown, nm), k + 1, j + 1);
				return DC_EIO;
			}
		}
		int k = 0;
		while (k < NCOL && strcmp(COLUMNS[k].name, nm) != 0)
			k++;
		if (k < NCOL) {
			seen[k] = 1;
			R->map[j] = k;
		} else {
			R->xname[R->nextra] = strdup(nm);
			if (!R->xname[R->nextra]) {
				if (err)
					snprintf(err, DC_ERRLEN, "out of memory reading %s", R->path);
				return DC_ENOMEM;
			}
			R->map[j] = -1 - R->nextra;
			R->nextra++;
		}
	}
	for (int k = 0; k < NCOL; k++) {
		if (!seen[k] && !COLUMNS[k].optional) {
			if (err)
				snprintf(err, DC_ERRLEN, "%s line 1: the header has no column "
				         "'%s' (is this a dcone steps.csv?)", R->path,
				         COLUMNS[k].name);
			return DC_EIO;
		}
	}
	return DC_OK;
}

static int grow(struct csv_reader *R, char *err)
{
	if (R->nrows < R->cap_rows)
		return DC_OK;
	if (R->max_rows >= 0 && R->nrows >= R->max_rows) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s line %ld: more than %d rows, the steps 0 to %d of "
			         "the run", R->path, R->lineno, R->max_rows, R->max_rows - 1);
		return DC_EIO;
	}
	if (R->cap_rows > INT_MAX / 2) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s: too many rows", R->path);
		return DC_EIO;
	}
	int cap = R->cap_rows ? 2 * R->cap_rows : 64;
	if (R->max_rows >= 0 && cap > R->max_rows)
		cap = R->max_rows;
	struct dc_step *rows = realloc(R->rows, (size_t)cap * sizeof *rows);
	if (!rows)
		goto oom;
	R->rows = rows;
	if (R->nextra) {
		double *xv = realloc(R->xv, (size_t)cap * (size_t)R->nextra * sizeof *xv);
		if (!xv)
			goto oom;
		R->xv = xv;
	}
	R->cap_rows = cap;
	return DC_OK;
oom:
	if (err)
		snprintf(err, DC_ERRLEN, "out of memory reading %s", R->path);
	return DC_ENOMEM;
}

static int data_line(struct csv_reader *R, char *err)
{
	int rc = grow(R, err);
	if (rc != DC_OK)
		return rc;
	int nf = 1;
	for (const char *p = R->line; *p; p++)
		nf += *p == ',';
	if (nf != R->ncol_file) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s line %ld has %d fields, the header has "
			         "%d columns", R->path, R->lineno, nf, R->ncol_file);
		return DC_EIO;
	}
	split_commas(R->line, R->field, nf);
	struct dc_step *row = &R->rows[R->nrows];
	memset(row, 0, sizeof *row);
	for (int k = 0; k < NCOL; k++)
		if (COLUMNS[k].optional) {
			const double nan = NAN;
			memcpy((char *)row + COLUMNS[k].offset, &nan, sizeof nan);
		}
	for (int j = 0; j < nf; j++) {
		const char *s = R->field[j];
		int k = R->map[j];
		int ok;
		if (k >= 0) {
			char *p = (char *)row + COLUMNS[k].offset;
			if (COLUMNS[k].type == DC_COL_INT) {
				int v = 0;
				ok = parse_int(s, &v);
				memcpy(p, &v, sizeof v);
			} else {
				double v = 0;
				ok = parse_double(s, &v);
				memcpy(p, &v, sizeof v);
			}
		} else {
			double v = 0;
			ok = parse_double(s, &v);
			R->xv[(size_t)R->nrows * (size_t)R->nextra + (size_t)(-1 - k)] = v;
		}
		if (!ok) {
			char shown[56];
			if (err)
				snprintf(err, DC_ERRLEN, "%s line %ld, column '%s': '%s' is "
				         "not %s", R->path, R->lineno,
				         k >= 0 ? COLUMNS[k].name : R->xname[-1 - k],
				         dc_escape(shown, sizeof shown, s),
				         k >= 0 && COLUMNS[k].type == DC_COL_INT ? "an integer"
				                                                 : "a number");
			return DC_EIO;
		}
	}
	R->nrows++;
	return DC_OK;
}

static int read_all(struct csv_reader *R, char *err)
{
	int rc = header(R, err);
	if (rc != DC_OK)
		return rc;
	/* a field holds at most DC_CSV_FIELD_MAX bytes with its comma */
	const size_t max = (size_t)R->ncol_file * DC_CSV_FIELD_MAX;
	size_t len;
	int g;
	while ((g = dc_io_read_line(R->f, R->path, R->lineno + 1, max, &R->line, &R->cap, &len,
	                            err)) > 0) {
		R->lineno++;
		chomp(R->line, &len);
		if (len == 0) {
			if (err)
				snprintf(err, DC_ERRLEN, "%s line %ld is empty", R->path,
				         R->lineno);
			return DC_EIO;
		}
		rc = data_line(R, err);
		if (rc != DC_OK)
			return rc;
	}
	return -g;
}

int dc_steps_csv_read(const char *path, int max_rows, struct dc_step **rows, int *nrows,
                      struct dc_steps_extra *extra, char *err)
{
	*rows = NULL;
	*nrows = 0;
	if (extra) {
		extra->ncol = 0;
		extra->name = NULL;
		extra->v = NULL;
	}
	struct csv_reader R = { .path = path, .max_rows = max_rows };
	int rc = dc_io_open_input(path, &R.f, NULL, err);
	if (rc != DC_OK)
		return rc;
	rc = read_all(&R, err);
	if (fclose(R.f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot close", path);
	free(R.line);
	free(R.field);
	free(R.map);
	if (rc == DC_OK && extra && R.nextra) {
		/* row-major while reading, column-major for the caller */
		size_t nr = (size_t)R.nrows, nx = (size_t)R.nextra;
		double *v = malloc((nr ? nr : 1) * nx * sizeof *v);
		if (!v) {
			if (err)
				snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
			rc = DC_ENOMEM;
		} else {
			for (size_t r = 0; r < nr; r++)
				for (size_t c = 0; c < nx; c++)
					v[c * nr + r] = R.xv[r * nx + c];
			extra->ncol = R.nextra;
			extra->name = R.xname;
			extra->v = v;
			R.xname = NULL;
		}
	}
	if (R.xname)
		for (int c = 0; c < R.nextra; c++)
			free(R.xname[c]);
	free(R.xname);
	free(R.xv);
	if (rc != DC_OK) {
		free(R.rows);
		return rc;
	}
	*rows = R.rows;
	*nrows = R.nrows;
	return DC_OK;
}
