/* The confinement experiment (paper's Methods and Fig. 1c): a circular
 * sheet, clamped at its centre, pulled quasi-statically up through a rigid
 * ring of smaller radius.
 *
 * Geometry: the ring's axis is the z axis.  The sheet's centre sits at the
 * in-plane offset (offset cos a, offset sin a, 0), a = offset_angle, and the
 * sheet lies flat at z = 0.  The ring is a torus with lip (tube) radius
 * ring_lip; sheet particles have contact radius contact_radius; their sum is
 * the contact reach.  R_r is the innermost radius of the ring as the sheet's
 * mid-surface sees it: the torus centre-line is at R_t = R_r + reach, at
 * height z_t = reach, so the flat sheet just touches its underside at d = 0
 * (first at radius R_t) and nothing penetrates.  The clamp (every particle
 * whose reference radius from the sheet centre is <= R_c) stays fixed in
 * plane and moves rigidly up by d = eps (R_r - R_c).
 */
#ifndef DCONE_EXPERIMENT_H
#define DCONE_EXPERIMENT_H

#include <stdio.h>

#include "dcone/params.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"
#include "dcone/solver_times.h"
#include "dcone/terms.h"

struct dc_newton;

/* A quasi-static step snapped when its equilibrium lay more than this
 * times the clamp's increment from its initial guess (enum dc_predictor,
 * dcone/params.h). */
#define DC_SNAP_CORRECTION 10.0

/* One load step's record: one row of steps.csv. */
struct dc_step {
	int step;
	double eps, d;         /* [-], [mm] */
	double force;          /* reaction on the clamp, dE/dd [N] */
	/* each term's energy [mJ], by DC_TERMS slot (dcone/terms.h):
	 * E[DC_TERM_bend] is E_bend, steps.csv's column */
	union {
		double E[DC_NTERMS];
		struct {
#define DC_STEP_ENERGY_(name, title) double E_##name;
			DC_TERMS(DC_STEP_ENERGY_)
#undef DC_STEP_ENERGY_
		};
	};
	int n_contact;           /* particles touching the ring */
	double max_penetration;  /* into the ring [mm] */
	double residual;       /* largest free-particle force [N] */
	int iterations;
	int converged;         /* 1 if the minimizer met ftol */
	int stable;            /* 1 positive definite, 0 not, -1 unknown */
	int n_shifted;         /* Newton iterations with a shifted Hessian */
	double E_kin;          /* kinetic energy of the free particles [mJ]
	                          (0 quasi-static) */
	double time;           /* MD time since the start [ms] (0 quasi-static) */
	/* the pass-through check of the run directory (dc_selfcheck_run,
	 * dcone/analysis.h), -1 where not checked: */
	int self_close;        /* non-neighbour pairs closer than self_radius */
	int self_cross;        /* lattice edges crossing a lattice triangle */
	double seconds;        /* wall time of this step */
	/* not in steps.csv (they differ between runs): */
	int factorizations;    /* Newton numeric factorizations */
	int n_reused;          /* Newton iterations on an earlier factorization */
	int n_cg;              /* Newton: conjugate-gradient iterations (newton_pcg) */
	int n_tracked;         /* Newton: particles the predictor kept on the
	                          ring (dc_ring_place) */
	int redone;            /* Newton: 1 if the step did not converge on
	                          the branch from the tracked predictor and was
	                          done again from the plain secant (iterations
	                          and times include both) */
	/* the indenter's contact (support = indent; else 0): particles
	 * touching it, their largest penetration [mm] */
	int n_indenter;
	double indenter_penetration;
	/* the gauge of the support's rigid modes (none: both 0): its largest
	 * reaction [N], and the largest it may be where every mode has no
	 * stiffness at all, at this residual (above it: the gauge did work) */
	double gauge_reaction, gauge_bound;
	double correction;     /* largest distance of a free particle from the
	                          step's initial guess [mm] */
	int snap;              /* 1: correction > DC_SNAP_CORRECTION dd: the
	                          branch of the previous step was lost (with the
	                          guarded predictor the next step starts here) */
	double eps_unstable;   /* snap: eps at which that branch was no longer
	                          found (bisected, unstable_bisect times, with
	                          Newton), NAN for other steps */
	struct dc_newton_times t_bisect;  /* the bisection's solver time */
	int factorizations_bisect;
	double t_bisect_wall;  /* [s] */
	struct dc_newton_times t;  /* Newton: the step's time by phase */
	/* protocol = continuation (else 0; steps.csv has them for it alone): */
	double s;              /* arclength of the point along the path [mm]
	                          (docs/model.md, "Continuation") */
	double dd_ds;          /* the tangent's load component t_d = dd/ds */
	int branch;            /* the branch: 0 from the flat sheet, one more
	                          after each switch */
	int n_neg;             /* negative eigenvalues of the Hessian (0: stable) */
	int point;             /* enum dc_cont_point: what the row is */
};

/* What a row of protocol = continuation is. */
enum dc_cont_point {
	DC_CONT_REGULAR = 0,   /* a point of the branch */
	DC_CONT_FOLD,          /* a fold located (|dd/ds| < cont_fold_tol) */
	DC_CONT_BIFURCATION,   /* the inertia changed without a fold: located
	                          where the eigenvalue nearest zero is */
	DC_CONT_JUMP,          /* the stable equilibrium reached from a fold of
	                          the stable path: the start of a new branch */
	DC_CONT_FOLD_UNREFINED /* a fold bracketed (dd/ds changed sign) but not
	                          located (the corrector failed inside the
	                          bracket): the bracket's end with the smaller
	                          |dd/ds| */
};
enum { DC_CONT_POINT_KINDS = DC_CONT_FOLD_UNREFINED + 1 };

struct dc_experiment;

/* Builds the sheet, the ring and the solver for resolved parameters p. */
int dc_experiment_create(struct dc_experiment **ex, const struct dc_params *p,
                         char *err);
void dc_experiment_destroy(struct dc_experiment *ex);

/* Computes the next load step (step 0 is the flat sheet) and fills *st.
 * Returns DC_OK, or an error code with a message when the solver could not
 * run.  A step that does not converge is DC_OK with st->converged = 0. */
int dc_experiment_next(struct dc_experiment *ex, struct dc_step *st, char *err);

/* Computes an equilibrium at the clamp height d [mm] chosen by the caller
 * (ε = d / (R_r − R_c)) as step dc_experiment_next_index, and fills *st:
 * a protocol of the caller's own (unloading, cycles, a finer step near a
 * cone).  Quasi-statically: in increments of at most the run's load step
 * eps_max (R_r − R_c) / steps, each an equilibrium found from the two
 * before as a load step is (predictor, snap check, stability certificate);
 * *st is the last one's, with the solver record (iterations,
 * factorizations, times) summed over them and snap set if any snapped.
 * A height one load step away is one increment: the very computation of
 * that load step.  Where an increment does not converge the step ends
 * there (st->d says at which height, st->converged = 0).  protocol =
 * quasistatic only, after step 0; d finite and |d| <= R_p; the step index
 * may go past dc_experiment_last_step. */
int dc_experiment_step_to(struct dc_experiment *ex, double d, struct dc_step *st, char *err);

/* Index of the next step to compute; == dc_experiment_last_step + 1 when
 * done. */
int dc_experiment_next_index(const struct dc_experiment *ex);
const struct dc_sheet *dc_experiment_sheet(const struct dc_experiment *ex);
const struct dc_ring *dc_experiment_ring(const struct dc_experiment *ex);
const struct dc_params *dc_experiment_params(const struct dc_experiment *ex);
/* The Newton workspace (NULL unless solver = newton, quasi-static). */
const struct dc_newton *dc_experiment_newton(const struct dc_experiment *ex);
/* Current equilibrium positions (3n). */
const double *dc_experiment_positions(const struct dc_experiment *ex);

/* Solver state for checkpoints: the last two equilibria (the predictor
 * extrapolates from them) and their clamp heights; for protocol = damped
 * also the velocities, the forces the next MD step starts from (they hold
 * the viscous term of the last half step) and the MD step count.  set_state
 * restores exactly what get_state returned, so a resumed run is
 * bit-identical. */
struct dc_exp_state {
	int next_step;
	const double *x, *x_prev;  /* 3n each */
	double d, d_prev;
	const double *v, *f;       /* 3n each, NULL for quasistatic */
	long md_step;              /* MD steps done since the start */
};
void dc_experiment_get_state(const struct dc_experiment *ex, struct dc_exp_state *s);
int dc_experiment_set_state(struct dc_experiment *ex, const struct dc_exp_state *s,
                            char *err);

/* The rows of a run are steps 0..dc_experiment_last_step(p): the grid
 * eps = k eps_max / steps, k = 0..steps, and, when protocol = damped and
 * hold_time > 0, one more row at the end of the hold, right after the row
 * at which the clamp stopped (dc_experiment_hold_step). */
int dc_experiment_last_step(const struct dc_params *p);
/* The row after which the clamp is held (the first grid row with eps >=
 * hold_at_eps), or -1 if there is no hold. */
int dc_experiment_hold_step(const struct dc_params *p);
/* eps and d [mm] of step k. */
double dc_experiment_eps(const struct dc_params *p, int k);
double dc_experiment_d(const struct dc_params *p, int k);

#endif /* DCONE_EXPERIMENT_H */
