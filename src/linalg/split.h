/* Two-domain Cholesky factorization of a symmetric matrix in 3x3 blocks
 * (csc.h; the Newton Hessian, a block per free particle), for two threads:
 * a backend of chol.h.
 *
 * The blocks are split by a node separator of the matrix's block
 * graph (CHOLMOD's cholmod_bisect, METIS) into two domains that share no
 * term.  With the dofs ordered [domain 1, domain 2, separator],
 *
 *   A = [A11  0   A1S]        S = ASS - A_S1 A11^-1 A_1S - A_S2 A22^-1 A_2S
 *       [ 0  A22  A2S]
 *       [AS1 AS2  ASS]        (the Schur complement on the separator),
 *
 * and A is positive definite iff A11, A22 and S are (inertia is additive
 * over a Schur complement).  Each domain is factorized by CHOLMOD on its own
 * thread, bordered by its separator coupling:
 *
 *   M_i = [A_ii  A_iS ]  = L_i L_i',  whose trailing block L_SS,i gives
 *         [A_Si  c I  ]               L_SS,i L_SS,i' = c I - A_Si A_ii^-1 A_iS,
 *
 * so S = ASS - sum_i (c I - L_SS,i L_SS,i') is assembled densely and
 * factorized by LAPACK (dpotrf).  c = 2 max_r sum_c |ASS(r, c)| (Gershgorin):
 * if A is positive definite, A_Si A_ii^-1 A_iS < ASS <= c/2 I, so M_i is
 * positive definite too, and a failed M_i says A is not.  A shift lam adds
 * lam to the whole diagonal of A (and of M_i, so c + lam there).
 *
 * Solves go through the same blocks: forward substitution in each domain
 * (CHOLMOD_L), the separator by S's factor, back substitution (CHOLMOD_Lt).
 * The result equals the one-matrix factorization's to round-off; it is
 * cheaper on two threads when the separator is small against the domains
 * (docs/performance.md, "Two domains"). */
#ifndef DCONE_SPLIT_H
#define DCONE_SPLIT_H

#include "linalg/csc.h"

/* The CHOLMOD settings of every factorization (ordering, supernode
 * amalgamation, no printing, a quick return when not positive definite);
 * cm is a cholmod_common. */
struct cholmod_common_struct;
void dc_cholmod_settings(struct cholmod_common_struct *cm);

/* Bytes of a CHOLMOD factor's values and indices (lnz: its nonzeros, which
 * a simplicial factor's size is counted from). */
struct cholmod_factor_struct;
double dc_cholmod_factor_bytes(const struct cholmod_factor_struct *L, double lnz);

struct dc_split;

/* Builds the split of H's pattern (H->colp, H->rowi: upper triangle, in 3x3
 * blocks: ncol / 3 block columns) and analyses both bordered domains (METIS
 * inside each, the separator last).  DC_OK, DC_ENOMEM, or DC_ESOLVER (with
 * err) when CHOLMOD cannot partition or analyse it. */
int dc_split_create(struct dc_split **sp, const struct dc_csc *H, char *err);
void dc_split_destroy(struct dc_split *s);

/* Factorizes H->val + lam I (the pattern of dc_split_create), the two
 * domains on two threads when threads >= 2.  1: positive definite, 0: not,
 * -1: solver failure. */
int dc_split_factor(struct dc_split *s, const double *val, double lam, int threads);

/* b = (H + lam I)^-1 b in place with the last positive definite factor
 * (ncol entries).  0, or -1 on solver failure. */
int dc_split_solve(struct dc_split *s, double *b, int threads);

struct dc_split_info {
	int ndof[3];          /* domain 1, domain 2, separator */
	double nnz_factor;    /* both domains' factors + the dense separator */
	double flops_factor;  /* of one factorization, as CHOLMOD counts it + dpotrf */
	double bytes_factor;
};
void dc_split_info(const struct dc_split *s, struct dc_split_info *info);

#endif
