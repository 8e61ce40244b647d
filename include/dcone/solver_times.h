/* Where a solver's wall time went, by phase (a step of steps.csv keeps it;
 * src/solve/newton.c fills it). */
#ifndef DCONE_SOLVER_TIMES_H
#define DCONE_SOLVER_TIMES_H

/* Wall time [s] of the phases of Newton's method over one minimization. */
struct dc_newton_times {
	double eval;         /* energy and force evaluations (n_eval of them) */
	double hessian;      /* Hessian assemblies (n_hessian) */
	double factor;       /* numeric factorizations (dc_min_result.factorizations) */
	double solve;        /* triangular solves (n_solve) */
	int n_eval, n_hessian, n_solve;
};

/* t += a, every field. */
void dc_newton_times_add(struct dc_newton_times *t, const struct dc_newton_times *a);

#endif /* DCONE_SOLVER_TIMES_H */
