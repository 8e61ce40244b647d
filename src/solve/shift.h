/* The shift strategy of Newton's method: where the Hessian H is not
 * positive definite, H + lam I is factorized instead, lam the first of a
 * sequence of shifts that gives a positive definite factorization.  The
 * sequence remembers the last shift that worked and the most negative
 * curvature last measured (dc_shift_far_below), so that the next iterate
 * starts near what it will need. */
#ifndef DCONE_SOLVE_SHIFT_H
#define DCONE_SOLVE_SHIFT_H

#include "linalg/chol.h"
#include "linalg/csc.h"

struct dc_shift {
	double lam_last;   /* last shift that worked (0 if none needed) */
	double mu_neg;     /* -(most negative curvature) last measured at an
	                      indefinite iterate; 0 once H is positive
	                      definite again */
	int prev_shifted;  /* the last factorization needed a shift */
};

/* Factorizes H (assembled into c's matrix, H here), shifting if needed: the
 * shifts tried are 0 (not if skip0), then l, 10 l, 100 l, ... (l = 2 mu_neg
 * where a small negative curvature was measured since H was last positive
 * definite, else max(lam_last / 10, 1e-8 of the mean diagonal)), and the
 * first positive definite one is taken (dc_chol_shift(c) then).  *nfact
 * counts the factorizations.  1 on success, -1 on solver failure. */
int dc_shift_factor(struct dc_shift *s, struct dc_chol *c, const struct dc_csc *H, int skip0,
                    int *nfact);

/* A most negative curvature mu measured with the factor of H + lam I:
 * where |mu| is far below lam (MU_SHIFT, shift.c) the next shifted
 * factorizations start at 2 |mu|.  Returns whether it was. */
int dc_shift_far_below(struct dc_shift *s, double mu, double lam);

#endif
