/* protocol = damped: move the support at constant speed and integrate
 * damped dynamics (src/solve/damped.c) from one row's load to the next,
 * holding it still for hold_time after the row at hold_at_eps.  A row is a
 * state along the trajectory, not an equilibrium. */
#include <limits.h>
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

struct damped {
	struct dc_protocol_env env;   /* the set-up, model and path it works on */
	const struct dc_params *p;    /* the set-up's */
	double *v, *fmd;              /* 3n: velocities, forces of the last MD step */
	long md_step;                 /* MD steps done */
	long md_per_step;             /* MD steps per load step */
	long md_hold;                 /* MD steps of the hold (0: none) */
	struct dc_md_opts md;         /* dt as used: md_dt lowered to fit */
};

static void damped_destroy(void *state)
{
	struct damped *m = state;
	if (!m)
		return;
	free(m->v);
	free(m->fmd);
	free(m);
}

static int damped_create(void **state, const struct dc_protocol_env *env, char *err)
{
	const struct dc_params *p = &env->su->p;
	const int n = env->su->sheet.n;
	const size_t n3 = 3 * (size_t)n;
	/* the integrator moves the held particles between two loads (as the
	 * clamp moves); an indenter's travel it does not move yet */
	if (p->support == DC_SUPPORT_INDENT) {
		snprintf(err, DC_ERRLEN, "protocol = damped does not move an indenter: "
		         "support = indent runs with protocol = quasistatic");
		return DC_EINVAL;
	}
	struct damped *m = calloc(1, sizeof *m);
	if (m) {
		m->v = calloc(n3, sizeof *m->v);
		m->fmd = calloc(n3, sizeof *m->fmd);
	}
	if (!m || !m->v || !m->fmd) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", n);
		damped_destroy(m);
		return DC_ENOMEM;
	}
	m->env = *env;
	m->p = p;
	/* a whole number of MD steps per load step (as the LAMMPS deck), so
	 * that every row falls on an MD step: lower md_dt to fit */
	const double dd = dc_schedule_increment(p);
	double n_per = ceil(dd / (p->pull_speed * p->md_dt) * (1.0 - 1e-12));
	if (!(n_per * p->steps < 1e15)) {
		snprintf(err, DC_ERRLEN, "the damped run would take %.3g MD steps (pull_speed "
		         "%g mm/ms, md_dt %g ms): raise pull_speed", n_per * p->steps,
		         p->pull_speed, p->md_dt);
		damped_destroy(m);
		return DC_EINVAL;
	}
	m->md_per_step = n_per < 1 ? 1 : (long)n_per;
	m->md.dt = dd / (p->pull_speed * (double)m->md_per_step);
	m->md.mass = p->md_mass;
	m->md.gamma = p->md_damping;
	m->md.support = &env->su->support;   /* moves its particles at every MD step */
	if (dc_experiment_hold_step(p) >= 0) {
		double nh = ceil(p->hold_time / m->md.dt * (1.0 - 1e-12));
		if (!(nh < 1e15)) {
			snprintf(err, DC_ERRLEN, "the hold would take %.3g MD steps (hold_time "
			         "%g ms, dt %g ms)", nh, p->hold_time, m->md.dt);
			damped_destroy(m);
			return DC_EINVAL;
		}
		m->md_hold = nh < 1 ? 1 : (long)nh;
	}
	*state = m;
	return DC_OK;
}

/* MD from the last row to step k. */
static int damped_next(void *state, int k, struct dc_step *st, char *err)
{
	struct damped *m = state;
	const struct dc_params *p = m->p;
	struct dc_path *pa = m->env.path;
	const size_t n3 = 3 * (size_t)m->env.su->sheet.n;
	const double t0 = dc_now_seconds();
	const double d = dc_experiment_d(p, k);
	struct dc_md_result r;
	int rc;

	memset(st, 0, sizeof *st);
	st->step = k;
	st->eps = dc_experiment_eps(p, k);
	st->d = d;
	memcpy(pa->x_prev, pa->x, n3 * sizeof *pa->x);
	if (k == 0) {
		/* the flat sheet at rest: an exact equilibrium */
		memset(m->v, 0, n3 * sizeof *m->v);
		rc = dc_md_start(m->env.model, pa->x, m->fmd, &r.e);
		if (rc != DC_OK)
			return rc;
		r.E_kin = 0.0;
		r.residual = dc_model_residual(m->env.model, m->fmd);
		st->iterations = 0;
	} else {
		long nsteps = k == dc_experiment_hold_step(p) + 1 ? m->md_hold : m->md_per_step;
		if (m->md_step == 0 && p->noise > 0) {
			dc_setup_add_noise(m->env.su, pa->x);
			rc = dc_md_start(m->env.model, pa->x, m->fmd, &r.e);
			if (rc != DC_OK)
				return rc;
		}
		rc = dc_md_run(m->env.model, &m->md, nsteps, pa->d, d, pa->x, m->v, m->fmd, &r, err);
		if (rc != DC_OK)
			return rc;
		m->md_step += nsteps;
		st->iterations = (int)(nsteps < INT_MAX ? nsteps : INT_MAX);
	}
	st->force = dc_support_force(&m->env.su->support, d, pa->x, m->fmd);
	dc_step_energies(st, &r.e);
	st->residual = r.residual;
	dc_step_gauge(st, m->env.su, pa->x);
	st->E_kin = r.E_kin;
	st->time = (double)m->md_step * m->md.dt;
	/* "converged": the dynamics stayed finite (a damped row is a state
	 * along the trajectory, not an equilibrium: residual says how far) */
	double Epot = r.e.term[0];
	for (int t = 1; t < DC_NTERMS; t++)
		Epot += r.e.term[t];
	st->converged = isfinite(r.residual) && isfinite(Epot + r.E_kin);
	st->stable = -1;
	st->n_shifted = 0;
	st->eps_unstable = NAN;   /* no solver says where a branch was lost */
	pa->d_prev = pa->d;
	pa->d = d;
	st->seconds = dc_now_seconds() - t0;
	return DC_OK;
}

static void damped_get_state(const void *state, struct dc_exp_state *s)
{
	const struct damped *m = state;
	s->v = m->v;
	s->f = m->fmd;
	s->md_step = m->md_step;
}

static int damped_set_state(void *state, const struct dc_exp_state *s, char *err)
{
	struct damped *m = state;
	const size_t n3 = 3 * (size_t)m->env.su->sheet.n;
	if (!s->v || !s->f || s->md_step < 0) {
		snprintf(err, DC_ERRLEN, "the checkpoint holds no velocities: it was not "
		         "written by a run with protocol = damped");
		return DC_EINVAL;
	}
	memcpy(m->v, s->v, n3 * sizeof *m->v);
	memcpy(m->fmd, s->f, n3 * sizeof *m->fmd);
	m->md_step = s->md_step;
	return DC_OK;
}

const struct dc_protocol_ops dc_protocol_damped = {
	.name = "damped",
	.create = damped_create,
	.destroy = damped_destroy,
	.next = damped_next,
	.load_follows = "pull_speed",
	.get_state = damped_get_state,
	.set_state = damped_set_state,
};
