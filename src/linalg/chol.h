/* The Cholesky factorization of a shifted sparse symmetric matrix, A + lam I
 * (csc.h), behind one interface: the pattern is analysed once
 * (dc_chol_create), then each dc_chol_factor takes A's current values and a
 * shift lam and says whether A + lam I is positive definite; the factor of
 * the last positive definite one is held and solves with it.
 *
 * Two backends, chosen by dc_chol_create: one CHOLMOD factorization of the
 * whole matrix (whole.h), or, on two threads and from SPLIT_MIN_COLS
 * columns on (chol.c), the two-domain factorization (split.h) that
 * factorizes two halves of A at once.  Beside the split a pair of whole
 * factorizations is kept where it fits in memory (dc_chol_pairs): two
 * shifts tried at once, one per thread.
 *
 * The object also keeps the time spent in factorizations and solves and the
 * number of solves (dc_chol_tally), which its callers report. */
#ifndef DCONE_LINALG_CHOL_H
#define DCONE_LINALG_CHOL_H

#include <stddef.h>

#include "linalg/csc.h"

struct dc_chol;

/* Analyses A's pattern (A's arrays must outlive c, A's values may change
 * between factorizations).  threads: how many the factorization may use (1
 * or 2).  DC_OK, DC_ENOMEM or DC_ESOLVER, with err. */
int dc_chol_create(struct dc_chol **cp, const struct dc_csc *A, int threads, char *err);
void dc_chol_destroy(struct dc_chol *c);

/* Factorizes A + lam I.  1: positive definite (the factor held from now
 * on), 0: not (no factor held), -1: solver failure.  Decided by a
 * supernodal LL' factorization, which CHOLMOD chooses where the factor has
 * dense blocks (the sheet's Hessian; dc_chol_info says), or, where it
 * chooses a simplicial LDL' one (a small, sparse matrix), by the signs of
 * D (Sylvester's law of inertia: LDL' itself succeeds on an indefinite
 * matrix with nonzero pivots; test_chol's tridiagonal of order 60). */
int dc_chol_factor(struct dc_chol *c, double lam);

/* 1 if dc_chol_factor_pair may be called (the split, with two whole
 * factors beside it). */
int dc_chol_pairs(const struct dc_chol *c);

/* Factorizes A + la I and A + lb I at once, one whole factorization per
 * thread; pd[0], pd[1] as dc_chol_factor's.  The positive definite one of
 * la first, else of lb, is then the factor held. */
void dc_chol_factor_pair(struct dc_chol *c, double la, double lb, int pd[2]);

/* A positive definite factorization is held (1) or not (0). */
int dc_chol_held(const struct dc_chol *c);

/* The shift of the last factorization (after a pair: of the one held, else
 * lb). */
double dc_chol_shift(const struct dc_chol *c);

/* The inertia CHOLMOD reports of the last dc_chol_factor: the number of
 * leading columns (in its fill-reducing order) factorized before the first
 * pivot that was not positive, ncol when positive definite; -1 when the
 * two-domain split factorized (its domains' pivots do not count A's). */
long dc_chol_minor(const struct dc_chol *c);

/* b = (A + lam I)^-1 b in place (ncol entries) with the factor held.  0, or
 * -1 on failure. */
int dc_chol_solve(struct dc_chol *c, double *b);

/* Which factorization acted last and CHOLMOD's status there, for a
 * message. */
void dc_chol_status(const struct dc_chol *c, char *buf, size_t len);

/* What the factorizations and solves cost so far (wall time [s]). */
struct dc_chol_tally {
	double factor, solve;
	int n_solve;
};
struct dc_chol_tally dc_chol_tally(const struct dc_chol *c);

struct dc_chol_info {
	double nnz_factor;    /* nonzeros of L (CHOLMOD's lnz) */
	double flops_factor;  /* floating-point operations of one factorization */
	double bytes_factor;  /* every factor's values and indices [B] */
	int supernodal;       /* 1: supernodal factor, 0: simplicial */
	int ordering;         /* CHOLMOD's ordering (CHOLMOD_METIS = 3, AMD = 2) */
	int split;            /* 1: two domains and a separator */
};
void dc_chol_info(const struct dc_chol *c, struct dc_chol_info *info);

#endif
