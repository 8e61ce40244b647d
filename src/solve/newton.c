/* Newton's method on the sparse Hessian, factorized with CHOLMOD.
 *
 * Each iteration factorizes H (or H + lambda I when H is not positive
 * definite, lambda grown tenfold from a small multiple of the mean diagonal
 * until the factorization succeeds), solves for the step, caps the largest
 * particle displacement, and backtracks on the energy (Armijo).  Converged
 * means: largest free force below ftol AND H positive definite there.  A
 * point with small force and an indefinite H is a saddle; the solver leaves
 * it along the direction of most negative curvature (inverse iteration on
 * the shifted factor) and goes on.  The symbolic analysis is done once in
 * dc_newton_create and reused by every factorization. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "core/parallel.h"
#include "dcone/minimize.h"

struct dc_newton {
	struct dc_hess H;
	cholmod_common cm;
	cholmod_sparse *A;
	cholmod_factor *L;
	cholmod_dense *b, *X, *Y, *E;
	double *f, *xt, *ft;    /* 3n */
	double *x0;             /* 3n: the starting point (max_travel) */
	double lam_last;        /* last shift that worked (0 if none needed) */
	int have_factor;        /* L holds a positive definite factorization */
	double lam_factor;      /* of H + lam_factor I */
	struct dc_newton_times t;  /* of the current minimization */
	unsigned long rng;      /* for the inverse-iteration start vector */
};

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
	cholmod_start(&w->cm);
	w->cm.quick_return_if_not_posdef = 1;
	w->cm.print = 0;
	const struct dc_hess *H = &w->H;
	w->A = cholmod_allocate_sparse((size_t)H->ncol, (size_t)H->ncol, (size_t)H->nnz,
	                               1, 1, 1, CHOLMOD_REAL, &w->cm);
	size_t n3 = 3 * (size_t)m->sheet->n;
	w->f = malloc(n3 * sizeof *w->f);
	w->xt = malloc(n3 * sizeof *w->xt);
	w->ft = malloc(n3 * sizeof *w->ft);
	w->x0 = malloc(n3 * sizeof *w->x0);
	w->b = cholmod_zeros((size_t)H->ncol, 1, CHOLMOD_REAL, &w->cm);
	if (!w->A || !w->f || !w->xt || !w->ft || !w->x0 || !w->b) {
		dc_newton_destroy(w);
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	int *Ap = w->A->p, *Ai = w->A->i;
	for (int c = 0; c <= H->ncol; c++)
		Ap[c] = (int)H->colp[c];
	for (long k = 0; k < H->nnz; k++)
		Ai[k] = H->rowi[k];
	struct dc_par_saved lv = dc_par_serial_begin();
	/* METIS nested dissection: on the default sheet (15,138 free dofs) it
	 * gives L 2.70e6 nonzeros and 0.71 GFlop per factorization, against
	 * 3.02e6 and 1.03 GFlop with CHOLMOD's default choice (AMD), and a
	 * factorization 28 % faster (55 against 76 ms CPU, supernodal; the
	 * simplicial factorization takes 280-440 ms).  A CHOLMOD built without
	 * METIS falls back to its default. */
	w->cm.nmethods = 1;
	w->cm.method[0].ordering = CHOLMOD_METIS;
	/* Relaxed amalgamation coarser than CHOLMOD's default (nrelax 4, 16,
	 * 48; zrelax 0.8, 0.1, 0.05): bigger supernodes with a few explicit
	 * zeros, which the dense kernels run faster than they cost.  Measured
	 * on eps 0 -> 0.35 of the default experiment (955 factorizations, the
	 * same iterates, forces within 1.5e-13): factorizations 60.0-60.2 s ->
	 * 51.2-52.7 s; the factor takes 5,235 B per particle against 4,579.
	 * Coarser still (16, 64, 256; 0.9, 0.5, 0.2) was slower. */
	w->cm.nrelax[0] = 8;
	w->cm.nrelax[1] = 32;
	w->cm.nrelax[2] = 96;
	w->cm.zrelax[0] = 0.9;
	w->cm.zrelax[1] = 0.3;
	w->cm.zrelax[2] = 0.1;
	w->L = cholmod_analyze(w->A, &w->cm);
	if (!w->L) {
		w->cm.nmethods = 0;
		w->L = cholmod_analyze(w->A, &w->cm);
	}
	dc_par_serial_end(lv);
	if (!w->L) {
		dc_newton_destroy(w);
		snprintf(err, DC_ERRLEN, "CHOLMOD could not analyse the Hessian pattern (status %d)",
		         w->cm.status);
		return DC_ESOLVER;
	}
	w->rng = 88172645463325252UL;
	*wp = w;
	return DC_OK;
}

void dc_newton_destroy(struct dc_newton *w)
{
	if (!w)
		return;
	cholmod_free_factor(&w->L, &w->cm);
	cholmod_free_sparse(&w->A, &w->cm);
	cholmod_free_dense(&w->b, &w->cm);
	cholmod_free_dense(&w->X, &w->cm);
	cholmod_free_dense(&w->Y, &w->cm);
	cholmod_free_dense(&w->E, &w->cm);
	cholmod_finish(&w->cm);
	dc_hess_free(&w->H);
	free(w->f);
	free(w->xt);
	free(w->ft);
	free(w->x0);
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

/* dc_model_hessian into w->H, timed. */
static void hessian(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	double t0 = dc_now_seconds();
	dc_model_hessian(m, x, &w->H);
	w->t.hessian += dc_now_seconds() - t0;
	w->t.n_hessian++;
}

/* Factorizes H + lam I.  1: positive definite, 0: not, -1: failure. */
static int factor(struct dc_newton *w, double lam)
{
	double beta[2] = { lam, 0.0 };
	double t0 = dc_now_seconds();
	memcpy(w->A->x, w->H.val, (size_t)w->H.nnz * sizeof(double));
	struct dc_par_saved lv = dc_par_serial_begin();
	int ok = cholmod_factorize_p(w->A, beta, NULL, 0, w->L, &w->cm);
	dc_par_serial_end(lv);
	w->t.factor += dc_now_seconds() - t0;
	w->have_factor = 0;
	if (w->cm.status == CHOLMOD_NOT_POSDEF)
		return 0;
	if (!ok || w->cm.status < CHOLMOD_OK)
		return -1;
	w->have_factor = w->L->minor == w->L->n;
	w->lam_factor = lam;
	return w->have_factor;
}

static double mean_diag(const struct dc_hess *H)
{
	double s = 0.0;
	for (int q = 0; q < H->nfree; q++)
		for (int c = 0; c < 3; c++)
			s += fabs(H->val[H->base[3 * H->diag_blk[q] + c] + c]);
	return s / (3.0 * H->nfree);
}

/* Factorizes H (assembled), shifting if needed; returns the shift used in
 * *lam, 1 on success, -1 on solver failure. */
static int factor_shifted(struct dc_newton *w, double *lam, int *nfact)
{
	int pd = factor(w, 0.0);
	(*nfact)++;
	if (pd < 0)
		return -1;
	if (pd == 1) {
		*lam = 0.0;
		w->lam_last *= 0.1;
		return 1;
	}
	double d = mean_diag(&w->H);
	double l = fmax(w->lam_last * 0.1, 1e-8 * d);
	for (int tries = 0; tries < 40; tries++, l *= 10.0) {
		pd = factor(w, l);
		(*nfact)++;
		if (pd < 0)
			return -1;
		if (pd == 1) {
			*lam = l;
			w->lam_last = l;
			return 1;
		}
	}
	return -1;
}

/* b = (H + lam I)^-1 b, in place, with the current factor. */
static int solve(struct dc_newton *w)
{
	double t0 = dc_now_seconds();
	struct dc_par_saved lv = dc_par_serial_begin();
	int ok = cholmod_solve2(CHOLMOD_A, w->L, w->b, NULL, &w->X, NULL, &w->Y, &w->E, &w->cm);
	dc_par_serial_end(lv);
	if (ok)
		memcpy(w->b->x, w->X->x, (size_t)w->H.ncol * sizeof(double));
	w->t.solve += dc_now_seconds() - t0;
	w->t.n_solve++;
	return ok ? 0 : -1;
}

/* y = H v with H the assembled (unshifted) upper-triangle matrix. */
static void hmul(const struct dc_hess *H, const double *v, double *y)
{
	memset(y, 0, (size_t)H->ncol * sizeof *y);
	for (int c = 0; c < H->ncol; c++)
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++) {
			int r = H->rowi[k];
			y[r] += H->val[k] * v[c];
			if (r != c)
				y[c] += H->val[k] * v[r];
		}
}

static double urand(unsigned long *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 7;
	*s ^= *s << 17;
	return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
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

/* xt = x + alpha p on the free particles; a particle in contact with the
 * ring at x moves over the lip instead (dc_ring_normal, forces.h): its distance
 * from the ring's centre-line changes by the normal part of alpha p, as
 * in the linear model, and its tangential part follows the surface. */
static void trial(const struct dc_hess *H, const struct dc_model *m, const double *x,
                  const double *p, double alpha, double *xt)
{
	memcpy(xt, x, 3 * (size_t)m->sheet->n * sizeof *xt);
	for (int q = 0; q < H->nfree; q++) {
		const int i = H->part[q];
		for (int a = 0; a < 3; a++)
			xt[3 * i + a] += alpha * p[3 * q + a];
		double dist, nv[3];
		if (m->ring && dc_ring_normal(m->ring, x + 3 * i, &dist, nv)) {
			double dn = alpha * (nv[0] * p[3 * q] + nv[1] * p[3 * q + 1] +
			                     nv[2] * p[3 * q + 2]);
			dc_ring_place(m->ring, xt + 3 * i, dist + dn);
		}
	}
}

/* Direction of most negative curvature of H, by inverse iteration with the
 * current (shifted, positive definite) factor.  Returns the Rayleigh
 * quotient of H; the direction is left in dir. */
static double neg_curvature(struct dc_newton *w, double *dir, double *tmp)
{
	const int nc = w->H.ncol;
	double *b = w->b->x;
	for (int k = 0; k < nc; k++)
		b[k] = urand(&w->rng);
	for (int it = 0; it < 40; it++) {
		double nrm = 0.0;
		for (int k = 0; k < nc; k++)
			nrm += b[k] * b[k];
		nrm = sqrt(nrm);
		for (int k = 0; k < nc; k++)
			b[k] /= nrm;
		if (solve(w) < 0)
			return 0.0;
	}
	double nrm = 0.0;
	for (int k = 0; k < nc; k++)
		nrm += b[k] * b[k];
	nrm = sqrt(nrm);
	for (int k = 0; k < nc; k++)
		dir[k] = b[k] / nrm;
	hmul(&w->H, dir, tmp);
	double mu = 0.0;
	for (int k = 0; k < nc; k++)
		mu += dir[k] * tmp[k];
	return mu;
}

void dc_newton_info(const struct dc_newton *w, struct dc_newton_info *info)
{
	const struct dc_hess *H = &w->H;
	const cholmod_factor *L = w->L;
	memset(info, 0, sizeof *info);
	info->ndof = H->ncol;
	info->nnz_hessian = H->nnz;
	info->nnz_factor = w->cm.lnz;
	info->flops_factor = w->cm.fl;
	/* H: colp, rowi, val, base, isdiag, slots, dof/part; CHOLMOD's A */
	info->bytes_hessian = (double)H->nnz * (sizeof *H->rowi + sizeof *H->val) * 2.0 +
	                      (double)H->ncol * sizeof *H->colp * 2.0 +
	                      (double)H->nblock * (3.0 * sizeof *H->base + 1.0) +
	                      (double)H->n * 2.0 * sizeof(int);
	if (L->is_super)
		info->bytes_factor = (double)L->xsize * sizeof(double) +
		                     (double)L->ssize * sizeof(int) +
		                     (double)L->nsuper * 4.0 * sizeof(int);
	else
		info->bytes_factor = w->cm.lnz * (sizeof(double) + sizeof(int)) +
		                     (double)L->n * 4.0 * sizeof(int);
	info->supernodal = L->is_super;
	info->ordering = L->ordering;
}

int dc_newton_is_stable(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	hessian(w, m, x);
	return factor(w, 0.0);
}

int dc_newton_minimize(struct dc_newton *w, const struct dc_model *m, double *x,
                       const struct dc_newton_opts *o, struct dc_min_result *r,
                       char *err)
{
	const int n = m->sheet->n;
	const int nc = w->H.ncol;
	struct dc_hess *H = &w->H;
	memset(r, 0, sizeof *r);
	r->stable = -1;
	double *p = malloc((size_t)nc * sizeof *p);
	double *tmp = malloc((size_t)nc * sizeof *tmp);
	if (!p || !tmp) {
		free(p);
		free(tmp);
		snprintf(err, DC_ERRLEN, "out of memory in the Newton solver");
		return DC_ENOMEM;
	}
	struct dc_energy e, et;
	int escapes = 0;
	/* fresh: w->L is the factorization of the Hessian at x (this
	 * iteration's); reuse: w->L, of an earlier x, may serve for the next
	 * step (a chord step), which the previous step's contraction decides */
	int fresh = 0, reuse = o->reuse && w->have_factor;
	memset(&w->t, 0, sizeof w->t);
	if (o->max_travel > 0.0)
		memcpy(w->x0, x, 3 * (size_t)n * sizeof *x);
	if (eval(w, m, x, w->f, &e) != DC_OK) {
		r->outcome = DC_MIN_NAN;
		goto done;
	}
	double res = dc_model_residual(m, w->f);
	for (;;) {
		if (!isfinite(res)) {
			r->outcome = DC_MIN_NAN;
			break;
		}
		int small = res < o->ftol;
		if (!small && r->iterations >= o->max_iter) {
			r->outcome = DC_MIN_MAXITER;
			break;
		}
		/* convergence is only certified by the Hessian at x itself */
		if (!fresh && (small || !reuse)) {
			hessian(w, m, x);
			double lam = 0.0;
			if (factor_shifted(w, &lam, &r->factorizations) < 0) {
				r->outcome = DC_MIN_SOLVER;
				snprintf(err, DC_ERRLEN, "CHOLMOD factorization failed (status %d)",
				         w->cm.status);
				break;
			}
			fresh = 1;
		}
		const double lam = w->lam_factor;
		if (small) {
			if (lam == 0.0) {
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 1;
				break;
			}
			/* a saddle (or a maximum): leave it downhill */
			double mu = neg_curvature(w, p, tmp);
			if (!(mu < 0.0) || escapes >= 20 || r->iterations >= o->max_iter) {
				/* no negative curvature the factor can resolve: a
				 * marginal point; report it converged but not stable */
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 0;
				break;
			}
			gather(H, w->f, tmp);
			double fv = 0.0;
			for (int k = 0; k < nc; k++)
				fv += tmp[k] * p[k];
			if (fv < 0)
				for (int k = 0; k < nc; k++)
					p[k] = -p[k];
			double md = max_disp(H, p);
			int moved = 0;
			for (double step = o->max_step; step > 1e-6 * o->max_step; step *= 0.5) {
				for (int sgn = 1; sgn >= -1 && !moved; sgn -= 2) {
					trial(H, m, x, p, sgn * step / md, w->xt);
					if (eval(w, m, w->xt, w->ft, &et) == DC_OK &&
					    et.total < e.total - 1e-12 * fabs(e.total))
						moved = 1;
				}
				if (moved)
					break;
			}
			escapes++;
			r->n_negcurv++;
			r->iterations++;
			if (!moved) {
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 0;
				break;
			}
			memcpy(x, w->xt, 3 * (size_t)n * sizeof *x);
			memcpy(w->f, w->ft, 3 * (size_t)n * sizeof *x);
			e = et;
			res = dc_model_residual(m, w->f);
			fresh = 0;
			reuse = 0;
			continue;
		}
		if (lam > 0.0)
			r->n_shifted++;
		if (!fresh)
			r->n_reused++;
		gather(H, w->f, w->b->x);
		if (solve(w) < 0) {
			r->outcome = DC_MIN_SOLVER;
			snprintf(err, DC_ERRLEN, "CHOLMOD solve failed (status %d)", w->cm.status);
			break;
		}
		memcpy(p, w->b->x, (size_t)nc * sizeof *p);
		double md = max_disp(H, p);
		if (md > o->max_step)
			for (int k = 0; k < nc; k++)
				p[k] *= o->max_step / md;
		gather(H, w->f, tmp);
		double slope = 0.0;
		for (int k = 0; k < nc; k++)
			slope += tmp[k] * p[k];
		/* Backtracking on the energy (Armijo).  Near the minimum the energy
		 * change of a step falls below the round-off of the energy sum
		 * (each term carries an error of order eps times its own scale,
		 * whatever the total), so there an unshifted full step is judged
		 * by the force instead: it is accepted when it lowers the
		 * residual, which Newton's quadratic convergence (and a chord
		 * step's contraction) guarantees. */
		double alpha = 1.0, res_t = res;
		int accepted = 0;
		for (int ls = 0; ls < 40; ls++, alpha *= 0.5) {
			trial(H, m, x, p, alpha, w->xt);
			if (eval(w, m, w->xt, w->ft, &et) != DC_OK) {
				if (!fresh)
					break;
				continue;
			}
			double dE = et.total - e.total;
			res_t = dc_model_residual(m, w->ft);
			int armijo = dE <= -1e-4 * alpha * slope;
			if (!fresh) {
				/* a chord step is taken whole, and only when it lowers
				 * the residual: one that does not says the earlier
				 * factorization no longer fits, so factorize here */
				accepted = res_t < res && (armijo || lam == 0.0);
				break;
			}
			if (armijo || (ls == 0 && lam == 0.0 && res_t < res)) {
				accepted = 1;
				break;
			}
		}
		r->iterations++;
		if (!accepted) {
			if (!fresh) {
				reuse = 0;
				continue;
			}
			r->outcome = DC_MIN_STALLED;
			break;
		}
		memcpy(x, w->xt, 3 * (size_t)n * sizeof *x);
		memcpy(w->f, w->ft, 3 * (size_t)n * sizeof *x);
		e = et;
		if (o->max_travel > 0.0 && dc_model_max_distance(m, x, w->x0) > o->max_travel) {
			r->outcome = DC_MIN_TRAVEL;
			break;
		}
		/* keep the factorization for the next step only while a full
		 * step contracts the residual fast enough to beat a new one */
		reuse = o->reuse && alpha == 1.0 && res_t <= o->reuse_rate * res;
		fresh = 0;
		res = res_t;
	}
done:
	r->residual = dc_model_residual(m, w->f);
	r->energy = e.total;
	r->t = w->t;
	free(p);
	free(tmp);
	return DC_OK;
}
