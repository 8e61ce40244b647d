/* The small sheet of the solver tests (test_damped.c, test_fire_newton_path.c)
 * and what they measure on it: the model of an experiment, and a certified
 * bound on the smallest eigenvalue of its Hessian.  Compiled into every test
 * program. */
#ifndef DCONE_SMALLCASE_H
#define DCONE_SMALLCASE_H

#include "dcone/experiment.h"
#include "model/model.h"

/* dc_params_defaults, then R_p = 6, R_r = 4, R_c = 2, h = 0.05 mm (q0 = 0.5,
 * 517 particles), eps_max = 0.04, one thread; not resolved. */
void tu_small_case(struct dc_params *p);
/* dc_params_resolve, failing the current cmocka test with its message. */
void tu_params_resolve(struct dc_params *p);
/* The set-up of the small case with support `support` (enum
 * dc_support_kind) and the sheet's centre off the ring's axis (offset
 * 0.3 mm at 40 degrees), p its parameters; fails the test if refused. */
struct dc_setup;
void tu_small_setup(struct dc_setup *su, struct dc_params *p, int support);
/* The experiment's model (sheet, ring, clamp), one thread. */
struct dc_model tu_model_of(const struct dc_experiment *ex);

/* A certified lower bound sigma on the smallest eigenvalue of the Hessian of
 * m at x on the free dofs, which must be positive definite (asserted):
 * inverse iteration on a band Cholesky factor (the lattice numbers the
 * particles row by row, so the Hessian is banded) gives the Rayleigh
 * quotient mu >= lambda_min (*mu, if not NULL); a successful factorization
 * of H - sigma I, sigma = 0.9 mu (halved until it succeeds), proves
 * lambda_min > sigma.  If u is not NULL (free dofs), it is replaced by
 * H^-1 u. */
double tu_lambda_min(const struct dc_model *m, const double *x, double *mu, double *u);

#endif /* DCONE_SMALLCASE_H */
