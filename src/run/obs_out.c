/* The observables' outputs of a run directory, shared by dcone run, analyze
 * and plot (run/obs_out.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "terms/forces.h"

#include "run/obs_out.h"
#include "plot/plot3d.h"
#include "terms/term.h"
#include "setup/setup.h"
#include "dcone/analysis.h"
#include "dcone/experiment.h"
#include "dcone/observe.h"
#include "io/atomic.h"
#include "io/column.h"
#include "io/observables.h"
#include "io/outdir.h"
#include "io/steps_csv.h"
#include "plot/plot.h"

enum { NRAY = 12 };

/* The files of figures/: each figure as NAME.png, .pdf or .svg (dcone plot
 * --format) and NAME.py, the script that redraws it; the 3-D view
 * (sheet3d) as NAME.png whatever the format. */
enum figure { FIG_FORCE, FIG_ENERGY, FIG_TOP_HEIGHT, FIG_TOP_S_PP, FIG_PROFILES, FIG_SHEET3D,
              FIG_COUNT };
static const char *const figure_name[FIG_COUNT] = {
	[FIG_FORCE] = "force", [FIG_ENERGY] = "energy", [FIG_TOP_HEIGHT] = "top_height",
	[FIG_TOP_S_PP] = "top_S_pp", [FIG_PROFILES] = "profiles", [FIG_SHEET3D] = "sheet3d",
};
static const char *const figure_ext[] = { ".png", ".pdf", ".svg", ".py" };
enum { FIG_NEXT = sizeof figure_ext / sizeof figure_ext[0] };
/* The stress scale ends at this percentile and at 100 minus it. */
static const double stress_clip_pct = 1.0;
/* The files of profiles/ (dc_obs_out_write_profiles) and the tables. */
static const struct dc_out_name profile_file[] = {
	{ "circ_step_", ".csv", 1 },
	{ "radial_step_", ".csv", 1 },
};
static const struct dc_out_name table_file[] = {
	{ "cones.csv", "", 0 },
	{ "events.csv", "", 0 },
	{ "summary.json", "", 0 },
	{ dc_barriers_csv, "", 0 },
};
static const char profiles_dir[] = "profiles", figures_dir[] = "figures";

static void figure_path(char *path, size_t len, const char *dir, const struct dc_obs_out *o,
                        enum figure f)
{
	snprintf(path, len, "%s/%s/%s.%s", dir, figures_dir, figure_name[f],
	         dc_plot_format_name(o->fig_format));
}

int dc_obs_out_init(struct dc_obs_out *o, const struct dc_setup *su, int cap, char *err)
{
	const struct dc_sheet *s = &su->sheet;
	const struct dc_ring *ring = &su->ring;
	const struct dc_params *p = &su->p;
	const struct dc_observe_opts oo = { p->cone_touch, p->cone_angle };
	memset(o, 0, sizeof *o);
	o->sheet = s;
	o->support = &su->support;
	o->R_r = ring->R_t - ring->reach;
	o->steps = dc_experiment_last_step(p) + 1;
	int rc = dc_observer_init(&o->ob, s, ring, &oo, err);
	if (rc != DC_OK)
		return rc;
	rc = dc_obs_series_init(&o->ser, cap, err);
	if (rc != DC_OK) {
		dc_observer_free(&o->ob);
		return rc;
	}
	size_t n = (size_t)s->n, nphi = (size_t)o->ob.wo.nphi;
	o->nr = (int)ceil(2.0 * s->p.R_p / s->p.q0) + 1;
	o->S_rr = malloc(n * sizeof *o->S_rr);
	o->S_pp = malloc(n * sizeof *o->S_pp);
	o->S_rp = malloc(n * sizeof *o->S_rp);
	o->e_bend_density = malloc(n * sizeof *o->e_bend_density);
	o->phi = malloc(nphi * sizeof *o->phi);
	o->z_circ = malloc(nphi * sizeof *o->z_circ);
	o->r = malloc((size_t)o->nr * sizeof *o->r);
	o->z_rad = malloc((size_t)o->nr * NRAY * sizeof *o->z_rad);
	if (!o->S_rr || !o->S_pp || !o->S_rp || !o->e_bend_density || !o->phi || !o->z_circ ||
	    !o->r || !o->z_rad) {
		dc_obs_out_free(o);
		snprintf(err, DC_ERRLEN, "out of memory for the observables of %d particles", s->n);
		return DC_ENOMEM;
	}
	for (size_t k = 0; k < nphi; k++)
		o->phi[k] = -M_PI + 2.0 * M_PI * (double)k / (double)nphi;
	for (int k = 0; k < o->nr; k++)
		o->r[k] = s->p.R_p * k / (o->nr - 1);
	return DC_OK;
}

void dc_obs_out_free(struct dc_obs_out *o)
{
	dc_observer_free(&o->ob);
	dc_obs_series_free(&o->ser);
	free(o->S_rr);
	free(o->S_pp);
	free(o->S_rp);
	free(o->e_bend_density);
	free(o->phi);
	free(o->z_circ);
	free(o->r);
	free(o->z_rad);
	memset(o, 0, sizeof *o);
}

int dc_obs_out_step(struct dc_obs_out *o, int step, double eps, double force, const double *x,
                    char *err)
{
	struct dc_step_obs so;
	int rc = dc_observe(&o->ob, x, &so, o->cone, err);
	if (rc != DC_OK)
		return rc;
	int nc = so.n_arcs < DC_OBS_CONE_CAP ? so.n_arcs : DC_OBS_CONE_CAP;
	return dc_obs_series_push(&o->ser, step, eps, force, &so, o->cone, nc, err);
}

void dc_obs_out_columns(const struct dc_obs_out *o, struct dc_column *col)
{
	for (int c = 0; c < DC_OBS_NCOL; c++) {
		col[c].name = dc_obs_column_name(c);
		col[c].v = o->ser.v[c];
	}
}

void dc_obs_out_fields(struct dc_obs_out *o, const double *x)
{
	const struct dc_sheet *s = o->sheet;
	const double A0 = sqrt(3.0) / 2.0 * s->p.q0 * s->p.q0;
	dc_stress_2pk_polar(s, x, o->S_rr, o->S_pp, o->S_rp);
	memset(o->e_bend_density, 0, (size_t)s->n * sizeof *o->e_bend_density);
	dc_bend_per_particle(&s->trip, x, o->e_bend_density);
	for (int i = 0; i < s->n; i++)
		o->e_bend_density[i] /= A0;
}

int dc_obs_out_mkdir(const char *dir, const char *sub, char *err)
{
	char path[4200];
	snprintf(path, sizeof path, "%s/%s", dir, sub);
	return dc_io_mkdir(path, err);
}

int dc_obs_out_write_profiles(struct dc_obs_out *o, const char *dir, int step, const double *x,
                              char *err)
{
	char path[4300];
	const struct dc_sheet *s = o->sheet;
	int rc = dc_obs_out_mkdir(dir, profiles_dir, err);
	if (rc != DC_OK)
		return rc;
	dc_profile_circle(&o->ob.map, x, o->ob.wo.r, o->ob.wo.nphi, o->z_circ);
	snprintf(path, sizeof path, "%s/profiles/circ_step_%06d.csv", dir, step);
	rc = dc_profile_circ_write(path, o->ob.wo.nphi, o->phi, o->z_circ, err);
	if (rc != DC_OK)
		return rc;
	for (int k = 0; k < NRAY; k++)
		dc_profile_ray(&o->ob.map, x, k * M_PI / 6.0, 0.0, s->p.R_p, o->nr,
		               o->z_rad + (size_t)k * (size_t)o->nr);
	snprintf(path, sizeof path, "%s/profiles/radial_step_%06d.csv", dir, step);
	return dc_profile_radial_write(path, o->nr, o->r, NRAY, o->z_rad, err);
}

/* A continuation's rows (v's): each row's n_cones from the series, the
 * critical point of the first cone and the barriers into v (*bar
 * malloc'd), barriers.csv, and each event within the snap from a critical
 * point of the stable path given that point's eps and force (the event's
 * eps and force_before: where the branch it left ends, not the end of the
 * unstable segment). */
static int cont_tables(const struct dc_obs_out *o, const char *dir, const struct dc_step *rows,
                       int nrows, struct dc_event *ev, int nev, struct dc_run_verdict *v,
                       struct dc_barrier **bar, char *err)
{
	const struct dc_obs_series *s = &o->ser;
	const size_t n = (size_t)(nrows > 0 ? nrows : 1);
	int *nc = malloc(n * sizeof *nc);
	*bar = malloc(n * sizeof **bar);
	if (!nc || !*bar) {
		free(nc);
		snprintf(err, DC_ERRLEN, "out of memory for the branches of %d rows", nrows);
		return DC_ENOMEM;
	}
	/* the series holds the rows' steps in order (every row is observed) */
	for (int k = 0, i = 0; k < nrows; k++) {
		while (i < s->n && s->step[i] < rows[k].step)
			i++;
		nc[k] = i < s->n && s->step[i] == rows[k].step ? s->n_cones[i] : -1;
	}
	dc_branch_first_cone(rows, nrows, nc, &v->cont_cone);
	free(nc);
	v->cont_nbarriers = dc_branch_barriers(rows, nrows, *bar);
	v->cont_barriers = *bar;
	for (int e = 0; e < nev; e++)
		for (int k = 0; k < nrows; k++)
			if (rows[k].step == ev[e].step) {
				const int c = dc_branch_critical_of(rows, nrows, k);
				if (c >= 0) {
					ev[e].eps = rows[c].eps;
					ev[e].force_before = rows[c].force;
				}
				break;
			}
	char path[4300];
	snprintf(path, sizeof path, "%s/%s", dir, dc_barriers_csv);
	return dc_barriers_csv_write(path, *bar, v->cont_nbarriers, rows, err);
}

int dc_obs_out_write_tables(struct dc_obs_out *o, const char *dir, const struct dc_step *rows,
                            int nrows, const struct dc_provenance *pv,
                            struct dc_summary *sum_out, char *err)
{
	char path[4300];
	struct dc_event *ev = NULL;
	struct dc_summary sum;
	struct dc_run_verdict v;
	int nev = 0, rc;

	snprintf(path, sizeof path, "%s/cones.csv", dir);
	rc = dc_cones_csv_write(path, &o->ser, err);
	if (rc != DC_OK)
		return rc;
	if (o->ser.n < 1)
		return DC_OK;
	rc = dc_obs_events(&o->ser, &ev, &nev, &sum, err);
	if (rc != DC_OK)
		return rc;
	/* the solver's record of where the branch was lost, at the event's step */
	for (int k = 0; rows && k < nev; k++)
		for (int j = 0; j < nrows; j++)
			if (rows[j].step == ev[k].step)
				ev[k].eps_unstable = rows[j].eps_unstable;
	struct dc_barrier *bar = NULL;
	if (rows) {
		dc_run_verdict_from_rows(rows, nrows, &v);
		if (v.cont_rows)
			rc = cont_tables(o, dir, rows, nrows, ev, nev, &v, &bar, err);
	}
	snprintf(path, sizeof path, "%s/events.csv", dir);
	if (rc == DC_OK)
		rc = dc_events_csv_write(path, ev, nev, err);
	if (rc == DC_OK) {
		snprintf(path, sizeof path, "%s/summary.json", dir);
		rc = dc_summary_json_write(path, &sum, ev, nev, rows ? &v : NULL, pv, err);
	}
	if (sum_out)
		*sum_out = sum;
	free(bar);
	free(ev);
	return rc;
}

/* ---- figures ---------------------------------------------------------------- */

static int series_index(const struct dc_obs_series *s, int step)
{
	for (int k = 0; k < s->n; k++)
		if (s->step[k] == step)
			return k;
	return -1;
}

int dc_obs_panel_states(const struct dc_obs_out *o, const struct dc_summary *sum,
                        const int *avail, int navail, int st[DC_OBS_PANEL_MAX],
                        const char *what[DC_OBS_PANEL_MAX])
{
	const struct dc_obs_series *s = &o->ser;
	int first = sum->first_step;   /* a load step (dc_obs_events), -1 if none */
	int w = -1, c = -1, n = 0;
	double best = -1;
	for (int k = 0; k < navail; k++) {
		int step = avail[k], i = series_index(s, step);
		if (first >= 0) {
			if (step < first)
				w = step;
			else if (c < 0)
				c = step;
		} else if (i >= 0 && s->v[1][i] > best) {
			best = s->v[1][i];
			w = step;
		}
	}
	int last = navail > 0 ? avail[navail - 1] : -1;
	if (w >= 0 && w != last) {
		st[n] = w;
		what[n++] = first >= 0 ? "before the first cone" : "largest wrinkles";
	}
	if (c >= 0 && c != last) {
		st[n] = c;
		what[n++] = "after the first cone";
	}
	if (last >= 0) {
		st[n] = last;
		what[n++] = "last step";
	}
	return n;
}

/* figures/NAME.py for figure f of kind (dc_figscript_write), with the
 * panels' states (st, labels; ns of them) if ns > 0 and the top view's
 * options if top. */
static int write_script(const struct dc_obs_out *o, const char *dir, enum figure f,
                        const char *kind, const int *st, char label[][160], int ns,
                        const struct dc_plot_top_opts *top, char *err)
{
	char path[4300], run[4200];
	snprintf(path, sizeof path, "%s/%s/%s.py", dir, figures_dir, figure_name[f]);
	if (!o->run_dir) {
		snprintf(run, sizeof run, "..");
	} else {
		char *abs = realpath(o->run_dir, NULL);
		snprintf(run, sizeof run, "%s", abs ? abs : o->run_dir);
		free(abs);
	}
	cJSON *c = cJSON_CreateObject(), *sts = cJSON_CreateArray();
	int ok = c && sts && cJSON_AddStringToObject(c, "name", figure_name[f]) &&
	         cJSON_AddStringToObject(c, "format", dc_plot_format_name(o->fig_format)) &&
	         cJSON_AddStringToObject(c, "dir", "..") && cJSON_AddStringToObject(c, "run", run);
	for (int k = 0; ok && k < ns; k++) {
		cJSON *e = cJSON_CreateObject();
		ok = e && cJSON_AddItemToArray(sts, e) && cJSON_AddNumberToObject(e, "step", st[k]) &&
		     cJSON_AddStringToObject(e, "label", label[k]);
	}
	if (ok && ns > 0) {
		ok = cJSON_AddItemToObject(c, "states", sts);
		sts = NULL;
	}
	if (ok && top)
		ok = cJSON_AddStringToObject(c, "field", top->diverging ? "S_pp" : "z") &&
		     cJSON_AddStringToObject(c, "what", top->what) &&
		     cJSON_AddNumberToObject(c, "ring_R", top->ring_R) &&
		     cJSON_AddBoolToObject(c, "diverging", top->diverging) &&
		     cJSON_AddBoolToObject(c, "per_panel", top->per_panel) &&
		     cJSON_AddNumberToObject(c, "clip_pct", top->clip_pct);
	if (ok && (f == FIG_FORCE || f == FIG_ENERGY))
		ok = cJSON_AddStringToObject(c, "load_on", o->support->ops->load_on) &&
		     cJSON_AddStringToObject(c, "eps_def",
		                             o->sheet->p.R_c == 0 ? "d/R_r" : "d/(R_r - R_c)");
	if (ok && f == FIG_ENERGY) {
		/* the energy curves: one per term of the list, its steps.csv
		 * column and legend */
		cJSON *terms = cJSON_AddArrayToObject(c, "terms");
		ok = terms != NULL;
		for (int t = 0; ok && t < DC_NTERMS; t++) {
			char col[64];
			snprintf(col, sizeof col, "E_%s", dc_term_registry[t]->name);
			cJSON *e = cJSON_CreateObject();
			ok = e && cJSON_AddItemToArray(terms, e) &&
			     cJSON_AddStringToObject(e, "column", col) &&
			     cJSON_AddStringToObject(e, "legend", dc_term_registry[t]->legend);
		}
	}
	if (ok && f == FIG_SHEET3D)
		ok = cJSON_AddNumberToObject(c, "ring_R", o->R_r) &&
		     cJSON_AddNumberToObject(c, "clamp_R", o->sheet->p.R_c) &&
		     cJSON_AddNumberToObject(c, "q0", o->sheet->p.q0);
	int rc = DC_OK;
	if (!ok) {
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		rc = DC_ENOMEM;
	} else {
		rc = dc_figscript_write(path, kind, c, err);
	}
	cJSON_Delete(sts);
	cJSON_Delete(c);
	return rc;
}

int dc_obs_out_write_figures(struct dc_obs_out *o, const char *dir, const struct dc_step *rows,
                             int nrows, const int *avail, int navail,
                             dc_obs_out_positions_fn get, void *ctx, char *err)
{
	char path[4300];
	struct dc_event *ev = NULL;
	struct dc_summary sum;
	int nev = 0, rc;
	const int n = o->sheet->n, NP = DC_OBS_PANEL_MAX, NC = DC_OBS_CONE_CAP;

	if (nrows < 1 || o->ser.n < 1)
		return DC_OK;
	rc = dc_obs_out_mkdir(dir, figures_dir, err);
	if (rc != DC_OK)
		return rc;
	rc = dc_obs_events(&o->ser, &ev, &nev, &sum, err);
	if (rc != DC_OK)
		return rc;
	const size_t ne = (size_t)(nev > 0 ? nev : 1);
	double *buf = malloc(((2 + DC_NTERMS) * (size_t)nrows + 2 * ne) * sizeof *buf);
	int *evn = malloc(2 * ne * sizeof *evn);
	double *xs = malloc((size_t)3 * NP * (size_t)n * sizeof *xs);
	double *cz = malloc((size_t)2 * NP * (size_t)n * sizeof *cz);
	double *zc = malloc((size_t)NP * (size_t)o->ob.wo.nphi * sizeof *zc);
	double *cones = malloc((size_t)2 * NP * NC * sizeof *cones);
	if (!buf || !evn || !xs || !cz || !zc || !cones) {
		snprintf(err, DC_ERRLEN, "out of memory for the figures");
		rc = DC_ENOMEM;
		goto out;
	}
	double *ev_eps = buf + (2 + DC_NTERMS) * (size_t)nrows, *ev_force = ev_eps + ne;
	struct dc_plot_series ps = {
		.n = nrows, .eps = buf, .force = buf + nrows, .nterm = DC_NTERMS, .nev = nev,
		.ev_eps = ev_eps, .ev_force = ev_force, .ev_n_before = evn, .ev_n_after = evn + ne,
		.F_c = sum.F_c, .eps_c = sum.eps_c, .load_on = o->support->ops->load_on,
		.eps_of_R_r = o->sheet->p.R_c == 0,
	};
	for (int t = 0; t < DC_NTERMS; t++) {
		ps.E[t] = buf + (2 + t) * (size_t)nrows;
		ps.E_legend[t] = dc_term_registry[t]->legend;
	}
	for (int k = 0; k < nrows; k++) {
		buf[k] = rows[k].eps;
		buf[nrows + k] = rows[k].force;
		for (int t = 0; t < DC_NTERMS; t++)
			buf[(2 + t) * (size_t)nrows + k] = rows[k].E[t];
	}
	for (int k = 0; k < nev; k++) {
		ev_eps[k] = ev[k].eps;
		ev_force[k] = ev[k].force_after;
		evn[k] = ev[k].n_before;
		evn[ne + k] = ev[k].n_after;
	}
	figure_path(path, sizeof path, dir, o, FIG_FORCE);
	rc = dc_plot_force(path, &ps, err);
	if (rc == DC_OK)
		rc = write_script(o, dir, FIG_FORCE, "force", NULL, NULL, 0, NULL, err);
	if (rc != DC_OK)
		goto out;
	figure_path(path, sizeof path, dir, o, FIG_ENERGY);
	rc = dc_plot_energy(path, &ps, err);
	if (rc == DC_OK)
		rc = write_script(o, dir, FIG_ENERGY, "energy", NULL, NULL, 0, NULL, err);
	if (rc != DC_OK)
		goto out;

	int st[DC_OBS_PANEL_MAX];
	const char *what[DC_OBS_PANEL_MAX];
	char label[DC_OBS_PANEL_MAX][160];
	struct dc_plot_state ph[DC_OBS_PANEL_MAX], pst[DC_OBS_PANEL_MAX];
	int ns = dc_obs_panel_states(o, &sum, avail, navail, st, what);
	for (int k = 0; k < ns; k++) {
		double *x = xs + (size_t)k * 3 * (size_t)n;
		rc = get(ctx, st[k], x, err);
		if (rc != DC_OK)
			goto out;
		int i = series_index(&o->ser, st[k]);
		double eps = i >= 0 ? o->ser.eps[i] : NAN;
		if (i >= 0)
			snprintf(label[k], sizeof label[k], "%s: step %d, #ge = %.3g, n#dw#u = %d, N = %d",
			         what[k], st[k], eps, o->ser.n_w[i], o->ser.n_cones[i]);
		else
			snprintf(label[k], sizeof label[k], "%s: step %d", what[k], st[k]);
		double *z = cz + (size_t)k * (size_t)n, *spp = cz + (size_t)(NP + k) * (size_t)n;
		for (int p = 0; p < n; p++)
			z[p] = x[3 * p + 2];
		dc_obs_out_fields(o, x);
		memcpy(spp, o->S_pp, (size_t)n * sizeof *spp);
		double *zk = zc + (size_t)k * (size_t)o->ob.wo.nphi;
		dc_profile_circle(&o->ob.map, x, o->ob.wo.r, o->ob.wo.nphi, zk);
		/* the major cones of the state, from the series */
		double *cc = cones + (size_t)k * 2 * NC, *ch = cc + NC;
		int nc = 0;
		for (int j = i >= 0 ? o->ser.cone_start[i] : 0;
		     i >= 0 && j < o->ser.cone_start[i + 1] && nc < NC; j++)
			if (o->ser.cones[j].major) {
				cc[nc] = o->ser.cones[j].centre;
				ch[nc++] = o->ser.cones[j].half_angle;
			}
		ph[k] = (struct dc_plot_state){ .label = label[k], .n = n, .x = x, .c = z,
		                                .nphi = o->ob.wo.nphi, .phi = o->phi, .z = zk,
		                                .ncone = nc, .cone_centre = cc, .cone_half = ch };
		pst[k] = ph[k];
		pst[k].c = spp;
	}
	if (ns > 0) {
		const struct dc_plot_top_opts oz = { o->R_r, "height z [mm]", 0, o->per_panel, 0 },
		                              os = { o->R_r, "stress S#d#gf#gf#u [N/mm]", 1,
		                                     o->per_panel, stress_clip_pct };
		const int scripts = !o->run_dir || o->run_dir[0];
		figure_path(path, sizeof path, dir, o, FIG_TOP_HEIGHT);
		rc = dc_plot_top(path, ph, ns, &oz, err);
		if (rc == DC_OK && scripts)
			rc = write_script(o, dir, FIG_TOP_HEIGHT, "top", st, label, ns, &oz, err);
		if (rc == DC_OK) {
			figure_path(path, sizeof path, dir, o, FIG_TOP_S_PP);
			rc = dc_plot_top(path, pst, ns, &os, err);
		}
		if (rc == DC_OK && scripts)
			rc = write_script(o, dir, FIG_TOP_S_PP, "top", st, label, ns, &os, err);
		if (rc == DC_OK) {
			figure_path(path, sizeof path, dir, o, FIG_PROFILES);
			rc = dc_plot_profiles(path, ph, ns, err);
		}
		if (rc == DC_OK)
			rc = write_script(o, dir, FIG_PROFILES, "profiles", st, label, ns, NULL, err);
		if (rc == DC_OK) {
			/* PNG whatever the format: the 3-D view is drawn as an image */
			snprintf(path, sizeof path, "%s/%s/%s.png", dir, figures_dir,
			         figure_name[FIG_SHEET3D]);
			rc = dc_plot_sheet3d_states(path, o->support, &o->ob.ring, ph, ns, err);
		}
		if (rc == DC_OK && scripts)
			rc = write_script(o, dir, FIG_SHEET3D, "sheet3d", st, label, ns, NULL, err);
	}
out:
	free(ev);
	free(buf);
	free(evn);
	free(xs);
	free(cz);
	free(zc);
	free(cones);
	return rc;
}

int dc_obs_out_find_columns(const struct dc_steps_extra *ex, int nrows,
                            const double *v[DC_OBS_NCOL])
{
	for (int c = 0; c < DC_OBS_NCOL; c++) {
		int col = -1;
		for (int k = 0; k < ex->ncol; k++)
			if (strcmp(ex->name[k], dc_obs_column_name(c)) == 0)
				col = k;
		if (col < 0)
			return c;
		v[c] = ex->v + (size_t)col * (size_t)nrows;
	}
	return -1;
}

struct dc_step_obs dc_obs_out_row(const double *const v[DC_OBS_NCOL], int k)
{
	struct dc_step_obs so = { (int)v[0][k], v[1][k], (int)v[2][k], (int)v[3][k], 0,
	                          v[4][k] };
	return so;
}

int dc_obs_out_load(struct dc_obs_out *o, const char *dir, struct dc_step **rows_out,
                    int *nrows_out, char *err)
{
	struct dc_step *rows = NULL;
	struct dc_steps_extra ex = { 0 };
	struct dc_cone_row *cr = NULL;
	int nrows = 0, ncr = 0, miss;
	const double *v[DC_OBS_NCOL];
	char path[4300];

	*rows_out = NULL;
	*nrows_out = 0;
	snprintf(path, sizeof path, "%s/steps.csv", dir);
	int rc = dc_steps_csv_read(path, o->steps, &rows, &nrows, &ex, err);
	if (rc == DC_OK && (miss = dc_obs_out_find_columns(&ex, nrows, v)) >= 0) {
		snprintf(err, DC_ERRLEN, "%.300s has no column '%s' (run 'dcone analyze' first)",
		         path, dc_obs_column_name(miss));
		rc = DC_EINVAL;
	}
	snprintf(path, sizeof path, "%s/cones.csv", dir);
	if (rc == DC_OK)
		rc = dc_cones_csv_read(path, o->steps * DC_OBS_CONE_CAP, &cr, &ncr, err);
	if (rc == DC_OK) {
		dc_obs_series_free(&o->ser);
		rc = dc_obs_series_init(&o->ser, nrows, err);
	}
	int j = 0;
	for (int k = 0; rc == DC_OK && k < nrows; k++) {
		struct dc_step_obs so = dc_obs_out_row(v, k);
		struct dc_cone cone[DC_OBS_CONE_CAP];
		int nc = 0;
		while (j < ncr && cr[j].step < rows[k].step)
			j++;
		for (; j < ncr && cr[j].step == rows[k].step; j++)
			if (nc < DC_OBS_CONE_CAP)
				cone[nc++] = cr[j].c;
		so.n_arcs = nc;
		rc = dc_obs_series_push(&o->ser, rows[k].step, rows[k].eps, rows[k].force, &so, cone,
		                        nc, err);
	}
	free(cr);
	dc_steps_extra_free(&ex);
	if (rc != DC_OK) {
		free(rows);
		return rc;
	}
	*rows_out = rows;
	*nrows_out = nrows;
	return DC_OK;
}

static int clear_figures(const char *dir, const char *fsub, dc_kept_fn kept, void *ctx,
                         char *err)
{
	struct dc_out_name names[FIG_COUNT * FIG_NEXT];
	for (int f = 0; f < FIG_COUNT; f++)
		for (int e = 0; e < FIG_NEXT; e++)
			names[f * FIG_NEXT + e] = (struct dc_out_name){ figure_name[f], figure_ext[e], 0 };
	return dc_out_clear(dir, fsub, names, FIG_COUNT * FIG_NEXT, NULL, kept, ctx, err);
}

int dc_obs_out_clear(const char *dir, const char *sub, const struct dc_out_name *more,
                     int nmore, const char *const *skip, dc_kept_fn kept, void *ctx, char *err)
{
	enum { NTAB = sizeof table_file / sizeof table_file[0], NMAX = NTAB + 12, NSKIP = 16 };
	struct dc_out_name names[NMAX];
	const char *skip_all[NSKIP] = { profiles_dir, figures_dir };
	char psub[600], fsub[600];
	int ns = 2;

	if (nmore > NMAX - NTAB) {
		snprintf(err, DC_ERRLEN, "dc_obs_out_clear: %d names are too many", nmore);
		return DC_EINVAL;
	}
	for (; skip && *skip && ns < NSKIP - 1; skip++)
		skip_all[ns++] = *skip;
	skip_all[ns] = NULL;
	memcpy(names, table_file, sizeof table_file);
	if (nmore > 0)
		memcpy(names + NTAB, more, (size_t)nmore * sizeof *more);
	const int top = !sub || sub[0] == '\0';
	snprintf(psub, sizeof psub, "%s%s%s", top ? "" : sub, top ? "" : "/", profiles_dir);
	snprintf(fsub, sizeof fsub, "%s%s%s", top ? "" : sub, top ? "" : "/", figures_dir);
	int rc = dc_obs_out_check_links(dir, sub, err);
	if (rc == DC_OK)
		rc = dc_out_clear(dir, psub, profile_file,
		                  (int)(sizeof profile_file / sizeof profile_file[0]), NULL, kept, ctx,
		                  err);
	if (rc == DC_OK)
		rc = clear_figures(dir, fsub, kept, ctx, err);
	if (rc == DC_OK)
		rc = dc_out_clear(dir, sub, names, NTAB + nmore, skip_all, kept, ctx, err);
	return rc;
}

int dc_obs_out_check_links(const char *dir, const char *sub, char *err)
{
	const int top = !sub || sub[0] == '\0';
	char path[600];
	int rc = top ? DC_OK : dc_out_check_not_link(dir, sub, err);
	const char *subs[] = { profiles_dir, figures_dir };
	for (int k = 0; rc == DC_OK && k < 2; k++) {
		snprintf(path, sizeof path, "%s%s%s", top ? "" : sub, top ? "" : "/", subs[k]);
		rc = dc_out_check_not_link(dir, path, err);
	}
	return rc;
}
