/* One CHOLMOD factorization of the whole matrix (the backend of chol.h
 * without the two-domain split), with its own cholmod_common so that two
 * can run at once, one per thread. */
#ifndef DCONE_LINALG_WHOLE_H
#define DCONE_LINALG_WHOLE_H

#include <cholmod.h>

#include "linalg/csc.h"

struct dc_whole {
	cholmod_common cm;
	cholmod_sparse *A;
	cholmod_factor *L;
	cholmod_dense *X, *Y, *E;
};

/* A's pattern and its symbolic analysis (METIS, else CHOLMOD's default
 * choice), in h.  DC_OK, DC_ENOMEM or DC_ESOLVER, with err. */
int dc_whole_init(struct dc_whole *h, const struct dc_csc *A, char *err);
void dc_whole_free(struct dc_whole *h);

/* The same for an indefinite A: its analysis for CHOLMOD's simplicial LDL'
 * factorization, which dc_whole_factor_ldl then uses (dc_whole_factor
 * must not be called on it). */
int dc_whole_init_ldl(struct dc_whole *h, const struct dc_csc *A, char *err);

/* Factorizes A->val = L D L' (no shift, no pivoting beyond the fill-
 * reducing order) and returns its inertia, the number of negative entries
 * of D (Sylvester's law: of negative eigenvalues of A), or -1 where a
 * pivot is zero or not finite, or CHOLMOD failed.  dc_whole_solve then
 * solves with it. */
long dc_whole_factor_ldl(struct dc_whole *h, const struct dc_csc *A);

/* Factorizes A->val + lam I on the calling thread (the caller brackets it
 * with dc_par_serial_begin/end or runs it in a pair's thread).  1: positive
 * definite, 0: not (h->L->minor is then the first column whose pivot was
 * not positive), -1: failure. */
int dc_whole_factor(struct dc_whole *h, const struct dc_csc *A, double lam);

/* b = (A + lam I)^-1 b in place (ncol entries) with the last factor: the
 * last positive definite one of dc_whole_factor, or of an LDL' handle the
 * last dc_whole_factor_ldl's (lam = 0), on the calling thread.  0, or -1
 * on failure. */
int dc_whole_solve(struct dc_whole *h, double *b);

/* Bytes of the factor's values and indices. */
double dc_whole_bytes(const struct dc_whole *h);

#endif
