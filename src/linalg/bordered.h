/* The solves of pseudo-arclength continuation (src/protocol/
 * continuation.c) with one LDL' factor of an indefinite H (whole.h,
 * dc_whole_init_ldl): the bordered system of the corrector and the
 * eigenvalue of H nearest zero.  Nothing here knows sheets or loads: H is
 * the Jacobian of a residual G(x, d) in x, g_d its derivative in the
 * parameter d. */
#ifndef DCONE_LINALG_BORDERED_H
#define DCONE_LINALG_BORDERED_H

#include "linalg/csc.h"
#include "linalg/whole.h"

/* The bordered system, n = ncol unknowns dx and one dd,
 *
 *   [ H         g_d ] [dx]     [g]
 *   [ w t_x'    t_d ] [dd] = - [r]
 *
 * by two solves with the factor F of H: H a = g, H b = g_d, then
 *   dd = (w t_x.a - r) / (t_d - w t_x.b),  dx = -a - dd b.
 * b (n) is left holding H^-1 g_d (the tangent's direction: (-b, 1)).
 * 0, or -1 where a solve fails or the border's pivot is zero or not
 * finite. */
int dc_bordered_solve(struct dc_whole *F, int n, const double *g, const double *g_d,
                      const double *t_x, double t_d, double w, double r, double *dx,
                      double *dd, double *b);

/* The eigenvalue of A nearest zero and its eigenvector, by inverse
 * iteration with F (A's LDL' factor): u (n, any start not orthogonal to
 * the eigenvector; a fixed pseudo-random one where it is zero) is
 * replaced by the normalized iterate after iters steps, and the Rayleigh
 * quotient u.Au returned (NAN where a solve fails).  w: n scratch. */
double dc_bordered_nearest_eig(struct dc_whole *F, const struct dc_csc *A, int iters,
                               double *u, double *w);

#endif
