/* Minimizers.  Both move only free particles, stop when the largest force
 * on a free particle is below ftol, and report what happened. */
#ifndef DCONE_MINIMIZE_H
#define DCONE_MINIMIZE_H

#include "dcone/solver_times.h"
#include "linalg/csc.h"
#include "model/model.h"

enum dc_min_outcome {
	DC_MIN_CONVERGED = 0,
	DC_MIN_MAXITER,     /* iteration budget spent */
	DC_MIN_NAN,         /* energy or force not finite */
	DC_MIN_STALLED,     /* line search could not make progress */
	DC_MIN_SOLVER,      /* sparse factorization failed for another reason */
	DC_MIN_TRAVEL       /* Newton: an iterate went farther than max_travel
	                       from the starting point */
};

struct dc_min_result {
	enum dc_min_outcome outcome;
	int iterations;
	double residual;     /* final largest free-particle force [N] */
	double energy;       /* final total energy [mJ] */
	int stable;          /* Newton: Hessian positive definite at the end (1),
	                        not (0), unknown (-1, FIRE) */
	int n_shifted;       /* Newton: iterations that needed a diagonal shift */
	int n_negcurv;       /* Newton: negative-curvature escapes from saddles */
	int factorizations;  /* Newton: numeric factorizations */
	int n_reused;        /* Newton: iterations on an earlier factorization */
	int n_cg;            /* Newton: conjugate-gradient iterations (pcg_max) */
	struct dc_newton_times t;  /* Newton: where the wall time went */
};

const char *dc_min_outcome_name(enum dc_min_outcome o);

struct dc_newton_opts {
	double ftol;         /* stop when max free force < ftol [N] */
	int max_iter;        /* Newton iterations */
	double max_step;     /* cap on any particle's displacement per iteration [mm] */
	int reuse;           /* 1: an iteration may reuse the factorization of
	                        an earlier one (also of the previous call), see
	                        reuse_rate; 0: factorize at every iteration */
	double reuse_rate;   /* reuse while a full step lowers the residual
	                        below reuse_rate times what it was */
	int pcg_max;         /* > 0: while the factorization held is of an earlier
	                        iterate (and unshifted), the Newton step is
	                        solved by conjugate gradients preconditioned with
	                        it, at most pcg_max iterations (then, or on
	                        non-positive curvature, factorize); 0: never */
	double max_travel;   /* > 0: give up (DC_MIN_TRAVEL) when an iterate's
	                        largest particle distance from the starting point
	                        exceeds it [mm]; 0: no limit */
};

/* FIRE 2.0 options; dc_fire_defaults gives LAMMPS's min_style fire values.
 * The time is fictitious: only dt^2 / mass matters for the trajectory. */
struct dc_fire_opts {
	double ftol;         /* stop when max free force < ftol [N] */
	long max_iter;       /* FIRE steps */
	double dt;           /* initial time step; <= 0: 0.1 sqrt(mass / (2 k)),
	                        k = sheet->bonds.k (the bond is a spring of 2k) */
	double dt_max;       /* largest time step; <= 0: 4 dt (LAMMPS: 10 dt,
	                        above the lattice's stability limit) */
	double dt_min;       /* dt is not shrunk below this; <= 0: 0.02 dt
	                        (LAMMPS tmin) */
	double max_step;     /* cap on any particle's displacement per step [mm]
	                        (LAMMPS dmax), applied through the time step */
	double mass;         /* particle mass (arbitrary units; sets the time scale) */
	int n_delay;         /* steps before dt may grow (LAMMPS: 20) */
	double f_inc, f_dec, alpha0, f_alpha;  /* 1.1, 0.5, 0.25, 0.99 */
	int n_stall;         /* give up (DC_MIN_STALLED) after more than this many
	                        consecutive steps with P = F.v <= 0 (LAMMPS vdfmax:
	                        2000); 0: never */
};

void dc_newton_defaults(struct dc_newton_opts *o);
void dc_fire_defaults(struct dc_fire_opts *o);

/* Opaque Newton workspace: holds the Hessian pattern, the CHOLMOD symbolic
 * factorization (analysed once and reused) and scratch vectors. */
struct dc_newton;
int dc_newton_create(struct dc_newton **w, const struct dc_model *m, char *err);
void dc_newton_destroy(struct dc_newton *w);

/* Size of the problem and of the solver's arrays (for benchmarks). */
struct dc_newton_info {
	long ndof;             /* free degrees of freedom */
	long nnz_hessian;      /* stored entries of the Hessian (upper triangle) */
	double nnz_factor;     /* nonzeros of L (CHOLMOD's lnz) */
	double flops_factor;   /* floating-point operations of one factorization */
	double bytes_hessian;  /* the pattern, values and slot tables [B] */
	double bytes_factor;   /* L's values and indices [B] */
	int supernodal;        /* 1: supernodal factor, 0: simplicial */
	int ordering;          /* CHOLMOD's ordering (CHOLMOD_METIS = 3, AMD = 2) */
	int split;             /* 1: two domains and a separator (two threads) */
};
void dc_newton_info(const struct dc_newton *w, struct dc_newton_info *info);

/* Minimizes from x (updated in place).  Returns DC_OK when the call itself
 * worked (whatever the outcome: see r->outcome), DC_ENOMEM/DC_ESOLVER when
 * the solver could not run. */
int dc_newton_minimize(struct dc_newton *w, const struct dc_model *m, double *x,
                       const struct dc_newton_opts *o, struct dc_min_result *r,
                       char *err);

/* The Hessian last assembled (after a converged minimization: at its
 * equilibrium), as the factorization sees it: the upper triangle of the
 * free dofs (linalg/csc.h).  For benchmarks of the factorization. */
const struct dc_csc *dc_newton_matrix(const struct dc_newton *w);

/* Is the Hessian at x positive definite on the free dofs? 1 yes, 0 no,
 * negative on solver error. */
int dc_newton_is_stable(struct dc_newton *w, const struct dc_model *m,
                        const double *x);

/* FIRE 2.0 (Guenole et al. 2020, as LAMMPS min_style fire; see
 * src/solve/fire.c).  Minimizes from x (updated in place).  Returns DC_OK
 * when the call itself worked (whatever the outcome: see r->outcome; on
 * DC_MIN_NAN x is left at the last configuration with finite forces),
 * DC_EINVAL for bad options, DC_ENOMEM.  r->iterations counts FIRE steps;
 * r->stable is -1 (not known). */
int dc_fire_minimize(const struct dc_model *m, double *x,
                     const struct dc_fire_opts *o, struct dc_min_result *r,
                     char *err);

/* Damped molecular dynamics (src/solve/damped.c), the authors' method as
 * LAMMPS runs it: velocity Verlet on the free particles (fix nve) with the
 * viscous force f_visc = -gamma m v (fix viscous with its coefficient
 * m gamma), added after the force evaluation with the half-step velocity,
 * as LAMMPS's post_force does:
 *   v += (dt/2) f/m;  x += dt v;  f = -dE/dx(x) - gamma m v;  v += (dt/2) f/m
 * The constrained particles are placed by the support at each step's load
 * (their v is left as it is).  Units: mm, g, ms (forces N, energies mJ). */
struct dc_support;

struct dc_md_opts {
	double dt;           /* time step [ms] */
	double mass;         /* mass of every particle [g] */
	double gamma;        /* damping rate [1/ms]; 0: none (energy conserving) */
	/* places the constrained particles (m->fixed, its mask) at each step's
	 * load (dc_support_place); NULL: their z is set to the load, their x
	 * and y left */
	const struct dc_support *support;
};

struct dc_md_result {
	struct dc_energy e;  /* potential energy terms at the end [mJ] */
	double E_kin;        /* kinetic energy of the free particles at the end [mJ] */
	double residual;     /* largest conservative force on a free particle at
	                        the end [N]; NaN if a force is not finite */
};

/* The forces a run starts from, f = -dE/dx at x (3n), with the particles
 * at rest (no viscous term).  Returns dc_model_eval's code. */
int dc_md_start(const struct dc_model *m, const double *x, double *f,
                struct dc_energy *e);

/* Advances x and v (3n each) by nsteps >= 1 steps.  f (3n) holds on entry
 * the forces the last step (or dc_md_start) left, and on return those of
 * the final step: on the free particles the conservative force plus the
 * viscous one, on the constrained particles the conservative force (their
 * reaction).  The load goes from z_from to z_to in nsteps equal
 * increments (step j at z_from + (z_to - z_from) j / nsteps, so exactly
 * z_to at the end), the constrained particles placed at it (o->support).  No allocation.  Returns DC_OK, or
 * DC_EINVAL for bad options. */
int dc_md_run(const struct dc_model *m, const struct dc_md_opts *o, long nsteps,
              double z_from, double z_to, double *x, double *v, double *f,
              struct dc_md_result *r, char *err);

/* Kinetic energy of the free particles, (m/2) sum v^2 [mJ]. */
double dc_md_kinetic(const struct dc_model *m, double mass, const double *v);

#endif /* DCONE_MINIMIZE_H */
