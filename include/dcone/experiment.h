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

#include "dcone/minimize.h"
#include "dcone/model.h"
#include "dcone/sheet.h"

enum dc_solver_kind { DC_SOLVER_NEWTON = 0, DC_SOLVER_FIRE = 1 };
/* The initial guess of a quasi-static load step (from step 2 on): the
 * secant through the last two equilibria; guarded: not through a snap,
 * a step whose equilibrium lay more than DC_SNAP_CORRECTION times the
 * clamp's increment from its initial guess (the next step then starts from
 * that equilibrium with only the clamp moved). */
enum dc_predictor { DC_PREDICTOR_GUARDED = 0, DC_PREDICTOR_SECANT = 1 };
#define DC_SNAP_CORRECTION 10.0
enum dc_on_fail { DC_ON_FAIL_CONTINUE = 0, DC_ON_FAIL_STOP = 1 };
/* quasistatic: each row relaxed to equilibrium (the solver); damped: the
 * authors' damped molecular dynamics (src/solve/damped.c), each row the
 * state when the clamp, moving at pull_speed, reaches that row's d. */
enum dc_protocol { DC_PROTOCOL_QUASISTATIC = 0, DC_PROTOCOL_DAMPED = 1 };

/* Every parameter of a run.  Zero in a field marked "auto" means: derive it
 * (dc_params_resolve).  The table in src/core/params.c is the one list of
 * keys, units, defaults and rules; docs and `dcone run -h` come from it. */
struct dc_params {
	/* geometry and material */
	double R_p;            /* sheet radius [mm] */
	double R_r;            /* ring radius (innermost, as the mid-surface sees it) [mm] */
	double R_c;            /* clamp radius [mm] */
	double h;              /* thickness [mm] */
	double E;              /* Young's modulus [MPa] */
	double q0;             /* lattice spacing [mm], auto = 10 h */
	double offset;         /* in-plane offset of the sheet centre from the ring axis [mm] */
	double offset_angle;   /* direction of the offset from the lattice x axis [deg] */
	double stretch_factor; /* multiplies Eq. 1's stretching constant */
	double bend_factor;    /* multiplies Eq. 1's bending constant */
	double noise;          /* amplitude of initial out-of-plane noise [mm] */
	int seed;              /* seed of that noise */
	/* ring contact */
	double ring_lip;       /* lip (tube) radius of the ring [mm] */
	double contact_radius; /* contact radius of a sheet particle [mm], auto = q0/2 */
	int contact_law;       /* enum dc_contact_law */
	double contact_k;      /* stiffness, auto = (4/3) E sqrt(reach) [N/mm^1.5 Hertz, N/mm Hooke] */
	double contact_ramp;   /* Hooke: stiffness ramp width [mm]; auto = 0 quasistatic,
	                          1e-3 * max penetration estimate for damped (params.c) */
	/* load protocol */
	double eps_max;        /* final eps = d / (R_r - R_c) */
	int steps;             /* load steps from 0 to eps_max */
	int protocol;          /* enum dc_protocol */
	/* damped dynamics (protocol = damped), in the units mm, g, ms of the
	 * LAMMPS deck (forces N, energies mJ).  auto: md_mass = 1.39e-3 h
	 * (sqrt3/2) q0^2, md_dt = 0.5/omega_max (the one used is lowered to a
	 * whole number of steps per load step), md_damping = omega_min,
	 * pull_speed = 0.0005 (R_p - R_c) omega_min, hold_at_eps = eps_max
	 * (dc_md_omega_max, dc_md_omega_min below) */
	double md_mass;        /* particle mass [g], auto */
	double md_dt;          /* largest time step [ms], auto */
	double md_damping;     /* gamma of the viscous force -gamma m v [1/ms], auto */
	double pull_speed;     /* clamp speed [mm/ms], auto */
	double hold_at_eps;    /* the clamp stops at the first step with eps >= this, auto */
	double hold_time;      /* and is held still this long [ms] (0: no hold) */
	/* solver */
	int solver;            /* enum dc_solver_kind */
	double ftol;           /* force tolerance [N] */
	int max_iter;          /* Newton iterations per load step */
	long fire_max_iter;    /* FIRE iterations per load step */
	double max_step;       /* largest particle move per iteration [mm], auto = q0 */
	/* Newton: reuse a factorization while a full step lowers the residual
	 * below newton_reuse times what it was (0: factorize every iteration);
	 * unstable_bisect: bisections of the load after a snap, for the eps at
	 * which the branch was lost */
	double newton_reuse;
	/* Newton: conjugate-gradient iterations per step on an earlier
	 * factorization (0: none) */
	int newton_pcg;
	int predictor;         /* enum dc_predictor */
	int unstable_bisect;
	int on_fail;           /* enum dc_on_fail */
	/* output */
	int dump_every;        /* snapshot every k steps (0: first and last only) */
	int vtk;               /* 1: each snapshot also as DIR/vtk/step_NNNNNN.vtu */
	int threads;           /* OpenMP threads (0: all cores) */
	/* analysis */
	double cone_touch;     /* the sheet touches the ring where their gap is at most
	                          this [mm]; auto = h/4 (dcone/analysis.h, cones) */
	int cone_angle;        /* enum dc_cone_angle: the cones' angles about the ring's
	                          axis, or in the flat sheet (dc_ring_gap_profile) */
};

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
	int n_contact;
	double max_penetration;  /* [mm] */
	double residual;       /* largest free-particle force [N] */
	int iterations;
	int converged;         /* 1 if the minimizer met ftol */
	int stable;            /* 1 positive definite, 0 not, -1 unknown */
	int n_shifted;         /* Newton iterations with a shifted Hessian */
	double E_kin;          /* kinetic energy of the free particles [mJ]
	                          (0 quasi-static) */
	double time;           /* MD time since the start [ms] (0 quasi-static) */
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
};

/* Sets st's energy columns (each term's energy, n_contact,
 * max_penetration) from e. */
void dc_step_set_energies(struct dc_step *st, const struct dc_energy *e);

void dc_params_defaults(struct dc_params *p);

/* The damped protocol's scales (docs/model.md, "The damped protocol"), from
 * p's material, geometry, contact and md_mass (resolved or not):
 * omega_max bounds the highest angular frequency of the sheet [1/ms],
 *   omega_max^2 = (12 (2 k_bond) + 36 k_bend/q0^2 + k_c) / m
 * (Gershgorin over six neighbours, k_c the contact stiffness at a
 * penetration of h/10; the LAMMPS deck's bound, dc_lammps_derive);
 * omega_min estimates the slowest bending mode of the free annulus [1/ms],
 *   omega_min = sqrt(B / (rho h)) (pi / (R_p - R_c))^2,
 * B = bend_factor 3 E h^3/32, rho h = m / ((sqrt3/2) q0^2). */
extern const double dc_md_density;  /* default density 1.39e-3 g/mm^3 (PET) */
double dc_md_omega_max(const struct dc_params *p);
double dc_md_omega_min(const struct dc_params *p);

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
