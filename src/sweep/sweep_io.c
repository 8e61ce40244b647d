/* The files of a sweep directory: plan.ini, points.csv, pNNNN/point.json,
 * sweep.csv and slurm/sweep.sbatch (dcone/sweep.h, docs/sweep.md). */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "io/atomic.h"
#include "io/input.h"
#include "io/outdir.h"
#include "dcone/params.h"
#include "dcone/sweep.h"
#include "io/json.h"

static const char *const status_names[] = {
	[DC_POINT_PENDING] = "pending",
	[DC_POINT_DONE] = "done",
	[DC_POINT_NOCONV] = "not-converged",
	[DC_POINT_FAILED] = "failed",
};

const char *dc_point_status_name(int status)
{
	if (status < 0 || status > DC_POINT_FAILED)
		return "unknown";
	return status_names[status];
}

/* ---- text that reaches a message, a script or a command -------------------------- */

static int control_char(const char *s)
{
	for (; *s; s++)
		if ((unsigned char)*s < 0x20 || *s == 0x7f)
			return 1;
	return 0;
}

int dc_sweep_check_text(const char *what, const char *s, char *err)
{
	if (!control_char(s))
		return DC_OK;
	char shown[320];
	snprintf(err, DC_ERRLEN, "%s '%s' holds a control character: a sweep takes none in its "
	         "paths and options", what, dc_escape(shown, sizeof shown, s));
	return DC_EINVAL;
}

int dc_shell_quote(FILE *f, const char *s)
{
	int ok = fputc('\'', f) != EOF;
	for (; ok && *s; s++)
		ok = *s == '\'' ? fputs("'\\''", f) != EOF : fputc(*s, f) != EOF;
	return ok && fputc('\'', f) != EOF;
}

int dc_sweep_point_dir(char *buf, size_t len, const char *dir, int k, char *err)
{
	if (snprintf(buf, len, "%s/p%04d", dir, k) >= (int)len) {
		snprintf(err, DC_ERRLEN, "sweep directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	return DC_OK;
}

/* DIR/NAME, DC_EINVAL if it does not fit */
static int sweep_file(char *buf, size_t len, const char *dir, const char *name, char *err)
{
	if (snprintf(buf, len, "%s/%s", dir, name) >= (int)len) {
		snprintf(err, DC_ERRLEN, "sweep directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	return DC_OK;
}

/* DIR/pNNNN/NAME */
static int point_file(char *buf, size_t len, const char *dir, int k, const char *name,
                      char *err)
{
	int rc = dc_sweep_point_dir(buf, len, dir, k, err);
	size_t n = strlen(buf);
	if (rc == DC_OK && snprintf(buf + n, len - n, "/%s", name) >= (int)(len - n)) {
		snprintf(err, DC_ERRLEN, "sweep directory name too long: %.300s", dir);
		rc = DC_EINVAL;
	}
	return rc;
}

/* ---- JSON files -------------------------------------------------------------- */

/* A point's point.json and summary.json hold a few kilobytes (the
 * summary one line per event); more is not one of them. */
enum { JSON_FILE_MAX = 16 << 20 };

/* The whole of a JSON file, parsed (*j NULL and DC_EIO with errno ENOENT if
 * it does not exist).  A regular file of at most JSON_FILE_MAX bytes. */
static int read_json(const char *path, cJSON **j, char *err)
{
	*j = NULL;
	FILE *f;
	long long size;
	int rc = dc_io_open_input(path, &f, &size, err);
	if (rc != DC_OK)
		return rc;
	if (size > JSON_FILE_MAX) {
		fclose(f);
		snprintf(err, DC_ERRLEN, "%.300s is %lld bytes, more than the %d a sweep's JSON "
		         "file holds", path, size, JSON_FILE_MAX);
		errno = EFBIG;
		return DC_EIO;
	}
	char *buf = NULL;
	size_t len = 0, cap = 0;
	for (;;) {
		if (len + 4096 + 1 > cap) {
			cap = 2 * cap + 8192;
			char *b = realloc(buf, cap);
			if (!b) {
				snprintf(err, DC_ERRLEN, "out of memory reading %.300s", path);
				rc = DC_ENOMEM;
				break;
			}
			buf = b;
		}
		size_t got = fread(buf + len, 1, 4096, f);
		len += got;
		if (got < 4096 || len > JSON_FILE_MAX)   /* it grew after the check */
			break;
	}
	if (rc == DC_OK && ferror(f))
		rc = dc_io_errno(err, "cannot read", path);
	fclose(f);
	if (rc == DC_OK) {
		buf[len] = '\0';
		*j = cJSON_Parse(buf);
		if (!*j) {
			snprintf(err, DC_ERRLEN, "%.300s is not valid JSON", path);
			rc = DC_EIO;
		}
	}
	free(buf);
	return rc;
}

int dc_point_result_write(const char *dir, int k, const struct dc_point_result *res,
                          char *err)
{
	char path[4200];
	int rc = point_file(path, sizeof path, dir, k, "point.json", err);
	if (rc != DC_OK)
		return rc;
	cJSON *o = cJSON_CreateObject();
	int ok = o && cJSON_AddNumberToObject(o, "point", k) &&
	         cJSON_AddStringToObject(o, "status", dc_point_status_name(res->status)) &&
	         cJSON_AddStringToObject(o, "message", res->message);
	if (!ok) {
		cJSON_Delete(o);
		o = NULL;
	}
	return dc_json_write(path, o, err);
}

int dc_point_result_read(const char *dir, int k, struct dc_point_result *res, char *err)
{
	char path[4200];
	cJSON *j;

	memset(res, 0, sizeof *res);
	int rc = point_file(path, sizeof path, dir, k, "point.json", err);
	if (rc == DC_OK)
		rc = read_json(path, &j, err);
	if (rc != DC_OK)
		return rc;
	const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "status");
	const cJSON *msg = cJSON_GetObjectItemCaseSensitive(j, "message");
	int status = -1;
	for (int s = 0; cJSON_IsString(st) && s <= DC_POINT_FAILED; s++)
		if (strcmp(st->valuestring, status_names[s]) == 0)
			status = s;
	if (status < 0) {
		snprintf(err, DC_ERRLEN, "%.300s has no valid \"status\"", path);
		rc = DC_EIO;
	} else {
		res->status = status;
		if (cJSON_IsString(msg))
			snprintf(res->message, sizeof res->message, "%s", msg->valuestring);
	}
	cJSON_Delete(j);
	return rc;
}

/* ---- plan.ini and points.csv ----------------------------------------------------- */

static int write_bytes(FILE *f, const char *path, void *ctx, char *err)
{
	const struct dc_plan *pl = ctx;
	if (fwrite(pl->text, 1, pl->len, f) != pl->len)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

static int write_points(FILE *f, const char *path, void *ctx, char *err)
{
	const struct dc_plan *pl = ctx;
	int ok = fputs("point,dir", f) != EOF;
	for (int j = 0; ok && j < pl->nkey; j++)
		ok = fprintf(f, ",%s", dc_params_info(pl->key[j].param)->key) > 0;
	ok = ok && fputc('\n', f) != EOF;
	for (int k = 0; ok && k < pl->npoints; k++) {
		ok = fprintf(f, "%d,p%04d", k, k) > 0;
		for (int j = 0; ok && j < pl->nkey; j++)
			ok = fprintf(f, ",%s", pl->key[j].val[dc_plan_value_index(pl, k, j)]) > 0;
		ok = ok && fputc('\n', f) != EOF;
	}
	return ok ? DC_OK : dc_io_errno(err, "cannot write", path);
}

int dc_sweep_load_plan(const char *dir, struct dc_plan *pl, char *err)
{
	char path[4200];
	int rc = dc_sweep_check_text("the sweep directory", dir, err);
	if (rc == DC_OK)
		rc = sweep_file(path, sizeof path, dir, "plan.ini", err);
	if (rc != DC_OK)
		return rc;
	struct stat sb;
	if (stat(path, &sb) != 0) {
		rc = dc_io_errno(err, "cannot read the sweep's plan", path);
		if (errno == ENOENT)
			snprintf(err, DC_ERRLEN, "%.300s is not a sweep directory: it has no plan.ini",
			         dir);
		return rc;
	}
	/* the sources of the points' values read "plan.ini line N" wherever
	 * the sweep lives, so that two sweeps of one plan write the same files */
	return dc_plan_load_as(pl, path, "plan.ini", err);
}

/* The sweep in dir if it has one: its plan.ini must have pl's points
 * (*resumed = 1), else DC_EINVAL.  No plan.ini: DC_OK, *resumed = 0.
 * plan.ini is renamed into place whole (dc_atomic_write), so a plan.ini
 * that exists can be read without a lock. */
static int existing_sweep(const struct dc_plan *pl, const char *dir, const char *path,
                          int *resumed, char *err)
{
	struct stat sb;
	struct dc_plan old;
	char msg[DC_ERRLEN];

	*resumed = 0;
	if (stat(path, &sb) != 0)
		return DC_OK;
	int rc = dc_plan_load(&old, path, msg);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "cannot resume the sweep in %.200s: %.280s", dir, msg);
		return DC_EINVAL;
	}
	rc = dc_plan_same(pl, &old, msg);
	dc_plan_free(&old);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "the plan changed: %.400s; a sweep resumes only with "
		         "the same points (use another directory)", msg);
		return DC_EINVAL;
	}
	*resumed = 1;
	return DC_OK;
}

/* 1 if dir holds an entry that the preparation of a sweep does not write
 * (sweep.lock, and points.csv and the .tmp files of a preparation that
 * was interrupted before its plan.ini), 0 if not, -1 (errno set) if dir
 * cannot be read. */
static int foreign_entries(const char *dir)
{
	static const char *const ours[] = {
		".", "..", "sweep.lock", "points.csv", "points.csv.tmp", "plan.ini.tmp",
	};
	DIR *d = opendir(dir);
	struct dirent *e;
	int found = 0;

	if (!d)
		return -1;
	while (!found && (e = readdir(d))) {
		found = 1;
		for (size_t i = 0; i < sizeof ours / sizeof ours[0]; i++)
			if (strcmp(e->d_name, ours[i]) == 0)
				found = 0;
	}
	closedir(d);
	return found;
}

/* DIR/points.csv, then DIR/plan.ini (path): a plan.ini means a prepared
 * sweep.  Under DIR/sweep.lock. */
static int write_plan(const struct dc_plan *pl, const char *dir, const char *path, char *err)
{
	char points[4200];
	int rc = sweep_file(points, sizeof points, dir, "points.csv", err);
	if (rc == DC_OK)
		rc = dc_atomic_write(points, write_points, (void *)pl, err);
	if (rc == DC_OK)
		rc = dc_atomic_write(path, write_bytes, (void *)pl, err);
	return rc;
}

int dc_sweep_prepare(const struct dc_plan *pl, const char *dir, int *resumed, char *err)
{
	char path[4200], lock[4200];
	struct stat sb;
	int fd;

	*resumed = 0;
	int rc = dc_sweep_check_text("the sweep directory", dir, err);
	if (rc == DC_OK)
		rc = sweep_file(path, sizeof path, dir, "plan.ini", err);
	if (rc == DC_OK)
		rc = sweep_file(lock, sizeof lock, dir, "sweep.lock", err);
	if (rc == DC_OK)
		rc = existing_sweep(pl, dir, path, resumed, err);
	if (rc != DC_OK || *resumed)
		return rc;
	if (stat(dir, &sb) == 0) {
		if (!S_ISDIR(sb.st_mode)) {
			snprintf(err, DC_ERRLEN, "cannot write the sweep into %.300s: it exists and is "
			         "not a directory", dir);
			return DC_EINVAL;
		}
		/* without sweep.lock, no dcone sweep has begun to prepare it */
		int has = stat(lock, &sb) == 0 ? 0 : dc_io_dir_has_entries(dir);
		if (has < 0)
			return dc_io_errno(err, "cannot read directory", dir);
		if (has) {
			snprintf(err, DC_ERRLEN, "%.300s is not empty and holds no sweep (no plan.ini)",
			         dir);
			return DC_EEXIST;
		}
	}
	/* a new sweep: DIR is prepared under DIR/sweep.lock, so that of two dcone
	 * sweep started at once on it one writes the plan and the other finds
	 * it (and joins the sweep, or refuses another plan); plan.ini comes
	 * last, so a plan.ini means a prepared sweep */
	rc = dc_io_mkdirs(dir, err);
	if (rc == DC_OK)
		rc = dc_dirlock_take(dir, "sweep.lock", DC_LOCK_WAIT, NULL, &fd, err);
	if (rc != DC_OK)
		return rc;
	rc = existing_sweep(pl, dir, path, resumed, err);
	if (rc == DC_OK && !*resumed) {
		int has = foreign_entries(dir);
		if (has < 0) {
			rc = dc_io_errno(err, "cannot read directory", dir);
		} else if (has) {
			snprintf(err, DC_ERRLEN, "%.300s is not empty and holds no sweep (no plan.ini)",
			         dir);
			rc = DC_EEXIST;
		}
	}
	if (rc == DC_OK && !*resumed)
		rc = write_plan(pl, dir, path, err);
	if (fd >= 0)
		close(fd);
	return rc;
}

/* 1 if point k has the same parameters in plans a and b (their
 * fingerprints), 0 if not, -1 with err if one cannot be made. */
static int same_point(const struct dc_plan *a, const struct dc_plan *b, int k, char *err)
{
	struct dc_params pa, pb;
	char fa[DC_PARAMS_FINGERPRINT_LEN], fb[DC_PARAMS_FINGERPRINT_LEN];
	if (dc_plan_point(a, k, &pa, NULL, err) != DC_OK || dc_plan_point(b, k, &pb, NULL, err) != DC_OK ||
	    dc_params_fingerprint(&pa, fa, sizeof fa) != DC_OK ||
	    dc_params_fingerprint(&pb, fb, sizeof fb) != DC_OK)
		return -1;
	return strcmp(fa, fb) == 0;
}

int dc_sweep_extend(const struct dc_plan *pl, const char *dir, int *extended, char *err)
{
	char path[4200], msg[DC_ERRLEN];
	struct dc_plan old;
	int fd = -1;

	*extended = 0;
	int rc = sweep_file(path, sizeof path, dir, "plan.ini", err);
	if (rc != DC_OK)
		return rc;
	struct stat sb;
	if (stat(path, &sb) != 0)
		return DC_OK;           /* no plan to extend (nor a lock to write) */
	rc = dc_dirlock_take(dir, "sweep.lock", DC_LOCK_WAIT, NULL, &fd, err);
	if (rc != DC_OK)
		return rc;
	if (dc_plan_load(&old, path, msg) != DC_OK) {
		if (fd >= 0)
			close(fd);
		return DC_OK;           /* no plan to extend: dc_sweep_prepare says why */
	}
	int prefix = old.npoints < pl->npoints;
	for (int k = 0; prefix > 0 && k < old.npoints; k++)
		prefix = same_point(pl, &old, k, msg);
	dc_plan_free(&old);
	if (prefix < 0) {
		snprintf(err, DC_ERRLEN, "cannot compare with the plan in %.200s: %.250s", dir, msg);
		rc = DC_EINVAL;
	} else if (prefix) {
		rc = write_plan(pl, dir, path, err);
		*extended = rc == DC_OK;
	}
	if (fd >= 0)
		close(fd);
	return rc;
}

/* ---- sweep.csv ---------------------------------------------------------------- */

/* The summary.json keys that sweep.csv repeats, in its column order
 * (wall_seconds, which differs from run to run, is the last column). */
static const char *const summary_keys[] = {
	"F_c", "eps_c", "F_c_step", "n_w", "eps_w", "w_step", "first_cone_step", "eps_first",
	"drop_first", "N_max", "n_cones_end", "theta_c", "theta_c_first", "n_narrow_max",
	"n_events", "steps", "converged_steps", "unstable_steps", "total_iterations",
};
enum { NSUMMARY = sizeof summary_keys / sizeof summary_keys[0] };

/* The parameters in sweep.csv: the swept ones and the geometry, in the
 * order of the parameter table. */
static int param_column(const struct dc_plan *pl, int i)
{
	static const char *const always[] = { "R_p", "R_r", "R_c", "h", "E" };
	for (size_t a = 0; a < sizeof always / sizeof always[0]; a++)
		if (strcmp(dc_params_info(i)->key, always[a]) == 0)
			return 1;
	for (int j = 0; j < pl->nkey; j++)
		if (pl->key[j].param == i)
			return 1;
	return 0;
}

/* A CSV field: quoted if it holds a comma, quote or newline. */
static int put_field(FILE *f, const char *s)
{
	if (s[strcspn(s, ",\"\n\r")] == '\0')
		return fputs(s, f) != EOF;
	int ok = fputc('"', f) != EOF;
	for (; ok && *s; s++)
		ok = (*s == '"' ? fputs("\"\"", f) != EOF : fputc(*s, f) != EOF);
	return ok && fputc('"', f) != EOF;
}

/* A summary value: %.17g, nan for null, 1/0 for booleans, "" if absent. */
static void summary_value(const cJSON *sum, const char *key, char *buf, size_t len)
{
	const cJSON *v = sum ? cJSON_GetObjectItemCaseSensitive(sum, key) : NULL;
	if (!sum || !v)
		buf[0] = '\0';
	else if (cJSON_IsNumber(v))
		snprintf(buf, len, "%.17g", v->valuedouble);
	else if (cJSON_IsBool(v))
		snprintf(buf, len, "%d", cJSON_IsTrue(v) ? 1 : 0);
	else
		snprintf(buf, len, "nan");
}

struct collect_ctx {
	const struct dc_plan *pl;
	const char *dir;
	struct dc_sweep_counts *c;
};

static int write_sweep(FILE *f, const char *path, void *vctx, char *err)
{
	struct collect_ctx *x = vctx;
	const struct dc_plan *pl = x->pl;
	char buf[DC_ERRLEN];
	int ok = fputs("point,dir", f) != EOF;

	for (int i = 0; ok && i < dc_params_count(); i++)
		if (param_column(pl, i))
			ok = fprintf(f, ",%s", dc_params_info(i)->key) > 0;
	ok = ok && fputs(",status", f) != EOF;
	for (int s = 0; ok && s < NSUMMARY; s++)
		ok = fprintf(f, ",%s", summary_keys[s]) > 0;
	ok = ok && fputs(",message,wall_seconds\n", f) != EOF;
	memset(x->c, 0, sizeof *x->c);
	x->c->total = pl->npoints;
	for (int k = 0; ok && k < pl->npoints; k++) {
		struct dc_params p;
		struct dc_point_result res;
		char msg[DC_ERRLEN], spath[4200];
		int rc = dc_plan_point(pl, k, &p, NULL, err);
		if (rc != DC_OK)
			return rc;
		struct dc_params pr = p;
		if (dc_params_resolve(&pr, NULL, msg) == DC_OK)
			p = pr;   /* the values the run used (auto ones filled) */
		if (dc_point_result_read(x->dir, k, &res, msg) != DC_OK)
			res.status = DC_POINT_PENDING;  /* none yet (or unreadable): pending */
		x->c->done += res.status == DC_POINT_DONE;
		x->c->noconv += res.status == DC_POINT_NOCONV;
		x->c->failed += res.status == DC_POINT_FAILED;
		x->c->pending += res.status == DC_POINT_PENDING;
		cJSON *sum = NULL;
		if (point_file(spath, sizeof spath, x->dir, k, "summary.json", err) != DC_OK)
			return DC_EINVAL;
		if (read_json(spath, &sum, msg) != DC_OK && errno != ENOENT) {
			/* a summary being rewritten is whole (atomic); one that does not
			 * parse is damaged: say so in the table */
			if (res.message[0] == '\0')
				snprintf(res.message, sizeof res.message, "%s", msg);
		}
		ok = fprintf(f, "%d,p%04d", k, k) > 0;
		for (int i = 0; ok && i < dc_params_count(); i++)
			if (param_column(pl, i)) {
				dc_params_format_value(&p, i, buf, sizeof buf);
				ok = fputc(',', f) != EOF && put_field(f, buf);
			}
		ok = ok && fprintf(f, ",%s", dc_point_status_name(res.status)) > 0;
		for (int s = 0; ok && s < NSUMMARY; s++) {
			summary_value(sum, summary_keys[s], buf, sizeof buf);
			ok = fprintf(f, ",%s", buf) > 0;
		}
		summary_value(sum, "wall_seconds", buf, sizeof buf);
		ok = ok && fputc(',', f) != EOF && put_field(f, res.message) &&
		     fprintf(f, ",%s\n", buf) > 0;
		cJSON_Delete(sum);
	}
	return ok ? DC_OK : dc_io_errno(err, "cannot write", path);
}

int dc_sweep_collect(const struct dc_plan *pl, const char *dir, struct dc_sweep_counts *c,
                     char *err)
{
	char path[4200];
	struct dc_sweep_counts local;
	struct collect_ctx x = { pl, dir, c ? c : &local };
	int fd;
	int rc = sweep_file(path, sizeof path, dir, "sweep.csv", err);
	/* one writer at a time: several dcone sweep (and --collect) may work on
	 * one directory, and the table's temporary file is DIR/sweep.csv.tmp */
	if (rc == DC_OK)
		rc = dc_dirlock_take(dir, "sweep.lock", DC_LOCK_WAIT, NULL, &fd, err);
	if (rc != DC_OK)
		return rc;
	rc = dc_atomic_write(path, write_sweep, &x, err);
	if (fd >= 0)
		close(fd);
	return rc;
}

/* ---- the SLURM batch script -------------------------------------------------------
 * sbatch reads each #SBATCH line into words (SLURM's src/sbatch/opt.c,
 * _get_argument): blanks split words; '...' and "..." group (a blank or
 * a # inside is kept); a backslash takes the next character as it is,
 * inside quotes too; an unquoted # starts a comment.  It also reads
 * "hetjob" or "packjob" anywhere in the line, in any case, as the start
 * of another component of a heterogeneous job.  The value of --output is
 * a filename pattern: % starts a replacement (%4a the task's index, %%
 * a %), and a backslash anywhere turns every replacement off. */

/* 1 if s holds "hetjob" or "packjob" in any case. */
static int het_word(const char *s, size_t len)
{
	static const char *const words[] = { "hetjob", "packjob" };
	for (size_t i = 0; i < len; i++)
		for (size_t w = 0; w < sizeof words / sizeof words[0]; w++) {
			size_t n = strlen(words[w]);
			size_t j = 0;
			while (j < n && i + j < len && tolower((unsigned char)s[i + j]) == words[w][j])
				j++;
			if (j == n)
				return 1;
		}
	return 0;
}

/* s as one word of an #SBATCH line: as it is, or in double quotes with a
 * backslash before each " and \ if it holds a blank, a quote, a backslash
 * or a #. */
static int put_directive_word(FILE *f, const char *s)
{
	if (s[strcspn(s, " \t\"'\\#")] == '\0')
		return fputs(s, f) != EOF;
	int ok = fputc('"', f) != EOF;
	for (; ok && *s; s++)
		ok = (*s == '"' || *s == '\\' ? fputc('\\', f) != EOF : 1) && fputc(*s, f) != EOF;
	return ok && fputc('"', f) != EOF;
}

static int sbatch_reserved(const char *name, size_t len)
{
	static const char *const reserved[] = { "array", "output", "error", "wait", "parsable" };
	for (size_t i = 0; i < sizeof reserved / sizeof reserved[0]; i++)
		if (strlen(reserved[i]) == len && strncmp(name, reserved[i], len) == 0)
			return 1;
	return 0;
}

int dc_sbatch_check(const char *key, size_t klen, const char *value, char *err)
{
	char name[128];
	snprintf(name, sizeof name, "%.*s", (int)(klen < 100 ? klen : 100), key);
	int rc = dc_sweep_check_text("the sbatch option name", name, err);
	if (rc == DC_OK && value)
		rc = dc_sweep_check_text("the sbatch option's value", value, err);
	if (rc != DC_OK)
		return rc;
	size_t ok = strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_");
	if (klen == 0 || klen >= 100 || ok != klen || !isalnum((unsigned char)key[0])) {
		snprintf(err, DC_ERRLEN, "'%s' is not an sbatch option name (letters, digits and "
		         "'-', as in 'cpus-per-task')", name);
		return DC_EINVAL;
	}
	if (sbatch_reserved(key, klen)) {
		snprintf(err, DC_ERRLEN, "sbatch option '%s' is set by dcone sweep itself", name);
		return DC_EINVAL;
	}
	if (het_word(key, klen) || (value && het_word(value, strlen(value)))) {
		snprintf(err, DC_ERRLEN, "sbatch option '%s' holds 'hetjob' or 'packjob', which sbatch "
		         "reads in any #SBATCH line as the start of another job", name);
		return DC_EINVAL;
	}
	return DC_OK;
}

/* The option name of "--KEY=VALUE", "KEY=VALUE" or "--KEY": its length;
 * *value the text after '=' (NULL if none). */
static size_t opt_parts(const char *o, const char **name, const char **value)
{
	while (*o == '-')
		o++;
	*name = o;
	size_t l = strcspn(o, "=");
	*value = o[l] == '=' ? o + l + 1 : NULL;
	return l;
}

/* A directory whose path can go into the script: no control character
 * (the script's lines), no backslash (it would turn off the replacements
 * of --output), not "hetjob" or "packjob"; a relative one is checked with
 * the working directory before it. */
static int check_slurm_dir(const char *dir, char *err)
{
	char cwd[4096];
	int rc = DC_OK;
	if (dir[0] != '/' && !getcwd(cwd, sizeof cwd))
		rc = dc_io_errno(err, "cannot find the working directory for", dir);
	for (int i = dir[0] == '/'; rc == DC_OK && i < 2; i++) {
		const char *s = i == 0 ? cwd : dir;
		rc = dc_sweep_check_text("the sweep directory", s, err);
		if (rc == DC_OK && strchr(s, '\\')) {
			snprintf(err, DC_ERRLEN, "the sweep directory %.300s holds a backslash, which "
			         "would turn off SLURM's replacements in its output file names", s);
			rc = DC_EINVAL;
		} else if (rc == DC_OK && het_word(s, strlen(s))) {
			snprintf(err, DC_ERRLEN, "the sweep directory %.300s holds 'hetjob' or 'packjob', "
			         "which sbatch reads in any #SBATCH line as the start of another job", s);
			rc = DC_EINVAL;
		}
	}
	return rc;
}

int dc_sweep_slurm_check(const char *dir, const char *const *opts, int nopt, char *err)
{
	int rc = check_slurm_dir(dir, err);
	for (int k = 0; rc == DC_OK && k < nopt; k++) {
		const char *nm, *val;
		char msg[DC_ERRLEN], shown[160];
		size_t l = opt_parts(opts[k], &nm, &val);
		dc_escape(shown, sizeof shown, opts[k]);
		if (l == 0) {
			snprintf(err, DC_ERRLEN, "--sbatch '%s': expected KEY=VALUE, --KEY=VALUE or --KEY",
			         shown);
			rc = DC_EINVAL;
		} else if ((rc = dc_sbatch_check(nm, l, val, msg)) != DC_OK) {
			snprintf(err, DC_ERRLEN, "--sbatch '%s': %.330s", shown, msg);
		}
	}
	return rc;
}

/* One option of the script: --NAME (nlen bytes) with value (NULL: none). */
struct sbatch_opt {
	const char *name, *value;
	size_t nlen;
};

struct sbatch_ctx {
	const char *dir, *dcone;
	const struct sbatch_opt *opt;
	int nopt, max_parallel, npoints;
	const int *todo;
	int ntodo;
};

static int write_sbatch(FILE *f, const char *path, void *vctx, char *err)
{
	const struct sbatch_ctx *x = vctx;
	int ok = fputs("#!/bin/bash\n"
	               "# Written by 'dcone sweep --slurm': one array task per point of the sweep\n"
	               "# (docs/sweep.md).  Submit with sbatch; afterwards build DIR/sweep.csv with\n"
	               "# 'dcone sweep --collect DIR'.\n"
	               "#SBATCH --job-name=dcone-sweep\n"
	               "#SBATCH --array=", f) != EOF;
	/* the task ids, consecutive ones as ranges: 0-3,5,7-9 */
	int n = x->todo ? x->ntodo : x->npoints;
	for (int i = 0; ok && i < n;) {
		int a = x->todo ? x->todo[i] : i, j = i;
		while (j + 1 < n && (x->todo ? x->todo[j + 1] : j + 1) == a + (j + 1 - i))
			j++;
		int b = x->todo ? x->todo[j] : j;
		ok = (i > 0 ? fputc(',', f) != EOF : 1) &&
		     (a == b ? fprintf(f, "%d", a) : fprintf(f, "%d-%d", a, b)) > 0;
		i = j + 1;
	}
	if (ok && x->max_parallel > 0)
		ok = fprintf(f, "%%%d", x->max_parallel) > 0;
	/* DIR/slurm/p%4a.out, with each % of DIR as %% */
	size_t dl = strlen(x->dir), m = 0;
	char *out = malloc(2 * dl + 32);
	if (!out) {
		snprintf(err, DC_ERRLEN, "out of memory writing %.300s", path);
		return DC_ENOMEM;
	}
	for (size_t i = 0; i < dl; i++)
		if ((out[m++] = x->dir[i]) == '%')
			out[m++] = '%';
	snprintf(out + m, 32, "/slurm/p%%4a.out");
	ok = ok && fputs("\n#SBATCH --output=", f) != EOF && put_directive_word(f, out) &&
	     fputc('\n', f) != EOF;
	free(out);
	/* the plan's options, then the command line's; a later one replaces
	 * an earlier one of the same name */
	for (int i = 0; ok && i < x->nopt; i++) {
		const struct sbatch_opt *o = &x->opt[i];
		int later = 0;
		for (int k = i + 1; k < x->nopt; k++)
			later |= x->opt[k].nlen == o->nlen && strncmp(x->opt[k].name, o->name, o->nlen) == 0;
		if (later)
			continue;
		ok = fprintf(f, "#SBATCH --%.*s", (int)o->nlen, o->name) > 0 &&
		     (!o->value || (fputc('=', f) != EOF && put_directive_word(f, o->value))) &&
		     fputc('\n', f) != EOF;
	}
	ok = ok && fputs("\n# one OpenMP thread per CPU the task was given\n"
	                 "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
	                 "exec ", f) != EOF;
	ok = ok && dc_shell_quote(f, x->dcone) &&
	     fputs(" sweep --point \"$SLURM_ARRAY_TASK_ID\" ", f) != EOF &&
	     dc_shell_quote(f, x->dir) && fputc('\n', f) != EOF;
	return ok ? DC_OK : dc_io_errno(err, "cannot write", path);
}

int dc_sweep_write_sbatch(const struct dc_plan *pl, const char *dir, const char *dcone,
                          const char *const *opts, int nopt, int max_parallel,
                          const int *todo, int ntodo, char *script, size_t len, char *err)
{
	char sub[4200];

	if ((todo && ntodo < 1) || (!todo && pl->npoints < 1)) {
		snprintf(err, DC_ERRLEN, "no point to run");
		return DC_EINVAL;
	}
	if (dir[0] != '/' || dcone[0] != '/') {
		snprintf(err, DC_ERRLEN, "the batch script needs absolute paths, got %.200s and %.200s",
		         dir, dcone);
		return DC_EINVAL;
	}
	int rc = dc_sweep_slurm_check(dir, opts, nopt, err);
	if (rc == DC_OK)
		rc = dc_sweep_check_text("the path of the dcone program", dcone, err);
	if (rc != DC_OK)
		return rc;
	if (snprintf(sub, sizeof sub, "%s/slurm", dir) >= (int)sizeof sub ||
	    snprintf(script, len, "%s/slurm/sweep.sbatch", dir) >= (int)len) {
		snprintf(err, DC_ERRLEN, "sweep directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	struct sbatch_opt *o = malloc((size_t)(pl->nsbatch + nopt + 1) * sizeof *o);
	if (!o) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	for (int i = 0; i < pl->nsbatch; i++)
		o[i] = (struct sbatch_opt){ pl->sbatch[i].key, pl->sbatch[i].value,
		                            strlen(pl->sbatch[i].key) };
	for (int k = 0; k < nopt; k++) {
		struct sbatch_opt *c = &o[pl->nsbatch + k];
		c->nlen = opt_parts(opts[k], &c->name, &c->value);
	}
	struct sbatch_ctx x = { dir, dcone, o, pl->nsbatch + nopt, max_parallel, pl->npoints,
	                        todo, ntodo };
	rc = dc_io_mkdir(sub, err);
	if (rc == DC_OK)
		rc = dc_atomic_write(script, write_sbatch, &x, err);
	free(o);
	return rc;
}
