/* FIRE 2.0: the fast inertial relaxation engine of Bitzek et al. (2006) as
 * revised by Guenole et al., Comput. Mater. Sci. 175 (2020) 109584, in the
 * form of LAMMPS `min_style fire` (integrator eulerimplicit, halfstepback
 * yes, initialdelay yes, abcfire no).  Damped Newtonian dynamics of the free
 * particles, each of mass m:
 *
 *   P = F . v  (over all free dofs), then
 *   P > 0:  after more than n_delay such steps since the last P <= 0,
 *           dt <- min(f_inc dt, dt_max) and alpha <- f_alpha alpha;
 *   P <= 0: unless within the first n_delay steps of the run (initial
 *           delay), alpha <- alpha0 and dt <- f_dec dt if that stays
 *           >= dt_min; then the half step back x <- x - (dt/2) v, v <- 0,
 *           and the forces are evaluated again at the new x;
 *   step:   dt' = dt, reduced so that dt' |v_i| <= max_step for every free
 *           particle i (with v_i = dt F_i / m right after a reset, as
 *           LAMMPS estimates it), then semi-implicit Euler with mixing:
 *             v <- v + dt' F / m
 *             v <- (1 - alpha) v + alpha |v_old| F / |F|    (only if P > 0)
 *             x <- x + dt' v
 *           where |v_old| is the norm of v at the start of the step (as in
 *           LAMMPS, which computes the mixing factors before the update).
 *
 * The run stops when the largest force on a free particle is below ftol
 * (DC_MIN_CONVERGED), after max_iter steps (DC_MIN_MAXITER), after more
 * than n_stall consecutive steps with P <= 0 (DC_MIN_STALLED; LAMMPS's
 * vdfmax), or when the energy or a force is not finite (DC_MIN_NAN; x is
 * then put back to the last configuration with finite forces, and the
 * reported energy and residual are those there, NaN if the start was not
 * finite).  Constrained particles (m->fixed) have no velocity and never
 * move.  One iteration is one FIRE step; each step costs one force
 * evaluation, plus one after every half step back.
 *
 * Time step.  The lattice's time scale is that of one bond: E = k (q - q0)^2
 * is a spring of stiffness 2k, of frequency w = sqrt(2k/m).  With dt <= 0
 * in the options the initial step is chosen as
 *     dt = 0.1 sqrt(m / (2k)),   k = m->sheet->bonds.k,
 * so that a bond oscillation takes ~60 initial steps; dt_max <= 0 means
 * 4 dt = 0.4 sqrt(m/(2k)) and dt_min <= 0 means 0.02 dt (LAMMPS tmin).
 * LAMMPS's tmax = 10 would put dt_max = sqrt(m/(2k)) above the stability
 * limit: the highest lattice mode (the zone-edge M point, curvature 12k,
 * measured 11.7k on a clamped sheet) makes semi-implicit Euler unstable
 * for dt > 0.82 sqrt(m/(2k)), and with the FIRE mixing the dynamics already
 * runs away above ~0.55 sqrt(m/(2k)) (~0.5 with a ring of stiffness
 * 500 N/mm against 2k = 87 N/mm).  There FIRE cycles: dt grows, a high mode blows
 * up, P < 0 halves dt and kills the inertia that the slow bending modes
 * need; on the unit-test sheet that costs 30-40 times more steps (106 000
 * against 3 200 at ftol = 1e-7 N), while dt_max between 0.3 and 0.5
 * sqrt(m/(2k)) changes the count by about 20 %.  A ring contact much
 * stiffer than 2k needs an explicit, smaller dt and dt_max.  Only dt^2/m
 * matters for the trajectory; the mass only sets the unit of time.
 *
 * Departures from LAMMPS, both on the safe side: the step cap uses each
 * particle's velocity norm (LAMMPS: the largest Cartesian component, up to
 * sqrt(3) more permissive), and the half step back uses min(dt, dt') so
 * that it never moves a particle further back than half the last (capped)
 * step did forward (LAMMPS uses dt, which after a capped step can exceed
 * the step just taken). */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solve/minimize.h"

void dc_fire_defaults(struct dc_fire_opts *o)
{
	o->ftol = 1e-9;
	o->max_iter = 1000000;
	o->dt = 0.0;         /* automatic: 0.1 sqrt(mass / (2 k)) */
	o->dt_max = 0.0;     /* automatic: 4 dt */
	o->dt_min = 0.0;     /* automatic: 0.02 dt */
	o->max_step = 0.1;   /* LAMMPS dmax = 0.1, here in units of mm (~0.1 q0) */
	o->mass = 1.0;
	o->n_delay = 20;
	o->f_inc = 1.1;
	o->f_dec = 0.5;
	o->alpha0 = 0.25;
	o->f_alpha = 0.99;
	o->n_stall = 2000;
}

static int check_opts(const struct dc_fire_opts *o, char *err)
{
	if (!(o->mass > 0.0 && isfinite(o->mass))) {
		snprintf(err, DC_ERRLEN, "FIRE mass = %g must be positive", o->mass);
		return DC_EINVAL;
	}
	if (!(o->max_step > 0.0)) {
		snprintf(err, DC_ERRLEN, "FIRE max_step = %g must be positive [mm]", o->max_step);
		return DC_EINVAL;
	}
	if (!(o->f_inc >= 1.0)) {
		snprintf(err, DC_ERRLEN, "FIRE f_inc = %g must be at least 1", o->f_inc);
		return DC_EINVAL;
	}
	if (!(o->f_dec > 0.0 && o->f_dec <= 1.0)) {
		snprintf(err, DC_ERRLEN, "FIRE f_dec = %g must be in (0, 1]", o->f_dec);
		return DC_EINVAL;
	}
	if (!(o->alpha0 >= 0.0 && o->alpha0 <= 1.0)) {
		snprintf(err, DC_ERRLEN, "FIRE alpha0 = %g must be in [0, 1]", o->alpha0);
		return DC_EINVAL;
	}
	if (!(o->f_alpha > 0.0 && o->f_alpha <= 1.0)) {
		snprintf(err, DC_ERRLEN, "FIRE f_alpha = %g must be in (0, 1]", o->f_alpha);
		return DC_EINVAL;
	}
	if (o->n_delay < 0 || o->n_stall < 0 || o->max_iter < 0) {
		snprintf(err, DC_ERRLEN,
		         "FIRE n_delay = %d, n_stall = %d and max_iter = %ld must not be negative",
		         o->n_delay, o->n_stall, o->max_iter);
		return DC_EINVAL;
	}
	return DC_OK;
}

/* Loops over the free particles run in parallel only when there are enough
 * of them to pay for the fork (the energy terms dominate the cost anyway). */
enum { PAR_MIN = 4096 };

/* Copies the free particles' positions of x into xs, or back (dir < 0). */
static void save_free(int nfree, const int *part, double *x, double *xs, int dir, int T)
{
	(void)T;
#pragma omp parallel for schedule(static) num_threads(T) if (nfree >= PAR_MIN)
	for (int q = 0; q < nfree; q++)
		for (int c = 0; c < 3; c++) {
			if (dir > 0)
				xs[3 * q + c] = x[3 * part[q] + c];
			else
				x[3 * part[q] + c] = xs[3 * q + c];
		}
}

/* Energy, forces and residual at x; 0 if all are finite. */
static int evaluate(const struct dc_model *m, const double *x, double *f,
                    struct dc_energy *e, double *res)
{
	int rc = dc_model_eval(m, x, f, e);
	*res = dc_model_residual(m, f);
	return rc == DC_OK && isfinite(*res) ? 0 : -1;
}

int dc_fire_minimize(const struct dc_model *m, double *x,
                     const struct dc_fire_opts *o, struct dc_min_result *r,
                     char *err)
{
	const int n = m->sheet->n;
	const int T = dc_model_threads(m);   /* the model's threads */
	(void)T;
	memset(r, 0, sizeof *r);
	r->stable = -1;
	r->residual = NAN;
	r->energy = NAN;
	int rc = check_opts(o, err);
	if (rc != DC_OK)
		return rc;
	double dt = o->dt;
	if (!(dt > 0.0)) {
		const double k = m->sheet->bonds.k;
		if (!(k > 0.0 && isfinite(k))) {
			snprintf(err, DC_ERRLEN,
			         "FIRE dt = %g asks for the automatic time step 0.1 sqrt(m/(2k)), "
			         "which needs a positive bond stiffness, not k = %g",
			         o->dt, k);
			return DC_EINVAL;
		}
		dt = 0.1 * sqrt(o->mass / (2.0 * k));
	}
	const double dt_max = o->dt_max > 0.0 ? o->dt_max : 4.0 * dt;
	const double dt_min = o->dt_min > 0.0 ? o->dt_min : 0.02 * dt;
	if (dt_max < dt_min) {
		snprintf(err, DC_ERRLEN, "FIRE dt_max = %g must not be smaller than dt_min = %g",
		         dt_max, dt_min);
		return DC_EINVAL;
	}

	/* workspace: the free particles' indices, velocities and saved
	 * positions, and the forces on all particles */
	int nfree = 0;
	for (int i = 0; i < n; i++)
		nfree += !m->fixed[i];
	const size_t n3f = 3 * (size_t)nfree + 1;
	int *part = malloc(((size_t)nfree + 1) * sizeof *part);
	double *v = calloc(n3f, sizeof *v);
	double *xs = malloc(n3f * sizeof *xs);
	double *f = malloc(3 * (size_t)n * sizeof *f);
	if (!part || !v || !xs || !f) {
		free(part);
		free(v);
		free(xs);
		free(f);
		snprintf(err, DC_ERRLEN, "out of memory for the FIRE workspace (%d particles)", n);
		return DC_ENOMEM;
	}
	for (int i = 0, q = 0; i < n; i++)
		if (!m->fixed[i])
			part[q++] = i;

	struct dc_energy e;
	double res;
	if (evaluate(m, x, f, &e, &res) != 0) {
		r->outcome = DC_MIN_NAN;
		goto done;
	}
	if (res < o->ftol) {
		r->outcome = DC_MIN_CONVERGED;
		goto done;
	}

	const double inv_m = 1.0 / o->mass;
	double alpha = o->alpha0;
	double dtv = dt;        /* the step actually taken (dt, or capped) */
	long it = 0;            /* steps taken */
	long last_neg = 0;      /* step of the last P <= 0 */
	int n_neg = 0;          /* consecutive steps with P <= 0 */
	int v_zero = 1;         /* v is identically zero (start, reset) */
	for (;;) {
		if (it >= o->max_iter) {
			r->outcome = DC_MIN_MAXITER;
			break;
		}
		it++;
		double P = 0.0, vv = 0.0, ff = 0.0, v2max = 0.0;
#pragma omp parallel for schedule(static) num_threads(T) if (nfree >= PAR_MIN) \
	reduction(+ : P, vv, ff) reduction(max : v2max)
		for (int q = 0; q < nfree; q++) {
			const double *fp = f + 3 * part[q], *vq = v + 3 * q;
			const double a = vq[0] * vq[0] + vq[1] * vq[1] + vq[2] * vq[2];
			P += vq[0] * fp[0] + vq[1] * fp[1] + vq[2] * fp[2];
			vv += a;
			ff += fp[0] * fp[0] + fp[1] * fp[1] + fp[2] * fp[2];
			if (a > v2max)
				v2max = a;
		}
		const int mix = P > 0.0;
		double s1 = 1.0, s2 = 0.0;
		if (mix) {
			n_neg = 0;
			s1 = 1.0 - alpha;
			s2 = alpha * sqrt(vv / ff);     /* P > 0 implies ff > 0 */
			if (it - last_neg > o->n_delay) {
				dt = fmin(dt * o->f_inc, dt_max);
				alpha *= o->f_alpha;
			}
		} else {
			last_neg = it;
			if (it >= o->n_delay) {         /* past the initial delay */
				alpha = o->alpha0;
				if (dt * o->f_dec >= dt_min)
					dt *= o->f_dec;
			}
			n_neg++;
			if (o->n_stall > 0 && n_neg > o->n_stall) {
				r->outcome = DC_MIN_STALLED;
				break;
			}
			if (!v_zero) {
				/* half step back, then the forces there */
				const double hb = 0.5 * fmin(dt, dtv);
				save_free(nfree, part, x, xs, 1, T);
#pragma omp parallel for schedule(static) num_threads(T) if (nfree >= PAR_MIN)
				for (int q = 0; q < nfree; q++)
					for (int c = 0; c < 3; c++)
						x[3 * part[q] + c] -= hb * v[3 * q + c];
				if (evaluate(m, x, f, &e, &res) != 0) {
					save_free(nfree, part, x, xs, -1, T);
					r->outcome = DC_MIN_NAN;
					break;
				}
				memset(v, 0, n3f * sizeof *v);
				v_zero = 1;
			}
		}
		/* cap the step; after a reset LAMMPS estimates v as dt F / m */
		const double vmax = v_zero ? dt * res * inv_m : sqrt(v2max);
		dtv = dt;
		if (vmax * dtv > o->max_step)
			dtv = o->max_step / vmax;
		/* semi-implicit Euler with the FIRE mixing */
		const double dtf = dtv * inv_m;
		save_free(nfree, part, x, xs, 1, T);
#pragma omp parallel for schedule(static) num_threads(T) if (nfree >= PAR_MIN)
		for (int q = 0; q < nfree; q++) {
			const int p = part[q];
			for (int c = 0; c < 3; c++) {
				double vc = v[3 * q + c] + dtf * f[3 * p + c];
				if (mix)
					vc = s1 * vc + s2 * f[3 * p + c];
				v[3 * q + c] = vc;
				x[3 * p + c] += dtv * vc;
			}
		}
		v_zero = 0;
		if (evaluate(m, x, f, &e, &res) != 0) {
			save_free(nfree, part, x, xs, -1, T);
			r->outcome = DC_MIN_NAN;
			break;
		}
		if (res < o->ftol) {
			r->outcome = DC_MIN_CONVERGED;
			break;
		}
	}
	r->iterations = it > INT_MAX ? INT_MAX : (int)it;
	if (r->outcome == DC_MIN_NAN)
		/* x is back at the last finite configuration: report it */
		(void)evaluate(m, x, f, &e, &res);
done:
	r->residual = res;
	r->energy = e.total;
	free(part);
	free(v);
	free(xs);
	free(f);
	return DC_OK;
}
