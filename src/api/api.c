/* The binding API (dcone/api.h): cases, the run directory and the driver
 * over the library's own structs, so that a binding sees handles, strings
 * and flat arrays only. */
#include "dcone/api.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/checkpoint.h"
#include "io/steps_csv.h"
#include "model/model.h"
#include "dcone/analysis.h"
#include "dcone/observe.h"
#include "dcone/params.h"
#include "dcone/rundir.h"
#include "protocol/protocol.h"

/* ---- cases -------------------------------------------------------------- */

struct dc_case {
	struct dc_params p;
	struct dc_params_prov prov;
};

int dc_case_new(struct dc_case **c, char *err)
{
	*c = malloc(sizeof **c);
	if (!*c) {
		snprintf(err, DC_ERRLEN, "out of memory for a case (%zu bytes)", sizeof **c);
		return DC_ENOMEM;
	}
	dc_params_defaults(&(*c)->p);
	dc_params_prov_init(&(*c)->prov);
	return DC_OK;
}

void dc_case_free(struct dc_case *c)
{
	free(c);
}

int dc_case_set(struct dc_case *c, const char *key, const char *value, const char *where,
                char *err)
{
	return dc_params_set(&c->p, &c->prov, key, value, where, err);
}

int dc_case_load_ini(struct dc_case *c, const char *path, char *err)
{
	return dc_params_load_ini(&c->p, &c->prov, path, err);
}

int dc_case_resolve(struct dc_case *c, char *err)
{
	return dc_params_resolve(&c->p, &c->prov, err);
}

int dc_case_get(const struct dc_case *c, const char *key, char *buf, size_t len, char *err)
{
	char shown[128];
	int i = dc_params_index(key);
	if (i < 0) {
		snprintf(err, DC_ERRLEN, "unknown parameter '%s'", dc_escape(shown, sizeof shown, key));
		return DC_EINVAL;
	}
	char val[64];
	dc_params_format_value(&c->p, i, val, sizeof val);
	if (strlen(val) >= len) {
		snprintf(err, DC_ERRLEN, "the value of %s (%s) needs %zu bytes, the buffer has %zu",
		         key, val, strlen(val) + 1, len);
		return DC_EINVAL;
	}
	snprintf(buf, len, "%s", val);
	return DC_OK;
}

const struct dc_params *dc_case_params(const struct dc_case *c)
{
	return &c->p;
}

/* ---- the run directory ---------------------------------------------------- */

enum { STATUS_OK = 0, STATUS_FAIL = 1, STATUS_INPUT = 2, STATUS_STOPPED = 130 };

int dc_case_run(const struct dc_case *c, const char *dir, int mode, const char *command,
                const int *stop, int *status, char *err)
{
	struct dc_rundir *rd;
	atomic_int never = 0;
	int input_error = 1, rc;
	char cerr[DC_ERRLEN];

	*status = STATUS_INPUT;
	if (mode < DC_RUNDIR_NEW || mode > DC_RUNDIR_RESUME) {
		snprintf(err, DC_ERRLEN, "run mode %d is not one of 0 (new), 1 (force), 2 (resume)",
		         mode);
		return DC_EINVAL;
	}
	/* the caller's int is read through an atomic load: a plain int set
	 * from another thread is what a binding can pass */
	struct dc_rundir_opts ro = {
		.dir = dir,
		.mode = (enum dc_rundir_mode)mode,
		.command = command,
		.stop = stop ? (const atomic_int *)stop : &never,
	};
	rc = dc_rundir_open(&rd, &ro, &c->p, &c->prov, &input_error, err);
	if (rc != DC_OK) {
		*status = input_error ? STATUS_INPUT : STATUS_FAIL;
		return rc;
	}
	if (dc_rundir_complete(rd)) {
		*status = dc_rundir_all_converged(rd) ? STATUS_OK : STATUS_FAIL;
		return dc_rundir_close(rd, err);
	}
	if (dc_rundir_stopped_on_fail(rd) >= 0) {
		rc = dc_rundir_run(rd, err);   /* writes nothing, says why */
		*status = STATUS_FAIL;
		dc_rundir_close(rd, cerr);
		return rc;
	}
	rc = dc_rundir_run(rd, err);
	if (rc == DC_OK)
		*status = dc_rundir_all_converged(rd) ? STATUS_OK : STATUS_FAIL;
	else if (rc == DC_EINTR)
		*status = STATUS_STOPPED;
	else
		*status = STATUS_FAIL;
	if (rc == DC_EINTR)
		dc_rundir_log(rd, "stop requested");
	dc_rundir_log(rd, "done: exit status %d", *status);
	if (dc_rundir_close(rd, rc == DC_OK ? err : cerr) != DC_OK && rc == DC_OK) {
		*status = STATUS_FAIL;
		return DC_EIO;
	}
	return rc;
}

/* ---- the driver --------------------------------------------------------- */

enum { CONE_FIELDS = 6 };

struct dc_driver {
	struct dc_experiment *ex;
	struct dc_observer ob;
	struct dc_model model;      /* for forces at the current positions */
	struct dc_step st;          /* the last step */
	struct dc_step_obs so;      /* and its observables */
	struct dc_cone cone[DC_OBS_CONE_CAP];
	double cones[CONE_FIELDS * DC_OBS_CONE_CAP];
	int ncones;
	int stepped;                /* 1 once a step is computed */
	int *tri;                   /* 3 ntri, made on demand */
	int ntri;
	struct dc_selfcheck *selfcheck;  /* the pass-through check of every step, as
	                                    the run directory's */
};

int dc_driver_create(struct dc_driver **dp, const struct dc_case *c, char *err)
{
	struct dc_driver *d = calloc(1, sizeof *d);
	int rc;

	*dp = NULL;
	if (!d) {
		snprintf(err, DC_ERRLEN, "out of memory for a driver");
		return DC_ENOMEM;
	}
	rc = dc_experiment_create(&d->ex, &c->p, err);
	if (rc != DC_OK) {
		free(d);
		return rc;
	}
	const struct dc_params *p = dc_experiment_params(d->ex);
	const struct dc_observe_opts oo = { p->cone_touch, p->cone_angle };
	rc = dc_observer_init(&d->ob, dc_experiment_sheet(d->ex), dc_experiment_ring(d->ex), &oo,
	                      err);
	if (rc == DC_OK && (rc = dc_selfcheck_create(&d->selfcheck, dc_experiment_sheet(d->ex),
	                                             dc_params_self_radius(p), err)) != DC_OK)
		dc_observer_free(&d->ob);
	if (rc != DC_OK) {
		dc_experiment_destroy(d->ex);
		free(d);
		return rc;
	}
	d->model.sheet = dc_experiment_sheet(d->ex);
	d->model.ring = dc_experiment_ring(d->ex);
	d->model.params = dc_experiment_params(d->ex);
	d->model.fixed = dc_experiment_setup(d->ex)->support.fixed;
	d->model.gauge = &dc_experiment_setup(d->ex)->gauge;
	d->model.nthreads = 1;
	/* the terms' storage is the experiment's (one evaluation at a time) */
	memcpy(d->model.state, dc_experiment_model(d->ex)->state, sizeof d->model.state);
	*dp = d;
	return DC_OK;
}

void dc_driver_destroy(struct dc_driver *d)
{
	if (!d)
		return;
	dc_observer_free(&d->ob);
	dc_selfcheck_destroy(d->selfcheck);
	dc_experiment_destroy(d->ex);
	free(d->tri);
	free(d);
}

int dc_driver_last_step(const struct dc_driver *d)
{
	return dc_experiment_last_step(dc_experiment_params(d->ex));
}

int dc_driver_done(const struct dc_driver *d)
{
	return dc_experiment_next_index(d->ex) > dc_driver_last_step(d);
}

int dc_driver_step_index(const struct dc_driver *d)
{
	return d->stepped ? d->st.step : -1;
}

static int observe_step(struct dc_driver *d, char *err);

int dc_driver_step(struct dc_driver *d, char *err)
{
	if (dc_driver_done(d)) {
		snprintf(err, DC_ERRLEN, "every step is done: the run has steps 0 to %d",
		         dc_driver_last_step(d));
		return DC_EINVAL;
	}
	int rc = dc_experiment_next(d->ex, &d->st, err);
	return rc == DC_OK ? observe_step(d, err) : rc;
}

int dc_driver_step_to(struct dc_driver *d, double height, char *err)
{
	int rc = dc_experiment_step_to(d->ex, height, &d->st, err);
	return rc == DC_OK ? observe_step(d, err) : rc;
}

/* The observables of the step just computed (d->st). */
static int observe_step(struct dc_driver *d, char *err)
{
	d->stepped = 1;
	int rc = dc_observe(&d->ob, dc_experiment_positions(d->ex), &d->so, d->cone, err);
	if (rc != DC_OK)
		return rc;
	struct dc_selfcheck_result sc;
	rc = dc_selfcheck_run(d->selfcheck, dc_experiment_positions(d->ex), &sc, err);
	if (rc != DC_OK)
		return rc;
	d->st.self_close = sc.n_close;
	d->st.self_cross = sc.n_cross;
	d->ncones = d->so.n_arcs < DC_OBS_CONE_CAP ? d->so.n_arcs : DC_OBS_CONE_CAP;
	for (int k = 0; k < d->ncones; k++) {
		double *o = d->cones + CONE_FIELDS * k;
		o[0] = d->cone[k].centre;
		o[1] = d->cone[k].half_angle;
		o[2] = d->cone[k].lo;
		o[3] = d->cone[k].hi;
		o[4] = d->cone[k].lift;
		o[5] = d->cone[k].major;
	}
	return DC_OK;
}

/* steps.csv's columns: the table's leading ones, the observables, the
 * trailing ones (dc_steps_csv_write's order). */
static int column_at(int i, const struct dc_step_column **col, int *obs)
{
	int ncol, lead = 0;
	const struct dc_step_column *t = dc_step_columns(&ncol);
	while (lead < ncol && !t[lead].trailing)
		lead++;
	*col = NULL;
	*obs = -1;
	if (i < 0)
		return 0;
	if (i < lead)
		*col = &t[i];
	else if (i < lead + DC_OBS_NCOL)
		*obs = i - lead;
	else if (i < ncol + DC_OBS_NCOL)
		*col = &t[i - DC_OBS_NCOL];
	else
		return 0;
	return 1;
}

const char *dc_driver_column(int i)
{
	const struct dc_step_column *col;
	int obs;
	if (!column_at(i, &col, &obs))
		return NULL;
	return col ? col->name : dc_obs_column_name(obs);
}

const char *dc_driver_column_unit(int i)
{
	static const char *const obs_unit[DC_OBS_NCOL] = { "", "mm", "", "", "rad" };
	const struct dc_step_column *col;
	int obs;
	if (!column_at(i, &col, &obs))
		return NULL;
	return col ? col->unit : obs_unit[obs];
}

int dc_driver_value(const struct dc_driver *d, const char *name, double *v, char *err)
{
	char shown[128];
	const struct dc_step_column *col;
	int obs;

	if (!d->stepped) {
		snprintf(err, DC_ERRLEN, "no step computed yet: '%s' has no value before the first "
		         "step", dc_escape(shown, sizeof shown, name));
		return DC_EINVAL;
	}
	for (int i = 0; column_at(i, &col, &obs); i++) {
		if (strcmp(dc_driver_column(i), name) != 0)
			continue;
		if (col) {
			const char *f = (const char *)&d->st + col->offset;
			if (col->type == DC_COL_INT) {
				int iv;
				memcpy(&iv, f, sizeof iv);
				*v = iv;
			} else {
				memcpy(v, f, sizeof *v);
			}
			return DC_OK;
		}
		const double ov[DC_OBS_NCOL] = { d->so.n_w, d->so.A_w, d->so.n_cones,
		                                 d->so.n_narrow, d->so.theta_c };
		*v = ov[obs];
		return DC_OK;
	}
	snprintf(err, DC_ERRLEN, "'%s' is not a column of steps.csv (docs/output.md lists them)",
	         dc_escape(shown, sizeof shown, name));
	return DC_EINVAL;
}

int dc_driver_n(const struct dc_driver *d)
{
	return dc_experiment_sheet(d->ex)->n;
}

const double *dc_driver_reference(const struct dc_driver *d)
{
	return dc_experiment_sheet(d->ex)->x0;
}

const unsigned char *dc_driver_clamped(const struct dc_driver *d)
{
	return dc_experiment_setup(d->ex)->support.fixed;
}

const int *dc_driver_bonds(const struct dc_driver *d, int *count)
{
	*count = dc_experiment_sheet(d->ex)->bonds.n;
	return dc_experiment_sheet(d->ex)->bonds.ij;
}

const int *dc_driver_triplets(const struct dc_driver *d, int *count)
{
	*count = dc_experiment_sheet(d->ex)->trip.n;
	return dc_experiment_sheet(d->ex)->trip.ijk;
}

/* Particle at lattice site (a, b) of the map, or -1. */
static int site(const struct dc_lattice_map *m, int a, int b)
{
	a -= m->ia_min;
	b -= m->ib_min;
	if (a < 0 || b < 0 || a >= m->na || b >= m->nb)
		return -1;
	return m->id[(size_t)b * (size_t)m->na + (size_t)a];
}

const int *dc_driver_triangles(struct dc_driver *d, int *count, char *err)
{
	const struct dc_sheet *s = dc_experiment_sheet(d->ex);
	const struct dc_lattice_map *m = &d->ob.map;

	if (d->tri) {
		*count = d->ntri;
		return d->tri;
	}
	/* at most two triangles a site: (a,b)(a+1,b)(a,b+1) and
	 * (a+1,b)(a+1,b+1)(a,b+1), both counter-clockwise */
	d->tri = malloc(6 * (size_t)s->n * sizeof *d->tri);
	if (!d->tri) {
		snprintf(err, DC_ERRLEN, "out of memory for the triangles of %d particles", s->n);
		*count = 0;
		return NULL;
	}
	d->ntri = 0;
	for (int i = 0; i < s->n; i++) {
		const int a = s->ia[i], b = s->ib[i];
		const int t[2][3] = { { i, site(m, a + 1, b), site(m, a, b + 1) },
		                      { site(m, a + 1, b), site(m, a + 1, b + 1), site(m, a, b + 1) } };
		for (int k = 0; k < 2; k++) {
			if (t[k][0] < 0 || t[k][1] < 0 || t[k][2] < 0)
				continue;
			memcpy(d->tri + 3 * (size_t)d->ntri, t[k], sizeof t[k]);
			d->ntri++;
		}
	}
	*count = d->ntri;
	return d->tri;
}

const double *dc_driver_positions(const struct dc_driver *d)
{
	return dc_experiment_positions(d->ex);
}

int dc_driver_forces(struct dc_driver *d, double *f, double *energies, char *err)
{
	struct dc_energy e;
	d->model.load = dc_experiment_load(d->ex);
	int rc = dc_model_eval(&d->model, dc_experiment_positions(d->ex), f, &e);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "the forces could not be evaluated: %s", dc_strerror(rc));
		return rc;
	}
	if (energies) {
		memcpy(energies, e.term, sizeof e.term);
		energies[DC_NTERMS] = e.total;
	}
	return DC_OK;
}

int dc_driver_energy_count(void)
{
	return DC_NTERMS;
}

const char *dc_driver_energy_name(int k)
{
	static const char *const name[DC_NTERMS] = {
#define TERM_NAME(nm, title) #nm,
		DC_TERMS(TERM_NAME)
#undef TERM_NAME
	};
	return k >= 0 && k < DC_NTERMS ? name[k] : NULL;
}

const double *dc_driver_cones(const struct dc_driver *d, int *count)
{
	*count = d->stepped ? d->ncones : 0;
	return d->cones;
}
