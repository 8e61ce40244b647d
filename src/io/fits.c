/* dcone fit: relations fitted to a sweep's sweep.csv, written to
 * DIR/fits.json and DIR/fits/NAME.png (dcone/sweep.h, docs/output.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "dcone/fit.h"
#include "dcone/io.h"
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

/* The rows of t whose status is done; x and y of each. */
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
		snprintf(err, DC_ERRLEN, "relation %.40s: %.400s", rel->name, msg);
		dc_expr_free(ex);
		return rc;
	}
	const int cs = dc_csv_table_column(t, "status"), cp = dc_csv_table_column(t, "point");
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
		if (cs < 0 || strcmp(row[cs], "done") != 0)
			continue;
		for (int c = 0; c < t->ncol; c++)
			vars[c] = cell_value(row[c]);
		vars[t->ncol] = dc_fit_nu;
		vars[t->ncol + 1] = dc_fit_theta_dcone;
		double x = dc_expr_eval(ex, vars), y = dc_expr_eval(ey, vars);
		if (!(x > 0 && y > 0 && isfinite(x) && isfinite(y))) {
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
		r->point[r->n] = cp >= 0 ? atoi(row[cp]) : i;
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
		snprintf(r->why, sizeof r->why, "%d done row(s) with x = %.60s > 0 and y = %.60s > 0 "
		         "(%d left out): a fit with a confidence interval needs 3", r->n, rel->x,
		         rel->y, r->dropped);
	} else if (distinct < 2) {
		snprintf(r->why, sizeof r->why, "x = %.60s takes one value (%.6g) over the %d rows",
		         rel->x, r->x[0], r->n);
	} else if (dc_fit_loglog(r->n, r->x, r->y, conf, &r->fit, msg) != DC_OK) {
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
		     cJSON_AddStringToObject(j, "name", r->rel.name) &&
		     cJSON_AddStringToObject(j, "description", r->rel.doc ? r->rel.doc : "") &&
		     cJSON_AddStringToObject(j, "x", r->rel.x) && cJSON_AddStringToObject(j, "y", r->rel.y) &&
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
			{ "prefactor", f->prefactor }, { "r2", f->r2 },
		};
		for (size_t m = 0; ok && m < sizeof num / sizeof num[0]; m++)
			ok = dc_json_add_num(j, num[m].key, num[m].v);
		ok = ok &&
		     cJSON_AddBoolToObject(j, "expected_in_ci", isfinite(r->rel.expected) &&
		                           r->rel.expected >= f->slope_lo && r->rel.expected <= f->slope_hi) &&
		     add_array(j, "points", r->n, NULL, r->point) && add_array(j, "x_values", r->n, r->x, NULL) &&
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

int dc_sweep_fit(const char *dir, const struct dc_relation *rel, int nrel, double conf,
                 int figures, struct dc_fit_result **res_out, char *err)
{
	struct dc_csv_table t;
	char path[4300];

	*res_out = NULL;
	snprintf(path, sizeof path, "%s/sweep.csv", dir);
	int rc = dc_csv_table_read(path, &t, err);
	if (rc != DC_OK)
		return rc;
	if (dc_csv_table_column(&t, "status") < 0) {
		snprintf(err, DC_ERRLEN, "%.300s has no column 'status': not a sweep table", path);
		dc_csv_table_free(&t);
		return DC_EIO;
	}
	struct dc_fit_result *res = calloc((size_t)(nrel > 0 ? nrel : 1), sizeof *res);
	if (!res) {
		dc_csv_table_free(&t);
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	for (int k = 0; rc == DC_OK && k < nrel; k++) {
		res[k].rel = rel[k];
		rc = fit_one(&t, &rel[k], conf, &res[k], err);
	}
	if (rc == DC_OK && figures) {
		for (int k = 0; rc == DC_OK && k < nrel; k++) {
			if (!res[k].ok)
				continue;
			char sub[4300], title[256];
			snprintf(sub, sizeof sub, "%s/fits", dir);
			rc = dc_io_mkdir(sub, err);
			snprintf(res[k].figure, sizeof res[k].figure, "fits/%.100s.png", rel[k].name);
			snprintf(path, sizeof path, "%s/%s", dir, res[k].figure);
			snprintf(title, sizeof title, "%.60s: %.80s against %.80s", rel[k].name, rel[k].y,
			         rel[k].x);
			struct dc_plot_fit pf = { title, rel[k].x, rel[k].y, res[k].n, res[k].x, res[k].y,
			                          res[k].fit.slope, res[k].fit.intercept,
			                          res[k].fit.slope_lo, res[k].fit.slope_hi, conf,
			                          rel[k].expected };
			if (rc == DC_OK)
				rc = dc_plot_fit(path, &pf, err);
		}
	}
	if (rc == DC_OK) {
		snprintf(path, sizeof path, "%s/fits.json", dir);
		rc = write_json(path, "sweep.csv", t.nrow, conf, res, nrel, err);
	}
	dc_csv_table_free(&t);
	if (rc != DC_OK) {
		dc_fit_results_free(res, nrel);
		return rc;
	}
	*res_out = res;
	return DC_OK;
}
