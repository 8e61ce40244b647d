/* The confinement experiment.  Quasi-static: at each load step move the
 * clamp, predict the free particles by extrapolating along the load path,
 * and relax to mechanical equilibrium.  Damped: move the clamp at constant
 * speed and integrate damped dynamics (src/solve/damped.c) from one row's
 * d to the next, holding the clamp still for hold_time after the row at
 * hold_at_eps. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "dcone/experiment.h"
#include "model/model.h"
#include "solve/minimize.h"
#include "terms/forces.h"

struct dc_experiment {
	struct dc_params p;
	struct dc_sheet sheet;
	struct dc_ring ring;
	struct dc_model model;
	struct dc_newton *newton;     /* NULL when solver = fire */
	struct dc_newton *probe;      /* for the stability bisection, made at the
	                                 first snap (its factorization must not
	                                 disturb newton's, which the next step
	                                 reuses) */
	double *x_lo, *x_probe;       /* 3n each, with probe */
	double off[2];                /* sheet centre in the ring frame [mm] */
	double *x, *x_prev, *x_try, *f; /* 3n each */
	double *x_pred;               /* 3n: the last step's predictor */
	double d, d_prev;             /* clamp height of x and x_prev [mm] */
	int next;                     /* next step to compute */
	/* protocol = damped */
	double *v, *fmd;              /* 3n: velocities, forces of the last MD step */
	long md_step;                 /* MD steps done */
	long md_per_step;             /* MD steps per load step */
	long md_hold;                 /* MD steps of the hold (0: none) */
	struct dc_md_opts md;         /* dt as used: md_dt lowered to fit */
};

int dc_experiment_hold_step(const struct dc_params *p)
{
	if (p->protocol != DC_PROTOCOL_DAMPED || !(p->hold_time > 0))
		return -1;
	/* the first grid row with eps >= hold_at_eps (to rounding) */
	double g = p->hold_at_eps / p->eps_max * (double)p->steps;
	int k = (int)ceil(g - 1e-9 * (g > 1 ? g : 1));
	return k < 0 ? 0 : (k > p->steps ? p->steps : k);
}

int dc_experiment_last_step(const struct dc_params *p)
{
	return p->steps + (dc_experiment_hold_step(p) >= 0);
}

/* The grid row of step k (the hold row is the grid row it holds). */
static int grid_row(const struct dc_params *p, int k)
{
	int kh = dc_experiment_hold_step(p);
	return kh >= 0 && k > kh ? k - 1 : k;
}

double dc_experiment_eps(const struct dc_params *p, int k)
{
	return p->eps_max * (double)grid_row(p, k) / (double)p->steps;
}

double dc_experiment_d(const struct dc_params *p, int k)
{
	return p->eps_max * (double)grid_row(p, k) / (double)p->steps * (p->R_r - p->R_c);
}

/* Reference position of particle i in the ring frame, lifted by z. */
static void place(const struct dc_experiment *ex, int i, double z, double *xi)
{
	xi[0] = ex->sheet.x0[3 * i] + ex->off[0];
	xi[1] = ex->sheet.x0[3 * i + 1] + ex->off[1];
	xi[2] = z;
}

int dc_experiment_create(struct dc_experiment **exp, const struct dc_params *p, char *err)
{
	struct dc_experiment *ex = calloc(1, sizeof *ex);
	if (!ex) {
		snprintf(err, DC_ERRLEN, "out of memory for the experiment");
		return DC_ENOMEM;
	}
	ex->p = *p;
	struct dc_sheet_params sp = {
		.R_p = p->R_p, .q0 = p->q0, .R_c = p->R_c, .E = p->E, .h = p->h,
		.stretch_factor = p->stretch_factor, .bend_factor = p->bend_factor,
	};
	int rc = dc_sheet_build(&ex->sheet, &sp, err);
	if (rc != DC_OK) {
		free(ex);
		return rc;
	}
	const double a = p->offset_angle * M_PI / 180.0;
	ex->off[0] = p->offset * cos(a);
	ex->off[1] = p->offset * sin(a);
	const double reach = p->ring_lip + p->contact_radius;
	ex->ring.R_t = p->R_r + reach;
	ex->ring.z_t = reach;
	ex->ring.reach = reach;
	ex->ring.k = p->contact_k;
	ex->ring.law = (enum dc_contact_law)p->contact_law;
	ex->ring.ramp = p->contact_law == DC_CONTACT_HOOKE ? p->contact_ramp : 0.0;
	ex->model.sheet = &ex->sheet;
	ex->model.ring = &ex->ring;
	ex->model.params = &ex->p;
	ex->model.fixed = ex->sheet.clamped;
	ex->model.nthreads = p->threads;
	rc = dc_model_threads_init(&ex->model, err);
	if (rc != DC_OK) {
		dc_sheet_free(&ex->sheet);
		free(ex);
		return rc;
	}
	const size_t n3 = 3 * (size_t)ex->sheet.n;
	ex->x = malloc(n3 * sizeof *ex->x);
	ex->x_prev = malloc(n3 * sizeof *ex->x_prev);
	ex->x_try = malloc(n3 * sizeof *ex->x_try);
	ex->f = malloc(n3 * sizeof *ex->f);
	ex->x_pred = malloc(n3 * sizeof *ex->x_pred);
	if (!ex->x || !ex->x_prev || !ex->x_try || !ex->f || !ex->x_pred) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", ex->sheet.n);
		dc_experiment_destroy(ex);
		return DC_ENOMEM;
	}
	for (int i = 0; i < ex->sheet.n; i++)
		place(ex, i, 0.0, ex->x + 3 * i);
	memcpy(ex->x_prev, ex->x, n3 * sizeof *ex->x);
	if (p->protocol == DC_PROTOCOL_DAMPED) {
		ex->v = calloc(n3, sizeof *ex->v);
		ex->fmd = calloc(n3, sizeof *ex->fmd);
		if (!ex->v || !ex->fmd) {
			snprintf(err, DC_ERRLEN, "out of memory for %d particles", ex->sheet.n);
			dc_experiment_destroy(ex);
			return DC_ENOMEM;
		}
		/* a whole number of MD steps per load step (as the LAMMPS deck),
		 * so that every row falls on an MD step: lower md_dt to fit */
		const double dd = p->eps_max / p->steps * (p->R_r - p->R_c);
		double n_per = ceil(dd / (p->pull_speed * p->md_dt) * (1.0 - 1e-12));
		if (!(n_per * p->steps < 1e15)) {
			snprintf(err, DC_ERRLEN, "the damped run would take %.3g MD steps (pull_speed "
			         "%g mm/ms, md_dt %g ms): raise pull_speed", n_per * p->steps,
			         p->pull_speed, p->md_dt);
			dc_experiment_destroy(ex);
			return DC_EINVAL;
		}
		ex->md_per_step = n_per < 1 ? 1 : (long)n_per;
		ex->md.dt = dd / (p->pull_speed * (double)ex->md_per_step);
		ex->md.mass = p->md_mass;
		ex->md.gamma = p->md_damping;
		if (dc_experiment_hold_step(p) >= 0) {
			double nh = ceil(p->hold_time / ex->md.dt * (1.0 - 1e-12));
			if (!(nh < 1e15)) {
				snprintf(err, DC_ERRLEN, "the hold would take %.3g MD steps (hold_time "
				         "%g ms, dt %g ms)", nh, p->hold_time, ex->md.dt);
				dc_experiment_destroy(ex);
				return DC_EINVAL;
			}
			ex->md_hold = nh < 1 ? 1 : (long)nh;
		}
	} else if (p->solver == DC_SOLVER_NEWTON) {
		rc = dc_newton_create(&ex->newton, &ex->model, err);
		if (rc != DC_OK) {
			dc_experiment_destroy(ex);
			return rc;
		}
	}
	*exp = ex;
	return DC_OK;
}

void dc_experiment_destroy(struct dc_experiment *ex)
{
	if (!ex)
		return;
	dc_newton_destroy(ex->newton);
	dc_newton_destroy(ex->probe);
	free(ex->x_lo);
	free(ex->x_probe);
	dc_model_threads_free(&ex->model);
	dc_sheet_free(&ex->sheet);
	free(ex->x);
	free(ex->x_prev);
	free(ex->x_try);
	free(ex->f);
	free(ex->x_pred);
	free(ex->v);
	free(ex->fmd);
	free(ex);
}

/* Adds the initial out-of-plane noise to the free particles of x. */
static void add_noise(const struct dc_experiment *ex, double *x)
{
	const struct dc_params *p = &ex->p;
	if (!(p->noise > 0))
		return;
	unsigned long s = 0x9E3779B97F4A7C15UL ^ (unsigned long)p->seed;
	for (int i = 0; i < ex->sheet.n; i++) {
		double u = dc_rng_uniform(&s);
		if (!ex->sheet.clamped[i])
			x[3 * i + 2] += p->noise * (2.0 * u - 1.0);
	}
}

/* Initial guess for step k at clamp height d, also kept in x_pred.  After
 * step 1 it is the secant through the last two equilibria, x + s (x -
 * x_prev); dc_experiment_next sets x_prev = x after a snap, so that the
 * step after one starts from its equilibrium (only the clamp moved).  With
 * track, the terms put back the particles they hold in x (dc_model_follow:
 * a particle in contact with the ring keeps its penetration, which the
 * secant would lift off the lip).  Returns the number of particles track
 * moved. */
static int predict(struct dc_experiment *ex, int from_flat, double d, int track)
{
	const int n = ex->sheet.n;
	const struct dc_params *p = &ex->p;
	int moved = 0;
	if (from_flat) {
		/* from the flat sheet: a cone from the clamp edge to the ring */
		for (int i = 0; i < n; i++) {
			double r = ex->sheet.r0[i];
			double t = (p->R_r - r) / (p->R_r - p->R_c);
			t = t < 0 ? 0 : (t > 1 ? 1 : t);
			place(ex, i, d * t, ex->x_try + 3 * i);
		}
		add_noise(ex, ex->x_try);
	} else {
		/* the secant through the last two equilibria; none where they were
		 * at one clamp height (dc_experiment_step_to may repeat one) */
		double s = ex->d != ex->d_prev ? (d - ex->d) / (ex->d - ex->d_prev) : 0.0;
		for (int i = 0; i < 3 * n; i++)
			ex->x_try[i] = ex->x[i] + s * (ex->x[i] - ex->x_prev[i]);
		if (track)
			moved = dc_model_follow(&ex->model, ex->x, ex->x_try);
	}
	for (int i = 0; i < n; i++)
		if (ex->sheet.clamped[i])
			place(ex, i, d, ex->x_try + 3 * i);
	memcpy(ex->x_pred, ex->x_try, 3 * (size_t)n * sizeof *ex->x_pred);
	return moved;
}

/* Largest distance of a free particle of x from the predictor [mm]. */
static double correction(const struct dc_experiment *ex, const double *x)
{
	return dc_model_max_distance(&ex->model, x, ex->x_pred);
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

/* Where the branch of the equilibrium x_lo at clamp height d_lo (stable)
 * stops being found before d_hi, where the step snapped: unstable_bisect
 * bisections of the load.  A probe at d_mid starts from the branch's last
 * point with only the clamp moved; the branch goes on there if Newton
 * converges within PROBE_MAX_ITER iterations to a stable equilibrium that
 * is not a snap (within DC_SNAP_CORRECTION (d_mid - d_lo) of the guess).
 * *d_lost is the upper end of the final bracket [mm] (d_hi with no
 * bisection).  Returns DC_OK or the solver's error. */
static int bisect_unstable(struct dc_experiment *ex, double d_lo, double d_hi,
                           double *d_lost, struct dc_newton_times *t, int *nfact, char *err)
{
	const struct dc_params *p = &ex->p;
	const int n = ex->sheet.n;
	const size_t n3 = 3 * (size_t)n;
	*d_lost = d_hi;
	if (p->unstable_bisect < 1)
		return DC_OK;
	if (!ex->probe) {
		int rc = dc_newton_create(&ex->probe, &ex->model, err);
		if (rc != DC_OK)
			return rc;
		ex->x_lo = malloc(n3 * sizeof *ex->x_lo);
		ex->x_probe = malloc(n3 * sizeof *ex->x_probe);
		if (!ex->x_lo || !ex->x_probe) {
			snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
			return DC_ENOMEM;
		}
	}
	memcpy(ex->x_lo, ex->x, n3 * sizeof *ex->x);
	struct dc_newton_opts o = newton_opts(p);
	o.reuse = 0;
	o.max_iter = PROBE_MAX_ITER;
	for (int b = 0; b < p->unstable_bisect; b++) {
		const double d_mid = 0.5 * (d_lo + d_hi);
		memcpy(ex->x_probe, ex->x_lo, n3 * sizeof *ex->x_probe);
		for (int i = 0; i < n; i++)
			if (ex->sheet.clamped[i])
				place(ex, i, d_mid, ex->x_probe + 3 * i);
		memcpy(ex->x_pred, ex->x_probe, n3 * sizeof *ex->x_pred);
		struct dc_min_result r;
		int rc = dc_newton_minimize(ex->probe, &ex->model, ex->x_probe, &o, &r, err);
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
		                !(correction(ex, ex->x_probe) > DC_SNAP_CORRECTION * fabs(d_mid - d_lo));
		if (on_branch) {
			d_lo = d_mid;
			memcpy(ex->x_lo, ex->x_probe, n3 * sizeof *ex->x_lo);
		} else {
			d_hi = d_mid;
		}
	}
	*d_lost = d_hi;
	return DC_OK;
}

/* Reaction on the clamp, -sum of the clamped particles' f_z [N]. */
static double clamp_force(const struct dc_experiment *ex, const double *f)
{
	double fz = 0.0;
	for (int i = 0; i < ex->sheet.n; i++)
		if (ex->sheet.clamped[i])
			fz += f[3 * i + 2];
	return 0.0 - fz; /* not -fz: no "-0" for the flat sheet */
}

/* protocol = damped: MD from the last row to step k. */
void dc_step_set_energies(struct dc_step *st, const struct dc_energy *e)
{
	memcpy(st->E, e->term, sizeof st->E);
	st->n_contact = e->n_contact;
	st->max_penetration = e->max_pen;
}

static int next_damped(struct dc_experiment *ex, struct dc_step *st, int k, char *err)
{
	const struct dc_params *p = &ex->p;
	const size_t n3 = 3 * (size_t)ex->sheet.n;
	const double d = dc_experiment_d(p, k);
	struct dc_md_result r;
	int rc;

	memcpy(ex->x_prev, ex->x, n3 * sizeof *ex->x);
	if (k == 0) {
		/* the flat sheet at rest: an exact equilibrium */
		memset(ex->v, 0, n3 * sizeof *ex->v);
		rc = dc_md_start(&ex->model, ex->x, ex->fmd, &r.e);
		if (rc != DC_OK)
			return rc;
		r.E_kin = 0.0;
		r.residual = dc_model_residual(&ex->model, ex->fmd);
		st->iterations = 0;
	} else {
		long nsteps = k == dc_experiment_hold_step(p) + 1 ? ex->md_hold : ex->md_per_step;
		if (ex->md_step == 0 && p->noise > 0) {
			add_noise(ex, ex->x);
			rc = dc_md_start(&ex->model, ex->x, ex->fmd, &r.e);
			if (rc != DC_OK)
				return rc;
		}
		rc = dc_md_run(&ex->model, &ex->md, nsteps, ex->d, d, ex->x, ex->v, ex->fmd, &r,
		               err);
		if (rc != DC_OK)
			return rc;
		ex->md_step += nsteps;
		st->iterations = (int)(nsteps < INT_MAX ? nsteps : INT_MAX);
	}
	st->force = clamp_force(ex, ex->fmd);
	dc_step_set_energies(st, &r.e);
	st->residual = r.residual;
	st->E_kin = r.E_kin;
	st->time = (double)ex->md_step * ex->md.dt;
	/* "converged": the dynamics stayed finite (a damped row is a state
	 * along the trajectory, not an equilibrium: residual says how far) */
	double Epot = r.e.term[0];
	for (int t = 1; t < DC_NTERMS; t++)
		Epot += r.e.term[t];
	st->converged = isfinite(r.residual) && isfinite(Epot + r.E_kin);
	st->stable = -1;
	st->n_shifted = 0;
	st->eps_unstable = NAN;   /* no solver says where a branch was lost */
	ex->d_prev = ex->d;
	ex->d = d;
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

/* The quasi-static step k at clamp height d (its confinement eps): an
 * equilibrium found from the predictor (from_flat: the cone from the flat
 * sheet of step 1, else the secant of the last two), checked for a snap,
 * and accepted as the new last one. */
static int quasistatic_step(struct dc_experiment *ex, int k, int from_flat, double d,
                            double eps, struct dc_step *st, char *err)
{
	const struct dc_params *p = &ex->p;
	const int n = ex->sheet.n;
	double t0 = dc_now_seconds();
	memset(st, 0, sizeof *st);
	st->step = k;
	struct dc_min_result r = { .outcome = DC_MIN_CONVERGED, .stable = 1 };
	if (k == 0) {
		/* the flat sheet is an exact equilibrium (zero energy, zero force) */
		memcpy(ex->x_try, ex->x, 3 * (size_t)n * sizeof *ex->x);
	} else {
		int rc;
		if (ex->newton) {
			/* From the predictor with the contacts tracked; a step that
			 * does not converge quickly from it to a stable equilibrium
			 * on the branch (a snap) is done again from the plain secant,
			 * so that where a snap lands does not depend on the tracking */
			struct dc_newton_opts o = newton_opts(p);
			st->n_tracked = predict(ex, from_flat, d, 1);
			int tracked = st->n_tracked > 0;
			if (tracked && o.max_iter > TRACK_MAX_ITER)
				o.max_iter = TRACK_MAX_ITER;
			/* an iterate beyond the snap criterion's distance from the
			 * predictor has left the branch: the attempt is over */
			if (tracked)
				o.max_travel = DC_SNAP_CORRECTION * fabs(d - ex->d);
			rc = dc_newton_minimize(ex->newton, &ex->model, ex->x_try, &o, &r, err);
			if (rc == DC_OK && tracked &&
			    !(r.outcome == DC_MIN_CONVERGED && r.stable == 1 &&
			      !(correction(ex, ex->x_try) > DC_SNAP_CORRECTION * fabs(d - ex->d)))) {
				struct dc_min_result r1 = r;
				predict(ex, from_flat, d, 0);
				o = newton_opts(p);
				rc = dc_newton_minimize(ex->newton, &ex->model, ex->x_try, &o, &r, err);
				add_cost(&r, &r1);
				st->redone = 1;
			}
		} else {
			predict(ex, from_flat, d, 0);
			struct dc_fire_opts o;
			dc_fire_defaults(&o);
			o.ftol = p->ftol;
			o.max_iter = p->fire_max_iter;
			o.max_step = p->max_step;
			rc = dc_fire_minimize(&ex->model, ex->x_try, &o, &r, err);
		}
		if (rc != DC_OK)
			return rc;
	}
	struct dc_energy e;
	dc_model_eval(&ex->model, ex->x_try, ex->f, &e);
	st->eps = eps;
	st->d = d;
	st->force = clamp_force(ex, ex->f);
	dc_step_set_energies(st, &e);
	st->residual = dc_model_residual(&ex->model, ex->f);
	st->iterations = r.iterations;
	st->converged = r.outcome == DC_MIN_CONVERGED;
	st->stable = r.stable;
	st->n_shifted = r.n_shifted;
	st->factorizations = r.factorizations;
	st->n_reused = r.n_reused;
	st->n_cg = r.n_cg;
	st->t = r.t;
	/* A snap: in a smooth step the secant predictor is off by a fraction
	 * of the clamp's increment dd (measured on the default experiment:
	 * 0.1-3.4 dd), in a snap by 25-85 dd, and in the step after a snap by
	 * as much again when the secant extrapolates the snap itself, which
	 * can lead that step to another branch. */
	st->correction = k > 0 ? correction(ex, ex->x_try) : 0.0;
	st->snap = k > 0 && st->correction > DC_SNAP_CORRECTION * fabs(d - ex->d);
	st->eps_unstable = NAN;
	if (st->snap) {
		/* the branch of step k-1 was lost in (d_{k-1}, d] */
		double dh = d;
		if (ex->newton && st->converged) {
			double tb = dc_now_seconds();
			int rc = bisect_unstable(ex, ex->d, d, &dh, &st->t_bisect,
			                         &st->factorizations_bisect, err);
			st->t_bisect_wall = dc_now_seconds() - tb;
			if (rc != DC_OK)
				return rc;
		}
		st->eps_unstable = dh / (p->R_r - p->R_c);
	}
	/* accept the step: shift the history the predictor extrapolates from */
	double *t = ex->x_prev;
	ex->x_prev = ex->x;
	ex->x = ex->x_try;
	ex->x_try = t;
	if (st->snap && p->predictor == DC_PREDICTOR_GUARDED)
		memcpy(ex->x_prev, ex->x, 3 * (size_t)n * sizeof *ex->x);
	ex->d_prev = ex->d;
	ex->d = d;
	ex->next = k + 1;
	st->seconds = dc_now_seconds() - t0;
	return DC_OK;
}

int dc_experiment_next(struct dc_experiment *ex, struct dc_step *st, char *err)
{
	const struct dc_params *p = &ex->p;
	const int k = ex->next;
	if (k > dc_experiment_last_step(p)) {
		snprintf(err, DC_ERRLEN, "the run is complete: all %d load steps are done",
		         dc_experiment_last_step(p));
		return DC_EINVAL;
	}
	double t0 = dc_now_seconds();
	if (p->protocol == DC_PROTOCOL_DAMPED) {
		memset(st, 0, sizeof *st);
		st->step = k;
		st->eps = dc_experiment_eps(p, k);
		st->d = dc_experiment_d(p, k);
		int rc = next_damped(ex, st, k, err);
		if (rc != DC_OK)
			return rc;
		ex->next = k + 1;
		st->seconds = dc_now_seconds() - t0;
		return DC_OK;
	}
	return quasistatic_step(ex, k, k == 1, dc_experiment_d(p, k), dc_experiment_eps(p, k), st,
	                        err);
}

int dc_experiment_step_to(struct dc_experiment *ex, double d, struct dc_step *st, char *err)
{
	const struct dc_params *p = &ex->p;
	if (p->protocol != DC_PROTOCOL_QUASISTATIC) {
		snprintf(err, DC_ERRLEN, "a step to a chosen clamp height needs protocol = "
		         "quasistatic (this experiment's is damped: its load follows pull_speed)");
		return DC_EINVAL;
	}
	if (ex->next == 0) {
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
	const double dd = p->eps_max * (p->R_r - p->R_c) / p->steps;
	const double span = fabs(d - ex->d);
	const int nsub = span > dd ? (int)ceil(span / dd - 1e-9) : 1;
	const int k = ex->next;
	struct dc_step sum = { 0 };
	for (int j = 1; j <= nsub; j++) {
		const double dj = j == nsub ? d : ex->d + (d - ex->d) / (nsub - j + 1);
		int rc = quasistatic_step(ex, k, k == 1 && j == 1, dj, dj / (p->R_r - p->R_c), st, err);
		if (rc != DC_OK)
			return rc;
		if (j < nsub) {
			if (!st->converged) {
				/* the path is lost: the step ends here, at this height */
				break;
			}
			ex->next = k;   /* the increments are one step */
			add_step_cost(&sum, st);
		}
	}
	add_step_cost(st, &sum);
	return DC_OK;
}

int dc_experiment_next_index(const struct dc_experiment *ex) { return ex->next; }
const struct dc_sheet *dc_experiment_sheet(const struct dc_experiment *ex) { return &ex->sheet; }
const struct dc_ring *dc_experiment_ring(const struct dc_experiment *ex) { return &ex->ring; }
const struct dc_params *dc_experiment_params(const struct dc_experiment *ex) { return &ex->p; }
const double *dc_experiment_positions(const struct dc_experiment *ex) { return ex->x; }
const struct dc_newton *dc_experiment_newton(const struct dc_experiment *ex) { return ex->newton; }

void dc_experiment_get_state(const struct dc_experiment *ex, struct dc_exp_state *s)
{
	s->next_step = ex->next;
	s->x = ex->x;
	s->x_prev = ex->x_prev;
	s->d = ex->d;
	s->d_prev = ex->d_prev;
	s->v = ex->v;
	s->f = ex->fmd;
	s->md_step = ex->md_step;
}

int dc_experiment_set_state(struct dc_experiment *ex, const struct dc_exp_state *s,
                            char *err)
{
	const int last = dc_experiment_last_step(&ex->p);
	if (s->next_step < 0 || s->next_step > last + 1) {
		snprintf(err, DC_ERRLEN, "checkpoint step %d is outside 0..%d", s->next_step,
		         last + 1);
		return DC_EINVAL;
	}
	const size_t n3 = 3 * (size_t)ex->sheet.n;
	if (ex->v) {
		if (!s->v || !s->f || s->md_step < 0) {
			snprintf(err, DC_ERRLEN, "the checkpoint holds no velocities: it was not "
			         "written by a run with protocol = damped");
			return DC_EINVAL;
		}
		memcpy(ex->v, s->v, n3 * sizeof *ex->v);
		memcpy(ex->fmd, s->f, n3 * sizeof *ex->fmd);
		ex->md_step = s->md_step;
	}
	memcpy(ex->x, s->x, n3 * sizeof *ex->x);
	memcpy(ex->x_prev, s->x_prev, n3 * sizeof *ex->x_prev);
	ex->d = s->d;
	ex->d_prev = s->d_prev;
	ex->next = s->next_step;
	return DC_OK;
}
