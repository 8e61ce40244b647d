/* The confinement experiment: its set-up (src/setup/setup.c), its model,
 * the path of its last two rows and the load protocol that advances them
 * (src/protocol/: quasistatic, damped), looked up by the parameter
 * protocol.  The load schedule is src/protocol/schedule.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/experiment.h"
#include "protocol/protocol.h"
#include "dcone/params.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"
#include "model/model.h"
#include "setup/setup.h"

struct dc_experiment {
	struct dc_setup su;
	struct dc_model model;
	struct dc_path path;
	const struct dc_protocol_ops *ops;
	void *proto;                  /* the protocol's state */
	int next;                     /* next step to compute */
	int done;                     /* the protocol's path ended (ops->done) */
};

int dc_experiment_create(struct dc_experiment **exp, const struct dc_params *p, char *err)
{
	const struct dc_protocol_ops *ops = dc_protocol_of(p, err);
	if (!ops)
		return DC_EINVAL;
	struct dc_experiment *ex = calloc(1, sizeof *ex);
	if (!ex) {
		snprintf(err, DC_ERRLEN, "out of memory for the experiment");
		return DC_ENOMEM;
	}
	ex->ops = ops;
	int rc = dc_setup_build(&ex->su, p, err);
	if (rc != DC_OK) {
		free(ex);
		return rc;
	}
	ex->model.sheet = &ex->su.sheet;
	ex->model.ring = &ex->su.ring;
	ex->model.params = &ex->su.p;
	ex->model.fixed = ex->su.support.fixed;
	ex->model.gauge = &ex->su.gauge;
	ex->model.nthreads = p->threads;
	rc = dc_model_threads_init(&ex->model, err);
	if (rc == DC_OK && (rc = dc_model_terms_init(&ex->model, err)) != DC_OK)
		dc_model_threads_free(&ex->model);
	if (rc != DC_OK) {
		dc_setup_free(&ex->su);
		free(ex);
		return rc;
	}
	const size_t n3 = 3 * (size_t)ex->su.sheet.n;
	ex->path.x = malloc(n3 * sizeof *ex->path.x);
	ex->path.x_prev = malloc(n3 * sizeof *ex->path.x_prev);
	if (!ex->path.x || !ex->path.x_prev) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", ex->su.sheet.n);
		dc_experiment_destroy(ex);
		return DC_ENOMEM;
	}
	memcpy(ex->path.x, ex->su.x, n3 * sizeof *ex->path.x);
	memcpy(ex->path.x_prev, ex->su.x, n3 * sizeof *ex->path.x_prev);
	const struct dc_protocol_env env = { &ex->su, &ex->model, &ex->path };
	rc = ops->create(&ex->proto, &env, err);
	if (rc != DC_OK) {
		ex->proto = NULL;
		dc_experiment_destroy(ex);
		return rc;
	}
	*exp = ex;
	return DC_OK;
}

void dc_experiment_destroy(struct dc_experiment *ex)
{
	if (!ex)
		return;
	if (ex->proto)
		ex->ops->destroy(ex->proto);
	dc_model_threads_free(&ex->model);
	dc_model_terms_free(&ex->model);
	free(ex->path.x);
	free(ex->path.x_prev);
	dc_setup_free(&ex->su);
	free(ex);
}

void dc_step_energies(struct dc_step *st, const struct dc_energy *e)
{
	memcpy(st->E, e->term, sizeof st->E);
	st->n_contact = e->touch[DC_TERM_contact].n_contact;
	st->max_penetration = e->touch[DC_TERM_contact].max_pen;
	st->n_indenter = e->touch[DC_TERM_indenter].n_contact;
	st->indenter_penetration = e->touch[DC_TERM_indenter].max_pen;
}

double dc_experiment_load(const struct dc_experiment *ex)
{
	return ex->path.d;
}

void dc_step_gauge(struct dc_step *st, const struct dc_setup *su, const double *x)
{
	st->gauge_reaction = st->gauge_bound = 0.0;
	if (su->gauge.n)
		st->gauge_reaction = dc_gauge_check(&su->gauge, &su->sheet, su->support.fixed, x,
		                                    st->residual, &st->gauge_bound);
}

int dc_experiment_next(struct dc_experiment *ex, struct dc_step *st, char *err)
{
	const int k = ex->next, last = dc_experiment_last_step(&ex->su.p);
	if (k > last || ex->done) {
		snprintf(err, DC_ERRLEN, "the run is complete: all %d load steps are done", last);
		return DC_EINVAL;
	}
	int rc = ex->ops->next(ex->proto, k, st, err);
	if (rc == DC_OK)
		ex->next = k + 1;
	/* a protocol whose path ended before its last row: the run is done
	 * (dc_experiment_next_index says last + 1; the checkpoint's next step
	 * stays the row count) */
	if (rc == DC_OK && ex->ops->done && ex->ops->done(ex->proto))
		ex->done = 1;
	st->self_close = st->self_cross = -1;   /* the run directory checks */
	return rc;
}

int dc_experiment_step_to(struct dc_experiment *ex, double d, struct dc_step *st, char *err)
{
	const int k = ex->next;
	if (!ex->ops->step_to) {
		snprintf(err, DC_ERRLEN, "a step to a chosen clamp height needs protocol = quasistatic "
		         "(this experiment's is %s: its load follows %s)", ex->ops->name,
		         ex->ops->load_follows);
		return DC_EINVAL;
	}
	int rc = ex->ops->step_to(ex->proto, k, d, st, err);
	if (rc == DC_OK)
		ex->next = k + 1;
	st->self_close = st->self_cross = -1;
	return rc;
}

int dc_experiment_next_index(const struct dc_experiment *ex)
{
	return ex->done ? dc_experiment_last_step(&ex->su.p) + 1 : ex->next;
}
const struct dc_setup *dc_experiment_setup(const struct dc_experiment *ex) { return &ex->su; }
const struct dc_model *dc_experiment_model(const struct dc_experiment *ex) { return &ex->model; }
const struct dc_sheet *dc_experiment_sheet(const struct dc_experiment *ex) { return &ex->su.sheet; }
const struct dc_ring *dc_experiment_ring(const struct dc_experiment *ex) { return &ex->su.ring; }
const struct dc_params *dc_experiment_params(const struct dc_experiment *ex) { return &ex->su.p; }
const double *dc_experiment_positions(const struct dc_experiment *ex) { return ex->path.x; }

const struct dc_newton *dc_experiment_newton(const struct dc_experiment *ex)
{
	return ex->ops->newton ? ex->ops->newton(ex->proto) : NULL;
}

void dc_experiment_get_state(const struct dc_experiment *ex, struct dc_exp_state *s)
{
	s->next_step = ex->next;
	s->x = ex->path.x;
	s->x_prev = ex->path.x_prev;
	s->d = ex->path.d;
	s->d_prev = ex->path.d_prev;
	s->v = s->f = NULL;
	s->md_step = 0;
	if (ex->ops->get_state)
		ex->ops->get_state(ex->proto, s);
}

int dc_experiment_set_state(struct dc_experiment *ex, const struct dc_exp_state *s,
                            char *err)
{
	const int last = dc_experiment_last_step(&ex->su.p);
	if (s->next_step < 0 || s->next_step > last + 1) {
		snprintf(err, DC_ERRLEN, "checkpoint step %d is outside 0..%d", s->next_step,
		         last + 1);
		return DC_EINVAL;
	}
	if (ex->ops->set_state) {
		int rc = ex->ops->set_state(ex->proto, s, err);
		if (rc != DC_OK)
			return rc;
	}
	const size_t n3 = 3 * (size_t)ex->su.sheet.n;
	memcpy(ex->path.x, s->x, n3 * sizeof *ex->path.x);
	memcpy(ex->path.x_prev, s->x_prev, n3 * sizeof *ex->path.x_prev);
	ex->path.d = s->d;
	ex->path.d_prev = s->d_prev;
	ex->model.load = s->d;
	ex->next = s->next_step;
	return DC_OK;
}
