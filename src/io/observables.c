/* The observables' files of a run directory: cones.csv, events.csv,
 * summary.json and the profiles (io.h, docs/output.md). */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include <cjson/cJSON.h>

#include "io/atomic.h"
#include "io/input.h"
#include "io/observables.h"
#include "io/steps_csv.h"
#include "io/json.h"

/* ---- cones.csv ------------------------------------------------------------- */

static const char cones_header[] = "step,eps,index,centre,half_angle,major,lift,lo,hi";

static int write_cones(FILE *f, const char *path, void *ctx, char *err)
{
	const struct dc_obs_series *s = ctx;
	if (fprintf(f, "%s\n", cones_header) < 0)
		return dc_io_errno(err, "cannot write", path);
	for (int k = 0; k < s->n; k++)
		for (int j = s->cone_start[k]; j < s->cone_start[k + 1]; j++) {
			const struct dc_cone *c = &s->cones[j];
			if (fprintf(f, "%d,%.17g,%d,%.17g,%.17g,%d,%.17g,%.17g,%.17g\n", s->step[k],
			            s->eps[k], j - s->cone_start[k], c->centre, c->half_angle,
			            c->major, c->lift, c->lo, c->hi) < 0)
				return dc_io_errno(err, "cannot write", path);
		}
	return DC_OK;
}

int dc_cones_csv_write(const char *path, const struct dc_obs_series *s, char *err)
{
	return dc_atomic_write(path, write_cones, (void *)s, err);
}

unsigned long long dc_cones_csv_max_bytes(int max_rows)
{
	return DC_CSV_HEADER_MAX + (unsigned long long)max_rows * DC_OBS_CONE_CAP * 9 * DC_CSV_FIELD_MAX;
}

int dc_cones_csv_read(const char *path, int max_rows, struct dc_cone_row **rows, int *nrows,
                      char *err)
{
	*rows = NULL;
	*nrows = 0;
	FILE *f;
	int rc = dc_io_open_input(path, &f, NULL, err);
	if (rc != DC_OK)
		return rc;
	char *line = NULL;
	size_t cap = 0, len;
	long lineno = 0;
	int n = 0, ncap = 0, g;
	struct dc_cone_row *r = NULL;
	/* the header, then 9 fields of at most DC_CSV_FIELD_MAX bytes */
	while (rc == DC_OK &&
	       (g = dc_io_read_line(f, path, lineno + 1, lineno ? 9 * DC_CSV_FIELD_MAX
	                                                      : DC_CSV_HEADER_MAX,
	                            &line, &cap, &len, err)) != 0) {
		if (g < 0) {
			rc = -g;
			break;
		}
		lineno++;
		while (len > 0 && line[len - 1] == '\r')
			line[--len] = '\0';
		if (lineno == 1) {
			if (strcmp(line, cones_header) != 0) {
				snprintf(err, DC_ERRLEN, "%s line 1: expected the header '%s'", path,
				         cones_header);
				rc = DC_EIO;
			}
			continue;
		}
		if (max_rows >= 0 && n >= max_rows) {
			snprintf(err, DC_ERRLEN, "%s line %ld: more than %d rows, the most the run's "
			         "steps hold", path, lineno, max_rows);
			rc = DC_EIO;
			break;
		}
		if (n == ncap) {
			ncap = ncap ? 2 * ncap : 64;
			if (max_rows >= 0 && ncap > max_rows)
				ncap = max_rows;
			struct dc_cone_row *t = realloc(r, (size_t)ncap * sizeof *t);
			if (!t) {
				snprintf(err, DC_ERRLEN, "out of memory reading %s", path);
				rc = DC_ENOMEM;
				break;
			}
			r = t;
		}
		struct dc_cone_row *q = &r[n];
		char *p = line, *end;
		double v[9];
		int ok = 1;
		for (int c = 0; c < 9 && ok; c++) {
			errno = 0;
			v[c] = strtod(p, &end);
			ok = end != p && (*end == (c < 8 ? ',' : '\0'));
			p = end + 1;
		}
		if (!ok) {
			snprintf(err, DC_ERRLEN, "%s line %ld: expected 9 numbers", path, lineno);
			rc = DC_EIO;
			break;
		}
		/* step, index and major are written as integers: anything else
		 * (1.5, 1e10, nan) would not convert to an int */
		static const struct { int col; const char *name; } ints[] = {
			{ 0, "step" }, { 2, "index" }, { 5, "major" },
		};
		for (size_t k = 0; k < sizeof ints / sizeof ints[0] && ok; k++) {
			double w = v[ints[k].col];
			if (!(w == floor(w) && w >= INT_MIN && w <= INT_MAX)) {
				snprintf(err, DC_ERRLEN, "%s line %ld: %s = %.17g is not an integer", path,
				         lineno, ints[k].name, w);
				ok = 0;
			}
		}
		if (!ok) {
			rc = DC_EIO;
			break;
		}
		q->step = (int)v[0];
		q->eps = v[1];
		q->index = (int)v[2];
		q->c.centre = v[3];
		q->c.half_angle = v[4];
		q->c.major = (int)v[5];
		q->c.lift = v[6];
		q->c.lo = v[7];
		q->c.hi = v[8];
		n++;
	}
	if (rc == DC_OK && lineno == 0) {
		snprintf(err, DC_ERRLEN, "%s is empty: no header line", path);
		rc = DC_EIO;
	}
	fclose(f);
	free(line);
	if (rc != DC_OK) {
		free(r);
		return rc;
	}
	*rows = r;
	*nrows = n;
	return DC_OK;
}

/* ---- events.csv ------------------------------------------------------------ */

struct events_ctx {
	const struct dc_event *ev;
	int nev;
};

static int write_events(FILE *f, const char *path, void *ctx, char *err)
{
	const struct events_ctx *c = ctx;
	if (fputs("step,eps,force_before,force_after,n_before,n_cones,n_new,centre,theta_c,"
	          "eps_unstable\n", f) == EOF)
		return dc_io_errno(err, "cannot write", path);
	for (int k = 0; k < c->nev; k++) {
		const struct dc_event *e = &c->ev[k];
		if (fprintf(f, "%d,%.17g,%.17g,%.17g,%d,%d,%d,%.17g,%.17g,%.17g\n", e->step, e->eps,
		            e->force_before, e->force_after, e->n_before, e->n_after, e->n_new,
		            e->centre, e->theta_c, e->eps_unstable) < 0)
			return dc_io_errno(err, "cannot write", path);
	}
	return DC_OK;
}

int dc_events_csv_write(const char *path, const struct dc_event *ev, int nev, char *err)
{
	struct events_ctx c = { ev, nev };
	return dc_atomic_write(path, write_events, &c, err);
}

/* ---- barriers.csv ---------------------------------------------------------- */

struct barriers_ctx {
	const struct dc_barrier *b;
	int nb;
	const struct dc_step *rows;
};

static int write_barriers(FILE *f, const char *path, void *ctx, char *err)
{
	const struct barriers_ctx *c = ctx;
	if (fputs("fold_step,step,d,eps,E_S,E_A,E_B,barrier_form,barrier_back,err_A,err_B\n", f) ==
	    EOF)
		return dc_io_errno(err, "cannot write", path);
	for (int k = 0; k < c->nb; k++) {
		const struct dc_barrier *q = &c->b[k];
		if (fprintf(f, "%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
		            q->fold_step, c->rows[q->row].step, q->d, q->eps, q->E_S, q->E_A, q->E_B,
		            q->form, q->back, q->err_A, q->err_B) < 0)
			return dc_io_errno(err, "cannot write", path);
	}
	return DC_OK;
}

int dc_barriers_csv_write(const char *path, const struct dc_barrier *b, int nb,
                          const struct dc_step *rows, char *err)
{
	struct barriers_ctx c = { b, nb, rows };
	return dc_atomic_write(path, write_barriers, &c, err);
}

/* ---- summary.json ---------------------------------------------------------- */

void dc_run_verdict_from_rows(const struct dc_step *rows, int nrows,
                              struct dc_run_verdict *v)
{
	memset(v, 0, sizeof *v);
	v->steps = nrows;
	for (int k = 0; k < nrows; k++) {
		v->converged_steps += rows[k].converged != 0;
		v->unstable_steps += rows[k].stable == 0;
		v->total_iterations += rows[k].iterations;
		v->wall_seconds += rows[k].seconds;
	}
	v->all_converged = nrows > 0 && v->converged_steps == nrows;
	v->hold_step = -1;
	v->hold_eps = v->hold_time = v->hold_F_before = v->hold_F_after = NAN;
	v->hold_change = NAN;
	v->cont_cone.row = v->cont_cone.cone_row = -1;
	if (nrows > 1 && rows[1].s > 0) {
		v->cont_rows = rows;
		v->cont_nrows = nrows;
	}
	for (int k = 1; k < nrows; k++)
		if (rows[k].d == rows[k - 1].d && rows[k].time > rows[k - 1].time) {
			v->hold_step = rows[k].step;
			v->hold_eps = rows[k].eps;
			v->hold_time = rows[k].time - rows[k - 1].time;
			v->hold_F_before = rows[k - 1].force;
			v->hold_F_after = rows[k].force;
			v->hold_change = (rows[k].force - rows[k - 1].force) / fabs(rows[k - 1].force);
			break;
		}
}

static int add_int(cJSON *o, const char *key, long v, int known)
{
	if (!known)
		return cJSON_AddNullToObject(o, key) != NULL;
	return cJSON_AddNumberToObject(o, key, (double)v) != NULL;
}

/* The energy a snap from fold f to jump j released [mJ]: the fold's
 * energy less the new branch's at the fold's load, E_j - F_j (d_j - d_f)
 * (the jump is computed a little past the fold: to first order in that
 * step, dE/dd = F). */
static double release(const struct dc_step *f, const struct dc_step *j)
{
	return dc_branch_energy(f) - (dc_branch_energy(j) - j->force * (j->d - f->d));
}

/* The object of a critical row r of the stable path (NULL: null) under
 * key: F, eps, d, dd/ds and step (and the kind of point, with kinds). */
static int add_critical(cJSON *c, const char *key, const struct dc_step *r,
                        const char *kind, cJSON **out)
{
	*out = NULL;
	if (!r)
		return cJSON_AddNullToObject(c, key) != NULL;
	cJSON *j = cJSON_AddObjectToObject(c, key);
	int ok = j != NULL;
	ok = ok && (!kind || cJSON_AddStringToObject(j, "kind", kind) != NULL);
	ok = ok && dc_json_add_num(j, "F", r->force);
	ok = ok && dc_json_add_num(j, "eps", r->eps);
	ok = ok && dc_json_add_num(j, "d", r->d);
	ok = ok && dc_json_add_num(j, "dd_ds", r->dd_ds);
	ok = ok && add_int(j, "step", r->step, 1);
	*out = j;
	return ok;
}

/* The largest barrier_form and the smallest barrier_back over the
 * barriers of fold row f (NAN where none is finite). */
static void barrier_range(const struct dc_run_verdict *v, int f, double *form_max,
                          double *back_min)
{
	*form_max = *back_min = NAN;
	for (int k = 0; k < v->cont_nbarriers; k++) {
		const struct dc_barrier *q = &v->cont_barriers[k];
		if (q->fold != f)
			continue;
		if (isfinite(q->form) && !(q->form <= *form_max))
			*form_max = q->form;
		if (isfinite(q->back) && !(q->back >= *back_min))
			*back_min = q->back;
	}
}

/* summary.json's "continuation": the first fold of the stable path, the
 * critical point of the first cone (F_c and eps_c from the fold, not the
 * load grid), and each fold, bifurcation and jump with the inertia either
 * side and, for a jump, the energy the snap released (release) and the
 * range of its barriers (analysis/branches.h). */
static int add_continuation(cJSON *o, const struct dc_run_verdict *v)
{
	static const char *const kinds[] = { "point", "fold", "bifurcation", "jump",
	                                     "fold_unrefined" };
	_Static_assert(sizeof kinds / sizeof kinds[0] == DC_CONT_POINT_KINDS,
	               "kinds[] follows enum dc_cont_point");
	const struct dc_step *rows = v->cont_rows;
	const int nrows = v->cont_nrows;
	cJSON *c = cJSON_AddObjectToObject(o, "continuation");
	int ok = c != NULL, first = -1, nf = 0, nb = 0, nj = 0;
	for (int k = 1; k < nrows; k++) {
		nf += dc_branch_is_fold(&rows[k]);
		nb += rows[k].point == DC_CONT_BIFURCATION;
		nj += rows[k].point == DC_CONT_JUMP;
		if (first < 0 && dc_branch_is_fold(&rows[k]) && rows[k - 1].n_neg == 0)
			first = k;
	}
	cJSON *j;
	ok = ok && add_critical(c, "first_fold", first >= 0 ? &rows[first] : NULL, NULL, &j);
	const struct dc_cone_fold *cf = &v->cont_cone;
	const struct dc_step *cr = cf->row >= 0 ? &rows[cf->row] : NULL;
	ok = ok && add_critical(c, "first_cone_fold", cr,
	                        cr ? kinds[cr->point >= 0 && cr->point < DC_CONT_POINT_KINDS
	                                   ? cr->point : 0] : NULL, &j);
	if (ok && j) {
		ok = add_int(j, "cone_step", rows[cf->cone_row].step, 1);
		ok = ok && add_int(j, "n_cones", cf->n_cones, 1);
	}
	ok = ok && add_int(c, "n_folds", nf, 1);
	ok = ok && add_int(c, "n_bifurcations", nb, 1);
	ok = ok && add_int(c, "n_jumps", nj, 1);
	ok = ok && dc_json_add_num(c, "s_end", rows[nrows - 1].s);
	cJSON *arr = ok ? cJSON_AddArrayToObject(c, "points") : NULL;
	ok = ok && arr;
	int last_fold = -1;
	for (int k = 1; ok && k < nrows; k++) {
		const struct dc_step *r = &rows[k];
		if (r->point == DC_CONT_REGULAR)
			continue;
		j = cJSON_CreateObject();
		ok = j && cJSON_AddItemToArray(arr, j);
		const int kind = r->point >= 0 && r->point < DC_CONT_POINT_KINDS ? r->point : 0;
		ok = ok && cJSON_AddStringToObject(j, "kind", kinds[kind]) != NULL;
		ok = ok && add_int(j, "step", r->step, 1);
		ok = ok && add_int(j, "branch", r->branch, 1);
		ok = ok && dc_json_add_num(j, "d", r->d);
		ok = ok && dc_json_add_num(j, "eps", r->eps);
		ok = ok && dc_json_add_num(j, "force", r->force);
		ok = ok && dc_json_add_num(j, "dd_ds", r->dd_ds);
		ok = ok && dc_json_add_num(j, "E", dc_branch_energy(r));
		ok = ok && add_int(j, "n_neg_before", rows[k - 1].n_neg, 1);
		ok = ok && add_int(j, "n_neg_after", k + 1 < nrows ? rows[k + 1].n_neg : 0,
		                   k + 1 < nrows);
		const int stable_fold = dc_branch_is_fold(r) && rows[k - 1].n_neg == 0;
		if (r->point == DC_CONT_JUMP) {
			double form_max, back_min;
			barrier_range(v, last_fold, &form_max, &back_min);
			ok = ok && dc_json_add_num(j, "energy_release",
			                           last_fold >= 0 ? release(&rows[last_fold], r) : NAN);
			ok = ok && dc_json_add_num(j, "barrier_form_max", form_max);
			ok = ok && dc_json_add_num(j, "barrier_back_min", back_min);
		}
		if (stable_fold)
			last_fold = k;
	}
	return ok;
}

int dc_summary_json_write(const char *path, const struct dc_summary *s,
                          const struct dc_event *ev, int nev,
                          const struct dc_run_verdict *v, const struct dc_provenance *pv,
                          char *err)
{
	cJSON *o = cJSON_CreateObject();
	int ok = o != NULL;
	int cone = s->first_step >= 0;
	ok = ok && add_int(o, "n_w", s->n_w_onset, s->n_w_onset >= 0);
	ok = ok && dc_json_add_num(o, "eps_w", s->eps_w);
	ok = ok && add_int(o, "w_step", s->w_step, s->w_step >= 0);
	ok = ok && dc_json_add_num(o, "F_c", s->F_c);
	ok = ok && dc_json_add_num(o, "eps_c", s->eps_c);
	ok = ok && add_int(o, "F_c_step", s->F_c_step, s->F_c_step >= 0);
	ok = ok && add_int(o, "first_cone_step", s->first_step, cone);
	ok = ok && dc_json_add_num(o, "eps_first", s->eps_first);
	ok = ok && dc_json_add_num(o, "drop_first", s->drop_first);
	ok = ok && add_int(o, "N_max", s->N_max, 1);
	ok = ok && add_int(o, "n_cones_end", s->n_cones_end, 1);
	ok = ok && dc_json_add_num(o, "theta_c", s->theta_c);
	ok = ok && dc_json_add_num(o, "theta_c_first", s->theta_c_first);
	ok = ok && add_int(o, "n_narrow_max", s->n_narrow_max, s->n_narrow_max >= 0);
	ok = ok && add_int(o, "n_events", s->n_events, 1);
	cJSON *arr = ok ? cJSON_AddArrayToObject(o, "events") : NULL;
	ok = ok && arr;
	for (int k = 0; ok && k < nev; k++) {
		const struct dc_event *e = &ev[k];
		cJSON *j = cJSON_CreateObject();
		ok = j && cJSON_AddItemToArray(arr, j);
		ok = ok && add_int(j, "step", e->step, 1);
		ok = ok && dc_json_add_num(j, "eps", e->eps);
		ok = ok && dc_json_add_num(j, "force_before", e->force_before);
		ok = ok && dc_json_add_num(j, "force_after", e->force_after);
		ok = ok && add_int(j, "n_before", e->n_before, 1);
		ok = ok && add_int(j, "n_cones", e->n_after, 1);
		ok = ok && add_int(j, "n_new", e->n_new, e->n_new >= 0);
		ok = ok && dc_json_add_num(j, "centre", e->centre);
		ok = ok && dc_json_add_num(j, "theta_c", e->theta_c);
		ok = ok && dc_json_add_num(j, "eps_unstable", e->eps_unstable);
	}
	if (v) {
		ok = ok && add_int(o, "steps", v->steps, 1);
		ok = ok && add_int(o, "converged_steps", v->converged_steps, 1);
		ok = ok && cJSON_AddBoolToObject(o, "all_converged", v->all_converged) != NULL;
		ok = ok && add_int(o, "unstable_steps", v->unstable_steps, 1);
		ok = ok && add_int(o, "total_iterations", v->total_iterations, 1);
		ok = ok && dc_json_add_num(o, "wall_seconds", v->wall_seconds);
		if (v->hold_step < 0) {
			ok = ok && cJSON_AddNullToObject(o, "hold") != NULL;
		} else {
			cJSON *hj = cJSON_AddObjectToObject(o, "hold");
			ok = ok && hj;
			ok = ok && add_int(hj, "step", v->hold_step, 1);
			ok = ok && dc_json_add_num(hj, "eps", v->hold_eps);
			ok = ok && dc_json_add_num(hj, "time", v->hold_time);
			ok = ok && dc_json_add_num(hj, "force_before", v->hold_F_before);
			ok = ok && dc_json_add_num(hj, "force_after", v->hold_F_after);
			ok = ok && dc_json_add_num(hj, "change", v->hold_change);
		}
	}
	if (v && v->cont_rows)
		ok = ok && add_continuation(o, v);
	ok = ok && (!pv || dc_provenance_json_add(o, pv));
	if (!ok) {
		cJSON_Delete(o);
		o = NULL;
	}
	return dc_json_write(path, o, err);
}

/* ---- profiles -------------------------------------------------------------- */

struct prof_ctx {
	int n, ncol;
	const double *t;          /* n abscissae */
	const double *z;          /* ncol * n */
	const char *header;
};

static int write_prof(FILE *f, const char *path, void *ctx, char *err)
{
	const struct prof_ctx *c = ctx;
	if (fprintf(f, "%s\n", c->header) < 0)
		return dc_io_errno(err, "cannot write", path);
	for (int i = 0; i < c->n; i++) {
		if (fprintf(f, "%.17g", c->t[i]) < 0)
			return dc_io_errno(err, "cannot write", path);
		for (int k = 0; k < c->ncol; k++)
			if (fprintf(f, ",%.17g", c->z[(size_t)k * (size_t)c->n + (size_t)i]) < 0)
				return dc_io_errno(err, "cannot write", path);
		if (fputc('\n', f) == EOF)
			return dc_io_errno(err, "cannot write", path);
	}
	return DC_OK;
}

int dc_profile_circ_write(const char *path, int nphi, const double *phi,
                          const double *z, char *err)
{
	struct prof_ctx c = { nphi, 1, phi, z, "phi,z" };
	return dc_atomic_write(path, write_prof, &c, err);
}

int dc_profile_radial_write(const char *path, int nr, const double *r, int nray,
                            const double *z, char *err)
{
	char header[16 * 64] = "r";
	size_t u = 1;
	for (int k = 0; k < nray && u < sizeof header - 16; k++)
		u += (size_t)snprintf(header + u, sizeof header - u, ",z_k%d", k);
	struct prof_ctx c = { nr, nray, r, z, header };
	return dc_atomic_write(path, write_prof, &c, err);
}
