/* Negative curvature: its direction, by inverse iteration on a shifted
 * factorization, and the escape along it from a saddle or an indefinite
 * region.  The points along the direction are the caller's: a dc_line
 * makes and evaluates them (Newton's trial points), so this unit knows
 * only the linear algebra and the rules of the walk. */
#ifndef DCONE_SOLVE_NEGCURV_H
#define DCONE_SOLVE_NEGCURV_H

#include "linalg/chol.h"
#include "linalg/csc.h"

/* The points x + t d along a direction d (the caller's): at(ctx, t, &E,
 * &push) makes the point t, evaluates it (its energy into E and, when push
 * is not NULL, the force's component along d into push) and leaves it as
 * the point last made.  0, or -1 when the evaluation failed. */
struct dc_line {
	int (*at)(void *ctx, double t, double *energy, double *push);
	void *ctx;
};

/* Direction of most negative curvature of H, by inverse iteration with the
 * positive definite factor c holds of H + lam I: at most 40 solves, fewer
 * once the eigenvalue estimate 1 / (v . (H + lam I)^-1 v) - lam is negative
 * and has settled to 1 % (the direction need not be an eigenvector, only of
 * clearly negative curvature).  Starts from dir if from_dir (and dir is not
 * zero), else from a random vector (*rng).  Returns the Rayleigh quotient
 * of H; the unit direction is left in dir.  tmp, b: ncol scratch each. */
double dc_negcurv_direction(struct dc_chol *c, const struct dc_csc *H, double *dir,
                            double *tmp, double *b, int from_dir, unsigned long *rng);

/* Moves along the unit direction d (nc entries; md: its largest particle
 * displacement), turned so that the force g does not oppose it, as far as
 * the force at the trial point still pushes along d: trial moves 2^-30,
 * 2^-29, ... of max_step (the largest particle's; at most 31 trials and one
 * evaluation of the point taken, each far cheaper than a factorization),
 * stopping at the first where it does not, or where the energy is
 * measurably above e0 (1e-12 relative: the sum's round-off).  The test is
 * on the force, not the energy, because beside a saddle whose negative
 * curvature is small the energy gained is below the round-off of the
 * energy sum while the force along d is not.  Returns 1 if it moved (the
 * point reached is l's last), 0 if not (the first trial already met no
 * push along d, or its evaluation failed). */
int dc_negcurv_escape(const struct dc_line *l, double *d, const double *g, int nc, double md,
                      double max_step, double e0);

/* Leaves a saddle (or a maximum) at energy e0 along the unit direction d of
 * negative curvature (turned so that the force g does not oppose it; md its
 * largest particle displacement): the longest step (max_step halved, down
 * to 1e-6 of it) that lowers the energy measurably, either way; else as far
 * as the force follows the direction (dc_negcurv_escape).  Returns 1 if it
 * moved (the point reached is l's last), 0 if not. */
int dc_negcurv_leave(const struct dc_line *l, double *d, const double *g, int nc, double md,
                     double max_step, double e0);

#endif
