/* A load protocol: how an experiment goes from one row of steps.csv to the
 * next.  The experiment (the dc_experiment_* API, a facade over this)
 * owns the set-up, the model and the path (the last two rows' positions
 * and loads, which a checkpoint holds); a protocol computes step k from
 * them and keeps what else it needs (solver workspaces, velocities).  One
 * implementation per file (src/protocol/NAME.c), each an ops table listed
 * once in src/protocol/registry.c under the name the parameter `protocol`
 * gives it. */
#ifndef DCONE_PROTOCOL_H
#define DCONE_PROTOCOL_H

#include "dcone/experiment.h"
#include "setup/setup.h"
#include "dcone/params.h"
#include "model/model.h"

/* The last two rows of the run: the state every protocol extrapolates,
 * integrates or restarts from. */
struct dc_path {
	double *x, *x_prev;           /* 3n each */
	double d, d_prev;             /* the loads of x and x_prev [mm] */
};

/* What a protocol works on, owned by the experiment. */
struct dc_protocol_env {
	const struct dc_setup *su;
	struct dc_model *model;       /* su's sheet, ring and support */
	struct dc_path *path;
};

struct dc_protocol_ops {
	const char *name;
	/* Its own state for env (kept by the protocol for its lifetime). */
	int (*create)(void **state, const struct dc_protocol_env *env, char *err);
	void (*destroy)(void *state);
	/* Computes step k of the schedule (src/protocol/schedule.c) into
	 * *row and advances the path.  DC_OK also when a step did not
	 * converge (row->converged = 0). */
	int (*next)(void *state, int k, struct dc_step *row, char *err);
	/* Computes step k at a load d chosen by the caller
	 * (dc_experiment_step_to); NULL: the protocol cannot, its load
	 * following load_follows ("pull_speed"), which the refusal names. */
	int (*step_to)(void *state, int k, double d, struct dc_step *row, char *err);
	const char *load_follows;
	/* The checkpoint's state beyond the path (v, f, md_step), NULL: none.
	 * set_state takes what get_state gave. */
	void (*get_state)(const void *state, struct dc_exp_state *s);
	int (*set_state)(void *state, const struct dc_exp_state *s, char *err);
	/* The Newton workspace, NULL: none. */
	const struct dc_newton *(*newton)(const void *state);
	/* 1 when the run ends before its last row (continuation: the path
	 * has reached eps_max); NULL: never. */
	int (*done)(const void *state);
};

/* The protocol called name, or NULL with a message naming the known ones. */
const struct dc_protocol_ops *dc_protocol_find(const char *name, char *err);
/* The protocol p->protocol names (its name in the parameter table). */
const struct dc_protocol_ops *dc_protocol_of(const struct dc_params *p, char *err);

/* A row's energies, contacts and penetration from the model's e. */
void dc_step_energies(struct dc_step *st, const struct dc_energy *e);

/* A row's gauge reaction and its bound (support/gauge.h) at x, from its
 * residual. */
void dc_step_gauge(struct dc_step *st, const struct dc_setup *su, const double *x);

/* Continuation's load derivative (continuation.c): gd = dG/dd, G = dE/dx
 * on the free dofs of H (by free index), at positions x (3n) and load d
 * [mm], by the central difference over d +- delta of support s placing its
 * particles and the terms' load m->load (left at d); xt, f: 3n scratch,
 * g: H->ncol scratch. */
struct dc_support;
void dc_cont_load_derivative(const struct dc_support *s, struct dc_model *m,
                             const struct dc_hess *H, const double *x, double d, double delta,
                             double *gd, double *xt, double *f, double *g);

/* The load d [mm] of the experiment's current positions (its path's). */
double dc_experiment_load(const struct dc_experiment *ex);

/* The experiment's set-up (the sheet, ring and support it was built on). */
const struct dc_setup *dc_experiment_setup(const struct dc_experiment *ex);
/* The experiment's model (its terms' storage: model.state). */
const struct dc_model *dc_experiment_model(const struct dc_experiment *ex);

/* The load schedule's increment of one grid step, eps_max / steps
 * (R_r - R_c) [mm]. */
double dc_schedule_increment(const struct dc_params *p);
/* The confinement eps of load d [mm]: d / (R_r - R_c). */
double dc_schedule_eps(const struct dc_params *p, double d);

#endif /* DCONE_PROTOCOL_H */
