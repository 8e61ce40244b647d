/* protocol = continuation: pseudo-arclength continuation of the
 * equilibrium branch in (x, d), x the free particles' positions and d the
 * load, through its folds and its unstable parts (docs/model.md,
 * "Continuation").
 *
 * The residual is G(x, d) = dE/dx on the free dofs; its load derivative
 * G_d a central difference in d (the support placed, and the terms given
 * the load, at d +- delta), which serves every support (the clamp and the
 * pin place their particles, the indenter's term reads the load).  A
 * point is the solution of
 *
 *   G(x, d) = 0,   N = w t_x.(x - x0) + t_d (d - d0) - ds = 0,
 *
 * (x0, d0) the last point, (t_x, t_d) its unit tangent in the norm
 * |(dx, dd)|^2 = w |dx|^2 + dd^2, w = 1 (ARC_WEIGHT; alpha = 1 in the
 * notation |dx|^2 + alpha^2 dd^2): the arclength s is in mm, the sheet's
 * motion and the load's alike.  The corrector is Newton on the bordered system,
 * two solves with one LDL' factor of the Hessian H, which may be
 * indefinite (linalg/bordered.h); the factor's D gives the number of
 * negative eigenvalues (Sylvester), each row's n_neg.  The tangent of a
 * converged point comes from the same factor: H b = G_d, t = (-b, 1) / |.|,
 * oriented along the last one.
 *
 * Folds: where t_d = dd/ds changes sign between two points, regula falsi
 * (Illinois) in the step from the first one locates |t_d| < cont_fold_tol;
 * the fold is a row of its own (where the corrector fails inside the
 * bracket, the bracket's end with the smaller |t_d|, marked unrefined).
 * A change of n_neg without a fold is a bifurcation, located by bisection
 * in the step on n_neg (the inertia of the factor); its row carries the
 * Hessian's eigenvalue nearest zero there (inverse iteration with the
 * factor).
 *
 * A fold of the stable path (n_neg 0 before it) is a snap: the path goes on
 * along the unstable branch for cont_unstable_extent of arclength (or until
 * that branch folds back), then jumps: from the fold's positions, moved
 * along the critical mode (t_x at the fold) to the side of lower energy,
 * Newton with its shifts (solve/minimize.h) relaxes at the fold's load plus
 * a small step (JUMP_FRACTION of the load grid's step: past the fold,
 * where the branch of the fold no longer exists, as a load step past it)
 * to a stable equilibrium, the first point of the next branch. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "protocol/protocol.h"
#include "dcone/experiment.h"
#include "dcone/params.h"
#include "linalg/bordered.h"
#include "linalg/hessian.h"
#include "linalg/whole.h"
#include "model/model.h"
#include "setup/setup.h"
#include "solve/minimize.h"
#include "support/support.h"

/* The arclength's norm |(dx, dd)|^2 = w |dx|^2 + dd^2 with w = 1 (alpha = 1
 * in |dx|^2 + alpha^2 dd^2): s measures the sheet's motion and the load's
 * alike [mm].  With w = 1 / (free particles) (the load weighing as much
 * as every free particle's motion) the folds of the small sheet of the
 * tests turned within 1e-7 mm of s and were not resolved below
 * |dd/ds| = 0.2; with w = 1 the folds where the unstable branch turns back
 * came to |dd/ds| < 1e-5. */
#define ARC_WEIGHT 1.0
/* Corrector iterations per point; a point that has not converged by then is
 * tried again with half the step.  From the tangent predictor a point takes
 * 2-4 on a smooth part of the branch. */
enum { CORRECTOR_MAX_ITER = 12 };
/* The step grows by GROW after a point that took at most FAST iterations,
 * shrinks by SHRINK after one that took SLOW or more. */
enum { FAST = 3, SLOW = 7 };
#define GROW 1.5
#define SHRINK 0.6
/* The corrector stalls when an iteration from the STALL_ITER-th on does
 * not halve the residual; RELAX_MAX_ITER: Newton's iterations then
 * (relax_at_load). */
enum { STALL_ITER = 4, RELAX_MAX_ITER = 60 };
/* A relaxed point (relax_at_load) is on the branch within this many times
 * the predictor's largest move of a particle from the stalled iterate
 * (whose residual is small): a snap's move is of the order of the sheet's
 * deflection. */
#define BRANCH_GUARD 0.25
/* Tangents this close (their scalar product) are one smooth branch. */
#define ALIGNED 0.99
/* Halvings of a corrector step that raises |G|. */
enum { BACKTRACK_MAX = 6 };
/* Refinements of a fold or a bifurcation. */
enum { LOCATE_MAX = 40 };
/* Inverse iterations for the eigenvalue nearest zero. */
enum { EIG_ITERS = 8 };
/* The flat sheet's tangent must move the load by at least this much of
 * its unit arclength: below it the branch leaves d = 0 without the load
 * (a support whose load reaches the sheet only later). */
#define START_TD_MIN 1e-6
/* The jump from a fold: the load past the fold, as a fraction of the load
 * grid's step. */
#define JUMP_FRACTION 0.01

/* A point of the path, with its tangent (free dofs) and inertia. */
struct point {
	double *x;        /* 3n */
	double *tx;       /* ncol */
	double d, td, s;
	long n_neg;
	double lam;       /* eigenvalue of H nearest zero (NAN: not computed) */
	int iters;        /* corrector iterations it took */
};

struct cont {
	struct dc_protocol_env env;
	const struct dc_params *p;
	struct dc_hess H;
	struct dc_csc A;
	struct dc_whole F;
	int have_F;
	struct dc_newton *newton;  /* the jumps' minimizer */
	int nc;                    /* free dofs */
	double w;                  /* the weight of x in the arclength (ARC_WEIGHT) */
	double *g, *gd, *dx, *b, *u, *v;  /* nc each */
	double *f, *xt, *xn, *xp;  /* 3n each */
	struct point cur;          /* the last point computed */
	struct point trial;
	struct point lo, hi;       /* a bracket being refined */
	double ds;                 /* the next arclength step [mm] */
	double ds_first, ds_min, ds_max, ds_unstable, d_end, delta;
	int branch;
	int started;               /* step 0 done */
	int past_fold;             /* 1: on the unstable branch past a fold of the
	                              stable path (fold), 2: and it folded back */
	struct point fold;         /* that fold */
	int fold_dir;              /* the load's direction of travel before it */
	/* rows waiting to be returned: a located point before the one that
	 * bracketed it */
	struct dc_step pending_row;
	struct point pending;
	int have_pending;
	int done;
	/* cost of the current row */
	int iters, facts;
};

static void point_free(struct point *q)
{
	free(q->x);
	free(q->tx);
}

static int point_alloc(struct point *q, size_t n3, int nc)
{
	q->x = malloc(n3 * sizeof *q->x);
	q->tx = calloc(nc > 0 ? (size_t)nc : 1, sizeof *q->tx);
	q->lam = NAN;
	return q->x && q->tx ? DC_OK : DC_ENOMEM;
}

static void point_copy(struct point *dst, const struct point *src, size_t n3, int nc)
{
	memcpy(dst->x, src->x, n3 * sizeof *dst->x);
	memcpy(dst->tx, src->tx, (size_t)nc * sizeof *dst->tx);
	dst->d = src->d;
	dst->td = src->td;
	dst->s = src->s;
	dst->n_neg = src->n_neg;
	dst->lam = src->lam;
}

static void cont_destroy(void *state)
{
	struct cont *c = state;
	if (!c)
		return;
	if (c->have_F)
		dc_whole_free(&c->F);
	dc_hess_free(&c->H);
	dc_newton_destroy(c->newton);
	free(c->g);
	free(c->gd);
	free(c->dx);
	free(c->b);
	free(c->u);
	free(c->v);
	free(c->f);
	free(c->xt);
	free(c->xn);
	free(c->xp);
	point_free(&c->cur);
	point_free(&c->trial);
	point_free(&c->lo);
	point_free(&c->hi);
	point_free(&c->fold);
	point_free(&c->pending);
	free(c);
}

static size_t n3_of(const struct cont *c) { return 3 * (size_t)c->env.su->sheet.n; }

static int cont_create(void **state, const struct dc_protocol_env *env, char *err)
{
	const struct dc_params *p = &env->su->p;
	const int n = env->su->sheet.n;
	if (p->solver != DC_SOLVER_NEWTON) {
		snprintf(err, DC_ERRLEN, "protocol = continuation solves with the sparse "
		         "factorization: it needs solver = newton (this run's is fire)");
		return DC_EINVAL;
	}
	if (p->self_contact) {
		snprintf(err, DC_ERRLEN, "protocol = continuation does not follow the changing "
		         "Hessian pattern of self_contact = on: run it with self_contact = off");
		return DC_EINVAL;
	}
	/* support, threads and the cont_* keys (rundir checks them first,
	 * naming where each came from) */
	int rc = dc_params_check_continuation(p, NULL, err);
	if (rc != DC_OK)
		return rc;
	struct cont *c = calloc(1, sizeof *c);
	if (!c) {
		snprintf(err, DC_ERRLEN, "out of memory for the continuation");
		return DC_ENOMEM;
	}
	c->env = *env;
	c->p = p;
	rc = dc_hess_build(&c->H, &env->su->sheet, env->model->fixed, err);
	if (rc != DC_OK) {
		free(c);
		return rc;
	}
	c->A = (struct dc_csc){ c->H.ncol, c->H.nnz, c->H.colp, c->H.rowi, c->H.val };
	c->nc = c->H.ncol;
	c->w = ARC_WEIGHT;
	const size_t nc = c->nc > 0 ? (size_t)c->nc : 1, n3 = 3 * (size_t)n;
	c->g = malloc(nc * sizeof *c->g);
	c->gd = malloc(nc * sizeof *c->gd);
	c->dx = malloc(nc * sizeof *c->dx);
	c->b = malloc(nc * sizeof *c->b);
	c->u = calloc(nc, sizeof *c->u);
	c->v = malloc(nc * sizeof *c->v);
	c->f = malloc(n3 * sizeof *c->f);
	c->xt = malloc(n3 * sizeof *c->xt);
	c->xn = malloc(n3 * sizeof *c->xn);
	c->xp = malloc(n3 * sizeof *c->xp);
	rc = c->g && c->gd && c->dx && c->b && c->u && c->v && c->f && c->xt && c->xn && c->xp
	             ? DC_OK : DC_ENOMEM;
	struct point *pts[] = { &c->cur, &c->trial, &c->lo, &c->hi, &c->fold, &c->pending };
	for (size_t k = 0; rc == DC_OK && k < sizeof pts / sizeof pts[0]; k++)
		rc = point_alloc(pts[k], n3, c->nc);
	if (rc != DC_OK) {
		snprintf(err, DC_ERRLEN, "out of memory for the continuation of %d particles", n);
		cont_destroy(c);
		return rc;
	}
	if ((rc = dc_whole_init_ldl(&c->F, &c->A, err)) != DC_OK) {
		dc_whole_free(&c->F);
		cont_destroy(c);
		return rc;
	}
	c->have_F = 1;
	if ((rc = dc_newton_create(&c->newton, env->model, err)) != DC_OK) {
		cont_destroy(c);
		return rc;
	}
	const double dd = dc_schedule_increment(p);
	c->ds = p->cont_ds > 0 ? p->cont_ds : dd;
	c->ds_max = p->cont_ds_max > 0 ? p->cont_ds_max : fmin(4.0 * dd, p->q0);
	c->ds_min = p->cont_ds_min > 0 ? p->cont_ds_min : 1e-6 * dd;
	c->ds_unstable = p->cont_unstable_extent > 0 ? p->cont_unstable_extent : 10.0 * dd;
	if (c->ds > c->ds_max)
		c->ds = c->ds_max;
	c->ds_first = c->ds;
	c->d_end = p->eps_max * (p->R_r - p->R_c);
	/* the load's central difference: its error (delta^2 G_ddd / 6) and the
	 * forces' rounding over delta (1e-16 |G| / delta) both far below ftol
	 * on a lattice of spacing q0 */
	c->delta = 1e-5 * p->q0;
	*state = c;
	return DC_OK;
}

/* ---- the residual, its load derivative and the factor -------------------- */

/* The index in x (3n) of H's free dof k. */
static inline size_t free_dof(const struct dc_hess *H, int k)
{
	return 3 * (size_t)H->part[k / 3] + (size_t)(k % 3);
}

/* Places support s at d in x (3n), gives the terms the load, and
 * evaluates m: f = -dE/dx (3n), g = dE/dx on the free dofs of H (by free
 * index; may be NULL).  Returns the residual (largest free-particle
 * force [N]). */
static double eval_at(const struct dc_support *s, struct dc_model *m, const struct dc_hess *H,
                      double *x, double d, double *g, double *f, struct dc_energy *e)
{
	dc_support_place(s, d, x);
	m->load = d;
	dc_model_eval(m, x, f, e);
	if (g)
		for (int k = 0; k < H->ncol; k++)
			g[k] = -f[free_dof(H, k)];
	return dc_model_residual(m, f);
}

void dc_cont_load_derivative(const struct dc_support *s, struct dc_model *m,
                             const struct dc_hess *H, const double *x, double d, double delta,
                             double *gd, double *xt, double *f, double *g)
{
	struct dc_energy e;
	memcpy(xt, x, 3 * (size_t)m->sheet->n * sizeof *xt);
	eval_at(s, m, H, xt, d + delta, gd, f, &e);
	eval_at(s, m, H, xt, d - delta, g, f, &e);
	for (int k = 0; k < H->ncol; k++)
		gd[k] = (gd[k] - g[k]) / (2.0 * delta);
	m->load = d;
}

/* eval_at with the continuation's support, model and Hessian. */
static double residual(struct cont *c, double *x, double d, double *g, struct dc_energy *e)
{
	return eval_at(&c->env.su->support, c->env.model, &c->H, x, d, g, c->f, e);
}

/* c->gd = dG/dd at (x, d) (dc_cont_load_derivative); x's constrained
 * particles are left at d. */
static void load_derivative(struct cont *c, double *x, double d)
{
	dc_cont_load_derivative(&c->env.su->support, c->env.model, &c->H, x, d, c->delta, c->gd,
	                        c->xt, c->f, c->v);
	dc_support_place(&c->env.su->support, d, x);
}

/* The Hessian at (x, d) factorized: its number of negative eigenvalues,
 * or -1 (a zero pivot: exactly singular, or the solver failed). */
static long factor(struct cont *c, const double *x, double d)
{
	c->env.model->load = d;
	dc_model_hessian(c->env.model, x, &c->H);
	c->facts++;
	return dc_whole_factor_ldl(&c->F, &c->A);
}

/* The unit tangent of the factorized point q (G_d in gd, n_neg set),
 * oriented along the point o before it (NULL: towards increasing load).
 * Along o: t.t_o > 0, unless the inertia changed by an odd count from o's
 * (det H changed sign): then a fold lies between them, across which t_d
 * changes sign while t_x goes on, and t takes the orientation whose t_d
 * has the other sign than o's (a step across a sharp fold may leave t.t_o
 * of either sign) -- except where t.t_o > ALIGNED without the flip, a
 * smooth crossing of an eigenvalue through zero (a bifurcation). */
static int tangent(struct cont *c, struct point *q, const struct point *o)
{
	memcpy(c->b, c->gd, (size_t)c->nc * sizeof *c->b);
	if (dc_whole_solve(&c->F, c->b) != 0)
		return -1;
	double td = 1.0 / sqrt(c->w * dc_dot(c->nc, c->b, c->b) + 1.0);
	if (!isfinite(td))
		return -1;
	if (o) {
		/* t . t_o in the norm of the arclength, t = td (-b, 1) */
		const double dot = td * (o->td - c->w * dc_dot(c->nc, c->b, o->tx));
		if (dot < 0.0)
			td = -td;
		const int odd = (q->n_neg - o->n_neg) % 2 != 0;
		if (odd && (td > 0) == (o->td > 0) && fabs(dot) < ALIGNED)
			td = -td;
	}
	for (int k = 0; k < c->nc; k++)
		q->tx[k] = -c->b[k] * td;
	q->td = td;
	return 0;
}

/* ---- a point --------------------------------------------------------------- */

/* q's tangent reversed. */
static void reverse(const struct cont *c, struct point *q)
{
	q->td = -q->td;
	for (int k = 0; k < c->nc; k++)
		q->tx[k] = -q->tx[k];
}

/* Moves the free particles of x by alpha dx (by free index). */
static void move(const struct cont *c, double *x, const double *dxv, double alpha)
{
	for (int k = 0; k < c->nc; k++)
		x[free_dof(&c->H, k)] += alpha * dxv[k];
}

/* Largest particle displacement of dx (free dofs) [mm]. */
static double largest_move(const struct cont *c, const double *dxv)
{
	double m2 = 0.0;
	for (int i = 0; i < c->H.nfree; i++) {
		const double *u = dxv + 3 * i;
		double a = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
		if (a > m2)
			m2 = a;
	}
	return sqrt(m2);
}

/* The arclength's distance of q from o, sqrt(w |x_q - x_o|^2 + (d_q -
 * d_o)^2) over the free dofs [mm]: s grows by it from one row to the
 * next. */
static double distance(const struct cont *c, const struct point *o, const struct point *q)
{
	double s2 = (q->d - o->d) * (q->d - o->d);
	for (int k = 0; k < c->nc; k++) {
		const size_t j = free_dof(&c->H, k);
		s2 += c->w * (q->x[j] - o->x[j]) * (q->x[j] - o->x[j]);
	}
	return sqrt(s2);
}

/* q (positions and load set, residual below ftol) factorized: its
 * inertia, G_d and tangent oriented along o's, its arclength from o's.  1,
 * or 0 where the Hessian is singular. */
static int finish_point(struct cont *c, const struct point *o, struct point *q, int it)
{
	long neg = factor(c, q->x, q->d);
	if (neg < 0)
		return 0;
	load_derivative(c, q->x, q->d);
	q->n_neg = neg;
	q->iters = it;
	q->lam = NAN;
	q->s = o->s + distance(c, o, q);
	return tangent(c, q, o) == 0 ? 1 : 0;
}

/* Where the bordered corrector stalls on the stable part of the path (a
 * particle at the ring's lip, where the contact's stiffness jumps, makes
 * its iterates alternate): Newton's minimization (line search on the
 * energy) at the load q->d reached, from the iterate q->x reached.  The
 * point is kept if it is a stable equilibrium within BRANCH_GUARD times
 * the predictor's largest move of a particle (pred_move [mm]) of that
 * iterate: on the branch.  1 found, 0 not, <0 solver error (err). */
static int relax_at_load(struct cont *c, const struct point *o, double pred_move,
                         struct point *q, char *err)
{
	const struct dc_params *p = c->p;
	memcpy(c->xp, q->x, n3_of(c) * sizeof *c->xp);
	const double *pred = c->xp;
	dc_support_place(&c->env.su->support, q->d, q->x);
	c->env.model->load = q->d;
	struct dc_newton_opts no = { .ftol = p->ftol, .max_iter = RELAX_MAX_ITER,
	                             .max_step = p->max_step,
	                             .max_travel = BRANCH_GUARD * pred_move };
	struct dc_min_result r;
	if (dc_newton_minimize(c->newton, c->env.model, q->x, &no, &r, err) != DC_OK)
		return -1;
	c->iters += r.iterations;
	c->facts += r.factorizations;
	if (r.outcome != DC_MIN_CONVERGED || r.stable != 1 ||
	    dc_model_max_distance(c->env.model, q->x, pred) > BRANCH_GUARD * pred_move)
		return 0;
	return finish_point(c, o, q, r.iterations + CORRECTOR_MAX_ITER);
}

/* The point at arclength step ds from o along o's tangent into q (its
 * tangent oriented along o's, its inertia, its residual below ftol).
 * 1: found, 0: the corrector did not converge, <0: solver error (err). */
static int point_at(struct cont *c, const struct point *o, double ds, struct point *q,
                    char *err)
{
	const struct dc_params *p = c->p;
	const size_t n3 = n3_of(c);
	memcpy(q->x, o->x, n3 * sizeof *q->x);
	move(c, q->x, o->tx, ds);
	q->d = o->d + ds * o->td;
	/* a particle in contact with the ring at o keeps its penetration */
	dc_model_follow(c->env.model, o->x, q->x);
	const double pred_move = ds * largest_move(c, o->tx);
	struct dc_energy e;
	double r0 = NAN, r_prev = INFINITY;
	for (int it = 0; it <= CORRECTOR_MAX_ITER; it++) {
		double r = residual(c, q->x, q->d, c->g, &e);
		if (!isfinite(r))
			return 0;
		if (it == 0)
			r0 = r;
		else if (r > 1e6 * r0 + 1.0)
			return 0;   /* diverging */
		long neg = factor(c, q->x, q->d);
		if (neg < 0)
			return 0;
		load_derivative(c, q->x, q->d);
		if (r < p->ftol && it > 0) {
			q->n_neg = neg;
			q->iters = it;
			q->s = o->s + distance(c, o, q);
			q->lam = NAN;
			return tangent(c, q, o) == 0 ? 1 : 0;
		}
		if (it >= STALL_ITER && r > 0.5 * r_prev && o->n_neg == 0)
			return relax_at_load(c, o, pred_move, q, err);
		r_prev = r;
		if (it == CORRECTOR_MAX_ITER)
			break;
		c->iters++;
		/* the arclength condition's residual */
		double N = q->d - o->d;
		N *= o->td;
		for (int k = 0; k < c->nc; k++) {
			const size_t j = free_dof(&c->H, k);
			N += c->w * o->tx[k] * (q->x[j] - o->x[j]);
		}
		N -= ds;
		double dd;
		if (dc_bordered_solve(&c->F, c->nc, c->g, c->gd, o->tx, o->td, c->w, N, c->dx, &dd,
		                      c->b) != 0)
			return 0;
		/* no particle moves more than max_step in one iteration; the
		 * ring's lip stops a particle the step brings into it (the
		 * terms' trial hook, as Newton's line search); the step is
		 * halved while it raises |G| (a contact coming in and out
		 * would make the iterates alternate) */
		const double mv = largest_move(c, c->dx);
		double alpha = mv > p->max_step ? p->max_step / mv : 1.0;
		const double g2 = dc_dot(c->nc, c->g, c->g);
		for (int h = 0;; h++) {
			memcpy(c->xn, q->x, n3 * sizeof *c->xn);
			move(c, c->xn, c->dx, alpha);
			dc_model_trial(c->env.model, &c->H, q->x, c->dx, alpha, p->ftol, c->xn);
			residual(c, c->xn, q->d + alpha * dd, c->v, &e);
			if (dc_dot(c->nc, c->v, c->v) < g2 || h == BACKTRACK_MAX)
				break;
			alpha *= 0.5;
		}
		memcpy(q->x, c->xn, n3 * sizeof *q->x);
		q->d += alpha * dd;
	}
	return o->n_neg == 0 ? relax_at_load(c, o, pred_move, q, err) : 0;
}

/* The eigenvalue of q's Hessian nearest zero (q's factor must be the one
 * held: right after point_at(q)). */
static double nearest_eig(struct cont *c, const struct point *q)
{
	(void)q;
	return dc_bordered_nearest_eig(&c->F, &c->A, EIG_ITERS, c->u, c->v);
}

/* ---- rows -------------------------------------------------------------- */

static void fill_row(struct cont *c, int k, const struct point *q, enum dc_cont_point kind,
                     struct dc_step *st)
{
	memset(st, 0, sizeof *st);
	struct dc_energy e;
	memcpy(c->xt, q->x, n3_of(c) * sizeof *c->xt);
	st->residual = residual(c, c->xt, q->d, NULL, &e);
	st->step = k;
	st->d = q->d;
	st->eps = dc_schedule_eps(c->p, q->d);
	st->force = dc_support_force(&c->env.su->support, q->d, c->xt, c->f);
	dc_step_energies(st, &e);
	dc_step_gauge(st, c->env.su, c->xt);
	st->converged = st->residual < c->p->ftol;
	st->stable = q->n_neg == 0;
	st->n_neg = (int)q->n_neg;
	st->s = q->s;
	st->dd_ds = q->td;
	st->branch = c->branch;
	st->point = kind;
	st->eps_unstable = NAN;
	st->iterations = c->iters;
	st->factorizations = c->facts;
	c->iters = c->facts = 0;
}

/* The path's last two rows become q's. */
static void advance_path(struct cont *c, const struct point *q)
{
	struct dc_path *pa = c->env.path;
	const size_t n3 = n3_of(c);
	memcpy(pa->x_prev, pa->x, n3 * sizeof *pa->x);
	memcpy(pa->x, q->x, n3 * sizeof *pa->x);
	pa->d_prev = pa->d;
	pa->d = q->d;
	c->env.model->load = q->d;
}

/* ---- folds and bifurcations ----------------------------------------------- */

/* Locates the fold between o (t_d = o->td) and the point at step ds_hi
 * (t_d of the other sign): regula falsi (Illinois) on t_d over the step
 * from o.  The fold into q.  1 located, 0 not, <0 solver error (err). */
static int locate_fold(struct cont *c, const struct point *o, double ds_hi, double td_hi,
                       struct point *q, char *err)
{
	double a = 0.0, fa = o->td, bb = ds_hi, fb = td_hi;
	int side = 0;
	for (int it = 0; it < LOCATE_MAX; it++) {
		double sm = a - fa * (bb - a) / (fb - fa);
		if (!(sm > a && sm < bb))
			sm = 0.5 * (a + bb);
		int rc = point_at(c, o, sm, q, err);
		if (rc < 0)
			return rc;
		if (rc == 0)
			return 0;
		const double fm = q->td;
		if (fabs(fm) < c->p->cont_fold_tol)
			return 1;
		/* t_d jumps across the fold (a corner: a contact opens or
		 * closes there): the bracket closes on it instead */
		if (bb - a < c->p->cont_fold_tol * ds_hi)
			return 1;
		if ((fm > 0) == (fa > 0)) {
			a = sm;
			fa = fm;
			if (side == -1)
				fb *= 0.5;
			side = -1;
		} else {
			bb = sm;
			fb = fm;
			if (side == 1)
				fa *= 0.5;
			side = 1;
		}
	}
	return 0;
}

/* Locates the bifurcation between o (n_neg = o->n_neg) and the point at
 * step ds_hi (another n_neg): bisection in the step on the inertia until
 * the bracket is cont_fold_tol ds_hi (the eigenvalue nearest zero, linear
 * in the step there, then as small relative to its change over the
 * step).  The point, with that eigenvalue (lam), into q; <0 solver error
 * (err). */
static int locate_bifurcation(struct cont *c, const struct point *o, double ds_hi,
                              struct point *q, char *err)
{
	double a = 0.0, bb = ds_hi;
	for (int it = 0; it < LOCATE_MAX; it++) {
		const double sm = 0.5 * (a + bb);
		int rc = point_at(c, o, sm, q, err);
		if (rc <= 0)
			return rc;
		q->lam = nearest_eig(c, q);
		if (bb - a < c->p->cont_fold_tol * ds_hi)
			return 1;
		if (q->n_neg == o->n_neg)
			a = sm;
		else
			bb = sm;
	}
	return 1;
}

/* The jump from the fold fo of the stable path: from its positions moved
 * along the critical mode to the side of lower energy, Newton relaxes at a
 * load just past the fold.  The stable equilibrium into q.  1 found, 0
 * not, <0 solver error (err). */
static int jump(struct cont *c, const struct point *fo, int dir, struct point *q, char *err)
{
	const struct dc_params *p = c->p;
	const size_t n3 = n3_of(c);
	const double dj = fo->d + dir * JUMP_FRACTION * dc_schedule_increment(p);
	/* the critical mode: the fold's tangent, of unit largest move */
	double mv = largest_move(c, fo->tx);
	double amp = mv > 0 ? 0.1 * p->q0 / mv : 0.0;
	struct dc_energy e;
	double Ebest = INFINITY;
	for (int sgn = -1; sgn <= 1; sgn += 2) {
		memcpy(c->xt, fo->x, n3 * sizeof *c->xt);
		move(c, c->xt, fo->tx, sgn * amp);
		residual(c, c->xt, dj, NULL, &e);
		if (e.total < Ebest) {
			Ebest = e.total;
			memcpy(q->x, c->xt, n3 * sizeof *q->x);
		}
	}
	struct dc_newton_opts o = { .ftol = p->ftol, .max_iter = p->max_iter,
	                            .max_step = p->max_step };
	struct dc_min_result r;
	dc_support_place(&c->env.su->support, dj, q->x);
	c->env.model->load = dj;
	int rc = dc_newton_minimize(c->newton, c->env.model, q->x, &o, &r, err);
	if (rc != DC_OK)
		return -1;
	c->iters += r.iterations;
	c->facts += r.factorizations;
	if (r.outcome != DC_MIN_CONVERGED || r.stable != 1)
		return 0;
	/* back on the fold's own branch (it goes on a little past the point
	 * located): within the snap criterion of the fold, as a load step */
	if (dc_model_max_distance(c->env.model, q->x, fo->x) <=
	    DC_SNAP_CORRECTION * fabs(dj - fo->d))
		return 0;
	q->d = dj;
	struct dc_energy e2;
	residual(c, q->x, dj, c->g, &e2);
	q->n_neg = factor(c, q->x, dj);
	if (q->n_neg < 0)
		return 0;
	load_derivative(c, q->x, dj);
	/* the new branch goes on with the load's direction before the fold */
	if (tangent(c, q, NULL) != 0)
		return 0;
	if (dir < 0)
		reverse(c, q);
	q->lam = NAN;
	/* s goes on from the last row (the end of the unstable branch) by
	 * the distance to the new branch's point: the snap's move */
	q->s = c->cur.s + distance(c, &c->cur, q);
	return 1;
}

/* ---- the protocol ------------------------------------------------------- */

/* Step 0: the flat sheet, an exact equilibrium at d = 0, and its tangent. */
static int start(struct cont *c, struct dc_step *st, char *err)
{
	const struct dc_path *pa = c->env.path;
	memcpy(c->cur.x, pa->x, n3_of(c) * sizeof *c->cur.x);
	c->cur.d = pa->d;
	c->cur.s = 0.0;
	struct dc_energy e;
	residual(c, c->cur.x, c->cur.d, c->g, &e);
	c->cur.n_neg = factor(c, c->cur.x, c->cur.d);
	if (c->cur.n_neg < 0) {
		snprintf(err, DC_ERRLEN, "the Hessian of the flat sheet is singular: "
		         "continuation cannot start from it");
		return DC_ESOLVER;
	}
	load_derivative(c, c->cur.x, c->cur.d);
	if (tangent(c, &c->cur, NULL) != 0) {
		snprintf(err, DC_ERRLEN, "the tangent of the flat sheet's branch is not finite");
		return DC_ESOLVER;
	}
	/* the branch must leave the flat sheet stable and with the load */
	if (c->cur.n_neg > 0 || !(fabs(c->cur.td) >= START_TD_MIN)) {
		char sup[40];
		dc_params_format_value(c->p, dc_params_index("support"), sup, sizeof sup);
		snprintf(err, DC_ERRLEN, "protocol = continuation cannot start from the flat sheet "
		         "with support = %s: its Hessian has %ld negative eigenvalues and its "
		         "tangent's dd/ds = %.3g (needs 0 and |dd/ds| >= %g)", sup, c->cur.n_neg,
		         c->cur.td, START_TD_MIN);
		return DC_EINVAL;
	}
	fill_row(c, 0, &c->cur, DC_CONT_REGULAR, st);
	c->started = 1;
	return DC_OK;
}

/* The path is done at its first stable point at the load d_end
 * (eps_max). */
static void check_done(struct cont *c)
{
	if (c->cur.n_neg == 0 && c->cur.d >= c->d_end)
		c->done = 1;
}

/* Accepts q as the current point and makes it the row k. */
static void accept(struct cont *c, int k, const struct point *q, enum dc_cont_point kind,
                   struct dc_step *st)
{
	if (q != &c->cur)
		point_copy(&c->cur, q, n3_of(c), c->nc);
	fill_row(c, k, &c->cur, kind, st);
	advance_path(c, &c->cur);
	check_done(c);
}

/* Row k: the jump from the fold of the stable path to the next branch
 * (jump), or, where none is found, the last row. */
static int switch_branch(struct cont *c, int k, struct dc_step *st, char *err)
{
	c->past_fold = 0;
	int rc = jump(c, &c->fold, c->fold_dir, &c->trial, err);
	if (rc < 0)
		return DC_ESOLVER;
	c->branch++;
	if (rc == 0) {
		/* no stable equilibrium found: the row says so, the run ends */
		fill_row(c, k, &c->cur, DC_CONT_REGULAR, st);
		st->converged = 0;
		c->done = 1;
		return DC_OK;
	}
	accept(c, k, &c->trial, DC_CONT_JUMP, st);
	c->ds = c->ds_first;
	return DC_OK;
}

static int cont_next(void *state, int k, struct dc_step *st, char *err)
{
	struct cont *c = state;
	const double t0 = dc_now_seconds();
	const size_t n3 = n3_of(c);
	int rc;
	if (k == 0 || !c->started) {
		rc = start(c, st, err);
		st->seconds = dc_now_seconds() - t0;
		return rc;
	}
	if (c->have_pending) {
		c->have_pending = 0;
		point_copy(&c->cur, &c->pending, n3, c->nc);
		*st = c->pending_row;
		st->step = k;
		advance_path(c, &c->cur);
		check_done(c);
		return DC_OK;
	}
	/* past a fold of the stable path, on the unstable branch: its extent
	 * spent, the jump */
	if (c->past_fold == 2 || (c->past_fold && c->cur.s - c->fold.s >= c->ds_unstable)) {
		rc = switch_branch(c, k, st, err);
		st->seconds = dc_now_seconds() - t0;
		return rc;
	}
	/* the next point, the step halved until the corrector converges */
	for (;;) {
		rc = point_at(c, &c->cur, c->ds, &c->trial, err);
		if (rc > 0)
			break;
		if (rc < 0)
			return DC_ESOLVER;
		c->ds *= 0.5;
		if (c->ds >= c->ds_min)
			continue;
		if (c->past_fold) {
			/* the unstable branch past a fold ends: the jump */
			rc = switch_branch(c, k, st, err);
		} else if (c->cur.n_neg == 0) {
			/* a corner of the stable path: the last point is where it
			 * ends (a contact that opens or closes there, where the
			 * Hessian jumps: no smooth fold, |t_d| not small); a fold
			 * row of its own, the jump next */
			point_copy(&c->fold, &c->cur, n3, c->nc);
			c->fold_dir = c->cur.td > 0 ? 1 : -1;
			c->past_fold = 2;
			accept(c, k, &c->fold, DC_CONT_FOLD, st);
			c->done = 0;
		} else {
			fill_row(c, k, &c->cur, DC_CONT_REGULAR, st);
			st->converged = 0;
			c->done = 1;
		}
		st->seconds = dc_now_seconds() - t0;
		return rc;
	}
	const int took = c->trial.iters;
	const double ds = c->ds;
	const struct point *o = &c->cur;
	int located = 0;
	enum dc_cont_point kind = DC_CONT_REGULAR;
	if ((o->td > 0) != (c->trial.td > 0)) {
		/* a fold between o and trial */
		point_copy(&c->pending, &c->trial, n3, c->nc);
		rc = locate_fold(c, o, ds, c->pending.td, &c->lo, err);
		if (rc < 0)
			return DC_ESOLVER;
		located = rc;
		kind = DC_CONT_FOLD;
	} else if (o->n_neg != c->trial.n_neg) {
		point_copy(&c->pending, &c->trial, n3, c->nc);
		rc = locate_bifurcation(c, o, ds, &c->lo, err);
		if (rc < 0)
			return DC_ESOLVER;
		located = rc;
		kind = DC_CONT_BIFURCATION;
	}
	/* the located point is this row, the bracketing one the next */
	const struct point *row = &c->lo;
	int then_pending = 1;
	if (kind == DC_CONT_FOLD && !located) {
		/* the fold not refined (the corrector failed inside the bracket):
		 * its row is the bracket's end with the smaller |dd/ds| (o again,
		 * or the bracketing point without a row after it) */
		kind = DC_CONT_FOLD_UNREFINED;
		located = 1;
		if (fabs(c->pending.td) < fabs(o->td)) {
			row = &c->pending;
			then_pending = 0;
		} else {
			point_copy(&c->lo, o, n3, c->nc);
		}
	}
	if (located) {
		const int stable_before = o->n_neg == 0;
		const int dir = o->td > 0 ? 1 : -1;
		const int is_fold = kind == DC_CONT_FOLD || kind == DC_CONT_FOLD_UNREFINED;
		accept(c, k, row, kind, st);
		c->done = 0;
		if (then_pending) {
			c->pending.s = c->cur.s + distance(c, &c->cur, &c->pending);
			fill_row(c, k + 1, &c->pending, DC_CONT_REGULAR, &c->pending_row);
			c->have_pending = 1;
		}
		if (is_fold && stable_before && !c->past_fold) {
			point_copy(&c->fold, &c->cur, n3, c->nc);
			c->fold_dir = dir;
			c->past_fold = 1;
		} else if (is_fold && c->past_fold) {
			/* the unstable branch folds back: the jump comes next */
			c->past_fold = 2;
		}
	} else {
		accept(c, k, &c->trial, DC_CONT_REGULAR, st);
	}
	if (took <= FAST)
		c->ds = fmin(GROW * c->ds, c->ds_max);
	else if (took >= SLOW)
		c->ds = fmax(SHRINK * c->ds, c->ds_min);
	st->seconds = dc_now_seconds() - t0;
	return DC_OK;
}

static int cont_set_state(void *state, const struct dc_exp_state *s, char *err)
{
	(void)state, (void)s;
	snprintf(err, DC_ERRLEN, "protocol = continuation does not resume from a checkpoint "
	         "(its tangent and branch are not in it): start the run again with --force");
	return DC_EINVAL;
}

static int cont_done(const void *state)
{
	const struct cont *c = state;
	return c->done && !c->have_pending;
}

static const struct dc_newton *cont_newton(const void *state)
{
	const struct cont *c = state;
	return c->newton;
}

const struct dc_protocol_ops dc_protocol_continuation = {
	.name = "continuation",
	.create = cont_create,
	.destroy = cont_destroy,
	.next = cont_next,
	.load_follows = "the branch",
	.set_state = cont_set_state,
	.newton = cont_newton,
	.done = cont_done,
};
