/* Snapshots as LAMMPS text dumps ("dump custom" layout), which OVITO and
 * LAMMPS's read_dump open, and a reader for dumps written by dcone or by
 * LAMMPS.  Layout of one frame:
 *   ITEM: TIMESTEP
 *   120
 *   ITEM: NUMBER OF ATOMS
 *   n
 *   ITEM: BOX BOUNDS ff ff ff          (triclinic: "xy xz yz ff ff ff")
 *   xlo xhi                            (triclinic: the bounding box, + tilt)
 *   ylo yhi
 *   zlo zhi
 *   ITEM: ATOMS id type x y z ...
 *   one line per atom
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "io/atomic.h"
#include "io/column.h"
#include "io/dump.h"
#include "io/input.h"

/* ---- writing ------------------------------------------------------------ */

void dc_dump_bounds(int n, const double *x, double margin, double box[6])
{
	for (int a = 0; a < 3; a++) {
		box[2 * a] = n > 0 ? INFINITY : 0.0;
		box[2 * a + 1] = n > 0 ? -INFINITY : 0.0;
	}
	for (int i = 0; i < n; i++) {
		for (int a = 0; a < 3; a++) {
			box[2 * a] = fmin(box[2 * a], x[3 * i + a]);
			box[2 * a + 1] = fmax(box[2 * a + 1], x[3 * i + a]);
		}
	}
	for (int a = 0; a < 3; a++) {
		if (!(box[2 * a] <= box[2 * a + 1])) { /* every coordinate NaN */
			box[2 * a] = 0.0;
			box[2 * a + 1] = 0.0;
		}
		box[2 * a] -= margin;
		box[2 * a + 1] += margin;
	}
}

static void default_box(int n, const double *x, double box[6])
{
	dc_dump_bounds(n, x, 0.0, box);
	double L = 0.0;
	for (int a = 0; a < 3; a++)
		L = fmax(L, box[2 * a + 1] - box[2 * a]);
	double m = fmax(0.05 * L, 1e-3);
	for (int a = 0; a < 3; a++) {
		box[2 * a] -= m;
		box[2 * a + 1] += m;
	}
}

static const char *const BUILTIN[] = { "id", "type", "x", "y", "z" };
enum { NBUILTIN = sizeof BUILTIN / sizeof BUILTIN[0] };

int dc_dump_check_frame(const char *name, int n, const double *x,
                        const struct dc_column *cols, int ncols, char *err)
{
	if (n < 0 || (n > 0 && !x)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d particles but no "
			         "positions", name, n);
		return DC_EINVAL;
	}
	if (ncols < 0 || (ncols > 0 && !cols)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d columns but no "
			         "table", name, ncols);
		return DC_EINVAL;
	}
	for (int c = 0; c < ncols; c++) {
		const char *nm = cols[c].name;
		if (!dc_column_name_ok(nm)) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: column %d has name "
				         "'%s' (needs a non-empty name without whitespace, "
				         "commas or quotes)", name, c + 1, nm ? nm : "(null)");
			return DC_EINVAL;
		}
		int dup = 0;
		for (int k = 0; k < NBUILTIN; k++)
			dup |= strcmp(BUILTIN[k], nm) == 0;
		for (int k = 0; k < c; k++)
			dup |= strcmp(cols[k].name, nm) == 0;
		if (dup) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: column '%s' given "
				         "twice", name, nm);
			return DC_EINVAL;
		}
		if (n > 0 && !cols[c].v) {
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: column '%s' has no "
				         "values", name, nm);
			return DC_EINVAL;
		}
	}
	return DC_OK;
}

int dc_dump_fwrite(FILE *f, const char *name, long timestep, int n,
                   const double *x, const unsigned char *fixed,
                   const double *box, const struct dc_column *cols, int ncols,
                   char *err)
{
	int rc = dc_dump_check_frame(name, n, x, cols, ncols, err);
	if (rc != DC_OK)
		return rc;
	double b[6];
	if (box)
		memcpy(b, box, sizeof b);
	else
		default_box(n, x, b);
	if (fprintf(f, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%d\n"
	            "ITEM: BOX BOUNDS ff ff ff\n%.17g %.17g\n%.17g %.17g\n"
	            "%.17g %.17g\nITEM: ATOMS id type x y z",
	            timestep, n, b[0], b[1], b[2], b[3], b[4], b[5]) < 0)
		return dc_io_errno(err, "cannot write", name);
	for (int c = 0; c < ncols; c++)
		if (fprintf(f, " %s", cols[c].name) < 0)
			return dc_io_errno(err, "cannot write", name);
	if (fputc('\n', f) == EOF)
		return dc_io_errno(err, "cannot write", name);
	for (int i = 0; i < n; i++) {
		int type = fixed && fixed[i] ? 2 : 1;
		if (fprintf(f, "%d %d %.17g %.17g %.17g", i + 1, type, x[3 * i],
		            x[3 * i + 1], x[3 * i + 2]) < 0)
			return dc_io_errno(err, "cannot write", name);
		for (int c = 0; c < ncols; c++)
			if (fprintf(f, " %.17g", cols[c].v[i]) < 0)
				return dc_io_errno(err, "cannot write", name);
		if (fputc('\n', f) == EOF)
			return dc_io_errno(err, "cannot write", name);
	}
	return DC_OK;
}

struct frame_ctx {
	long timestep;
	int n;
	const double *x;
	const unsigned char *fixed;
	const double *box;
	const struct dc_column *cols;
	int ncols;
};

static int write_frame(FILE *f, const char *path, void *ctx, char *err)
{
	const struct frame_ctx *c = ctx;
	return dc_dump_fwrite(f, path, c->timestep, c->n, c->x, c->fixed, c->box,
	                      c->cols, c->ncols, err);
}

int dc_dump_write(const char *path, long timestep, int n, const double *x,
                  const unsigned char *fixed, const double *box,
                  const struct dc_column *cols, int ncols, char *err)
{
	int rc = dc_dump_check_frame(path, n, x, cols, ncols, err);
	if (rc != DC_OK)
		return rc;
	struct frame_ctx c = { timestep, n, x, fixed, box, cols, ncols };
	return dc_atomic_write(path, write_frame, &c, err);
}

int dc_snapshot_path(char *buf, size_t len, const char *dir, int step, char *err)
{
	if (step < 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "snapshot of step %d: steps start at 0",
			         step);
		return DC_EINVAL;
	}
	int w = snprintf(buf, len, "%s/snapshots/step_%06d.dump", dir, step);
	if (w < 0 || (size_t)w >= len) {
		if (err)
			snprintf(err, DC_ERRLEN, "snapshot path %s/snapshots/step_%06d.dump "
			         "is longer than %zu bytes", dir, step, len ? len - 1 : 0);
		return DC_EINVAL;
	}
	return DC_OK;
}

int dc_snapshot_read(const char *dir, int step, int n, double max_coord, double *x,
                     char *err)
{
	char path[4200];
	struct dc_dump_frame *fr = NULL;
	int nfr = 0;
	const struct dc_dump_limits lim = { n, max_coord, step };
	int rc = dc_snapshot_path(path, sizeof path, dir, step, err);
	if (rc == DC_OK)
		rc = dc_dump_read_limited(path, &lim, &fr, &nfr, err);
	if (rc == DC_OK && (nfr < 1 || fr[0].n != n)) {
		snprintf(err, DC_ERRLEN, "%.300s does not hold the %d particles of the run", path, n);
		rc = DC_EIO;
	}
	if (rc == DC_OK)
		memcpy(x, fr[0].x, 3 * (size_t)n * sizeof *x);
	dc_dump_frames_free(fr, nfr);
	return rc;
}

/* ---- reading ------------------------------------------------------------ */

void dc_dump_frame_free(struct dc_dump_frame *fr)
{
	if (!fr)
		return;
	for (int c = 0; c < fr->ncol; c++)
		free(fr->name[c]);
	free(fr->name);
	free(fr->v);
	free(fr->id);
	free(fr->type);
	free(fr->x);
	memset(fr, 0, sizeof *fr);
}

void dc_dump_frames_free(struct dc_dump_frame *frames, int nframes)
{
	if (!frames)
		return;
	for (int k = 0; k < nframes; k++)
		dc_dump_frame_free(&frames[k]);
	free(frames);
}

struct rd {
	FILE *f;
	const char *name;
	long *line;
	const struct dc_dump_limits *lim;   /* never NULL */
	long long size;   /* of the file, if regular; -1 unknown (a stream) */
	size_t max;       /* longest line accepted now */
	char *buf;
	size_t cap;
	size_t len;
	char **tok;       /* tokens of the current line */
	int ntok, captok;
};

/* Reads the next line without its end-of-line and trailing blanks;
 * 1 got a line, 0 end of file, negative: minus the error (err filled). */
static int next_line(struct rd *R, char *err)
{
	int g = dc_io_read_line(R->f, R->name, *R->line + 1, R->max, &R->buf, &R->cap, &R->len,
	                        err);
	if (g <= 0)
		return g;
	++*R->line;
	while (R->len > 0 && (R->buf[R->len - 1] == '\r' || R->buf[R->len - 1] == ' ' ||
	                      R->buf[R->len - 1] == '\t'))
		R->buf[--R->len] = '\0';
	return 1;
}

/* Splits s in place at blanks into R->tok. */
static int tokenize(struct rd *R, char *s, char *err)
{
	R->ntok = 0;
	for (;;) {
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s)
			return DC_OK;
		if (R->ntok == R->captok) {
			int cap = R->captok ? 2 * R->captok : 16;
			char **t = realloc(R->tok, (size_t)cap * sizeof *t);
			if (!t) {
				if (err)
					snprintf(err, DC_ERRLEN, "out of memory reading %s", R->name);
				return DC_ENOMEM;
			}
			R->tok = t;
			R->captok = cap;
		}
		R->tok[R->ntok++] = s;
		while (*s && *s != ' ' && *s != '\t')
			s++;
		if (*s)
			*s++ = '\0';
	}
}

static int bad(struct rd *R, char *err, const char *what, const char *detail)
{
	char shown[80];
	if (err)
		snprintf(err, DC_ERRLEN, "%s line %ld: %s%s%s%s", R->name, *R->line,
		         what, detail ? " '" : "", detail ? dc_escape(shown, sizeof shown, detail) : "",
		         detail ? "'" : "");
	return DC_EIO;
}

/* A required line; end of file inside a frame is an error. */
static int need_line(struct rd *R, const char *what, char *err)
{
	int g = next_line(R, err);
	if (g < 0)
		return -g;
	if (g == 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s: ends at line %ld, in the middle of a "
			         "frame (expected %s)", R->name, *R->line, what);
		return DC_EIO;
	}
	return DC_OK;
}

static int parse_long(const char *s, long *v)
{
	char *end;
	errno = 0;
	*v = strtol(s, &end, 10);
	return end != s && *end == '\0' && errno != ERANGE;
}

static int parse_double(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return end != s && *end == '\0' && !(errno == ERANGE && isinf(*v));
}

static int parse_finite(const char *s, double *v)
{
	return parse_double(s, v) && isfinite(*v);
}

/* The value line after an ITEM line, as one long. */
static int item_long(struct rd *R, const char *item, long *v, char *err)
{
	char what[64];
	snprintf(what, sizeof what, "the value of ITEM: %s", item);
	int rc = need_line(R, what, err);
	if (rc != DC_OK)
		return rc;
	const char *s = R->buf;
	while (*s == ' ' || *s == '\t')
		s++;
	if (!parse_long(s, v)) {
		snprintf(what, sizeof what, "ITEM: %s must be followed by an integer, "
		         "not", item);
		return bad(R, err, what, R->buf);
	}
	return DC_OK;
}

static int expect_item(struct rd *R, const char *item, char *err)
{
	char what[64];
	snprintf(what, sizeof what, "ITEM: %s", item);
	int rc = need_line(R, what, err);
	if (rc != DC_OK)
		return rc;
	if (strcmp(R->buf, what) != 0) {
		snprintf(what, sizeof what, "expected ITEM: %s, found", item);
		return bad(R, err, what, R->buf);
	}
	return DC_OK;
}

static int box_lines(struct rd *R, struct dc_dump_frame *fr, char *err)
{
	/* "ITEM: BOX BOUNDS [xy xz yz] [flags...]" */
	int rc = tokenize(R, R->buf + strlen("ITEM: BOX BOUNDS"), err);
	if (rc != DC_OK)
		return rc;
	int t0 = 0;
	if (R->ntok >= 3 && strcmp(R->tok[0], "xy") == 0 &&
	    strcmp(R->tok[1], "xz") == 0 && strcmp(R->tok[2], "yz") == 0) {
		fr->triclinic = 1;
		t0 = 3;
	}
	fr->bounds[0] = '\0';
	for (int t = t0; t < R->ntok; t++) {
		size_t used = strlen(fr->bounds);
		snprintf(fr->bounds + used, sizeof fr->bounds - used, "%s%s",
		         t > t0 ? " " : "", R->tok[t]);
	}
	double lo[3], hi[3], tilt[3] = { 0, 0, 0 };
	const int want = fr->triclinic ? 3 : 2;
	for (int a = 0; a < 3; a++) {
		rc = need_line(R, "a line of box bounds", err);
		if (rc != DC_OK)
			return rc;
		rc = tokenize(R, R->buf, err);
		if (rc != DC_OK)
			return rc;
		if (R->ntok != want) {
			char what[80];
			snprintf(what, sizeof what, "box bounds need %d numbers per line, "
			         "found %d", want, R->ntok);
			return bad(R, err, what, NULL);
		}
		if (!parse_finite(R->tok[0], &lo[a]))
			return bad(R, err, "box bound is not a finite number:", R->tok[0]);
		if (!parse_finite(R->tok[1], &hi[a]))
			return bad(R, err, "box bound is not a finite number:", R->tok[1]);
		if (want == 3 && !parse_finite(R->tok[2], &tilt[a]))
			return bad(R, err, "tilt factor is not a finite number:", R->tok[2]);
	}
	if (fr->triclinic) {
		/* LAMMPS writes the bounding box of the tilted cell; undo that
		 * (LAMMPS manual, Howto triclinic) */
		const double xy = tilt[0], xz = tilt[1], yz = tilt[2];
		lo[0] -= fmin(fmin(0.0, xy), fmin(xz, xy + xz));
		hi[0] -= fmax(fmax(0.0, xy), fmax(xz, xy + xz));
		lo[1] -= fmin(0.0, yz);
		hi[1] -= fmax(0.0, yz);
	}
	for (int a = 0; a < 3; a++) {
		fr->box[2 * a] = lo[a];
		fr->box[2 * a + 1] = hi[a];
		fr->tilt[a] = tilt[a];
	}
	return DC_OK;
}

/* Coordinates: the first complete triple, in this order of preference. */
static const char *const COORDS[][3] = {
	{ "x", "y", "z" }, { "xu", "yu", "zu" },
	{ "xs", "ys", "zs" }, { "xsu", "ysu", "zsu" },
};
enum { NCOORDS = sizeof COORDS / sizeof COORDS[0] };

struct idrow {
	long id;
	int row;
};

static int cmp_idrow(const void *a, const void *b)
{
	const struct idrow *p = a, *q = b;
	return (p->id > q->id) - (p->id < q->id);
}

struct atoms_tmp {
	char *hdr;         /* copy of the ITEM: ATOMS names */
	char **col;        /* the names, pointers into hdr */
	int *map;          /* per file column: -1 id, -2 type, -3..-5 coordinate, >= 0 extra */
	size_t cap;        /* atoms the arrays below have room for */
	long *id;
	int *type;
	double *x;
	double *v;         /* row-major here: atom i's column c at v[i * ncol + c] */
	struct idrow *ord;
};

static void atoms_tmp_free(struct atoms_tmp *t)
{
	free(t->hdr);
	free(t->col);
	free(t->map);
	free(t->id);
	free(t->type);
	free(t->x);
	free(t->v);
	free(t->ord);
}

static int oom(struct rd *R, char *err)
{
	if (err)
		snprintf(err, DC_ERRLEN, "out of memory reading %s", R->name);
	return DC_ENOMEM;
}

/* Room for one more atom line: the arrays grow with the lines read, so a
 * header that announces more atoms than come costs no memory. */
static int atoms_grow(struct rd *R, struct atoms_tmp *t, size_t n, int ncol, char *err)
{
	size_t cap = t->cap ? 2 * t->cap : 1024;
	if (cap > n)
		cap = n;
	const size_t nv = ncol ? (size_t)ncol : 1;
	long *id = realloc(t->id, cap * sizeof *id);
	if (id)
		t->id = id;
	int *type = realloc(t->type, cap * sizeof *type);
	if (type)
		t->type = type;
	double *x = realloc(t->x, 3 * cap * sizeof *x);
	if (x)
		t->x = x;
	double *v = realloc(t->v, nv * cap * sizeof *v);
	if (v)
		t->v = v;
	struct idrow *ord = realloc(t->ord, cap * sizeof *ord);
	if (ord)
		t->ord = ord;
	if (!id || !type || !x || !v || !ord)
		return oom(R, err);
	t->cap = cap;
	return DC_OK;
}

/* Coordinate a (0..2) of an atom: finite, within the caller's bound. */
static int check_coord(struct rd *R, const char *name, double v, char *err)
{
	const double max = R->lim->max_coord;
	if (!isfinite(v) || (max > 0 && fabs(v) > max)) {
		if (err && !isfinite(v))
			snprintf(err, DC_ERRLEN, "%s line %ld: %s = %g is not finite", R->name,
			         *R->line, name, v);
		else if (err)
			snprintf(err, DC_ERRLEN, "%s line %ld: %s = %g mm is beyond %g mm, the bound "
			         "of a coordinate of this sheet (a million times its radius)",
			         R->name, *R->line, name, v, max);
		return DC_EIO;
	}
	return DC_OK;
}

static int atoms(struct rd *R, struct dc_dump_frame *fr, struct atoms_tmp *t,
                 long n_line, char *err)
{
	/* the column names outlive R->buf, which the atom lines reuse */
	t->hdr = strdup(R->buf + strlen("ITEM: ATOMS"));
	if (!t->hdr)
		return oom(R, err);
	int rc = tokenize(R, t->hdr, err);
	if (rc != DC_OK)
		return rc;
	const int nc = R->ntok;
	if (nc == 0)
		return bad(R, err, "ITEM: ATOMS names no columns", NULL);
	t->col = malloc((size_t)nc * sizeof *t->col);
	if (!t->col)
		return oom(R, err);
	memcpy(t->col, R->tok, (size_t)nc * sizeof *t->col);
	char **const col = t->col;
	t->map = malloc((size_t)nc * sizeof *t->map);
	char **names = calloc((size_t)nc, sizeof *names);
	if (!t->map || !names) {
		free(names);
		return oom(R, err);
	}
	int idcol = -1, typecol = -1, set = -1, cc[3] = { -1, -1, -1 };
	for (int j = 0; j < nc; j++) {
		for (int k = 0; k < j; k++)
			if (strcmp(col[k], col[j]) == 0) {
				free(names);
				return bad(R, err, "ITEM: ATOMS names a column twice:", col[j]);
			}
		if (strcmp(col[j], "id") == 0)
			idcol = j;
		else if (strcmp(col[j], "type") == 0)
			typecol = j;
	}
	for (int s = 0; s < NCOORDS && set < 0; s++) {
		int found[3] = { -1, -1, -1 };
		for (int j = 0; j < nc; j++)
			for (int a = 0; a < 3; a++)
				if (strcmp(col[j], COORDS[s][a]) == 0)
					found[a] = j;
		if (found[0] >= 0 && found[1] >= 0 && found[2] >= 0) {
			set = s;
			memcpy(cc, found, sizeof cc);
		}
	}
	if (set < 0) {
		free(names);
		return bad(R, err, "ITEM: ATOMS has no complete set of coordinates "
		           "(x y z, xu yu zu, xs ys zs or xsu ysu zsu)", NULL);
	}
	fr->ncol = 0;
	for (int j = 0; j < nc; j++) {
		if (j == idcol)
			t->map[j] = -1;
		else if (j == typecol)
			t->map[j] = -2;
		else if (j == cc[0] || j == cc[1] || j == cc[2])
			t->map[j] = j == cc[0] ? -3 : j == cc[1] ? -4 : -5;
		else {
			names[fr->ncol] = strdup(col[j]);
			if (!names[fr->ncol]) {
				for (int c = 0; c < fr->ncol; c++)
					free(names[c]);
				free(names);
				fr->ncol = 0;
				return oom(R, err);
			}
			t->map[j] = fr->ncol++;
		}
	}
	fr->name = names;
	const size_t n = (size_t)fr->n, n1 = n ? n : 1;
	const size_t ncol = (size_t)fr->ncol;
	/* what the rest of a regular file can hold: a line per atom, each of nc
	 * values of at least one character and a blank or newline after each
	 * (the last line may lack its newline) */
	if (R->size >= 0 && n > 0) {
		off_t pos = ftello(R->f);
		long long left = pos >= 0 && (long long)pos <= R->size ? R->size - (long long)pos : 0;
		if ((long long)n > (left + 1) / (2 * (long long)nc)) {
			if (err)
				snprintf(err, DC_ERRLEN, "%s line %ld: NUMBER OF ATOMS is %d, more than the "
				         "%lld bytes left in the file hold (an atom line of %d columns "
				         "takes at least %d bytes)", R->name, n_line, fr->n, left, nc,
				         2 * nc);
			return DC_EIO;
		}
	}
	R->max = (size_t)nc * DC_DUMP_COLUMN_MAX;
	const double *b = fr->box, xy = fr->tilt[0], xz = fr->tilt[1], yz = fr->tilt[2];
	const double lx = b[1] - b[0], ly = b[3] - b[2], lz = b[5] - b[4];

	for (size_t i = 0; i < n; i++) {
		if (i == t->cap && (rc = atoms_grow(R, t, n, fr->ncol, err)) != DC_OK)
			return rc;
		rc = need_line(R, "an atom line", err);
		if (rc != DC_OK)
			return rc;
		if (strncmp(R->buf, "ITEM:", 5) == 0) {
			char what[96];
			snprintf(what, sizeof what, "found an ITEM line after %zu of the "
			         "%d atoms:", i, fr->n);
			return bad(R, err, what, R->buf);
		}
		rc = tokenize(R, R->buf, err);
		if (rc != DC_OK)
			return rc;
		if (R->ntok != nc) {
			char what[96];
			snprintf(what, sizeof what, "atom line has %d values, ITEM: ATOMS "
			         "names %d columns", R->ntok, nc);
			return bad(R, err, what, NULL);
		}
		t->id[i] = (long)i + 1;
		t->type[i] = 1;
		double *p = &t->x[3 * i];
		for (int j = 0; j < nc; j++) {
			const char *s = R->tok[j];
			const int m = t->map[j];
			int ok;
			if (m == -1 || m == -2) {
				long l = 0;
				ok = parse_long(s, &l) && l >= INT_MIN && l <= INT_MAX;
				if (m == -1)
					t->id[i] = l;
				else
					t->type[i] = (int)l;
			} else if (m <= -3) {
				ok = parse_double(s, &p[-3 - m]);
				/* scaled ones are bounded once converted, below */
				if (ok && (set < 2 || !isfinite(p[-3 - m])) &&
				    (rc = check_coord(R, col[j], p[-3 - m], err)) != DC_OK)
					return rc;
			} else {
				ok = parse_double(s, &t->v[i * ncol + (size_t)m]);
			}
			if (!ok) {
				char what[96];
				snprintf(what, sizeof what, "column '%s' needs %s, found",
				         col[j], m >= -2 && m < 0 ? "an integer" : "a number");
				return bad(R, err, what, s);
			}
		}
		if (set >= 2) {
			/* scaled coordinates to box coordinates */
			const double s0 = p[0], s1 = p[1], s2 = p[2];
			p[0] = b[0] + s0 * lx + s1 * xy + s2 * xz;
			p[1] = b[2] + s1 * ly + s2 * yz;
			p[2] = b[4] + s2 * lz;
			for (int a = 0; a < 3; a++)
				if ((rc = check_coord(R, COORDS[0][a], p[a], err)) != DC_OK)
					return rc;
		}
		t->ord[i].id = t->id[i];
		t->ord[i].row = (int)i;
	}

	if (n > 0)   /* n = 0: nothing was allocated */
		qsort(t->ord, n, sizeof *t->ord, cmp_idrow);
	for (size_t i = 1; i < n; i++) {
		if (t->ord[i].id == t->ord[i - 1].id) {
			if (err)
				snprintf(err, DC_ERRLEN, "%s: frame of timestep %ld has two "
				         "atoms with id %ld", R->name, fr->timestep, t->ord[i].id);
			return DC_EIO;
		}
	}
	fr->id = malloc(n1 * sizeof *fr->id);
	fr->x = malloc(3 * n1 * sizeof *fr->x);
	fr->v = malloc((ncol ? ncol : 1) * n1 * sizeof *fr->v);
	if (typecol >= 0)
		fr->type = malloc(n1 * sizeof *fr->type);
	if (!fr->id || !fr->x || !fr->v || (typecol >= 0 && !fr->type))
		return oom(R, err);
	for (size_t i = 0; i < n; i++) {
		const size_t r = (size_t)t->ord[i].row;
		fr->id[i] = (int)t->ord[i].id;
		if (fr->type)
			fr->type[i] = t->type[r];
		for (int a = 0; a < 3; a++)
			fr->x[3 * i + (size_t)a] = t->x[3 * r + (size_t)a];
		for (size_t c = 0; c < ncol; c++)
			fr->v[c * n + i] = t->v[r * ncol + c];
	}
	return DC_OK;
}

static int read_frame(struct rd *R, struct dc_dump_frame *fr, int *got, char *err)
{
	int g;
	do { /* blank lines between frames */
		g = next_line(R, err);
		if (g < 0)
			return -g;
		if (g == 0) {
			*got = 0;
			return DC_OK;
		}
	} while (R->len == 0);
	/* optional items of newer LAMMPS versions before the timestep */
	while (strcmp(R->buf, "ITEM: UNITS") == 0 || strcmp(R->buf, "ITEM: TIME") == 0) {
		int rc = need_line(R, "the value of an ITEM", err);
		if (rc == DC_OK)
			rc = need_line(R, "ITEM: TIMESTEP", err);
		if (rc != DC_OK)
			return rc;
	}
	if (strcmp(R->buf, "ITEM: TIMESTEP") != 0)
		return bad(R, err, "expected ITEM: TIMESTEP (is this a LAMMPS text "
		           "dump?), found", R->buf);
	*got = 1;
	int rc = item_long(R, "TIMESTEP", &fr->timestep, err);
	if (rc != DC_OK)
		return rc;
	if (R->lim->timestep >= 0 && fr->timestep != R->lim->timestep) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s line %ld: ITEM: TIMESTEP is %ld, the file name "
			         "says step %ld", R->name, *R->line, fr->timestep, R->lim->timestep);
		return DC_EIO;
	}
	rc = expect_item(R, "NUMBER OF ATOMS", err);
	long n = 0;
	if (rc == DC_OK)
		rc = item_long(R, "NUMBER OF ATOMS", &n, err);
	if (rc != DC_OK)
		return rc;
	const long n_line = *R->line;
	if (R->lim->n >= 0 && n != R->lim->n) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s line %ld: NUMBER OF ATOMS is %ld; the sheet has %d "
			         "particles", R->name, n_line, n, R->lim->n);
		return DC_EIO;
	}
	if (n < 0 || n > INT_MAX / 3) {
		char num[32];
		snprintf(num, sizeof num, "%ld", n);
		return bad(R, err, "unusable number of atoms", num);
	}
	fr->n = (int)n;
	rc = need_line(R, "ITEM: BOX BOUNDS", err);
	if (rc != DC_OK)
		return rc;
	if (strncmp(R->buf, "ITEM: BOX BOUNDS", 16) != 0)
		return bad(R, err, "expected ITEM: BOX BOUNDS, found", R->buf);
	rc = box_lines(R, fr, err);
	if (rc != DC_OK)
		return rc;
	rc = need_line(R, "ITEM: ATOMS", err);
	if (rc != DC_OK)
		return rc;
	if (strncmp(R->buf, "ITEM: ATOMS", 11) != 0 ||
	    (R->buf[11] != ' ' && R->buf[11] != '\t' && R->buf[11] != '\0'))
		return bad(R, err, "expected ITEM: ATOMS, found", R->buf);
	struct atoms_tmp t = { 0 };
	rc = atoms(R, fr, &t, n_line, err);
	atoms_tmp_free(&t);
	return rc;
}

static const struct dc_dump_limits NO_LIMITS = { -1, 0.0, -1 };

static int fread_limited(FILE *f, const char *name, long long size, long *line,
                         const struct dc_dump_limits *lim, struct dc_dump_frame *fr,
                         int *got, char *err)
{
	memset(fr, 0, sizeof *fr);
	*got = 0;
	struct rd R = { .f = f, .name = name, .line = line, .lim = lim ? lim : &NO_LIMITS,
	                .size = size, .max = DC_DUMP_HEAD_MAX };
	int rc = read_frame(&R, fr, got, err);
	free(R.buf);
	free(R.tok);
	if (rc != DC_OK || !*got) {
		dc_dump_frame_free(fr);
		*got = 0;
	}
	return rc;
}

int dc_dump_fread(FILE *f, const char *name, long *line,
                  struct dc_dump_frame *fr, int *got, char *err)
{
	/* the size bounds the atoms of a regular file; a stream of unknown
	 * size (a pipe, fmemopen) has only the line bounds */
	struct stat sb;
	int fd = fileno(f);
	long long size = fd >= 0 && fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode)
	                 ? (long long)sb.st_size : -1;
	return fread_limited(f, name, size, line, NULL, fr, got, err);
}

int dc_dump_read_limited(const char *path, const struct dc_dump_limits *lim,
                         struct dc_dump_frame **frames, int *nframes, char *err)
{
	*frames = NULL;
	*nframes = 0;
	FILE *f;
	long long size;
	int rc = dc_io_open_input(path, &f, &size, err);
	if (rc != DC_OK)
		return rc;
	struct dc_dump_frame *fr = NULL;
	int nf = 0, cap = 0;
	long line = 0;
	for (;;) {
		if (nf == cap) {
			int c = cap ? 2 * cap : 4;
			struct dc_dump_frame *p = c < INT_MAX / 2 ?
				realloc(fr, (size_t)c * sizeof *p) : NULL;
			if (!p) {
				if (err)
					snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
				rc = DC_ENOMEM;
				break;
			}
			fr = p;
			cap = c;
		}
		int got;
		rc = fread_limited(f, path, size, &line, lim, &fr[nf], &got, err);
		if (rc != DC_OK || !got)
			break;
		nf++;
	}
	if (fclose(f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot close", path);
	if (rc == DC_OK && nf == 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s holds no frame (an empty file?)", path);
		rc = DC_EIO;
	}
	if (rc != DC_OK) {
		dc_dump_frames_free(fr, nf);
		return rc;
	}
	*frames = fr;
	*nframes = nf;
	return DC_OK;
}

int dc_dump_read(const char *path, struct dc_dump_frame **frames, int *nframes,
                 char *err)
{
	return dc_dump_read_limited(path, NULL, frames, nframes, err);
}
