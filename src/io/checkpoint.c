/* The binary checkpoint that --resume continues from (layout in
 * src/io/checkpoint.h).  Numbers are stored in native byte order, raw, so a
 * restored state is bit-identical; the header's byte-order mark lets a
 * machine of the other byte order refuse the file instead of misreading it.
 * An FNV-1a 64 checksum of every byte before the trailer catches corruption
 * (not tampering: it is no cryptographic hash). */
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "io/checkpoint.h"
#include "io/input.h"
#include "io/steps_csv.h"
#include "dcone/observe.h"
#include "dcone/params.h"

_Static_assert(sizeof(double) == 8, "checkpoints store doubles as 8 bytes");
_Static_assert(sizeof(int) == 4, "checkpoints store ints as 4 bytes");

static const char MAGIC[8] = { 'D', 'C', 'O', 'N', 'E', 'C', 'K', 'P' };
static const uint32_t BYTE_ORDER = 0x01020304u;
enum { HEADER_BYTES = 24, TRAILER_BYTES = 8 };

static const uint64_t FNV_OFFSET = 0xcbf29ce484222325ull;
static const uint64_t FNV_PRIME = 0x100000001b3ull;

static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
	const unsigned char *b = p;
	for (size_t i = 0; i < n; i++) {
		h ^= b[i];
		h *= FNV_PRIME;
	}
	return h;
}

/* "step:i,eps:d,...": the row layout, from the steps.csv column table. */
static char *row_signature(size_t *len, size_t *row_bytes)
{
	int nc;
	const struct dc_step_column *c = dc_step_columns(&nc);
	size_t L = 0, rb = 0;
	for (int k = 0; k < nc; k++) {
		L += strlen(c[k].name) + 3;
		rb += c[k].type == DC_COL_INT ? 4 : 8;
	}
	char *s = malloc(L + 1);
	if (!s)
		return NULL;
	size_t o = 0;
	for (int k = 0; k < nc; k++)
		o += (size_t)snprintf(s + o, L + 1 - o, "%s%s:%c", k ? "," : "",
		                      c[k].name, c[k].type == DC_COL_INT ? 'i' : 'd');
	*len = o;
	*row_bytes = rb;
	return s;
}

/* ---- writing ------------------------------------------------------------ */

struct ck_ctx {
	const struct dc_exp_state *st;
	int n;
	const struct dc_step *rows;
	int nrows;
	const char *fp;
	uint32_t fplen;
	const char *sig;
	uint32_t siglen;
	const struct dc_checkpoint_copy *copy;
	int ncopy;
	uint64_t payload;
};

struct hw {
	FILE *f;
	const char *path;
	uint64_t h;
};

static int put(struct hw *w, const void *p, size_t n, char *err)
{
	w->h = fnv1a(w->h, p, n);
	if (n && fwrite(p, 1, n, w->f) != n)
		return dc_io_errno(err, "cannot write", w->path);
	return DC_OK;
}

static int put_u32(struct hw *w, uint32_t v, char *err) { return put(w, &v, 4, err); }
static int put_i32(struct hw *w, int32_t v, char *err) { return put(w, &v, 4, err); }
static int put_u64(struct hw *w, uint64_t v, char *err) { return put(w, &v, 8, err); }
static int put_f64(struct hw *w, double v, char *err) { return put(w, &v, 8, err); }

static int write_ck(FILE *f, const char *path, void *ctx, char *err)
{
	const struct ck_ctx *c = ctx;
	const struct dc_exp_state *st = c->st;
	struct hw w = { f, path, FNV_OFFSET };
	int nc;
	const struct dc_step_column *col = dc_step_columns(&nc);
	const size_t n3 = 3 * (size_t)c->n;
	int rc = put(&w, MAGIC, sizeof MAGIC, err);
	if (rc == DC_OK) rc = put_u32(&w, DC_CHECKPOINT_VERSION, err);
	if (rc == DC_OK) rc = put_u32(&w, BYTE_ORDER, err);
	if (rc == DC_OK) rc = put_u64(&w, c->payload, err);
	if (rc == DC_OK) rc = put_i32(&w, c->n, err);
	if (rc == DC_OK) rc = put_i32(&w, st->next_step, err);
	if (rc == DC_OK) rc = put_f64(&w, st->d, err);
	if (rc == DC_OK) rc = put_f64(&w, st->d_prev, err);
	if (rc == DC_OK) rc = put_u32(&w, c->fplen, err);
	if (rc == DC_OK) rc = put(&w, c->fp, c->fplen, err);
	if (rc == DC_OK) rc = put_u32(&w, c->siglen, err);
	if (rc == DC_OK) rc = put(&w, c->sig, c->siglen, err);
	if (rc == DC_OK) rc = put_i32(&w, c->nrows, err);
	for (int r = 0; r < c->nrows && rc == DC_OK; r++)
		for (int k = 0; k < nc && rc == DC_OK; k++)
			rc = put(&w, (const char *)&c->rows[r] + col[k].offset,
			         col[k].type == DC_COL_INT ? 4 : 8, err);
	if (rc == DC_OK) rc = put(&w, st->x, n3 * sizeof(double), err);
	if (rc == DC_OK) rc = put(&w, st->x_prev, n3 * sizeof(double), err);
	if (rc == DC_OK) rc = put_u64(&w, (uint64_t)st->md_step, err);
	if (rc == DC_OK) rc = put_i32(&w, st->v != NULL, err);
	if (rc == DC_OK && st->v) rc = put(&w, st->v, n3 * sizeof(double), err);
	if (rc == DC_OK && st->v) rc = put(&w, st->f, n3 * sizeof(double), err);
	if (rc == DC_OK) rc = put_u32(&w, (uint32_t)c->ncopy, err);
	for (int k = 0; k < c->ncopy && rc == DC_OK; k++) {
		const struct dc_checkpoint_copy *cp = &c->copy[k];
		rc = put_u32(&w, (uint32_t)strlen(cp->name), err);
		if (rc == DC_OK) rc = put(&w, cp->name, strlen(cp->name), err);
		if (rc == DC_OK) rc = put_u64(&w, cp->len, err);
		if (rc == DC_OK) rc = put(&w, cp->data, cp->len, err);
	}
	if (rc == DC_OK) {
		uint64_t h = w.h;
		rc = put_u64(&w, h, err);
	}
	return rc;
}

int dc_checkpoint_write(const char *path, const struct dc_exp_state *st, int n,
                        const struct dc_step *rows, int nrows,
                        const char *fingerprint, char *err)
{
	return dc_checkpoint_write_copies(path, st, n, rows, nrows, fingerprint, NULL, 0, err);
}

int dc_checkpoint_write_copies(const char *path, const struct dc_exp_state *st, int n,
                               const struct dc_step *rows, int nrows, const char *fingerprint,
                               const struct dc_checkpoint_copy *copy, int ncopy, char *err)
{
	const char *why = NULL;
	if (!st)
		why = "no state given";
	else if (n < 0 || n > INT_MAX / 3)
		why = "bad particle count";
	else if (n > 0 && (!st->x || !st->x_prev))
		why = "the state has no positions";
	else if (n > 0 && st->v && !st->f)
		why = "the state has velocities but no forces";
	else if (st->md_step < 0)
		why = "negative MD step count";
	else if (nrows < 0 || (nrows > 0 && !rows))
		why = "bad table of step rows";
	else if (ncopy < 0 || (ncopy > 0 && !copy))
		why = "bad table of file copies";
	uint64_t copy_bytes = 4;
	for (int k = 0; !why && k < ncopy; k++) {
		if (!copy[k].name || strlen(copy[k].name) > UINT32_MAX || (copy[k].len && !copy[k].data))
			why = "bad file copy";
		else
			copy_bytes += 4 + strlen(copy[k].name) + 8 + (uint64_t)copy[k].len;
	}
	if (!fingerprint)
		fingerprint = "";
	size_t fplen = strlen(fingerprint);
	if (!why && fplen > UINT32_MAX)
		why = "fingerprint too long";
	if (why) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write checkpoint %s: %s", path, why);
		return DC_EINVAL;
	}
	size_t siglen, row_bytes;
	char *sig = row_signature(&siglen, &row_bytes);
	if (!sig) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory writing %s", path);
		return DC_ENOMEM;
	}
	struct ck_ctx c = {
		.st = st, .n = n, .rows = rows, .nrows = nrows,
		.fp = fingerprint, .fplen = (uint32_t)fplen,
		.sig = sig, .siglen = (uint32_t)siglen,
		.copy = copy, .ncopy = ncopy,
	};
	c.payload = 4 + 4 + 8 + 8 + 4 + (uint64_t)fplen + 4 + (uint64_t)siglen + 4 +
	            (uint64_t)nrows * row_bytes + 2 * 3 * (uint64_t)n * 8 + 8 + 4 +
	            (st->v ? 2 * 3 * (uint64_t)n * 8 : 0) + copy_bytes;
	int rc = dc_atomic_write(path, write_ck, &c, err);
	free(sig);
	return rc;
}

/* ---- reading ------------------------------------------------------------ */

void dc_checkpoint_free(struct dc_checkpoint *ck)
{
	if (!ck)
		return;
	free(ck->x);
	free(ck->x_prev);
	free(ck->v);
	free(ck->f);
	free(ck->rows);
	free(ck->fingerprint);
	for (int k = 0; k < ck->ncopy; k++) {
		free(ck->copy[k].name);
		free(ck->copy[k].data);
	}
	free(ck->copy);
	memset(ck, 0, sizeof *ck);
}

/* The first bytes of the file (the header and n), then, once the size is
 * known to be within bounds, all of it: exactly size bytes. */
static int read_bytes(FILE *f, const char *path, unsigned char *b, size_t n, size_t *got,
                      char *err)
{
	*got = n ? fread(b, 1, n, f) : 0;
	if (*got < n && ferror(f))
		return dc_io_errno(err, "cannot read", path);
	return DC_OK;
}

struct cur {
	const unsigned char *p;
	size_t len, off;
};

static int get(struct cur *c, void *out, size_t n)
{
	if (c->len - c->off < n)
		return 0;
	memcpy(out, c->p + c->off, n);
	c->off += n;
	return 1;
}

/* The part of s around position at, for a message: the line holding it
 * (fingerprints are usually "key=value" lines), cut to about 40 characters
 * around at if longer; non-printing characters shown as '?'. */
static void excerpt(char *out, size_t outlen, const char *s, size_t slen,
                    size_t at)
{
	size_t lo = at < slen ? at : slen, hi = lo;
	while (lo > 0 && s[lo - 1] != '\n')
		lo--;
	while (hi < slen && s[hi] != '\n')
		hi++;
	if (at > lo + 20)
		lo = at - 20;
	if (hi > at + 20)
		hi = at + 20;
	size_t o = 0;
	if (lo > 0 && s[lo - 1] != '\n' && o + 3 < outlen) {
		memcpy(out + o, "...", 3);
		o += 3;
	}
	for (size_t i = lo; i < hi && o + 1 < outlen; i++)
		out[o++] = (s[i] >= ' ' && s[i] < 0x7f) ? s[i] : '?';
	if (hi < slen && s[hi] != '\n' && o + 3 < outlen) {
		memcpy(out + o, "...", 3);
		o += 3;
	}
	if (at >= slen && o + 5 < outlen) { /* s ends where the other goes on */
		memcpy(out + o, "<end>", 5);
		o += 5;
	}
	out[o] = '\0';
}

static int corrupt(char *err, const char *path, const char *what, size_t off)
{
	if (err)
		snprintf(err, DC_ERRLEN, "checkpoint %s is corrupt: %s (at byte %zu)",
		         path, what, off);
	return DC_EIO;
}

/* The copies of files at the end of the payload, which they must fill. */
static int read_copies(struct cur *c, const char *path, struct dc_checkpoint *ck, char *err)
{
	uint32_t ncopy;
	if (!get(c, &ncopy, 4) || ncopy > (c->len - c->off) / 12)
		return corrupt(err, path, "bad number of file copies", c->off);
	ck->copy = calloc(ncopy ? ncopy : 1, sizeof *ck->copy);
	if (!ck->copy)
		goto nomem;
	for (uint32_t k = 0; k < ncopy; k++) {
		uint32_t nlen;
		uint64_t dlen;
		if (!get(c, &nlen, 4) || nlen > c->len - c->off)
			return corrupt(err, path, "a file copy's name runs past the end", c->off);
		struct dc_checkpoint_copy *cp = &ck->copy[ck->ncopy++];
		cp->name = malloc((size_t)nlen + 1);
		if (!cp->name)
			goto nomem;
		get(c, cp->name, nlen);
		cp->name[nlen] = '\0';
		if (memchr(cp->name, '\0', nlen) || nlen == 0)
			return corrupt(err, path, "a file copy has a bad name", c->off);
		if (!get(c, &dlen, 8) || dlen > c->len - c->off)
			return corrupt(err, path, "a file copy runs past the end", c->off);
		cp->len = (size_t)dlen;
		cp->data = malloc(cp->len + 1);
		if (!cp->data)
			goto nomem;
		get(c, cp->data, cp->len);
		cp->data[cp->len] = '\0';
	}
	if (c->off != c->len)
		return corrupt(err, path, "bytes after the last file copy", c->off);
	return DC_OK;
nomem:
	if (err)
		snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
	return DC_ENOMEM;
}

/* The header: b holds the file's first have bytes (all of them, or at
 * least HEADER_BYTES), size the file's length. */
static int check_header(const char *path, const unsigned char *b, size_t have,
                        unsigned long long size, char *err)
{
	/* magic first, so a file of another kind is named as such */
	size_t m = have < sizeof MAGIC ? have : sizeof MAGIC;
	if (memcmp(b, MAGIC, m) != 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "%s is not a dcone checkpoint (bad magic: "
			         "it does not start with \"DCONECKP\")", path);
		return DC_EIO;
	}
	if (size < HEADER_BYTES) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s is truncated: %llu bytes, "
			         "shorter than the %d-byte header", path, size, HEADER_BYTES);
		return DC_EIO;
	}
	uint32_t version, bom;
	uint64_t payload;
	memcpy(&version, b + 8, 4);
	memcpy(&bom, b + 12, 4);
	memcpy(&payload, b + 16, 8);
	if (version != DC_CHECKPOINT_VERSION) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s has format version %u; this "
			         "build of dcone reads version %d%s", path, (unsigned)version,
			         DC_CHECKPOINT_VERSION, version < DC_CHECKPOINT_VERSION
			         ? " (it was written by an older dcone: start the run again "
			           "with --force)" : "");
		return DC_EIO;
	}
	if (bom != BYTE_ORDER) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s has byte-order mark 0x%08x, "
			         "not 0x%08x: written on a machine of another byte order, "
			         "or corrupt", path, (unsigned)bom, (unsigned)BYTE_ORDER);
		return DC_EIO;
	}
	const uint64_t want = (uint64_t)HEADER_BYTES + TRAILER_BYTES;
	if (payload > UINT64_MAX - want || size != payload + want) {
		if (err) {
			if (payload <= UINT64_MAX - want && size < payload + want)
				snprintf(err, DC_ERRLEN, "checkpoint %s is truncated: %llu bytes, "
				         "its header announces %llu", path, size,
				         (unsigned long long)(payload + want));
			else if (payload <= UINT64_MAX - want)
				snprintf(err, DC_ERRLEN, "checkpoint %s has %llu bytes after its "
				         "end (%llu bytes, its header announces %llu)", path,
				         (unsigned long long)(size - (payload + want)), size,
				         (unsigned long long)(payload + want));
			else
				snprintf(err, DC_ERRLEN, "checkpoint %s is corrupt: its header "
				         "announces %llu payload bytes", path,
				         (unsigned long long)payload);
		}
		return DC_EIO;
	}
	return DC_OK;
}

static int too_many_rows(char *err, const char *path, long long nrows, int max_rows)
{
	if (err)
		snprintf(err, DC_ERRLEN, "checkpoint %s holds %lld step rows; this run has at most "
		         "%d (steps 0 to %d)", path, nrows, max_rows, max_rows - 1);
	return DC_EINVAL;
}

static int parse(const char *path, const unsigned char *b, size_t len,
                 int n_expected, int max_rows, const char *fingerprint,
                 struct dc_checkpoint *ck, char *err)
{
	int rc = check_header(path, b, len, len, err);
	if (rc != DC_OK)
		return rc;
	uint64_t stored, h = fnv1a(FNV_OFFSET, b, len - TRAILER_BYTES);
	memcpy(&stored, b + len - TRAILER_BYTES, 8);
	if (stored != h) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s is corrupt: checksum "
			         "mismatch (stored %016llx, contents give %016llx)", path,
			         (unsigned long long)stored, (unsigned long long)h);
		return DC_EIO;
	}

	/* payload */
	struct cur c = { b, len - TRAILER_BYTES, HEADER_BYTES };
	int32_t n, next_step, nrows;
	double d, d_prev;
	uint32_t fplen, siglen;
	if (!get(&c, &n, 4) || !get(&c, &next_step, 4) || !get(&c, &d, 8) ||
	    !get(&c, &d_prev, 8) || !get(&c, &fplen, 4))
		return corrupt(err, path, "payload ends inside the state", c.off);
	if (n < 0 || n > INT_MAX / 3)
		return corrupt(err, path, "bad particle count", HEADER_BYTES);
	if (n_expected >= 0 && n != n_expected) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s is for a sheet of %d "
			         "particles, this one has %d", path, (int)n, n_expected);
		return DC_EINVAL;
	}
	if (fplen > c.len - c.off)
		return corrupt(err, path, "fingerprint runs past the end", c.off);
	const char *fp = (const char *)b + c.off;
	c.off += fplen;
	if (memchr(fp, '\0', fplen))
		return corrupt(err, path, "fingerprint contains a NUL byte", c.off);
	if (fingerprint) {
		size_t flen = strlen(fingerprint), i = 0;
		while (i < fplen && i < flen && fp[i] == fingerprint[i])
			i++;
		if (i < fplen || i < flen) {
			char a[64], e[64];
			excerpt(a, sizeof a, fp, fplen, i);
			excerpt(e, sizeof e, fingerprint, flen, i);
			if (err)
				snprintf(err, DC_ERRLEN, "checkpoint %s was written with other "
				         "parameters: it has '%s' where this run has '%s' (the "
				         "fingerprints differ from character %zu on)", path, a, e,
				         i + 1);
			return DC_EINVAL;
		}
	}
	size_t siglen_here, row_bytes;
	char *sig = row_signature(&siglen_here, &row_bytes);
	if (!sig) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
		return DC_ENOMEM;
	}
	if (!get(&c, &siglen, 4) || siglen > c.len - c.off) {
		free(sig);
		return corrupt(err, path, "step-column signature runs past the end", c.off);
	}
	const char *fsig = (const char *)b + c.off;
	c.off += siglen;
	if (siglen != siglen_here || memcmp(fsig, sig, siglen) != 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "checkpoint %s was written by a dcone with other "
			         "steps.csv columns (start the run again with --force): it stores "
			         "step rows with columns '%.*s'; this build's are '%.200s'", path,
			         (int)(siglen < 200 ? siglen : 200), fsig, sig);
		free(sig);
		return DC_EIO;
	}
	free(sig);
	if (!get(&c, &nrows, 4) || nrows < 0)
		return corrupt(err, path, "bad number of step rows", c.off);
	if (max_rows >= 0 && nrows > max_rows)
		return too_many_rows(err, path, nrows, max_rows);
	const size_t n3 = 3 * (size_t)n;
	const uint64_t rest = (uint64_t)nrows * row_bytes + 2 * n3 * 8;
	if ((uint64_t)(c.len - c.off) < rest + 12)
		return corrupt(err, path, "the payload's length does not match its "
		               "particle and row counts", c.off);
	uint64_t md_step;
	int32_t has_v;
	memcpy(&md_step, b + c.off + rest, 8);
	memcpy(&has_v, b + c.off + rest + 8, 4);
	if (md_step > (uint64_t)LONG_MAX || (has_v != 0 && has_v != 1))
		return corrupt(err, path, "bad MD state", c.off + rest);
	if ((uint64_t)(c.len - c.off) < rest + 12 + (has_v ? 2 * n3 * 8 : 0) + 4)
		return corrupt(err, path, "the payload's length does not match its "
		               "particle and row counts", c.off);

	memset(ck, 0, sizeof *ck);
	ck->n = n;
	ck->nrows = nrows;
	ck->fingerprint = malloc((size_t)fplen + 1);
	ck->rows = malloc((nrows ? (size_t)nrows : 1) * sizeof *ck->rows);
	ck->x = malloc((n3 ? n3 : 1) * sizeof *ck->x);
	ck->x_prev = malloc((n3 ? n3 : 1) * sizeof *ck->x_prev);
	if (has_v) {
		ck->v = malloc((n3 ? n3 : 1) * sizeof *ck->v);
		ck->f = malloc((n3 ? n3 : 1) * sizeof *ck->f);
	}
	if (!ck->fingerprint || !ck->rows || !ck->x || !ck->x_prev ||
	    (has_v && (!ck->v || !ck->f))) {
		dc_checkpoint_free(ck);
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
		return DC_ENOMEM;
	}
	memcpy(ck->fingerprint, fp, fplen);
	ck->fingerprint[fplen] = '\0';
	int nc;
	const struct dc_step_column *col = dc_step_columns(&nc);
	for (int32_t r = 0; r < nrows; r++) {
		memset(&ck->rows[r], 0, sizeof ck->rows[r]);
		for (int k = 0; k < nc; k++)
			get(&c, (char *)&ck->rows[r] + col[k].offset,
			    col[k].type == DC_COL_INT ? 4 : 8);
	}
	get(&c, ck->x, n3 * 8);
	get(&c, ck->x_prev, n3 * 8);
	c.off += 12;  /* md_step and has_v, read above */
	if (has_v) {
		get(&c, ck->v, n3 * 8);
		get(&c, ck->f, n3 * 8);
	}
	rc = read_copies(&c, path, ck, err);
	if (rc != DC_OK) {
		dc_checkpoint_free(ck);
		return rc;
	}
	ck->st.v = ck->v;
	ck->st.f = ck->f;
	ck->st.md_step = (long)md_step;
	ck->st.next_step = next_step;
	ck->st.d = d;
	ck->st.d_prev = d_prev;
	ck->st.x = ck->x;
	ck->st.x_prev = ck->x_prev;
	return DC_OK;
}

/* The most bytes a checkpoint of n particles and at most max_rows step
 * rows holds, the MD state included, with a fingerprint as long as fp or
 * DC_PARAMS_FINGERPRINT_LEN, whichever is longer: a checkpoint of other
 * parameters is refused by its fingerprint, which names the difference.
 * Its copies are those of steps.csv and cones.csv (rundir.c), each at most
 * as long as their readers accept (dc_steps_csv_max_bytes,
 * dc_cones_csv_max_bytes), with a name of at most DC_CSV_HEADER_MAX bytes
 * each. */
static unsigned long long max_bytes(int n, int max_rows, const char *fp)
{
	size_t siglen, row_bytes, fplen = fp ? strlen(fp) : 0;
	free(row_signature(&siglen, &row_bytes));
	const unsigned long long n3 = 3 * (unsigned long long)n, rows = (unsigned long long)max_rows,
		fp_max = fplen > DC_PARAMS_FINGERPRINT_LEN ? fplen : DC_PARAMS_FINGERPRINT_LEN,
		copy_head = 4 + DC_CSV_HEADER_MAX + 8,   /* a name's length, the name, the data's */
		copies = 4 + 2 * copy_head + dc_steps_csv_max_bytes(max_rows) +
		         dc_cones_csv_max_bytes(max_rows);
	return HEADER_BYTES + TRAILER_BYTES + 4 + 4 + 8 + 8 + 4 + fp_max + 4 + siglen + 4 +
	       rows * row_bytes + 2 * n3 * 8 + 8 + 4 + 2 * n3 * 8 + copies;
}

int dc_checkpoint_read(const char *path, int n_expected, int max_rows,
                       const char *fingerprint, struct dc_checkpoint *ck, char *err)
{
	memset(ck, 0, sizeof *ck);
	FILE *f;
	long long size;
	int rc = dc_io_open_input(path, &f, &size, err);
	if (rc != DC_OK)
		return rc;
	/* the header first: what it says, and what the run allows, bound what
	 * is read and allocated */
	unsigned char head[HEADER_BYTES + 4], *b = NULL;
	size_t got = 0;
	rc = read_bytes(f, path, head, sizeof head, &got, err);
	if (rc == DC_OK && got < sizeof head && (long long)got < size)
		size = (long long)got;   /* shorter than fstat said: it shrank */
	if (rc == DC_OK)
		rc = check_header(path, head, got, (unsigned long long)size, err);
	if (rc == DC_OK && n_expected >= 0 && max_rows >= 0 &&
	    (unsigned long long)size > max_bytes(n_expected, max_rows, fingerprint)) {
		int32_t n = -1;
		if (got >= sizeof head)
			memcpy(&n, head + HEADER_BYTES, 4);
		if (n != n_expected) {
			snprintf(err, DC_ERRLEN, "checkpoint %s is for a sheet of %d particles, this "
			         "one has %d", path, (int)n, n_expected);
			rc = DC_EINVAL;
		} else {
			snprintf(err, DC_ERRLEN, "checkpoint %s is %lld bytes, more than a checkpoint "
			         "of %d particles and at most %d step rows holds (%llu)", path, size,
			         n_expected, max_rows, max_bytes(n_expected, max_rows, fingerprint));
			rc = DC_EIO;
		}
	}
	if (rc == DC_OK && (unsigned long long)size > SIZE_MAX) {
		snprintf(err, DC_ERRLEN, "out of memory reading %s (%lld bytes)", path, size);
		rc = DC_ENOMEM;
	}
	if (rc == DC_OK && !(b = malloc((size_t)size))) {
		snprintf(err, DC_ERRLEN, "out of memory reading %s (%lld bytes)", path, size);
		rc = DC_ENOMEM;
	}
	if (rc == DC_OK) {
		memcpy(b, head, got);
		size_t more;
		rc = read_bytes(f, path, b + got, (size_t)size - got, &more, err);
		if (rc == DC_OK && got + more != (size_t)size) {
			snprintf(err, DC_ERRLEN, "checkpoint %s is truncated: %zu bytes read, it had "
			         "%lld when opened", path, got + more, size);
			rc = DC_EIO;
		}
	}
	if (fclose(f) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot close", path);
	if (rc == DC_OK)
		rc = parse(path, b, (size_t)size, n_expected, max_rows, fingerprint, ck, err);
	free(b);
	return rc;
}
