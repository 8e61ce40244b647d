/* Newton's method on the sparse Hessian, factorized with CHOLMOD.
 *
 * Each iteration factorizes H (or H + lambda I when H is not positive
 * definite, lambda grown tenfold from a small multiple of the mean diagonal
 * until the factorization succeeds), solves for the step, caps the largest
 * particle displacement, and backtracks on the energy (Armijo).  Converged
 * means: largest free force below ftol AND H positive definite there.  A
 * point with small force and an indefinite H is a saddle; the solver leaves
 * it along the direction of most negative curvature (inverse iteration on
 * the shifted factor) and goes on.  Where H is indefinite away from
 * equilibrium and the shifted steps make little progress, the same
 * direction serves twice: the shift is brought down to twice its
 * curvature where it was far above it, and where the residual grows the
 * iterate first moves along it as far as the force follows.  Where the
 * line search of a fresh factorization finds no Armijo decrease, a full
 * step that lowers the residual, or else a trial that brings a contact
 * in, is taken if the energy does not rise beyond its round-off
 * (fallback: near-zero modes make such steps).  The symbolic
 * analysis is done once in dc_newton_create and reused by every
 * factorization.
 *
 * In layers: the factorization of H + lam I, its solves and conjugate
 * gradients are linalg/chol.h and linalg/pcg.h; the shift sequence is
 * shift.h, the direction of negative curvature and the escape along it
 * negcurv.h.  Here: the iteration, one phase a function over the state of
 * the minimization (struct state), and the trial points (trial). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solve/minimize.h"
#include "linalg/chol.h"
#include "linalg/pcg.h"
#include "solve/negcurv.h"
#include "solve/shift.h"

struct dc_newton {
	struct dc_hess H;
	struct dc_csc A;        /* H as the linear algebra sees it */
	struct dc_chol *chol;   /* the factorization of H + lam I (linalg/chol.h) */
	struct dc_shift shift;  /* the shift sequence's memory (shift.h) */
	double *b;              /* ncol: right-hand side, then solution */
	double *f, *xt, *ft;    /* 3n */
	double *x0;             /* 3n: the starting point (max_travel) */
	struct dc_newton_times t;  /* of the current minimization */
	unsigned long rng;      /* for the inverse-iteration start vector */
	double *cg;             /* 4 ncol: conjugate gradients' work (on first use) */
	/* the pairs H's pattern holds beyond the bonds' and triplets' (the
	 * self-contact's: dc_model_pattern_pairs), and what the factorizations
	 * of the patterns before this one cost */
	int *extra;
	int nextra;
	struct dc_chol_tally tally_before;
};

/* Conjugate gradients (dc_newton_opts.pcg_max) stop at this relative
 * residual |H p - g| <= PCG_TOL |g|.  An inexact Newton step with relative
 * error eta contracts the force by about eta besides the quadratic term, so
 * a looser tolerance costs Newton iterations and a tighter one CG
 * iterations.  Measured (docs/performance.md): 1e-2 against 1e-3, the
 * default sheet over eps 0 -> 0.11 0.91 against 1.21 s per load step (270
 * against 257 Newton iterations), 49,933 particles 12.9 against 16.6 s
 * (one run each; 14.8 s in a second run with 1e-2). */
#define PCG_TOL 1e-2

/* Escapes along negative curvature per minimization, at most. */
enum { MAX_ESCAPES = 20 };

const char *dc_min_outcome_name(enum dc_min_outcome o)
{
	switch (o) {
	case DC_MIN_CONVERGED: return "converged";
	case DC_MIN_MAXITER: return "max-iterations";
	case DC_MIN_NAN: return "nan";
	case DC_MIN_STALLED: return "stalled";
	case DC_MIN_SOLVER: return "solver-failure";
	case DC_MIN_TRAVEL: return "left-the-start";
	}
	return "unknown";
}

void dc_newton_times_add(struct dc_newton_times *t, const struct dc_newton_times *a)
{
	t->eval += a->eval;
	t->hessian += a->hessian;
	t->factor += a->factor;
	t->solve += a->solve;
	t->n_eval += a->n_eval;
	t->n_hessian += a->n_hessian;
	t->n_solve += a->n_solve;
}

void dc_newton_defaults(struct dc_newton_opts *o)
{
	o->ftol = 1e-9;
	o->max_iter = 500;
	o->max_step = 1.0;
	o->reuse = 0;
	o->reuse_rate = 0.5;
	o->pcg_max = 0;
	o->max_travel = 0.0;
}

int dc_newton_create(struct dc_newton **wp, const struct dc_model *m, char *err)
{
	struct dc_newton *w = calloc(1, sizeof *w);
	if (!w) {
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	int rc = dc_hess_build(&w->H, m->sheet, m->fixed, err);
	if (rc != DC_OK) {
		free(w);
		return rc;
	}
	const struct dc_hess *H = &w->H;
	w->A = (struct dc_csc){ H->ncol, H->nnz, H->colp, H->rowi, H->val };
	size_t n3 = 3 * (size_t)m->sheet->n;
	w->f = malloc(n3 * sizeof *w->f);
	w->xt = malloc(n3 * sizeof *w->xt);
	w->ft = malloc(n3 * sizeof *w->ft);
	w->x0 = malloc(n3 * sizeof *w->x0);
	w->b = calloc(H->ncol > 0 ? (size_t)H->ncol : 1, sizeof *w->b);
	if (!w->f || !w->xt || !w->ft || !w->x0 || !w->b) {
		dc_newton_destroy(w);
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	w->rng = 88172645463325252UL;
	rc = dc_chol_create(&w->chol, &w->A, dc_model_eval_threads(m), err);
	if (rc != DC_OK) {
		dc_newton_destroy(w);
		return rc;
	}
	*wp = w;
	return DC_OK;
}

void dc_newton_destroy(struct dc_newton *w)
{
	if (!w)
		return;
	dc_chol_destroy(w->chol);
	dc_hess_free(&w->H);
	free(w->extra);
	free(w->b);
	free(w->f);
	free(w->xt);
	free(w->ft);
	free(w->x0);
	free(w->cg);
	free(w);
}

/* dc_model_eval, timed. */
static int eval(struct dc_newton *w, const struct dc_model *m, const double *x, double *f,
                struct dc_energy *e)
{
	double t0 = dc_now_seconds();
	int rc = dc_model_eval(m, x, f, e);
	w->t.eval += dc_now_seconds() - t0;
	w->t.n_eval++;
	return rc;
}

/* The factorizations' and solves' cost so far, over every pattern. */
static struct dc_chol_tally tally(const struct dc_newton *w)
{
	struct dc_chol_tally t = dc_chol_tally(w->chol);
	t.factor += w->tally_before.factor;
	t.solve += w->tally_before.solve;
	t.n_solve += w->tally_before.n_solve;
	return t;
}

/* The Hessian's pattern for x.  A term that couples pairs beyond the
 * bonds and triplets (the self-contact) changes the pattern with x: where
 * a pair it couples at x is not in H's pattern, H is built again with its
 * candidates at x (dc_model_pattern_pairs) and the factorization analyses
 * the new pattern (the factor held is lost).  force: at the start of a
 * minimization, the candidates rebuilt from x and the pattern built again
 * unless it holds exactly those, so that a minimization depends on its
 * starting point alone (a resumed run repeats an uninterrupted one).
 * Without such a term nothing is done.  On failure (out of memory) the
 * pattern stays, and the Hessian lacks the new pairs' blocks. */
static void follow_pattern(struct dc_newton *w, const struct dc_model *m, const double *x,
                           int force)
{
	int *ij = NULL;
	int np;
	if (force) {
		np = dc_model_pattern_pairs(m, x, 1, &ij);
		if (np < 0 || (np == w->nextra && (np == 0 || memcmp(ij, w->extra,
		                                                     2 * (size_t)np * sizeof *ij) == 0))) {
			free(ij);
			return;
		}
	} else {
		if (dc_model_pattern_holds(m, x, &w->H))
			return;
		np = dc_model_pattern_pairs(m, x, 0, &ij);
		if (np < 0)
			return;
	}
	char err[DC_ERRLEN];
	struct dc_hess H;
	struct dc_chol *c = NULL;
	if (dc_hess_build_pairs(&H, m->sheet, m->fixed, ij, np, err) != DC_OK) {
		free(ij);
		return;
	}
	const struct dc_csc A = { H.ncol, H.nnz, H.colp, H.rowi, H.val };
	if (dc_chol_create(&c, &A, dc_model_eval_threads(m), err) != DC_OK) {
		dc_hess_free(&H);
		free(ij);
		return;
	}
	w->tally_before = tally(w);
	dc_chol_destroy(w->chol);
	dc_hess_free(&w->H);
	free(w->extra);
	w->H = H;
	w->A = A;
	w->chol = c;
	w->extra = ij;
	w->nextra = np;
}

/* dc_model_hessian into w->H (its pattern first made to hold x's pairs),
 * timed. */
static void hessian(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	double t0 = dc_now_seconds();
	follow_pattern(w, m, x, 0);
	dc_model_hessian(m, x, &w->H);
	w->t.hessian += dc_now_seconds() - t0;
	w->t.n_hessian++;
}

/* Largest displacement of one particle for the dof-vector p. */
static double max_disp(const struct dc_hess *H, const double *p)
{
	double m = 0.0;
	for (int q = 0; q < H->nfree; q++) {
		double a = p[3 * q] * p[3 * q] + p[3 * q + 1] * p[3 * q + 1]
		           + p[3 * q + 2] * p[3 * q + 2];
		if (a > m)
			m = a;
	}
	return sqrt(m);
}

static void gather(const struct dc_hess *H, const double *f, double *v)
{
	for (int q = 0; q < H->nfree; q++)
		for (int a = 0; a < 3; a++)
			v[3 * q + a] = f[3 * H->part[q] + a];
}

/* xt = x + alpha p on the free particles; the terms then move the particles
 * they hold over their surfaces (dc_model_trial: the ring's lip). */
static void trial(const struct dc_hess *H, const struct dc_model *m, const double *x,
                  const double *p, double alpha, double ftol, double *xt)
{
	memcpy(xt, x, 3 * (size_t)m->sheet->n * sizeof *xt);
	for (int q = 0; q < H->nfree; q++) {
		const int i = H->part[q];
		for (int a = 0; a < 3; a++)
			xt[3 * i + a] += alpha * p[3 * q + a];
	}
	dc_model_trial(m, H, x, p, alpha, ftol, xt);
}


void dc_newton_info(const struct dc_newton *w, struct dc_newton_info *info)
{
	const struct dc_hess *H = &w->H;
	memset(info, 0, sizeof *info);
	info->ndof = H->ncol;
	info->nnz_hessian = H->nnz;
	/* H: colp, rowi, val, base, isdiag, slots, dof/part; CHOLMOD's A */
	info->bytes_hessian = (double)H->nnz * (sizeof *H->rowi + sizeof *H->val) * 2.0 +
	                      (double)H->ncol * sizeof *H->colp * 2.0 +
	                      (double)H->nblock * (3.0 * sizeof *H->base + 1.0) +
	                      (double)H->n * 2.0 * sizeof(int);
	struct dc_chol_info ci;
	dc_chol_info(w->chol, &ci);
	info->nnz_factor = ci.nnz_factor;
	info->flops_factor = ci.flops_factor;
	info->bytes_factor = ci.bytes_factor;
	info->supernodal = ci.supernodal;
	info->ordering = ci.ordering;
	info->split = ci.split;
}

const struct dc_csc *dc_newton_matrix(const struct dc_newton *w)
{
	return &w->A;
}

int dc_newton_is_stable(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	hessian(w, m, x);
	return dc_chol_factor(w->chol, 0.0);
}

/* The state of one minimization (dc_newton_minimize) and its phases, each
 * of which says where the iteration goes next. */
struct state {
	struct dc_newton *w;
	const struct dc_model *m;
	const struct dc_newton_opts *o;
	struct dc_min_result *r;
	char *err;
	double *x;              /* the iterate (3n), its force w->f */
	double *p, *tmp;        /* ncol: the step, scratch */
	struct dc_energy e, et; /* at x, at the trial point w->xt */
	double res;             /* largest free force at x */
	double lam;             /* shift of the factor the step is solved with */
	int small;              /* res < ftol */
	int cg;                 /* this step by conjugate gradients on the factor held */
	int escapes;            /* along negative curvature so far */
	/* the last step was a shifted one that raised the residual (rising),
	 * that did not halve it (slow) */
	int rising, slow;
	/* fresh: the factor held is the Hessian's at x (this iteration's);
	 * reuse: the factor held, of an earlier x, may serve for the next step
	 * (a chord step), which the previous step's contraction decides;
	 * cg_off: this iterate factorizes, conjugate gradients or a step on an
	 * earlier factorization having failed on it; h_at_x: H is the Hessian
	 * at x (assembled once per iterate); newton: the step is as good as
	 * Newton's (the exact one, or conjugate gradients' on this Hessian),
	 * else a chord step */
	int fresh, reuse, cg_off, h_at_x, newton;
	/* of the last line search: the shortest trial step that brought a
	 * contact in (more particles in contact than at x; 0: none), and the
	 * residual of the full step's trial point (NAN: not evaluated) */
	double a_enter, res_full;
};

enum next { GO, AGAIN, STOP };  /* the next phase, the next iteration, the end */

/* The Hessian at x, assembled once per iterate. */
static void assemble(struct state *s)
{
	if (!s->h_at_x)
		hessian(s->w, s->m, s->x);
	s->h_at_x = 1;
}

/* The outcome and message of a failed factorization. */
static enum next factor_failed(struct state *s)
{
	char st[64];
	s->r->outcome = DC_MIN_SOLVER;
	dc_chol_status(s->w->chol, st, sizeof st);
	snprintf(s->err, DC_ERRLEN, "CHOLMOD factorization failed (%s)", st);
	return STOP;
}

/* The trial point (w->xt, its force w->ft, energy et) becomes the iterate
 * x (force w->f, energy e). */
static void take_trial(struct state *s)
{
	const size_t n3 = 3 * (size_t)s->m->sheet->n;
	memcpy(s->x, s->w->xt, n3 * sizeof *s->x);
	memcpy(s->w->f, s->w->ft, n3 * sizeof *s->x);
	s->e = s->et;
}

/* x is farther than max_travel from the starting point (if one is set). */
static int left_start(const struct state *s)
{
	return s->o->max_travel > 0.0 &&
	       dc_model_max_distance(s->m, s->x, s->w->x0) > s->o->max_travel;
}

/* The points x + t p along the direction in p (negcurv.h's dc_line). */
static int line_at(void *ctx, double t, double *energy, double *push)
{
	struct state *s = ctx;
	struct dc_newton *w = s->w;
	trial(&w->H, s->m, s->x, s->p, t, s->o->ftol, w->xt);
	if (eval(w, s->m, w->xt, w->ft, &s->et) != DC_OK)
		return -1;
	*energy = s->et.total;
	if (push) {
		gather(&w->H, w->ft, s->tmp);
		*push = dc_dot(w->H.ncol, s->tmp, s->p);
	}
	return 0;
}

/* An escape along negative curvature (counted by the caller) reached the
 * trial point: it becomes the iterate, whose Hessian is still to be
 * assembled and factorized. */
static void escaped(struct state *s)
{
	take_trial(s);
	s->res = dc_model_residual(s->m, s->w->f);
	s->fresh = s->h_at_x = s->reuse = 0;
}

/* The force is below ftol: converged, stable (1: H positive definite) or
 * not (0). */
static enum next converged(struct state *s, int stable)
{
	s->r->outcome = DC_MIN_CONVERGED;
	s->r->stable = stable;
	return STOP;
}

/* Not finite, or out of iterations: the end.  Else whether this step is
 * by conjugate gradients on the factor held, while it is of an unshifted
 * (positive definite) Hessian; convergence is only certified by a
 * factorization of the Hessian at x itself. */
static enum next check(struct state *s)
{
	const struct dc_chol *c = s->w->chol;
	if (!isfinite(s->res)) {
		s->r->outcome = DC_MIN_NAN;
		return STOP;
	}
	s->small = s->res < s->o->ftol;
	if (!s->small && s->r->iterations >= s->o->max_iter) {
		s->r->outcome = DC_MIN_MAXITER;
		return STOP;
	}
	s->cg = s->o->pcg_max > 0 && !s->small && !s->fresh && !s->cg_off &&
	        dc_chol_held(c) && dc_chol_shift(c) == 0.0;
	return GO;
}

/* The Hessian at x factorized (shifted as it needs: shift.h), unless the
 * step is on the factor held. */
static enum next factorize(struct state *s)
{
	struct dc_newton *w = s->w;
	if (!s->fresh && !s->cg && (s->small || !s->reuse || s->cg_off)) {
		assemble(s);
		if (dc_shift_factor(&w->shift, w->chol, &w->A, 0, &s->r->factorizations) < 0)
			return factor_failed(s);
		s->fresh = 1;
		s->cg_off = 0;
	}
	s->lam = dc_chol_shift(w->chol);
	return GO;
}

/* The force is below ftol.  With H positive definite: converged.  Else a
 * saddle (or a maximum): leave it downhill along negative curvature
 * (negcurv.h); where there is none the factor can resolve, or no move
 * lowers the energy, a marginal point: converged but not stable. */
static enum next saddle(struct state *s)
{
	struct dc_newton *w = s->w;
	struct dc_min_result *r = s->r;
	if (s->lam == 0.0)
		return converged(s, 1);
	double mu = dc_negcurv_direction(w->chol, &w->A, s->p, s->tmp, w->b, 0, &w->rng);
	dc_shift_far_below(&w->shift, mu, s->lam);
	if (!(mu < 0.0) || s->escapes >= MAX_ESCAPES || r->iterations >= s->o->max_iter)
		return converged(s, 0);
	gather(&w->H, w->f, s->tmp);
	const struct dc_line l = { line_at, s };
	int moved = dc_negcurv_leave(&l, s->p, s->tmp, w->H.ncol, max_disp(&w->H, s->p),
	                             s->o->max_step, s->e.total);
	s->escapes++;
	r->n_negcurv++;
	r->iterations++;
	if (!moved)
		return converged(s, 0);
	escaped(s);
	return AGAIN;
}

/* H indefinite here, away from equilibrium, and the last (shifted) step
 * did not halve the residual: the most negative curvature mu of H, by a
 * few solves with the shifted factor (from that step where it raised the
 * residual: mostly along the unstable mode then). */
static enum next unstable(struct state *s)
{
	struct dc_newton *w = s->w;
	struct dc_min_result *r = s->r;
	double mu = dc_negcurv_direction(w->chol, &w->A, s->p, s->tmp, w->b, s->rising, &w->rng);
	/* a shift far above |mu| makes the step a short gradient step along
	 * the unstable mode: the next shifted factorizations start at 2 |mu|
	 * (on the paper's thinnest sheet mu was -1e-9 to -3e-9 N/mm, the
	 * smallest shift of the sequence 1e-8 of the mean diagonal, 7.9e-7) */
	const int far = dc_shift_far_below(&w->shift, mu, s->lam);
	/* Where the residual grew, first along the direction of negative
	 * curvature as far as the force follows it.  The shifted step alone
	 * leaves such a region slowly: its component along the unstable mode
	 * grows by about 1 + |mu| / lam an iteration (1.27 measured at a snap
	 * of the default experiment, 15 iterations of 3 factorizations each). */
	if (mu < 0.0 && s->rising && s->escapes < MAX_ESCAPES) {
		gather(&w->H, w->f, s->tmp);
		const struct dc_line l = { line_at, s };
		if (dc_negcurv_escape(&l, s->p, s->tmp, w->H.ncol, max_disp(&w->H, s->p),
		                      s->o->max_step, s->e.total)) {
			s->escapes++;
			r->n_negcurv++;
			r->n_shifted++;
			r->iterations++;
			escaped(s);
			if (left_start(s)) {
				r->outcome = DC_MIN_TRAVEL;
				return STOP;
			}
			return AGAIN;
		}
	}
	/* else this step on H + 2 |mu| I */
	if (far) {
		if (dc_shift_factor(&w->shift, w->chol, &w->A, 1, &r->factorizations) < 0)
			return factor_failed(s);
		s->lam = dc_chol_shift(w->chol);
	}
	return GO;
}

/* The step p: by conjugate gradients on this Hessian (where they fail on
 * it, the next try factorizes), else by a solve with the factor held. */
static enum next direction(struct state *s)
{
	struct dc_newton *w = s->w;
	struct dc_min_result *r = s->r;
	const int nc = w->H.ncol;
	if (s->lam > 0.0)
		r->n_shifted++;
	int cg_ok = 0;
	if (s->cg) {
		assemble(s);
		if (!dc_chol_held(w->chol)) {
			/* the pattern changed with x: no factor to precondition */
			s->cg_off = 1;
			return AGAIN;
		}
		gather(&w->H, w->f, s->tmp);
		int its = 0, c = -1;
		if (w->cg || (w->cg = malloc(4 * (size_t)nc * sizeof *w->cg)))
			c = dc_pcg(w->chol, &w->A, s->tmp, s->p, s->o->pcg_max, PCG_TOL, w->cg, &its);
		r->n_cg += its;
		if (c < 0) {
			r->outcome = DC_MIN_SOLVER;
			snprintf(s->err, DC_ERRLEN, "conjugate gradients failed (a solve with "
			         "the factor held, or out of memory)");
			return STOP;
		}
		/* not converged, or no descent direction: factorize here */
		cg_ok = c == 1 && dc_dot(nc, s->tmp, s->p) > 0.0;
		if (!cg_ok) {
			s->cg_off = 1;
			return AGAIN;
		}
	}
	if (!s->fresh)
		r->n_reused++;
	if (!cg_ok) {
		gather(&w->H, w->f, w->b);
		if (dc_chol_solve(w->chol, w->b) < 0) {
			r->outcome = DC_MIN_SOLVER;
			char st[64];
			dc_chol_status(w->chol, st, sizeof st);
			snprintf(s->err, DC_ERRLEN, "CHOLMOD solve failed (%s)", st);
			return STOP;
		}
		memcpy(s->p, w->b, (size_t)nc * sizeof *s->p);
	}
	s->newton = s->fresh || cg_ok;
	return GO;
}

/* Backtracking on the energy (Armijo) from x along p (capped at max_step
 * already; slope: the force's component along it).  Near the minimum the
 * energy change of a step falls below the round-off of the energy sum
 * (each term carries an error of order eps times its own scale, whatever
 * the total), so there an unshifted full step is judged by the force
 * instead: it is accepted when it lowers the residual, which Newton's
 * quadratic convergence (and a chord step's contraction) guarantees.
 * Returns whether a step was accepted (w->xt then), its alpha and residual
 * in *alpha, *res_t. */
static int backtrack(struct state *s, double slope, double *alpha, double *res_t)
{
	struct dc_newton *w = s->w;
	*alpha = 1.0;
	*res_t = s->res;
	s->a_enter = 0.0;
	s->res_full = NAN;
	for (int ls = 0; ls < 40; ls++, *alpha *= 0.5) {
		trial(&w->H, s->m, s->x, s->p, *alpha, s->o->ftol, w->xt);
		if (eval(w, s->m, w->xt, w->ft, &s->et) != DC_OK) {
			if (!s->newton)
				return 0;
			continue;
		}
		double dE = s->et.total - s->e.total;
		*res_t = dc_model_residual(s->m, w->ft);
		if (s->et.n_contact > s->e.n_contact)
			s->a_enter = *alpha;
		if (ls == 0)
			s->res_full = *res_t;
		int armijo = dE <= -1e-4 * *alpha * slope;
		/* a chord step is taken whole, and only when it lowers the
		 * residual: one that does not says the earlier factorization no
		 * longer fits, so factorize here */
		if (!s->newton)
			return *res_t < s->res && (armijo || s->lam == 0.0);
		if (armijo || (ls == 0 && s->lam == 0.0 && *res_t < s->res))
			return 1;
	}
	return 0;
}

/* The trial point x + alpha p into w->xt (its force, energy; its residual
 * into *res_t): whether it may be taken, its energy no higher than x's
 * within the round-off of the two (dc_model_roundoff) and it doing what
 * it was chosen for (entry: a contact brought in; else the residual
 * lowered). */
static int take_within_roundoff(struct state *s, double alpha, int entry, double *res_t)
{
	struct dc_newton *w = s->w;
	trial(&w->H, s->m, s->x, s->p, alpha, s->o->ftol, w->xt);
	if (eval(w, s->m, w->xt, w->ft, &s->et) != DC_OK)
		return 0;
	*res_t = dc_model_residual(s->m, w->ft);
	if (entry ? !(s->et.n_contact > s->e.n_contact) : !(*res_t < s->res))
		return 0;
	const double tol = dc_model_roundoff(s->m, s->x, &s->e) +
	                   dc_model_roundoff(s->m, w->xt, &s->et);
	return s->et.total - s->e.total <= tol;
}

/* No step along p lowered the energy by Armijo's rule, on this iterate's
 * own factorization: where the energy cannot tell, a step that the force
 * or the contacts say helps.  Two cases, measured with support = indent
 * and a point indenter, where the in-plane translations are near-zero
 * modes (docs/model.md, "Rigid modes"):
 *
 * - the full step lowers the residual, but its energy change is below
 *   the round-off of the energy sum: judged by the force, as the
 *   unshifted full step is in backtrack, here whatever the shift (the
 *   near-zero modes make H indefinite by round-off: a shift of 3.2e-12
 *   on R_r = 4, h = 0.027, q0 = 0.15, where every dE of 40 halvings was
 *   round-off, 1e-17 to 1.5e-15 mJ against a bound of 9.3e-14, and the
 *   full step took the residual from 1.16e-8 to 1.4e-9 N);
 *
 * - a trial brought a contact in: a particle just out of the ring's
 *   reach, which the force presses into it, and which H therefore lacks
 *   (its contact stiffness).  The Newton step sends it into the ring as
 *   deep as the linear model goes; the trial stops it at the lip (the
 *   ring's trial, ring.c), a change of the step at first order, and what
 *   is left of the step is no descent direction: on Chaieb's sheet
 *   (R_r = 15, eps 0.005) the step's slope f . p = +1.8e-10 mJ, the trial
 *   path's -2.3e-10 mJ (its energy rising linearly in alpha down to the
 *   round-off), because the step was almost orthogonal to the force (cos
 *   2e-6: mostly along the translations) and the entering particle
 *   carried more than all of f . p (3.8e-5 N, the residual, times its
 *   1.1e-5 mm normal step).  Every iteration met the same particle out
 *   of reach.  The entry itself is the step that helps (an active-set
 *   step of projected Newton methods): the shortest trial that brought
 *   the contact in, and the next Hessian holds the contact.
 *
 * Returns whether a step was taken (w->xt then), its alpha and residual
 * in *alpha, *res_t, and in *entry whether it was the entry. */
static int fallback(struct state *s, double *alpha, double *res_t, int *entry)
{
	*entry = 0;
	if (s->res_full < s->res && take_within_roundoff(s, 1.0, 0, res_t)) {
		*alpha = 1.0;
		return 1;
	}
	if (s->a_enter > 0.0 && take_within_roundoff(s, s->a_enter, 1, res_t)) {
		*alpha = s->a_enter;
		*entry = 1;
		return 1;
	}
	return 0;
}

/* The step p capped at max_step for any particle, backtracked, and taken:
 * the iterate moves, and what the step did decides the next. */
static enum next line_search(struct state *s)
{
	struct dc_newton *w = s->w;
	const struct dc_newton_opts *o = s->o;
	const int nc = w->H.ncol;
	double md = max_disp(&w->H, s->p);
	if (md > o->max_step)
		for (int k = 0; k < nc; k++)
			s->p[k] *= o->max_step / md;
	gather(&w->H, w->f, s->tmp);
	double alpha, res_t;
	int accepted = backtrack(s, dc_dot(nc, s->tmp, s->p), &alpha, &res_t);
	s->r->iterations++;
	int entered = 0;
	if (!accepted) {
		/* on an earlier factorization: factorize here */
		if (!s->fresh) {
			s->reuse = 0;
			s->cg_off = 1;
			return AGAIN;
		}
		if (!fallback(s, &alpha, &res_t, &entered)) {
			s->r->outcome = DC_MIN_STALLED;
			return STOP;
		}
	}
	take_trial(s);
	s->h_at_x = 0;
	if (left_start(s)) {
		s->r->outcome = DC_MIN_TRAVEL;
		return STOP;
	}
	/* keep the factorization for the next step only while a full step
	 * contracts the residual fast enough to beat a new one */
	s->reuse = o->reuse && alpha == 1.0 && res_t <= o->reuse_rate * s->res;
	/* an entry is no step of the shifted model: it says nothing of it */
	s->rising = !entered && s->lam > 0.0 && res_t > s->res;
	s->slow = !entered && s->lam > 0.0 && res_t > 0.5 * s->res;
	s->fresh = 0;
	s->res = res_t;
	return AGAIN;
}

/* One Newton iteration, phase by phase. */
static enum next iterate(struct state *s)
{
	enum next n = check(s);
	if (n == GO)
		n = factorize(s);
	if (n == GO && s->small)
		n = saddle(s);
	if (n == GO && s->fresh && s->lam > 0.0 && s->slow)
		n = unstable(s);
	if (n == GO)
		n = direction(s);
	if (n == GO)
		n = line_search(s);
	return n;
}

int dc_newton_minimize(struct dc_newton *w, const struct dc_model *m, double *x,
                       const struct dc_newton_opts *o, struct dc_min_result *r,
                       char *err)
{
	const int nc = w->H.ncol;
	memset(r, 0, sizeof *r);
	r->stable = -1;
	follow_pattern(w, m, x, 1);
	struct state s = { .w = w, .m = m, .o = o, .r = r, .err = err, .x = x,
	                   .reuse = o->reuse && dc_chol_held(w->chol) };
	s.p = malloc((size_t)nc * sizeof *s.p);
	s.tmp = malloc((size_t)nc * sizeof *s.tmp);
	if (!s.p || !s.tmp) {
		free(s.p);
		free(s.tmp);
		snprintf(err, DC_ERRLEN, "out of memory in the Newton solver");
		return DC_ENOMEM;
	}
	memset(&w->t, 0, sizeof w->t);
	const struct dc_chol_tally t0 = tally(w);
	if (o->max_travel > 0.0)
		memcpy(w->x0, x, 3 * (size_t)m->sheet->n * sizeof *x);
	if (eval(w, m, x, w->f, &s.e) != DC_OK) {
		r->outcome = DC_MIN_NAN;
	} else {
		s.res = dc_model_residual(m, w->f);
		while (iterate(&s) != STOP)
			;
	}
	const struct dc_chol_tally t1 = tally(w);
	w->t.factor = t1.factor - t0.factor;
	w->t.solve = t1.solve - t0.solve;
	w->t.n_solve = t1.n_solve - t0.n_solve;
	r->residual = dc_model_residual(m, w->f);
	r->energy = s.e.total;
	r->t = w->t;
	free(s.p);
	free(s.tmp);
	return DC_OK;
}
