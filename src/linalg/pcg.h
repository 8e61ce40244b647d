/* Conjugate gradients on A p = g (csc.h), preconditioned by a Cholesky
 * factorization (chol.h) of a nearby matrix: of an earlier assembly of A on
 * the same pattern, or of A itself shifted. */
#ifndef DCONE_LINALG_PCG_H
#define DCONE_LINALG_PCG_H

#include "linalg/chol.h"
#include "linalg/csc.h"

/* Solves A p = g (ncol entries each) to |A p - g| <= tol |g| within maxit
 * iterations, preconditioned by the factor c holds; work: 4 ncol doubles.
 * *its gets the iterations.  1: converged; 0: not (maxit reached, or a
 * direction of non-positive curvature met: A is not positive definite
 * there, or nearly not); -1: a solve failed. */
int dc_pcg(struct dc_chol *c, const struct dc_csc *A, const double *g, double *p, int maxit,
           double tol, double *work, int *its);

#endif
