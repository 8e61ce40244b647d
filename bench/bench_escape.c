/* The work Newton's escape from a saddle takes: the buckling annulus of
 * test_minimizers (tests/support/annulus.h; its flat start is a saddle)
 * minimized from the rippled flat start.  Figures of merit: iterations,
 * shifted and negative-curvature iterations, factorizations, and the
 * minimum reached (max |z|, energy, residual).  The counts depend on the
 * rounding path (OpenBLAS's kernel: OPENBLAS_CORETYPE), which is why they
 * are printed here and asserted nowhere; test_minimizers certifies the
 * minimum.  docs/performance.md gives them for each kernel. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "solve/minimize.h"

#include "annulus.h"

int main(void)
{
	char err[DC_ERRLEN];
	struct tu_annulus a;
	if (tu_annulus_build(&a, err) != DC_OK) {
		fprintf(stderr, "bench_escape: %s\n", err);
		return 1;
	}
	struct dc_newton *w;
	if (dc_newton_create(&w, &a.m, err) != DC_OK) {
		fprintf(stderr, "bench_escape: %s\n", err);
		tu_annulus_free(&a);
		return 1;
	}
	struct dc_newton_opts no;
	dc_newton_defaults(&no);
	no.ftol = 1e-9;   /* N: test_minimizers' FTOL */
	struct dc_min_result r;
	const int rc = dc_newton_minimize(w, &a.m, a.x, &no, &r, err);
	dc_newton_destroy(w);
	if (rc != DC_OK) {
		fprintf(stderr, "bench_escape: %s\n", err);
		tu_annulus_free(&a);
		return 1;
	}
	double zmax = 0.0;
	for (int i = 0; i < a.s.n; i++)
		zmax = fmax(zmax, fabs(a.x[3 * i + 2]));
	const char *core = getenv("OPENBLAS_CORETYPE");
	printf("dcone %s: Newton from a saddle (buckling annulus, %d particles)\n",
	       dc_version(), a.s.n);
	printf("build: %s\n", DCONE_BUILD_FLAGS);
	printf("OPENBLAS_CORETYPE: %s\n", core ? core : "(unset: OpenBLAS's choice for this CPU)");
	printf("  %s, stable %d: %d iterations (%d shifted, %d along negative curvature), "
	       "%d factorizations; max |z| %.4f mm, E %.12g mJ, residual %.3g N\n",
	       dc_min_outcome_name(r.outcome), r.stable, r.iterations, r.n_shifted, r.n_negcurv,
	       r.factorizations, zmax, r.energy, r.residual);
	tu_annulus_free(&a);
	return r.outcome == DC_MIN_CONVERGED ? 0 : 1;
}
