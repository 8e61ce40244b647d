/* dcone converge's library: the plan of the levels, their check against the
 * lattice's rules, and the report of their observables (converge.h). */
#include "sweep/converge.h"

#include <dirent.h>
#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "io/atomic.h"
#include "io/json.h"
#include "io/outdir.h"
#include "io/table_csv.h"
#include "plot/plot.h"

const char *const dc_converge_observables[] = { "F_c", "eps_c", "n_w", "theta_c_first", NULL };

/* The shortest %g text that reads back to v. */
static void shortest(double v, char *buf, size_t len)
{
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(buf, len, "%.*g", prec, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

int dc_converge_parse_levels(const char *list, double h, struct dc_converge_level *lv, int *n,
                             char *err)
{
	*n = 0;
	const char *s = list;
	while (*s) {
		const char *end = strchr(s, ',');
		size_t len = end ? (size_t)(end - s) : strlen(s);
		char item[40];
		while (len > 0 && (*s == ' ' || *s == '\t')) {
			s++;
			len--;
		}
		while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\t'))
			len--;
		if (len == 0 || len >= sizeof item) {
			snprintf(err, DC_ERRLEN, "--q0 '%.200s': item %d is %s", list, *n + 1,
			         len == 0 ? "empty" : "too long");
			return DC_EINVAL;
		}
		memcpy(item, s, len);
		item[len] = '\0';
		char *rest;
		errno = 0;
		double v = strtod(item, &rest);
		int of_h = (rest[0] == 'h' && rest[1] == '\0');
		if (rest == item || errno || (!of_h && rest[0] != '\0') || !(v > 0) || !isfinite(v)) {
			snprintf(err, DC_ERRLEN, "--q0 '%.200s': '%s' is not a spacing: a number > 0 "
			         "[mm], or a multiple of h such as 10h", list, item);
			return DC_EINVAL;
		}
		if (*n >= DC_CONVERGE_MAX_LEVELS) {
			snprintf(err, DC_ERRLEN, "--q0 '%.200s': more than %d levels", list,
			         DC_CONVERGE_MAX_LEVELS);
			return DC_EINVAL;
		}
		struct dc_converge_level *l = &lv[(*n)++];
		l->q0 = of_h ? v * h : v;
		memcpy(l->text, item, len + 1);
		if (*n > 1 && !(l->q0 < lv[*n - 2].q0)) {
			snprintf(err, DC_ERRLEN, "--q0 '%.200s': the levels go from coarse to fine, but "
			         "%s (%g mm) follows %s (%g mm)", list, l->text, l->q0, lv[*n - 2].text,
			         lv[*n - 2].q0);
			return DC_EINVAL;
		}
		if (!end)
			break;
		s = end + 1;
	}
	if (*n < 2) {
		snprintf(err, DC_ERRLEN, "--q0 '%.200s': at least two levels are needed (three for an "
		         "observed order)", list);
		return DC_EINVAL;
	}
	return DC_OK;
}

int dc_converge_plan_text(const struct dc_params *p, const struct dc_params_prov *prov,
                          const struct dc_converge_level *lv, int n, char **text, char *err)
{
	const int iq0 = dc_params_index("q0"), icr = dc_params_index("contact_radius");
	char buf[64];
	size_t len = 0;
	*text = NULL;
	if (prov->where[iq0][0]) {
		snprintf(err, DC_ERRLEN, "q0 is set (from %.200s), but it is what dcone converge varies: "
		         "give the levels with --q0", prov->where[iq0]);
		return DC_EINVAL;
	}
	FILE *f = open_memstream(text, &len);
	if (!f) {
		snprintf(err, DC_ERRLEN, "out of memory writing the plan");
		return DC_ENOMEM;
	}
	int ok = fprintf(f, "; dcone converge: %d levels of the lattice spacing q0, coarse to fine:",
	                 n) > 0;
	for (int k = 0; ok && k < n; k++)
		ok = fprintf(f, " %s", lv[k].text) > 0;
	ok = ok && fprintf(f, "\n[base]\n") > 0;
	for (int i = 0; ok && i < dc_params_count(); i++) {
		if (!prov->where[i][0])
			continue;
		const struct dc_param_info *pi = dc_params_info(i);
		dc_params_format_value(p, i, buf, sizeof buf);
		if (dc_params_auto_text(i) && strcmp(buf, "0") == 0)
			snprintf(buf, sizeof buf, "auto");
		ok = fprintf(f, "%s = %s\n", pi->key, buf) > 0;
	}
	if (ok && !prov->where[icr][0]) {
		shortest(p->h / 2, buf, sizeof buf);
		ok = fprintf(f, "; the sheet's half-thickness h/2 on every level, not q0/2\n"
		             "contact_radius = %s\n", buf) > 0;
	}
	ok = ok && fprintf(f, "[sweep]\nq0 = ") > 0;
	for (int k = 0; ok && k < n; k++) {
		shortest(lv[k].q0, buf, sizeof buf);
		ok = fprintf(f, "%s%s", k ? ", " : "", buf) > 0;
	}
	ok = ok && fprintf(f, "\n") > 0;
	if (fclose(f) != 0 || !ok) {
		free(*text);
		*text = NULL;
		snprintf(err, DC_ERRLEN, "out of memory writing the plan");
		return DC_ENOMEM;
	}
	return DC_OK;
}

int dc_converge_plan(const struct dc_params *p, const struct dc_params_prov *prov,
                     const struct dc_converge_level *lv, int n, struct dc_plan *pl, char *err)
{
	char *text, path[4096];
	memset(pl, 0, sizeof *pl);
	int rc = dc_converge_plan_text(p, prov, lv, n, &text, err);
	if (rc != DC_OK)
		return rc;
	const char *tmp = getenv("TMPDIR");
	snprintf(path, sizeof path, "%s/dcone-converge-XXXXXX", tmp && *tmp ? tmp : "/tmp");
	int fd = mkstemp(path);
	if (fd < 0) {
		free(text);
		return dc_io_errno(err, "cannot create", path);
	}
	size_t len = strlen(text), at = 0;
	while (at < len) {
		ssize_t w = write(fd, text + at, len - at);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			break;
		at += (size_t)w;
	}
	free(text);
	if (at < len || close(fd) != 0) {
		rc = dc_io_errno(err, "cannot write", path);
		unlink(path);
		return rc;
	}
	rc = dc_plan_load_as(pl, path, "plan.ini", err);
	unlink(path);
	return rc;
}

int dc_converge_check(const struct dc_plan *pl, char *err)
{
	struct dc_params_prov *prov = malloc(sizeof *prov);
	char msg[DC_ERRLEN];
	int rc = DC_OK;
	if (!prov) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	for (int k = 0; rc == DC_OK && k < pl->npoints; k++) {
		struct dc_params p;
		rc = dc_plan_point(pl, k, &p, prov, msg);
		if (rc != DC_OK) {
			snprintf(err, DC_ERRLEN, "level %d: %.400s", k, msg);
			break;
		}
		double cr = p.contact_radius > 0 ? p.contact_radius : p.q0 / 2;
		double reach = p.ring_lip + cr, circ = p.q0 / sqrt(3.0);
		if (!(reach > circ)) {
			snprintf(err, DC_ERRLEN, "level %d (q0 = %g mm = %g h): reach = ring_lip + "
			         "contact_radius = %g + %g = %g mm must exceed q0/sqrt(3) = %g mm, the "
			         "lattice's triangle circumradius: raise ring_lip above %g mm for every "
			         "level, or leave this level out (no q0 above sqrt(3) reach = %g mm is "
			         "possible at this reach)", k, p.q0, p.q0 / p.h, p.ring_lip, cr, reach, circ,
			         circ - cr, sqrt(3.0) * reach);
			rc = DC_EINVAL;
		} else if (dc_params_resolve(&p, prov, msg) != DC_OK) {
			snprintf(err, DC_ERRLEN, "level %d (q0 = %g mm = %g h): %.380s", k, p.q0,
			         p.q0 / p.h, msg);
			rc = DC_EINVAL;
		}
	}
	free(prov);
	return rc;
}

/* ---- the report ------------------------------------------------------------------- */

/* A number of summary.json (null, absent: NAN). */
static double json_num(const cJSON *o, const char *key)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
	return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* The force at eps, linear between the rows of steps.csv around it (a row
 * at eps exactly: its force).  NAN outside the rows or with a non-finite
 * value. */
static double force_at(const struct dc_csv_table *t, double eps)
{
	int ce = dc_csv_table_column(t, "eps"), cf = dc_csv_table_column(t, "force");
	if (ce < 0 || cf < 0)
		return NAN;
	for (int r = 0; r < t->nrow; r++) {
		double e0 = strtod(t->cell[r * t->ncol + ce], NULL);
		double f0 = strtod(t->cell[r * t->ncol + cf], NULL);
		if (e0 == eps)
			return f0;
		if (r + 1 < t->nrow) {
			double e1 = strtod(t->cell[(r + 1) * t->ncol + ce], NULL);
			double f1 = strtod(t->cell[(r + 1) * t->ncol + cf], NULL);
			if (e0 < eps && eps < e1)
				return f0 + (f1 - f0) * (eps - e0) / (e1 - e0);
		}
	}
	return NAN;
}

/* Level k's values of every observable into res[*][k]. */
static int read_level(const struct dc_plan *pl, const char *dir, int k,
                      const struct dc_converge_opts *o, struct dc_converge_obs *res, char *err)
{
	struct dc_point_result pr;
	struct dc_params p;
	char pdir[4200], path[4300], msg[DC_ERRLEN];
	int nres = o->nobs + o->nforce;
	int rc = dc_plan_point(pl, k, &p, NULL, err);
	if (rc != DC_OK)
		return rc;
	for (int j = 0; j < nres; j++) {
		res[j].q0[k] = p.q0;
		res[j].h = p.h;
		res[j].value[k] = NAN;
		res[j].n = pl->npoints;
	}
	if (dc_point_result_read(dir, k, &pr, msg) != DC_OK)
		pr.status = DC_POINT_PENDING;
	for (int j = 0; j < nres; j++)
		snprintf(res[j].status[k], sizeof res[j].status[k], "%s",
		         dc_point_status_name(pr.status));
	if (pr.status != DC_POINT_DONE)
		return DC_OK;
	rc = dc_sweep_point_dir(pdir, sizeof pdir, dir, k, err);
	if (rc != DC_OK)
		return rc;
	unsigned char *buf;
	size_t len;
	snprintf(path, sizeof path, "%s/summary.json", pdir);
	rc = dc_io_read_file(path, 1 << 24, &buf, &len, err);
	if (rc != DC_OK)
		return rc;
	cJSON *sum = cJSON_Parse((const char *)buf);
	free(buf);
	if (!sum) {
		snprintf(err, DC_ERRLEN, "%.300s is not valid JSON", path);
		return DC_EIO;
	}
	for (int j = 0; j < o->nobs; j++)
		res[j].value[k] = json_num(sum, o->obs[j]);
	cJSON_Delete(sum);
	if (o->nforce > 0) {
		struct dc_csv_table t;
		snprintf(path, sizeof path, "%s/steps.csv", pdir);
		rc = dc_csv_table_read(path, &t, err);
		if (rc != DC_OK)
			return rc;
		for (int j = 0; j < o->nforce; j++)
			res[o->nobs + j].value[k] = force_at(&t, o->force_at[j]);
		dc_csv_table_free(&t);
	}
	return DC_OK;
}

struct csv_ctx {
	const struct dc_converge_obs *res;
	int nres;
};

static int write_csv(FILE *f, const char *path, void *vctx, char *err)
{
	const struct csv_ctx *c = vctx;
	char flags[160];
	int ok = fprintf(f, "observable,level,dir,q0,q0_over_h,status,value,p,gci,spread,u,"
	                 "flags\n") > 0;
	for (int j = 0; ok && j < c->nres; j++) {
		const struct dc_converge_obs *r = &c->res[j];
		for (int k = 0; ok && k < r->n; k++)
			ok = fprintf(f, "%s,%d,p%04d,%.17g,%.17g,%s,%.17g,,,,,\n", r->name, k, k, r->q0[k],
			             r->q0[k] / r->h, r->status[k], r->value[k]) > 0;
		dc_conv_flags_text(r->est.flags, flags, sizeof flags);
		ok = ok && fprintf(f, "%s,extrapolated,,0,0,,%.17g,%.17g,%.17g,%.17g,%.17g,\"%s\"\n",
		                   r->name, r->est.f0, r->est.p, r->est.gci, r->est.spread, r->est.u,
		                   flags) > 0;
	}
	if (!ok)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

static cJSON *obs_json(const struct dc_converge_obs *r)
{
	cJSON *o = cJSON_CreateObject(), *lv = cJSON_CreateArray(), *fl = cJSON_CreateArray();
	int ok = o && lv && fl && cJSON_AddStringToObject(o, "name", r->name) &&
	         dc_json_add_num(o, "p", r->est.p) && dc_json_add_num(o, "f0", r->est.f0) &&
	         dc_json_add_num(o, "f_fine", r->est.f_fine) && dc_json_add_num(o, "gci", r->est.gci) &&
	         dc_json_add_num(o, "spread", r->est.spread) &&
	         cJSON_AddNumberToObject(o, "subsets", r->est.nsubsets) &&
	         dc_json_add_num(o, "u", r->est.u) &&
	         cJSON_AddNumberToObject(o, "levels_used", r->est.used) &&
	         cJSON_AddStringToObject(o, "message", r->est.message);
	for (int b = 0; ok && b < DC_CONV_NFLAGS; b++)
		if (r->est.flags & (1 << b))
			ok = cJSON_AddItemToArray(fl, cJSON_CreateString(dc_conv_flag_name(b)));
	for (int k = 0; ok && k < r->n; k++) {
		cJSON *l = cJSON_CreateObject();
		char d[16];
		snprintf(d, sizeof d, "p%04d", k);
		ok = l && cJSON_AddItemToArray(lv, l) && cJSON_AddStringToObject(l, "dir", d) &&
		     dc_json_add_num(l, "q0", r->q0[k]) && dc_json_add_num(l, "q0_over_h", r->q0[k] / r->h) &&
		     cJSON_AddStringToObject(l, "status", r->status[k]) &&
		     dc_json_add_num(l, "value", r->value[k]);
	}
	if (ok && cJSON_AddItemToObject(o, "flags", fl)) {
		fl = NULL;
		if (cJSON_AddItemToObject(o, "levels", lv))
			return o;
		lv = NULL;
	}
	cJSON_Delete(fl);
	cJSON_Delete(lv);
	cJSON_Delete(o);
	return NULL;
}

static int write_json(const char *path, const struct dc_converge_obs *res, int nres,
                      const struct dc_converge_opts *o, char *err)
{
	cJSON *j = cJSON_CreateObject(), *arr = cJSON_CreateArray();
	int ok = j && arr && cJSON_AddStringToObject(j, "method", "Richardson extrapolation, order "
	                                             "by Celik et al. 2008, GCI by Roache") &&
	         dc_json_add_num(j, "h", nres > 0 ? res[0].h : NAN) &&
	         dc_json_add_num(j, "safety_factor", o->est.fs3) &&
	         dc_json_add_num(j, "safety_factor_two_levels", o->est.fs2) &&
	         dc_json_add_num(j, "assumed_order", o->est.p_assumed) &&
	         dc_json_add_num(j, "p_min", o->est.p_min) && dc_json_add_num(j, "p_max", o->est.p_max) &&
	         cJSON_AddStringToObject(j, "quoted", "u = max(gci, spread)") &&
	         cJSON_AddStringToObject(j, "force_at", "linear between the load steps around eps");
	for (int k = 0; ok && k < nres; k++) {
		cJSON *x = obs_json(&res[k]);
		ok = x && cJSON_AddItemToArray(arr, x);
	}
	if (!ok || !cJSON_AddItemToObject(j, "observables", arr)) {
		if (!ok)
			cJSON_Delete(arr);
		cJSON_Delete(j);
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		return DC_ENOMEM;
	}
	return dc_json_write(path, j, err);
}

static int write_figure(const char *dir, const struct dc_converge_obs *res, int nres, char *err)
{
	char path[4300];
	struct dc_plot_conv *pc = calloc((size_t)(nres > 0 ? nres : 1), sizeof *pc);
	if (!pc) {
		snprintf(err, DC_ERRLEN, "out of memory drawing converge.png");
		return DC_ENOMEM;
	}
	char (*flags)[160] = calloc((size_t)(nres > 0 ? nres : 1), sizeof *flags);
	if (!flags) {
		free(pc);
		snprintf(err, DC_ERRLEN, "out of memory drawing converge.png");
		return DC_ENOMEM;
	}
	for (int j = 0; j < nres; j++) {
		dc_conv_flags_text(res[j].est.flags, flags[j], sizeof flags[j]);
		pc[j] = (struct dc_plot_conv){ res[j].name, res[j].n, res[j].q0, res[j].value,
		                               res[j].est.f0, res[j].est.p, res[j].est.u,
		                               res[j].est.fine >= 0 ? res[j].q0[res[j].est.fine] : NAN,
		                               res[j].est.f_fine, flags[j] };
	}
	snprintf(path, sizeof path, "%s/converge.png", dir);
	int rc = dc_plot_converge(path, pc, nres, err);
	free(pc);
	free(flags);
	if (rc != DC_OK)
		return rc;
	snprintf(path, sizeof path, "%s/converge.py", dir);
	cJSON *c = cJSON_CreateObject();
	if (!c || !cJSON_AddStringToObject(c, "name", "converge") ||
	    !cJSON_AddStringToObject(c, "format", "png") || !cJSON_AddStringToObject(c, "dir", ".")) {
		cJSON_Delete(c);
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		return DC_ENOMEM;
	}
	rc = dc_figscript_write(path, "converge", c, err);
	cJSON_Delete(c);
	return rc;
}

int dc_converge_report(const struct dc_plan *pl, const char *dir,
                       const struct dc_converge_opts *o, struct dc_converge_obs **res_out,
                       int *nres_out, char *err)
{
	char path[4300];
	const int nres = o->nobs + o->nforce;
	*res_out = NULL;
	*nres_out = 0;
	if (pl->npoints > DC_CONVERGE_MAX_LEVELS || nres > DC_CONVERGE_MAX_OBS || nres < 1) {
		snprintf(err, DC_ERRLEN, "%d levels and %d observables: at most %d and %d", pl->npoints,
		         nres, DC_CONVERGE_MAX_LEVELS, DC_CONVERGE_MAX_OBS);
		return DC_EINVAL;
	}
	struct dc_converge_obs *res = calloc((size_t)nres, sizeof *res);
	if (!res) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	for (int j = 0; j < o->nobs; j++)
		snprintf(res[j].name, sizeof res[j].name, "%s", o->obs[j]);
	for (int j = 0; j < o->nforce; j++) {
		char v[30];
		shortest(o->force_at[j], v, sizeof v);
		snprintf(res[o->nobs + j].name, sizeof res[o->nobs + j].name, "force_at_%.28s", v);
	}
	int rc = DC_OK;
	for (int k = 0; rc == DC_OK && k < pl->npoints; k++)
		rc = read_level(pl, dir, k, o, res, err);
	for (int j = 0; rc == DC_OK && j < nres; j++)
		rc = dc_conv_estimate(res[j].n, res[j].q0, res[j].value, &o->est, &res[j].est, err);
	if (rc == DC_OK) {
		struct csv_ctx c = { res, nres };
		snprintf(path, sizeof path, "%s/converge.csv", dir);
		rc = dc_atomic_write(path, write_csv, &c, err);
	}
	if (rc == DC_OK) {
		snprintf(path, sizeof path, "%s/converge.json", dir);
		rc = write_json(path, res, nres, o, err);
	}
	if (rc == DC_OK && o->figure)
		rc = write_figure(dir, res, nres, err);
	if (rc != DC_OK) {
		free(res);
		return rc;
	}
	*res_out = res;
	*nres_out = nres;
	return DC_OK;
}

/* ---- starting afresh (--force) -------------------------------------------------- */

static int remove_entry(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
	(void)st;
	(void)type;
	if (ftw->level == 0)
		return 0;           /* DIR itself stays */
	return remove(path) == 0 ? 0 : -1;
}

int dc_converge_clear(const char *dir, char *err)
{
	char path[4300];
	unsigned char *buf = NULL;
	size_t len;
	static const char mark[] = "; dcone converge:";
	snprintf(path, sizeof path, "%s/plan.ini", dir);
	if (dc_io_read_file(path, 1 << 24, &buf, &len, err) != DC_OK ||
	    strncmp((const char *)buf, mark, sizeof mark - 1) != 0) {
		free(buf);
		snprintf(err, DC_ERRLEN, "%.300s is not empty and not a convergence directory (no "
		         "plan.ini written by dcone converge): it is left as it is, even with --force",
		         dir);
		return DC_EEXIST;
	}
	free(buf);
	int fd = -1;
	int rc = dc_dirlock_take(dir, "sweep.lock", DC_LOCK_FAIL, NULL, &fd, err);
	if (rc != DC_OK)
		return rc;
	DIR *d = opendir(dir);
	if (!d) {
		if (fd >= 0)
			close(fd);
		return dc_io_errno(err, "cannot read", dir);
	}
	struct dirent *e;
	while (rc == DC_OK && (e = readdir(d)) != NULL) {
		if (e->d_name[0] != 'p' || strspn(e->d_name + 1, "0123456789") != strlen(e->d_name + 1))
			continue;
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		if (dc_dirlock_held(path, "point.lock") || dc_dirlock_held(path, dc_run_lock)) {
			snprintf(err, DC_ERRLEN, "%.300s is in use by another process: --force clears a "
			         "convergence directory only when nothing runs in it", path);
			rc = DC_EBUSY;
		}
	}
	closedir(d);
	if (rc == DC_OK && nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0)
		rc = dc_io_errno(err, "cannot clear", dir);
	if (fd >= 0)
		close(fd);
	return rc;
}
