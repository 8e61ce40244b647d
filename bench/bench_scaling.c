/* Scaling of the quasi-static Newton solver with the size of the sheet.
 *
 *   bench_scaling N [STEPS [KEY=VALUE ...]]
 *
 * builds the default experiment scaled to about N particles (R_p, R_r and
 * R_c times sqrt(N / 5815), q0 and h fixed, so the lattice and the
 * material are the default's and only the sheet grows; the load step dd is
 * the default's), analyses the Hessian (CHOLMOD, METIS), and, if STEPS > 0,
 * computes load steps 0..STEPS.  It prints one line of key=value pairs:
 * particles, dofs, the Hessian's and the factor's nonzeros, the flops of
 * one factorization, the time of the set-up and of each load step, Newton
 * iterations and factorizations, the bytes per particle of the state
 * (the experiment's five 3n position/force arrays), of the Hessian and of
 * the factor, and the peak resident set of the process (getrusage), so one
 * process per size gives each size its own peak.  STEPS = 0 stops after
 * the analysis: the factor's size and flops are then CHOLMOD's prediction.
 * KEY=VALUE are run parameters (e.g. ftol=1e-8, the default). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "bench_args.h"
#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/params.h"
#include "solve/minimize.h"

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double peak_rss_bytes(void)
{
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	return 1024.0 * (double)ru.ru_maxrss;  /* Linux: kilobytes */
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: bench_scaling N [STEPS [KEY=VALUE ...]]\n");
		return 2;
	}
	const double N = atof(argv[1]);
	const int nsteps = argc > 2 ? atoi(argv[2]) : 2;
	char err[DC_ERRLEN];
	struct dc_params p;
	struct dc_params_prov *prov = malloc(sizeof *prov);
	if (!prov || !(N > 0) || nsteps < 0) {
		fprintf(stderr, "bench_scaling: bad arguments\n");
		return 2;
	}
	dc_params_defaults(&p);
	dc_params_prov_init(prov);
	const double s = sqrt(N / 5815.0);
	/* the default's eps grid: dd = 4 mm * eps_max / steps = 0.02 mm */
	const double dd = 0.02, span = 4.0 * s;
	char v[64];
	snprintf(v, sizeof v, "%.9g", 30.0 * s);
	int rc = dc_params_set(&p, prov, "R_p", v, "bench", err);
	snprintf(v, sizeof v, "%.9g", 15.0 * s);
	if (rc == DC_OK)
		rc = dc_params_set(&p, prov, "R_r", v, "bench", err);
	snprintf(v, sizeof v, "%.9g", 11.0 * s);
	if (rc == DC_OK)
		rc = dc_params_set(&p, prov, "R_c", v, "bench", err);
	snprintf(v, sizeof v, "%.9g", 0.75);
	if (rc == DC_OK)
		rc = dc_params_set(&p, prov, "q0", v, "bench", err);
	snprintf(v, sizeof v, "%d", nsteps > 0 ? nsteps : 1);
	if (rc == DC_OK)
		rc = dc_params_set(&p, prov, "steps", v, "bench", err);
	snprintf(v, sizeof v, "%.9g", (nsteps > 0 ? nsteps : 1) * dd / span);
	if (rc == DC_OK)
		rc = dc_params_set(&p, prov, "eps_max", v, "bench", err);
	if (rc == DC_OK)
		rc = bench_set_args(&p, prov, argc, argv, 3, err);
	if (rc == DC_OK)
		rc = dc_params_resolve(&p, prov, err);
	if (rc != DC_OK) {
		fprintf(stderr, "bench_scaling: %s\n", err);
		return 2;
	}
	double t0 = now();
	struct dc_experiment *ex;
	if (dc_experiment_create(&ex, &p, err) != DC_OK) {
		fprintf(stderr, "bench_scaling: %s\n", err);
		return 1;
	}
	const double t_setup = now() - t0;
	const int n = dc_experiment_sheet(ex)->n;
	struct dc_newton_info in;
	dc_newton_info(dc_experiment_newton(ex), &in);
	printf("particles=%d dofs=%ld R_p=%.4g nnz_H=%ld nnz_L=%.4g gflop_factor=%.4g "
	       "supernodal=%d ordering=%d setup_s=%.3f",
	       n, in.ndof, p.R_p, in.nnz_hessian, in.nnz_factor, 1e-9 * in.flops_factor,
	       in.supernodal, in.ordering, t_setup);
	double t_steps = 0.0, t_fact = 0.0;
	long iters = 0, facts = 0, cgits = 0;
	int conv = 0;
	for (int k = 0; k <= nsteps && nsteps > 0; k++) {
		struct dc_step st;
		if (dc_experiment_next(ex, &st, err) != DC_OK) {
			fprintf(stderr, "\nbench_scaling: step %d: %s\n", k, err);
			return 1;
		}
		if (k == 0)
			continue;  /* the flat sheet: no solve */
		t_steps += st.seconds;
		t_fact += st.t.factor;
		iters += st.iterations;
		facts += st.factorizations;
		cgits += st.n_cg;
		conv += st.converged;
	}
	const double per = nsteps > 0 ? 1.0 / nsteps : 0.0;
	printf(" steps=%d converged=%d s_per_step=%.3f iterations_per_step=%.1f "
	       "factorizations_per_step=%.1f s_per_factorization=%.3f cg_per_step=%.1f "
	       "newton_pcg=%d",
	       nsteps, conv, t_steps * per, (double)iters * per, (double)facts * per,
	       facts > 0 ? t_fact / (double)facts : 0.0, (double)cgits * per, p.newton_pcg);
	printf(" B_per_particle_state=%.0f B_per_particle_hessian=%.0f "
	       "B_per_particle_factor=%.0f peak_rss_MB=%.1f\n",
	       5.0 * 3.0 * sizeof(double), in.bytes_hessian / n, in.bytes_factor / n,
	       peak_rss_bytes() / 1048576.0);
	dc_experiment_destroy(ex);
	free(prov);
	return 0;
}
