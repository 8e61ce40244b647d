/* protocol = quasistatic: at each load step move the support, predict the
 * free particles by extrapolating along the load path, and relax to
 * mechanical equilibrium (Newton, or FIRE); a step whose equilibrium lies
 * far from its prediction is a snap, and Newton bisects the load for
 * where the branch before it was lost. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "protocol/protocol.h"
#include "dcone/experiment.h"
#include "dcone/params.h"
#include "model/model.h"
#include "setup/setup.h"
#include "solve/minimize.h"
#include "support/support.h"

struct quasistatic {
	struct dc_protocol_env env;   /* the set-up, model and path it works on */
	const struct dc_params *p;    /* the set-up's */
	struct dc_newton *newton;     /* NULL when solver = fire */
	struct dc_newton *probe;      /* for the stability bisection, made at the
	                                 first snap (its factorization must not
	                                 disturb newton's, which the next step
	                                 reuses) */
	double *x_lo, *x_probe;       /* 3n each, with probe */
	double *x_try, *f;            /* 3n each */
	double *x_pred;               /* 3n: the last step's predictor */
};

static void qs_destroy(void *state)
{
	struct quasistatic *q = state;
	if (!q)
		return;
	dc_newton_destroy(q->newton);
	dc_newton_destroy(q->probe);
	free(q->x_lo);
	free(q->x_probe);
	free(q->x_try);
	free(q->f);
	free(q->x_pred);
	free(q);
}

static int qs_create(void **state, const struct dc_protocol_env *env, char *err)
{
	const int n = env->su->sheet.n;
	struct quasistatic *q = calloc(1, sizeof *q);
	if (q) {
		const size_t n3 = 3 * (size_t)n;
		q->x_try = malloc(n3 * sizeof *q->x_try);
		q->f = malloc(n3 * sizeof *q->f);
		q->x_pred = malloc(n3 * sizeof *q->x_pred);
	}
	if (!q || !q->x_try || !q->f || !q->x_pred) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
		qs_destroy(q);
		return DC_ENOMEM;
	}
	q->env = *env;
	q->p = &env->su->p;
	if (q->p->solver == DC_SOLVER_NEWTON) {
		int rc = dc_newton_create(&q->newton, q->env.model, err);
		if (rc != DC_OK) {
			qs_destroy(q);
			return rc;
		}
	}
	*state = q;
	return DC_OK;
}

/* Initial guess for step k at load d, also kept in x_pred.  After step 1
 * it is the secant through the last two equilibria, x + s (x - x_prev);
 * quasistatic_step sets x_prev = x after a snap, so that the step after
 * one starts from its equilibrium (only the support moved).  With track,
 * a particle in contact with the ring in x keeps its penetration
 * (dc_model_follow: the terms put back the particles they hold, the ring
 * those in contact, which the secant would lift off the lip).
 * Returns the number of particles track moved. */
static int predict(struct quasistatic *q, int from_flat, double d, int track)
{
	const struct dc_setup *su = q->env.su;
	const struct dc_path *pa = q->env.path;
	const int n = su->sheet.n;
	const struct dc_params *p = q->p;
	int moved = 0;
	if (from_flat) {
		/* from the flat sheet: a cone from the clamp edge to the ring */
		for (int i = 0; i < n; i++) {
			double r = su->sheet.r0[i];
			double t = (p->R_r - r) / (p->R_r - p->R_c);
			t = t < 0 ? 0 : (t > 1 ? 1 : t);
			dc_setup_place(su, i, d * t, q->x_try + 3 * i);
		}
		dc_setup_add_noise(su, q->x_try);
	} else {
		/* the secant through the last two equilibria; none where they were
		 * at one load (dc_experiment_step_to may repeat one) */
		double s = pa->d != pa->d_prev ? (d - pa->d) / (pa->d - pa->d_prev) : 0.0;
		for (int i = 0; i < 3 * n; i++)
			q->x_try[i] = pa->x[i] + s * (pa->x[i] - pa->x_prev[i]);
		if (track)
			moved = dc_model_follow(q->env.model, pa->x, q->x_try);
	}
	dc_support_place(&su->support, d, q->x_try);
	q->env.model->load = d;
	memcpy(q->x_pred, q->x_try, 3 * (size_t)n * sizeof *q->x_pred);
	return moved;
}

/* Largest distance of a free particle of x from the predictor [mm]. */
static double correction(const struct quasistatic *q, const double *x)
{
	return dc_model_max_distance(q->env.model, x, q->x_pred);
}

/* 1 if a step that moved the load by dd [mm] landed within the snap
 * criterion of its predictor: on the branch. */
static int within_snap(const struct quasistatic *q, const double *x, double dd)
{
	return !(correction(q, x) > DC_SNAP_CORRECTION * fabs(dd));
}

static struct dc_newton_opts newton_opts(const struct dc_params *p)
{
	struct dc_newton_opts o = { .ftol = p->ftol, .max_iter = p->max_iter,
	                            .max_step = p->max_step, .reuse = p->newton_reuse > 0,
	                            .reuse_rate = p->newton_reuse, .pcg_max = p->newton_pcg };
	return o;
}

/* Iterations a probe of the bisection may take: a step on the branch takes
 * 4-16 on the default experiment, one across a snap 20-60. */
enum { PROBE_MAX_ITER = 20 };

/* Iterations Newton may take from the tracked predictor (predict) before
 * the step is done again from the plain secant: most steps on the branch
 * take 3-7 from it on the default experiment.  The attempt also ends as
 * soon as an iterate is farther from the predictor than a snap's
 * equilibrium would be (max_travel): the step would be done again anyway,
 * and its tracked iterations spent for nothing. */
enum { TRACK_MAX_ITER = 20 };

/* Adds the cost of the minimization a into r. */
static void add_cost(struct dc_min_result *r, const struct dc_min_result *a)
{
	r->iterations += a->iterations;
	r->n_shifted += a->n_shifted;
	r->n_negcurv += a->n_negcurv;
	r->factorizations += a->factorizations;
	r->n_reused += a->n_reused;
	r->n_cg += a->n_cg;
	dc_newton_times_add(&r->t, &a->t);
}

/* Where the branch of the equilibrium x_lo at load d_lo (stable) stops
 * being found before d_hi, where the step snapped: unstable_bisect
 * bisections of the load.  A probe at d_mid starts from the branch's last
 * point with only the support moved; the branch goes on there if Newton
 * converges within PROBE_MAX_ITER iterations to a stable equilibrium that
 * is not a snap (within DC_SNAP_CORRECTION (d_mid - d_lo) of the guess).
 * *d_lost is the upper end of the final bracket [mm] (d_hi with no
 * bisection).  Returns DC_OK or the solver's error. */
static int bisect_unstable(struct quasistatic *q, double d_lo, double d_hi, double *d_lost,
                           struct dc_newton_times *t, int *nfact, char *err)
{
	const struct dc_params *p = q->p;
	const int n = q->env.su->sheet.n;
	const size_t n3 = 3 * (size_t)n;
	*d_lost = d_hi;
	if (p->unstable_bisect < 1)
		return DC_OK;
	if (!q->probe) {
		int rc = dc_newton_create(&q->probe, q->env.model, err);
		if (rc != DC_OK)
			return rc;
		q->x_lo = malloc(n3 * sizeof *q->x_lo);
		q->x_probe = malloc(n3 * sizeof *q->x_probe);
		if (!q->x_lo || !q->x_probe) {
			snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
			return DC_ENOMEM;
		}
	}
	memcpy(q->x_lo, q->env.path->x, n3 * sizeof *q->x_lo);
	const double d_load = q->env.model->load;   /* the step's, put back after */
	struct dc_newton_opts o = newton_opts(p);
	o.reuse = 0;
	o.max_iter = PROBE_MAX_ITER;
	for (int b = 0; b < p->unstable_bisect; b++) {
		const double d_mid = 0.5 * (d_lo + d_hi);
		memcpy(q->x_probe, q->x_lo, n3 * sizeof *q->x_probe);
		dc_support_place(&q->env.su->support, d_mid, q->x_probe);
		q->env.model->load = d_mid;
		memcpy(q->x_pred, q->x_probe, n3 * sizeof *q->x_pred);
		struct dc_min_result r;
		int rc = dc_newton_minimize(q->probe, q->env.model, q->x_probe, &o, &r, err);
		if (rc != DC_OK)
			return rc;
		t->eval += r.t.eval;
		t->hessian += r.t.hessian;
		t->factor += r.t.factor;
		t->solve += r.t.solve;
		t->n_eval += r.t.n_eval;
		t->n_hessian += r.t.n_hessian;
		t->n_solve += r.t.n_solve;
		*nfact += r.factorizations;
		int on_branch = r.outcome == DC_MIN_CONVERGED && r.stable == 1 &&
		                within_snap(q, q->x_probe, d_mid - d_lo);
		if (on_branch) {
			d_lo = d_mid;
			memcpy(q->x_lo, q->x_probe, n3 * sizeof *q->x_lo);
		} else {
			d_hi = d_mid;
		}
	}
	*d_lost = d_hi;
	q->env.model->load = d_load;
	return DC_OK;
}

/* Adds the solver record of b (iterations, factorizations, times, snap)
 * to a: the increments of one dc_experiment_step_to. */
static void add_step_cost(struct dc_step *a, const struct dc_step *b)
{
	a->iterations += b->iterations;
	a->factorizations += b->factorizations;
	a->n_shifted += b->n_shifted;
	a->n_reused += b->n_reused;
	a->n_cg += b->n_cg;
	a->n_tracked += b->n_tracked;
	a->redone |= b->redone;
	dc_newton_times_add(&a->t, &b->t);
	dc_newton_times_add(&a->t_bisect, &b->t_bisect);
	a->factorizations_bisect += b->factorizations_bisect;
	a->t_bisect_wall += b->t_bisect_wall;
	a->seconds += b->seconds;
	if (b->snap && !a->snap) {
		a->snap = 1;
		a->eps_unstable = b->eps_unstable;
	}
}

/* The equilibrium of step k > 0 at load d into x_try, from the predictor
 * (from_flat: the cone from the flat sheet of step 1, else the secant of
 * the last two). */
static int relax(struct quasistatic *q, int from_flat, double d, struct dc_step *st,
                 struct dc_min_result *r, char *err)
{
	const struct dc_params *p = q->p;
	const double dd = d - q->env.path->d;
	if (!q->newton) {
		predict(q, from_flat, d, 0);
		struct dc_fire_opts o;
		dc_fire_defaults(&o);
		o.ftol = p->ftol;
		o.max_iter = p->fire_max_iter;
		o.max_step = p->max_step;
		return dc_fire_minimize(q->env.model, q->x_try, &o, r, err);
	}
	/* From the predictor with the contacts tracked; a step that does not
	 * converge quickly from it to a stable equilibrium on the branch (a
	 * snap) is done again from the plain secant, so that where a snap
	 * lands does not depend on the tracking */
	struct dc_newton_opts o = newton_opts(p);
	st->n_tracked = predict(q, from_flat, d, 1);
	int tracked = st->n_tracked > 0;
	if (tracked && o.max_iter > TRACK_MAX_ITER)
		o.max_iter = TRACK_MAX_ITER;
	/* an iterate beyond the snap criterion's distance from the predictor
	 * has left the branch: the attempt is over */
	if (tracked)
		o.max_travel = DC_SNAP_CORRECTION * fabs(dd);
	int rc = dc_newton_minimize(q->newton, q->env.model, q->x_try, &o, r, err);
	if (rc == DC_OK && tracked &&
	    !(r->outcome == DC_MIN_CONVERGED && r->stable == 1 && within_snap(q, q->x_try, dd))) {
		struct dc_min_result r1 = *r;
		predict(q, from_flat, d, 0);
		o = newton_opts(p);
		rc = dc_newton_minimize(q->newton, q->env.model, q->x_try, &o, r, err);
		add_cost(r, &r1);
		st->redone = 1;
	}
	return rc;
}

/* The quasi-static step k at load d (its confinement eps): an equilibrium
 * found from the predictor, checked for a snap, and accepted as the new
 * last one. */
static int quasistatic_step(struct quasistatic *q, int k, int from_flat, double d, double eps,
                            struct dc_step *st, char *err)
{
	const struct dc_params *p = q->p;
	struct dc_path *pa = q->env.path;
	const int n = q->env.su->sheet.n;
	double t0 = dc_now_seconds();
	memset(st, 0, sizeof *st);
	st->step = k;
	struct dc_min_result r = { .outcome = DC_MIN_CONVERGED, .stable = 1 };
	if (k == 0) {
		/* the flat sheet is an exact equilibrium (zero energy, zero force) */
		memcpy(q->x_try, pa->x, 3 * (size_t)n * sizeof *pa->x);
	} else {
		int rc = relax(q, from_flat, d, st, &r, err);
		if (rc != DC_OK)
			return rc;
	}
	struct dc_energy e;
	dc_model_eval(q->env.model, q->x_try, q->f, &e);
	st->eps = eps;
	st->d = d;
	st->force = dc_support_force(&q->env.su->support, d, q->x_try, q->f);
	dc_step_energies(st, &e);
	st->residual = dc_model_residual(q->env.model, q->f);
	dc_step_gauge(st, q->env.su, q->x_try);
	st->iterations = r.iterations;
	st->converged = r.outcome == DC_MIN_CONVERGED;
	st->stable = r.stable;
	st->n_shifted = r.n_shifted;
	st->factorizations = r.factorizations;
	st->n_reused = r.n_reused;
	st->n_cg = r.n_cg;
	st->t = r.t;
	/* A snap: in a smooth step the secant predictor is off by a fraction
	 * of the load's increment dd (measured on the default experiment:
	 * 0.1-3.4 dd), in a snap by 25-85 dd, and in the step after a snap by
	 * as much again when the secant extrapolates the snap itself, which
	 * can lead that step to another branch. */
	st->correction = k > 0 ? correction(q, q->x_try) : 0.0;
	st->snap = k > 0 && st->correction > DC_SNAP_CORRECTION * fabs(d - pa->d);
	st->eps_unstable = NAN;
	if (st->snap) {
		/* the branch of step k-1 was lost in (d_{k-1}, d] */
		double dh = d;
		if (q->newton && st->converged) {
			double tb = dc_now_seconds();
			int rc = bisect_unstable(q, pa->d, d, &dh, &st->t_bisect,
			                         &st->factorizations_bisect, err);
			st->t_bisect_wall = dc_now_seconds() - tb;
			if (rc != DC_OK)
				return rc;
		}
		st->eps_unstable = dc_schedule_eps(p, dh);
	}
	/* accept the step: shift the history the predictor extrapolates from */
	double *t = pa->x_prev;
	pa->x_prev = pa->x;
	pa->x = q->x_try;
	q->x_try = t;
	if (st->snap && p->predictor == DC_PREDICTOR_GUARDED)
		memcpy(pa->x_prev, pa->x, 3 * (size_t)n * sizeof *pa->x);
	pa->d_prev = pa->d;
	pa->d = d;
	st->seconds = dc_now_seconds() - t0;
	return DC_OK;
}

static int qs_next(void *state, int k, struct dc_step *st, char *err)
{
	struct quasistatic *q = state;
	return quasistatic_step(q, k, k == 1, dc_experiment_d(q->p, k), dc_experiment_eps(q->p, k),
	                        st, err);
}

static int qs_step_to(void *state, int k, double d, struct dc_step *st, char *err)
{
	struct quasistatic *q = state;
	const struct dc_params *p = q->p;
	const struct dc_path *pa = q->env.path;
	if (k == 0) {
		snprintf(err, DC_ERRLEN, "a step to a chosen clamp height starts from an "
		         "equilibrium: compute step 0 (the flat sheet) first");
		return DC_EINVAL;
	}
	/* beyond a sheet's radius the clamp has pulled it through the ring */
	if (!isfinite(d) || fabs(d) > p->R_p) {
		snprintf(err, DC_ERRLEN, "clamp height d = %g mm: must be finite and within "
		         "R_p = %g mm of the ring's plane", d, p->R_p);
		return DC_EINVAL;
	}
	/* quasi-statically: in increments no larger than the run's load step,
	 * each from the equilibrium before (one jump of many load steps from
	 * the secant lands on equilibria no quasi-static path reaches: from
	 * eps 0.15 straight to 0 on a 6 mm sheet, a stable one of 54 mJ).
	 * The relative 1e-9 keeps a height one load step away (a step of the
	 * grid, rounded) one increment. */
	const double dd = dc_schedule_increment(p);
	const double span = fabs(d - pa->d);
	const int nsub = span > dd ? (int)ceil(span / dd - 1e-9) : 1;
	struct dc_step sum = { 0 };
	for (int j = 1; j <= nsub; j++) {
		const double dj = j == nsub ? d : pa->d + (d - pa->d) / (nsub - j + 1);
		int rc = quasistatic_step(q, k, k == 1 && j == 1, dj, dc_schedule_eps(p, dj), st, err);
		if (rc != DC_OK)
			return rc;
		if (j < nsub) {
			if (!st->converged) {
				/* the path is lost: the step ends here, at this height */
				break;
			}
			add_step_cost(&sum, st);   /* the increments are one step */
		}
	}
	add_step_cost(st, &sum);
	return DC_OK;
}

static const struct dc_newton *qs_newton(const void *state)
{
	const struct quasistatic *q = state;
	return q->newton;
}

const struct dc_protocol_ops dc_protocol_quasistatic = {
	.name = "quasistatic",
	.create = qs_create,
	.destroy = qs_destroy,
	.next = qs_next,
	.step_to = qs_step_to,
	.newton = qs_newton,
};
