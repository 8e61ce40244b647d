/* Damped dynamics (src/solve/damped.c) and the damped protocol of the
 * experiment, on a small sheet (R_p = 6, R_r = 4, R_c = 2, h = 0.05 mm,
 * q0 = 0.5 mm, about 500 particles; (a) and (b) for both contact laws,
 * Hooke with its auto ramp for damped runs and Hertz: see small_params):
 *
 * (a) without damping and with the clamp held, velocity Verlet conserves
 *     E_pot + E_kin up to its O(dt^2) error: the largest deviation over a
 *     fixed time falls by about 4 when dt is halved (3 to 5.5 accepted: the
 *     leading term is dt^2; the next, (omega dt)^4 relative, is below 10 % at
 *     omega_max dt <= 1/4, and the contact's curvature jump adds a little);
 * (b) with damping and the clamp held, the state converges to the
 *     quasi-static equilibrium: Newton from the damped end state moves the
 *     particles by at most 2 |f|_2 / lambda_min (|f|_2 the damped state's
 *     free forces, lambda_min the smallest eigenvalue of the Hessian at the
 *     equilibrium: to first order the distance is |H^-1 f| <= |f|/lambda_min;
 *     the factor 2 covers the second-order term, the residual being
 *     1e-6 of the force scale);
 * (c) rows: E_kin and time filled, iterations = MD steps per row, the hold
 *     row after the last grid row.
 *
 * Left out of make test's sanitizer pass: under ASan + UBSan it took 611 s
 * of that pass's 699 on a Zen 1 machine of this kind (22 s in the release
 * build); the damped dynamics still runs under the sanitizers in
 * cli/test_damped_resume.
 * ctest-labels: slow */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/experiment.h"
#include "solve/minimize.h"
#include "dcone/params.h"

#include "smallcase.h"

static void small_params(struct dc_params *p, int law)
{
	tu_small_case(p);
	p->steps = 2;
	p->protocol = DC_PROTOCOL_DAMPED;
	p->dump_every = 0;
	/* Both laws have a stiffness continuous at first contact: Hertz's grows
	 * from 0 as delta^(1/2); Hooke's ramps from 0 to k over contact_ramp
	 * (auto 1e-5 h for damped runs).  A plain Hooke step (no ramp) makes
	 * velocity Verlet lose its O(dt^2) energy error (measured: the drift
	 * falls only 1.5x from dt to dt/2) and keeps a particle at the contact's
	 * edge chattering under damping (residual 5e-4 N after an 8 ms hold):
	 * see docs/model.md. */
	p->contact_law = law;
	/* 0.01 (R_p - R_c) omega_min: twenty times the auto speed, to keep the
	 * test short; the holds below relax whatever lag it leaves */
	p->pull_speed = 0.06;
	tu_params_resolve(p);
}

static struct dc_experiment *make(const struct dc_params *p)
{
	char err[DC_ERRLEN];
	struct dc_experiment *ex = NULL;
	if (dc_experiment_create(&ex, p, err) != DC_OK)
		fail_msg("%s", err);
	return ex;
}

static void step(struct dc_experiment *ex, struct dc_step *st)
{
	char err[DC_ERRLEN];
	if (dc_experiment_next(ex, st, err) != DC_OK)
		fail_msg("%s", err);
}

/* Largest |H(t) - H(0)| over time T at time step dt, from (x0, v0), clamp
 * held at z, no damping; H sampled every 8 steps. */
static double energy_drift(const struct dc_model *m, double mass, double dt, double T,
                           double z, const double *x0, const double *v0, double *x,
                           double *v, double *f)
{
	const size_t n3 = 3 * (size_t)m->sheet->n;
	char err[DC_ERRLEN];
	struct dc_energy e;
	struct dc_md_result r;
	memcpy(x, x0, n3 * sizeof *x);
	memcpy(v, v0, n3 * sizeof *v);
	assert_int_equal(dc_md_start(m, x, f, &e), DC_OK);
	const double H0 = e.stretch + e.bend + e.contact + dc_md_kinetic(m, mass, v);
	const struct dc_md_opts o = { .dt = dt, .mass = mass, .gamma = 0.0 };
	const long total = lround(T / dt), chunk = 8;
	double worst = 0.0;
	for (long j = 0; j < total; j += chunk) {
		assert_int_equal(dc_md_run(m, &o, chunk, z, z, x, v, f, &r, err), DC_OK);
		double H = r.e.stretch + r.e.bend + r.e.contact + r.E_kin;
		worst = fmax(worst, fabs(H - H0));
	}
	return worst;
}

static void energy_conservation(int law)
{
	struct dc_params p;
	small_params(&p, law);
	/* Velocity Verlet's error is O(dt^2) only where the force is smooth on
	 * the scale of a step.  A particle crossing Hooke's ramp (width w) at the
	 * normal speed v spends w/v in it; at the auto w = 1e-5 h = 5e-7 mm and
	 * v ~ pull_speed = 0.06 mm/ms that is 8e-6 ms, half a step: the ramp is
	 * a kink to the integrator and the drift's ratio falls anywhere in
	 * [0.5, 3.2] (measured: it depends on which contact crosses during T).
	 * w = 1e-3 h makes the crossing 56 steps long, so the order is tested. */
	if (law == DC_CONTACT_HOOKE)
		p.contact_ramp = 1e-3 * p.h;
	struct dc_experiment *ex = make(&p);
	struct dc_step st;
	step(ex, &st);
	step(ex, &st);   /* a state in motion at eps = 0.02 */
	assert_true(st.E_kin > 0);
	struct dc_exp_state es;
	dc_experiment_get_state(ex, &es);
	const struct dc_model m = tu_model_of(ex);
	const size_t n3 = 3 * (size_t)m.sheet->n;
	double *x0 = malloc(n3 * sizeof *x0), *v0 = malloc(n3 * sizeof *v0);
	double *x = malloc(n3 * sizeof *x), *v = malloc(n3 * sizeof *v);
	double *f = malloc(n3 * sizeof *f);
	assert_non_null(x0 && v0 && x && v && f);
	memcpy(x0, es.x, n3 * sizeof *x0);
	memcpy(v0, es.v, n3 * sizeof *v0);
	/* omega_max dt = 1/4 and 1/8 */
	const double dt = 0.25 / dc_md_omega_max(&p);
	const double T = 2000 * dt;
	double e1 = energy_drift(&m, p.md_mass, dt, T, es.d, x0, v0, x, v, f);
	double e2 = energy_drift(&m, p.md_mass, dt / 2, T, es.d, x0, v0, x, v, f);
	double Epot = st.E_stretch + st.E_bend + st.E_contact;
	print_message("energy drift over %.3g ms: %.3e mJ at dt = %.3g ms, %.3e at dt/2, "
	              "ratio %.3f (E_pot %.3e, E_kin %.3e mJ)\n", T, e1, dt, e2, e1 / e2,
	              Epot, st.E_kin);
	assert_true(e1 < 1e-3 * (Epot + st.E_kin));
	assert_true(e1 / e2 > 3.0 && e1 / e2 < 5.5);
	free(x0);
	free(v0);
	free(x);
	free(v);
	free(f);
	dc_experiment_destroy(ex);
}

static void hold_converges_to_equilibrium(int law)
{
	char err[DC_ERRLEN];
	struct dc_params p;
	small_params(&p, law);
	p.steps = 1;
	p.hold_time = 2.0;   /* ms: about 15 / omega_min here */
	struct dc_experiment *ex = make(&p);
	assert_int_equal(dc_experiment_last_step(&p), 2);
	struct dc_step st[3];
	for (int k = 0; k <= 2; k++)
		step(ex, &st[k]);
	assert_true(st[2].eps == st[1].eps && st[2].d == st[1].d && st[2].time > st[1].time);
	const struct dc_model m = tu_model_of(ex);
	const int n = m.sheet->n;
	const size_t n3 = 3 * (size_t)n;
	double *x = malloc(n3 * sizeof *x), *f = malloc(n3 * sizeof *f);
	assert_non_null(x && f);
	memcpy(x, dc_experiment_positions(ex), n3 * sizeof *x);
	struct dc_energy e;
	assert_int_equal(dc_model_eval(&m, x, f, &e), DC_OK);
	double f2 = 0.0;
	for (int i = 0; i < n; i++)
		if (!m.fixed[i])
			for (int c = 0; c < 3; c++)
				f2 += f[3 * i + c] * f[3 * i + c];
	const double fnorm = sqrt(f2);
	assert_true(fabs(dc_model_residual(&m, f) - st[2].residual) <= 1e-12 + 1e-9 * st[2].residual);
	struct dc_newton *w = NULL;
	assert_int_equal(dc_newton_create(&w, &m, err), DC_OK);
	struct dc_newton_opts o = { .ftol = 1e-12, .max_iter = 50, .max_step = p.q0 };
	struct dc_min_result r;
	assert_int_equal(dc_newton_minimize(w, &m, x, &o, &r, err), DC_OK);
	assert_int_equal(r.outcome, DC_MIN_CONVERGED);
	assert_int_equal(r.stable, 1);
	double dx2 = 0.0;
	const double *xm = dc_experiment_positions(ex);
	for (size_t k = 0; k < n3; k++)
		dx2 += (x[k] - xm[k]) * (x[k] - xm[k]);
	double lmin;   /* the Rayleigh estimate of lambda_min */
	tu_lambda_min(&m, x, &lmin, NULL);
	const double bound = 2.0 * fnorm / lmin;
	print_message("hold %.3g ms: residual %.3e N, |f| %.3e N, lambda_min %.4g N/mm, "
	              "|x_md - x_eq| %.3e mm <= %.3e mm; F %.6g -> %.6g N (eq %.6g)\n",
	              st[2].time - st[1].time, st[2].residual, fnorm, lmin, sqrt(dx2), bound,
	              st[1].force, st[2].force, 0.0);
	assert_true(st[2].residual < 1e-5);
	assert_true(sqrt(dx2) <= bound);
	assert_true(st[2].E_kin < 1e-9);
	dc_newton_destroy(w);
	free(x);
	free(f);
	dc_experiment_destroy(ex);
}

static void test_rows(void **state)
{
	(void)state;
	struct dc_params p;
	small_params(&p, DC_CONTACT_HOOKE);
	struct dc_experiment *ex = make(&p);
	assert_int_equal(dc_experiment_hold_step(&p), -1);
	assert_int_equal(dc_experiment_last_step(&p), p.steps);
	struct dc_step st;
	/* step 0 is the flat sheet at rest, by definition no MD step; step 1
	 * pulls the clamp, which takes at least one: contracts of the
	 * protocol, not counts a CPU's rounding sets */
	step(ex, &st);
	assert_true(st.E_kin == 0 && st.time == 0 && st.iterations == 0 && st.force == 0);
	step(ex, &st);
	assert_true(st.iterations > 0 && st.E_kin > 0 && st.time > 0 && st.converged == 1);
	assert_true(st.stable == -1);
	assert_true(isnan(st.eps_unstable));   /* a solver's notion: none here */
	/* the clamp moves at pull_speed: time = d / v */
	assert_true(fabs(st.time - st.d / p.pull_speed) < 1e-9 * st.time);
	dc_experiment_destroy(ex);
	/* hold_at_eps between rows: the clamp stops at the next row */
	p.steps = 4;
	p.hold_at_eps = 0.015;
	p.hold_time = 0.1;
	assert_int_equal(dc_experiment_hold_step(&p), 2);
	assert_int_equal(dc_experiment_last_step(&p), 5);
	assert_true(dc_experiment_eps(&p, 3) == dc_experiment_eps(&p, 2));
	assert_true(dc_experiment_eps(&p, 5) == p.eps_max);
	p.protocol = DC_PROTOCOL_QUASISTATIC;
	assert_int_equal(dc_experiment_hold_step(&p), -1);
}

static void test_energy_conservation_hooke(void **state)
{
	(void)state;
	energy_conservation(DC_CONTACT_HOOKE);
}

static void test_energy_conservation_hertz(void **state)
{
	(void)state;
	energy_conservation(DC_CONTACT_HERTZ);
}

static void test_hold_hooke(void **state)
{
	(void)state;
	hold_converges_to_equilibrium(DC_CONTACT_HOOKE);
}

static void test_hold_hertz(void **state)
{
	(void)state;
	hold_converges_to_equilibrium(DC_CONTACT_HERTZ);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rows),
		cmocka_unit_test(test_energy_conservation_hooke),
		cmocka_unit_test(test_energy_conservation_hertz),
		cmocka_unit_test(test_hold_hooke),
		cmocka_unit_test(test_hold_hertz),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
