/* Damped molecular dynamics: velocity Verlet with LAMMPS's fix nve and fix
 * viscous, over flat arrays (minimize.h).  The viscous force uses the
 * velocity at the half step, where LAMMPS's post_force sees it; the force
 * array therefore carries that term from one step into the next, and the
 * state of a run is (x, v, f), not (x, v).  The updates run on the threads
 * the forces use (dc_model_eval_threads); each particle's update is the
 * same whatever the threads.  The support places the constrained particles
 * at each step's load (dc_md_opts.support). */
#include <math.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "solve/minimize.h"
#include "support/support.h"

double dc_md_kinetic(const struct dc_model *m, double mass, const double *v)
{
	const int n = m->sheet->n;
	double s = 0.0;
	for (int i = 0; i < n; i++) {
		if (m->fixed && m->fixed[i])
			continue;
		const double *vi = v + 3 * i;
		s += vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
	}
	return 0.5 * mass * s;
}

int dc_md_start(const struct dc_model *m, const double *x, double *f,
                struct dc_energy *e)
{
	return dc_model_eval(m, x, f, e);
}

int dc_md_run(const struct dc_model *m, const struct dc_md_opts *o, long nsteps,
              double z_from, double z_to, double *x, double *v, double *f,
              struct dc_md_result *r, char *err)
{
	if (!(o->dt > 0) || !(o->mass > 0) || !(o->gamma >= 0) || !isfinite(o->dt) ||
	    !isfinite(o->mass) || !isfinite(o->gamma) || nsteps < 1) {
		snprintf(err, DC_ERRLEN, "damped dynamics: dt = %g ms, mass = %g g, gamma = %g "
		         "1/ms and %ld steps: dt and mass must be > 0, gamma >= 0, steps >= 1",
		         o->dt, o->mass, o->gamma, nsteps);
		return DC_EINVAL;
	}
	const int n = m->sheet->n;
	const unsigned char *fixed = m->fixed;
	const struct dc_support *sup = o->support;
	const double h = 0.5 * o->dt / o->mass;   /* (dt/2)/m */
	const double dt = o->dt, gm = o->gamma * o->mass;
	double fmax2 = 0.0;
	struct dc_energy e = { 0 };
	int rc;

	const int T = dc_model_eval_threads(m);
	for (long j = 1; j <= nsteps; j++) {
		const double z = j == nsteps ? z_to
		               : z_from + (z_to - z_from) * ((double)j / (double)nsteps);
#pragma omp parallel for schedule(static) num_threads(T) if (T > 1)
		for (int i = 0; i < n; i++) {
			double *xi = x + 3 * i;
			if (fixed && fixed[i]) {
				if (!sup)
					xi[2] = z;
				continue;
			}
			double *vi = v + 3 * i;
			const double *fi = f + 3 * i;
			for (int c = 0; c < 3; c++) {
				vi[c] += h * fi[c];
				xi[c] += dt * vi[c];
			}
		}
		if (sup)
			dc_support_place(sup, z, x);
		rc = dc_model_eval(m, x, f, &e);
		if (rc != DC_OK)
			return rc;
		if (j == nsteps)
			for (int i = 0; i < n; i++) {
				if (fixed && fixed[i])
					continue;
				const double *fi = f + 3 * i;
				double a = fi[0] * fi[0] + fi[1] * fi[1] + fi[2] * fi[2];
				fmax2 = a > fmax2 || isnan(a) ? a : fmax2;
			}
#pragma omp parallel for schedule(static) num_threads(T) if (T > 1)
		for (int i = 0; i < n; i++) {
			if (fixed && fixed[i])
				continue;
			double *vi = v + 3 * i;
			double *fi = f + 3 * i;
			for (int c = 0; c < 3; c++) {
				fi[c] -= gm * vi[c];
				vi[c] += h * fi[c];
			}
		}
	}
	r->e = e;
	r->E_kin = dc_md_kinetic(m, o->mass, v);
	r->residual = sqrt(fmax2);
	return DC_OK;
}
