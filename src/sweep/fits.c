/* dcone fit: relations fitted to a sweep's sweep.csv, written to
 * DIR/fits.json and DIR/fits/NAME.png (dcone/sweep.h, docs/output.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "dcone/fit.h"
#include "io/atomic.h"
#include "io/table_csv.h"
#include "plot/plot.h"
#include "dcone/sweep.h"
#include "io/json.h"

/* The names an expression may use: the table's columns, then nu and
 * theta_dcone. */
struct names {
	const struct dc_csv_table *t;
};

static int lookup(void *ctx, const char *name)
{
	const struct names *nm = ctx;
	int c = dc_csv_table_column(nm->t, name);
	if (c >= 0)
		return c;
	if (strcmp(name, "nu") == 0)
		return nm->t->ncol;
	if (strcmp(name, "theta_dcone") == 0)
		return nm->t->ncol + 1;
	return -1;
}

static double cell_value(const char *s)
{
	char *end;
	double v = strtod(s, &end);
	return end != s && *end == '\0' ? v : NAN;
}

/* The rows of t (a sweep table: those whose status is done; a steps table:
 * all); x and y of each. */
static int fit_one(const struct dc_csv_table *t, const struct dc_relation *rel, double conf,
                   struct dc_fit_result *r, char *err)
{
	struct names nm = { t };
	struct dc_expr *ex = NULL, *ey = NULL;
	char msg[DC_ERRLEN];
	int rc = dc_expr_parse(&ex, rel->x, lookup, &nm, msg);
	if (rc == DC_OK)
		rc = dc_expr_parse(&ey, rel->y, lookup, &nm, msg);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "relation %.40s (%.100s): %.300s", rel->name, r->table, msg);
		dc_expr_free(ex);
		return rc;
	}
	const int cs = dc_csv_table_column(t, "status"), cp = dc_csv_table_column(t, "point"),
	          cstep = dc_csv_table_column(t, "step");   /* per point: fit_table checked it */
	double *vars = malloc((size_t)(t->ncol + 2) * sizeof *vars);
	r->point = malloc((size_t)(t->nrow > 0 ? t->nrow : 1) * sizeof *r->point);
	r->x = malloc((size_t)(t->nrow > 0 ? t->nrow : 1) * sizeof *r->x);
	r->y = malloc((size_t)(t->nrow > 0 ? t->nrow : 1) * sizeof *r->y);
	if (!vars || !r->point || !r->x || !r->y) {
		free(vars);
		dc_expr_free(ex);
		dc_expr_free(ey);
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	const char *held_value[16] = { 0 };
	int held_col[16], nheld = 0;
	char held[256];
	snprintf(held, sizeof held, "%s", rel->held ? rel->held : "");
	char *save = NULL;
	for (char *h = strtok_r(held, ",", &save); h && nheld < 16;
	     h = strtok_r(NULL, ",", &save))
		held_col[nheld++] = dc_csv_table_column(t, h);
	r->why[0] = '\0';
	for (int i = 0; i < t->nrow; i++) {
		char *const *row = t->cell + (size_t)i * (size_t)t->ncol;
		if (!rel->per_point && (cs < 0 || strcmp(row[cs], "done") != 0))
			continue;
		for (int c = 0; c < t->ncol; c++)
			vars[c] = cell_value(row[c]);
		vars[t->ncol] = dc_fit_nu;
		vars[t->ncol + 1] = dc_fit_theta_dcone;
		double x = dc_expr_eval(ex, vars), y = dc_expr_eval(ey, vars);
		if (!(isfinite(x) && isfinite(y) && (rel->linear || (x > 0 && y > 0)))) {
			r->dropped++;
			continue;
		}
		for (int h = 0; h < nheld && !r->why[0]; h++) {
			if (held_col[h] < 0)
				continue;
			const char *v = row[held_col[h]];
			if (!held_value[h])
				held_value[h] = v;
			else if (strcmp(held_value[h], v) != 0)
				snprintf(r->why, sizeof r->why, "%s takes more than one value (%.40s, %.40s) "
				         "over the rows; this relation holds it fixed", t->name[held_col[h]],
				         held_value[h], v);
		}
		/* the point's number, or (per point) the row's step */
		r->point[r->n] = rel->per_point ? atoi(row[cstep]) : cp >= 0 ? atoi(row[cp]) : i;
		r->x[r->n] = x;
		r->y[r->n] = y;
		r->n++;
	}
	free(vars);
	dc_expr_free(ex);
	dc_expr_free(ey);
	int distinct = 0;
	for (int i = 0; i < r->n && distinct < 2; i++)
		distinct = r->x[i] != r->x[0] ? 2 : 1;
	if (r->why[0]) {
		/* said above */
	} else if (r->n < 3) {
		snprintf(r->why, sizeof r->why, "%d %srow(s) with x = %.60s%s and y = %.60s%s "
		         "(%d left out): a fit with a confidence interval needs 3", r->n,
		         rel->per_point ? "" : "done ", rel->x, rel->linear ? " finite" : " > 0", rel->y,
		         rel->linear ? " finite" : " > 0", r->dropped);
	} else if (distinct < 2) {
		snprintf(r->why, sizeof r->why, "x = %.60s takes one value (%.6g) over the %d rows",
		         rel->x, r->x[0], r->n);
	} else if ((rel->linear ? dc_fit_linear : dc_fit_loglog)(r->n, r->x, r->y, conf, &r->fit,
	                                                          msg) != DC_OK) {
		snprintf(r->why, sizeof r->why, "%s", msg);
	} else {
		r->ok = 1;
	}
	return DC_OK;
}

/* ---- fits.json ---------------------------------------------------------------- */

static int add_array(cJSON *o, const char *key, int n, const double *v, const int *iv)
{
	cJSON *a = cJSON_AddArrayToObject(o, key);
	int ok = a != NULL;
	for (int i = 0; ok && i < n; i++) {
		char t[40];
		if (iv)
			snprintf(t, sizeof t, "%d", iv[i]);
		else
			snprintf(t, sizeof t, "%.17g", v[i]);
		cJSON *item = cJSON_CreateRaw(t);
		ok = item && cJSON_AddItemToArray(a, item);
	}
	return ok;
}

static int write_json(const char *path, const char *source, int nrow, double conf,
                      const struct dc_fit_result *res, int n, char *err)
{
	cJSON *o = cJSON_CreateObject(), *arr = NULL;
	int ok = o && cJSON_AddStringToObject(o, "source", source) &&
	         cJSON_AddNumberToObject(o, "rows", nrow) && dc_json_add_num(o, "confidence", conf) &&
	         (arr = cJSON_AddArrayToObject(o, "fits"));
	for (int k = 0; ok && k < n; k++) {
		const struct dc_fit_result *r = &res[k];
		cJSON *j = cJSON_CreateObject();
		ok = j && cJSON_AddItemToArray(arr, j) &&
		     cJSON_AddStringToObject(j, "name", r->name) &&
		     cJSON_AddStringToObject(j, "relation", r->rel.name) &&
		     cJSON_AddStringToObject(j, "table", r->table) &&
		     (r->of_point >= 0 ? cJSON_AddNumberToObject(j, "point", r->of_point) != NULL
		                       : cJSON_AddNullToObject(j, "point") != NULL) &&
		     cJSON_AddStringToObject(j, "description", r->rel.doc ? r->rel.doc : "") &&
		     cJSON_AddStringToObject(j, "x", r->rel.x) && cJSON_AddStringToObject(j, "y", r->rel.y) &&
		     cJSON_AddStringToObject(j, "model", r->rel.linear ? "linear" : "loglog") &&
		     dc_json_add_num(j, "expected_slope", r->rel.expected) &&
		     cJSON_AddStringToObject(j, "held", r->rel.held ? r->rel.held : "") &&
		     cJSON_AddNumberToObject(j, "n", r->n) && cJSON_AddNumberToObject(j, "left_out", r->dropped);
		if (ok && !r->ok) {
			ok = cJSON_AddStringToObject(j, "skipped", r->why) != NULL;
			continue;
		}
		const struct dc_fit *f = &r->fit;
		const struct { const char *key; double v; } num[] = {
			{ "slope", f->slope }, { "slope_se", f->slope_se }, { "t", f->t },
			{ "slope_lo", f->slope_lo }, { "slope_hi", f->slope_hi },
			{ "intercept", f->intercept }, { "intercept_se", f->intercept_se },
			{ "intercept_lo", f->intercept_lo }, { "intercept_hi", f->intercept_hi },
			{ "prefactor", f->prefactor }, { "r2", f->r2 },
		};
		for (size_t m = 0; ok && m < sizeof num / sizeof num[0]; m++)
			ok = dc_json_add_num(j, num[m].key, num[m].v);
		ok = ok &&
		     cJSON_AddBoolToObject(j, "expected_in_ci", isfinite(r->rel.expected) &&
		                           r->rel.expected >= f->slope_lo && r->rel.expected <= f->slope_hi) &&
		     add_array(j, r->of_point >= 0 ? "steps" : "points", r->n, NULL, r->point) && add_array(j, "x_values", r->n, r->x, NULL) &&
		     add_array(j, "y_values", r->n, r->y, NULL) &&
		     (r->figure[0] ? cJSON_AddStringToObject(j, "figure", r->figure) != NULL
		                   : cJSON_AddNullToObject(j, "figure") != NULL);
	}
	if (!ok) {
		cJSON_Delete(o);
		o = NULL;
	}
	return dc_json_write(path, o, err);
}

void dc_fit_results_free(struct dc_fit_result *res, int n)
{
	for (int k = 0; res && k < n; k++) {
		free(res[k].point);
		free(res[k].x);
		free(res[k].y);
	}
	free(res);
}

/* The done points of the sweep table t: their numbers and directories. */
static int done_points(const struct dc_csv_table *t, int *npt, int **num, char ***dir, char *err)
{
	const int cs = dc_csv_table_column(t, "status"), cp = dc_csv_table_column(t, "point"),
	          cd = dc_csv_table_column(t, "dir");
	*npt = 0;
	*num = malloc((size_t)(t->nrow > 0 ? t->nrow : 1) * sizeof **num);
	*dir = malloc((size_t)(t->nrow > 0 ? t->nrow : 1) * sizeof **dir);
	if (!*num || !*dir) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	if (cp < 0 || cd < 0) {
		snprintf(err, DC_ERRLEN, "sweep.csv has no column '%s': a per-point relation needs "
		         "each point's directory", cp < 0 ? "point" : "dir");
		return DC_EIO;
	}
	for (int i = 0; i < t->nrow; i++) {
		char *const *row = t->cell + (size_t)i * (size_t)t->ncol;
		if (strcmp(row[cs], "done") != 0)
			continue;
		(*num)[*npt] = atoi(row[cp]);
		(*dir)[*npt] = row[cd];
		(*npt)++;
	}
	return DC_OK;
}

/* Fits relation rel to the table at DIR/table (read here unless t is
 * given) into r. */
static int fit_table(const char *dir, const char *table, const struct dc_csv_table *t,
                     const struct dc_relation *rel, int of_point, double conf,
                     struct dc_fit_result *r, char *err)
{
	r->rel = *rel;
	r->of_point = of_point;
	snprintf(r->table, sizeof r->table, "%s", table);
	if (of_point >= 0)
		snprintf(r->name, sizeof r->name, "%.80s-p%04d", rel->name, of_point);
	else
		snprintf(r->name, sizeof r->name, "%.90s", rel->name);
	if (t)
		return fit_one(t, rel, conf, r, err);
	struct dc_csv_table own;
	char path[4400];
	snprintf(path, sizeof path, "%s/%s", dir, table);
	/* a point without a readable steps table is one fit skipped, not the end
	 * of the others */
	char msg[DC_ERRLEN];
	if (dc_csv_table_read(path, &own, msg) != DC_OK) {
		snprintf(r->why, sizeof r->why, "%.600s", msg);
		return DC_OK;
	}
	int rc = DC_OK;
	if (dc_csv_table_column(&own, "step") < 0)
		snprintf(r->why, sizeof r->why, "%.300s has no column 'step': not a steps table", path);
	else
		rc = fit_one(&own, rel, conf, r, err);
	dc_csv_table_free(&own);
	return rc;
}

/* fits/NAME.py, the script that redraws fits/NAME.png from fits.json. */
static int write_fit_script(const char *dir, const char *name, const char *xlabel,
                            const char *ylabel, char *err)
{
	char path[4300];
	snprintf(path, sizeof path, "%s/fits/%.100s.py", dir, name);
	cJSON *c = cJSON_CreateObject();
	if (!c || !cJSON_AddStringToObject(c, "name", name) ||
	    !cJSON_AddStringToObject(c, "format", "png") ||
	    !cJSON_AddStringToObject(c, "dir", "..") || !cJSON_AddStringToObject(c, "fit", name) ||
	    !cJSON_AddStringToObject(c, "xlabel", xlabel) ||
	    !cJSON_AddStringToObject(c, "ylabel", ylabel)) {
		cJSON_Delete(c);
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		return DC_ENOMEM;
	}
	int rc = dc_figscript_write(path, "fit", c, err);
	cJSON_Delete(c);
	return rc;
}

int dc_sweep_fit(const char *dir, const struct dc_relation *rel, int nrel, double conf,
                 int figures, struct dc_fit_result **res_out, int *nres_out, char *err)
{
	struct dc_csv_table t;
	char path[4300];

	*res_out = NULL;
	*nres_out = 0;
	snprintf(path, sizeof path, "%s/sweep.csv", dir);
	int rc = dc_csv_table_read(path, &t, err);
	if (rc != DC_OK)
		return rc;
	if (dc_csv_table_column(&t, "status") < 0) {
		snprintf(err, DC_ERRLEN, "%.300s has no column 'status': not a sweep table", path);
		dc_csv_table_free(&t);
		return DC_EIO;
	}
	int npt = 0, *num = NULL, nper = 0;
	char **pdir = NULL;
	for (int k = 0; k < nrel; k++)
		nper += rel[k].per_point != 0;
	if (nper > 0)
		rc = done_points(&t, &npt, &num, &pdir, err);
	const int nres = nrel - nper + nper * npt;
	struct dc_fit_result *res = calloc((size_t)(nres > 0 ? nres : 1), sizeof *res);
	if (rc == DC_OK && !res) {
		snprintf(err, DC_ERRLEN, "out of memory");
		rc = DC_ENOMEM;
	}
	int m = 0;
	for (int k = 0; rc == DC_OK && k < nrel; k++) {
		if (!rel[k].per_point) {
			rc = fit_table(dir, "sweep.csv", &t, &rel[k], -1, conf, &res[m++], err);
			continue;
		}
		for (int p = 0; rc == DC_OK && p < npt; p++) {
			char table[128];
			snprintf(table, sizeof table, "%.100s/steps.csv", pdir[p]);
			rc = fit_table(dir, table, NULL, &rel[k], num[p], conf, &res[m++], err);
		}
	}
	free(num);
	free(pdir);
	if (rc == DC_OK && figures) {
		for (int k = 0; rc == DC_OK && k < nres; k++) {
			const struct dc_relation *rk = &res[k].rel;
			if (!res[k].ok)
				continue;
			char sub[4300], title[256];
			snprintf(sub, sizeof sub, "%s/fits", dir);
			rc = dc_io_mkdir(sub, err);
			snprintf(res[k].figure, sizeof res[k].figure, "fits/%.100s.png", res[k].name);
			snprintf(path, sizeof path, "%s/%s", dir, res[k].figure);
			snprintf(title, sizeof title, "%.70s: %.80s against %.80s", res[k].name, rk->y,
			         rk->x);
			struct dc_plot_fit pf = { title, rk->xlabel ? rk->xlabel : rk->x,
			                          rk->ylabel ? rk->ylabel : rk->y, res[k].n, res[k].x, res[k].y,
			                          res[k].fit.slope, res[k].fit.intercept,
			                          res[k].fit.slope_lo, res[k].fit.slope_hi, conf,
			                          rk->expected, rk->linear, res[k].fit.intercept_lo,
			                          res[k].fit.intercept_hi };
			if (rc == DC_OK)
				rc = dc_plot_fit(path, &pf, err);
			if (rc == DC_OK)
				rc = write_fit_script(dir, res[k].name, pf.xlabel, pf.ylabel, err);
		}
	}
	if (rc == DC_OK) {
		snprintf(path, sizeof path, "%s/fits.json", dir);
		rc = write_json(path, "sweep.csv", t.nrow, conf, res, nres, err);
	}
	dc_csv_table_free(&t);
	if (rc != DC_OK) {
		dc_fit_results_free(res, nres);
		return rc;
	}
	*res_out = res;
	*nres_out = nres;
	return DC_OK;
}
