/* The buckling annulus of test_minimizers (test_buckling_escape) and of
 * bench/bench_escape.c: the small sheet (R_p = 8, q0 = 1 mm, h = 0.1 mm,
 * E = 1000 MPa) without the ring, clamped at r <= 2 mm, compressed by an
 * inward radial force of 5 mN on each rim particle (r > 7 mm), just past
 * its buckling load (flat at 4 mN, buckled to 0.34 mm at 5 mN), started
 * flat with a three-fold ripple of 1 um: a saddle.  Plain C (no cmocka),
 * so that the benchmark links it too. */
#ifndef DCONE_ANNULUS_H
#define DCONE_ANNULUS_H

#include "model/model.h"

struct tu_annulus {
	struct dc_sheet s;
	double *f_ext;        /* 3n [N] */
	double *x;            /* 3n [mm]: the rippled flat start */
	struct dc_model m;    /* sheet, f_ext, the clamp; one thread, no ring */
};

/* Builds it; DC_OK, or a code with the reason in err. */
int tu_annulus_build(struct tu_annulus *a, char err[DC_ERRLEN]);
void tu_annulus_free(struct tu_annulus *a);

#endif /* DCONE_ANNULUS_H */
