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
 * iterate first moves along it as far as the force follows.  The symbolic
 * analysis is done once in dc_newton_create and reused by every
 * factorization. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "core/parallel.h"
#include "core/rng.h"
#include "dcone/minimize.h"
#include "solve/split.h"

/* One CHOLMOD factorization of the whole Hessian, with its own common so
 * that two can run at once, one per thread. */
struct whole {
	cholmod_common cm;
	cholmod_sparse *A;
	cholmod_factor *L;
	cholmod_dense *X, *Y, *E;
};

struct dc_newton {
	struct dc_hess H;
	cholmod_common cm;      /* for b */
	cholmod_dense *b;
	struct whole wh[2];     /* wh[0]: without the split; both: a pair (below) */
	int nwhole;             /* 0, 1 or 2 of wh in use */
	struct dc_split *split; /* two domains on two threads (split.h), or NULL */
	int holder;             /* the positive definite factor: 0, 1 (wh), 2 (split) */
	double *f, *xt, *ft;    /* 3n */
	double *x0;             /* 3n: the starting point (max_travel) */
	double lam_last;        /* last shift that worked (0 if none needed) */
	double mu_neg;          /* -(most negative curvature) last measured at an
	                           indefinite iterate; 0 once H is positive
	                           definite again */
	int prev_shifted;       /* the last factorization needed a shift */
	int have_factor;        /* a positive definite factorization is held */
	double lam_factor;      /* of H + lam_factor I */
	struct dc_newton_times t;  /* of the current minimization */
	unsigned long rng;      /* for the inverse-iteration start vector */
	int threads;            /* the model's threads */
	double *cg;             /* 3 ncol: conjugate gradients' r, d, q (on first use) */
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

/* An indefinite iterate whose most negative curvature mu is below MU_SHIFT
 * times the shift the sequence found is refactorized at 2 |mu| (below).
 * Measured: at the snaps of the default experiment lam / |mu| is about 5,
 * and a shift of 2 |mu| there (MU_SHIFT 0.1) changed where two of them
 * landed and cost 538 iterations over eps 0 -> 0.3 instead of 446; on the
 * paper's thinnest sheet it is about 400. */
#define MU_SHIFT 0.01

/* Two threads factorize the Hessian as two domains and their separator
 * (split.h) from this many free particles on.  The default sheet (5,046
 * free particles) splits into 2 x 7,419 dofs and a separator of 300:
 * docs/performance.md, "Two domains on two threads". */
enum { SPLIT_MIN_FREE = 2000 };

/* With the split, the shifts that are likely to fail (below) are tried two
 * at a time as whole factorizations, one per thread: a failed whole
 * factorization stops at its first non-positive pivot, a failed split one
 * waits for the other domain.  Only while two whole factors fit in this
 * many bytes. */
#define PAIR_MAX_BYTES 2e9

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

static void whole_free(struct whole *h)
{
	cholmod_free_factor(&h->L, &h->cm);
	cholmod_free_sparse(&h->A, &h->cm);
	cholmod_free_dense(&h->X, &h->cm);
	cholmod_free_dense(&h->Y, &h->cm);
	cholmod_free_dense(&h->E, &h->cm);
	cholmod_finish(&h->cm);
}

/* The whole Hessian's pattern and its symbolic analysis, in h. */
static int whole_init(struct whole *h, const struct dc_hess *H, char *err)
{
	cholmod_start(&h->cm);
	dc_cholmod_settings(&h->cm);
	h->A = cholmod_allocate_sparse((size_t)H->ncol, (size_t)H->ncol, (size_t)H->nnz,
	                               1, 1, 1, CHOLMOD_REAL, &h->cm);
	if (!h->A) {
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	int *Ap = h->A->p, *Ai = h->A->i;
	for (int c = 0; c <= H->ncol; c++)
		Ap[c] = (int)H->colp[c];
	for (long k = 0; k < H->nnz; k++)
		Ai[k] = H->rowi[k];
	struct dc_par_saved lv = dc_par_serial_begin();
	h->L = cholmod_analyze(h->A, &h->cm);
	if (!h->L) {
		/* a CHOLMOD built without METIS: its default choice */
		h->cm.nmethods = 0;
		h->L = cholmod_analyze(h->A, &h->cm);
	}
	dc_par_serial_end(lv);
	if (!h->L) {
		snprintf(err, DC_ERRLEN, "CHOLMOD could not analyse the Hessian pattern (status %d)",
		         h->cm.status);
		return DC_ESOLVER;
	}
	return DC_OK;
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
	const struct dc_hess *H = &w->H;
	size_t n3 = 3 * (size_t)m->sheet->n;
	w->f = malloc(n3 * sizeof *w->f);
	w->xt = malloc(n3 * sizeof *w->xt);
	w->ft = malloc(n3 * sizeof *w->ft);
	w->x0 = malloc(n3 * sizeof *w->x0);
	w->b = cholmod_zeros((size_t)H->ncol, 1, CHOLMOD_REAL, &w->cm);
	if (!w->f || !w->xt || !w->ft || !w->x0 || !w->b) {
		dc_newton_destroy(w);
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	w->rng = 88172645463325252UL;
	w->threads = dc_model_eval_threads(m);
	if (w->threads >= 2 && H->nfree >= SPLIT_MIN_FREE) {
		/* a sheet that cannot be split is factorized whole */
		char e2[DC_ERRLEN];
		rc = dc_split_create(&w->split, H, e2);
		if (rc == DC_ENOMEM) {
			dc_newton_destroy(w);
			snprintf(err, DC_ERRLEN, "%s", e2);
			return rc;
		}
	}
	w->nwhole = 1;
	rc = whole_init(&w->wh[0], H, err);
	if (rc == DC_OK && w->split) {
		if (2.0 * dc_cholmod_factor_bytes(w->wh[0].L, w->wh[0].cm.lnz) <= PAIR_MAX_BYTES) {
			w->nwhole = 2;
			rc = whole_init(&w->wh[1], H, err);
		} else {
			whole_free(&w->wh[0]);
			memset(&w->wh[0], 0, sizeof w->wh[0]);
			w->nwhole = 0;
		}
	}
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
	dc_split_destroy(w->split);
	for (int k = 0; k < w->nwhole; k++)
		whole_free(&w->wh[k]);
	cholmod_free_dense(&w->b, &w->cm);
	cholmod_finish(&w->cm);
	dc_hess_free(&w->H);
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

/* dc_model_hessian into w->H, timed. */
static void hessian(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	double t0 = dc_now_seconds();
	dc_model_hessian(m, x, &w->H);
	w->t.hessian += dc_now_seconds() - t0;
	w->t.n_hessian++;
}

/* Factorizes H + lam I into wh[k] on the calling thread.  1: positive
 * definite, 0: not, -1: failure. */
static int whole_factor(struct whole *h, const struct dc_hess *H, double lam)
{
	double beta[2] = { lam, 0.0 };
	memcpy(h->A->x, H->val, (size_t)H->nnz * sizeof(double));
	int ok = cholmod_factorize_p(h->A, beta, NULL, 0, h->L, &h->cm);
	if (h->cm.status == CHOLMOD_NOT_POSDEF)
		return 0;
	if (!ok || h->cm.status < CHOLMOD_OK)
		return -1;
	return h->L->minor == h->L->n;
}

/* Factorizes H + lam I (the split if there is one).  1: positive definite,
 * 0: not, -1: failure. */
static int factor(struct dc_newton *w, double lam)
{
	double t0 = dc_now_seconds();
	int pd;
	if (w->split) {
		pd = dc_split_factor(w->split, w->H.val, lam, w->threads);
		w->holder = 2;
	} else {
		struct dc_par_saved lv = dc_par_serial_begin();
		pd = whole_factor(&w->wh[0], &w->H, lam);
		dc_par_serial_end(lv);
		w->holder = 0;
	}
	w->t.factor += dc_now_seconds() - t0;
	w->have_factor = pd == 1;
	w->lam_factor = lam;
	return pd;
}

/* Factorizes H + la I and H + lb I at once, one whole factorization per
 * thread; pd[0], pd[1] as factor's.  The positive definite one of la
 * first, else of lb, is then the factor held. */
static void factor_pair(struct dc_newton *w, double la, double lb, int pd[2])
{
	double t0 = dc_now_seconds();
	struct dc_par_saved lv = dc_par_pair_begin();
#pragma omp parallel for num_threads(2) schedule(static, 1)
	for (int k = 0; k < 2; k++)
		pd[k] = whole_factor(&w->wh[k], &w->H, k ? lb : la);
	dc_par_pair_end(lv);
	w->t.factor += dc_now_seconds() - t0;
	w->have_factor = pd[0] == 1 || pd[1] == 1;
	w->holder = pd[0] == 1 ? 0 : 1;
	w->lam_factor = pd[0] == 1 ? la : lb;
}

static double mean_diag(const struct dc_hess *H)
{
	double s = 0.0;
	for (int q = 0; q < H->nfree; q++)
		for (int c = 0; c < 3; c++)
			s += fabs(H->val[H->base[3 * H->diag_blk[q] + c] + c]);
	return s / (3.0 * H->nfree);
}

/* Factorizes H (assembled), shifting if needed: the shifts tried are 0
 * (not if skip0), then l, 10 l, 100 l, ... (l = 2 mu_neg where a small
 * negative curvature was measured since H was last positive definite,
 * else max(lam_last / 10, 1e-8 of the mean diagonal)), and the first
 * positive definite one is taken.  Returns it in *lam, 1 on success, -1 on
 * solver failure.
 *
 * With a pair of whole factors (two threads, the split), two consecutive
 * shifts of that sequence are tried at once where the first is likely to
 * fail, and the first positive definite of the two is taken: the shift
 * one at a time would take.  Likely to fail, measured on eps 0 -> 0.35 of
 * the default experiment: the shift 0 after a factorization that needed a
 * shift (95 of 128 failed; after one that did not, 33 of 735), and the
 * first shift l (92 of 122). */
static int factor_shifted(struct dc_newton *w, double *lam, int *nfact, int skip0)
{
	enum { NSHIFT = 41 };
	double shift[NSHIFT];
	shift[0] = 0.0;
	shift[1] = w->mu_neg > 0.0 ? 2.0 * w->mu_neg
	                           : fmax(w->lam_last * 0.1, 1e-8 * mean_diag(&w->H));
	for (int k = 2; k < NSHIFT; k++)
		shift[k] = shift[k - 1] * 10.0;
	int pd = 0;
	for (int k = skip0 ? 1 : 0; k < NSHIFT && pd != 1;) {
		if (w->nwhole == 2 && k + 1 < NSHIFT && (k == 0 ? w->prev_shifted : k == 1)) {
			int p2[2];
			factor_pair(w, shift[k], shift[k + 1], p2);
			*nfact += 2;
			if (p2[0] < 0 || p2[1] < 0)
				return -1;
			pd = p2[0] == 1 || p2[1] == 1;
			k += 2;
		} else {
			pd = factor(w, shift[k]);
			(*nfact)++;
			if (pd < 0)
				return -1;
			k++;
		}
	}
	if (pd != 1)
		return -1;
	*lam = w->lam_factor;
	if (*lam == 0.0) {
		w->lam_last *= 0.1;
		w->mu_neg = 0.0;
	} else {
		w->lam_last = *lam;
	}
	w->prev_shifted = *lam > 0.0;
	return 1;
}

/* b = (H + lam I)^-1 b, in place, with the factor held. */
static int solve(struct dc_newton *w)
{
	double t0 = dc_now_seconds();
	int rc;
	if (w->holder == 2) {
		rc = dc_split_solve(w->split, w->b->x, w->threads);
	} else {
		struct whole *h = &w->wh[w->holder];
		struct dc_par_saved lv = dc_par_serial_begin();
		int ok = cholmod_solve2(CHOLMOD_A, h->L, w->b, NULL, &h->X, NULL, &h->Y, &h->E,
		                        &h->cm);
		dc_par_serial_end(lv);
		if (ok)
			memcpy(w->b->x, h->X->x, (size_t)w->H.ncol * sizeof(double));
		rc = ok ? 0 : -1;
	}
	w->t.solve += dc_now_seconds() - t0;
	w->t.n_solve++;
	return rc;
}

/* Which factorization failed and CHOLMOD's status there, for a message. */
static void solver_status(const struct dc_newton *w, char *buf, size_t len)
{
	if (w->holder == 2)
		snprintf(buf, len, "the two-domain factorization");
	else
		snprintf(buf, len, "status %d", w->wh[w->holder].cm.status);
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

static double dot(int n, const double *a, const double *b)
{
	double s = 0.0;
	for (int k = 0; k < n; k++)
		s += a[k] * b[k];
	return s;
}

/* Conjugate gradients on H p = g, H the Hessian assembled at this iterate
 * (unshifted), preconditioned by the factor held: of an earlier iterate's
 * Hessian, unshifted.  *its gets the iterations.  1: |H p - g| <= PCG_TOL
 * |g| within maxit iterations; 0: not (maxit reached, or a direction of
 * non-positive curvature met: H is not positive definite there, or
 * nearly not); -1: a solve failed. */
static int pcg(struct dc_newton *w, const double *g, double *p, int maxit, int *its)
{
	const int nc = w->H.ncol;
	if (!w->cg && !(w->cg = malloc(3 * (size_t)nc * sizeof *w->cg)))
		return -1;
	double *r = w->cg, *d = r + nc, *q = d + nc, *z = w->b->x;
	const double gn = sqrt(dot(nc, g, g));
	memset(p, 0, (size_t)nc * sizeof *p);
	*its = 0;
	if (gn == 0.0)
		return 1;
	memcpy(r, g, (size_t)nc * sizeof *r);
	memcpy(z, r, (size_t)nc * sizeof *z);
	if (solve(w) < 0)
		return -1;
	memcpy(d, z, (size_t)nc * sizeof *d);
	double rz = dot(nc, r, z);
	for (int k = 1; k <= maxit; k++) {
		*its = k;
		hmul(&w->H, d, q);
		const double dq = dot(nc, d, q);
		if (!(dq > 0.0))
			return 0;
		const double a = rz / dq;
		for (int i = 0; i < nc; i++) {
			p[i] += a * d[i];
			r[i] -= a * q[i];
		}
		if (sqrt(dot(nc, r, r)) <= PCG_TOL * gn)
			return 1;
		memcpy(z, r, (size_t)nc * sizeof *z);
		if (solve(w) < 0)
			return -1;
		const double rz1 = dot(nc, r, z);
		const double beta = rz1 / rz;
		rz = rz1;
		for (int i = 0; i < nc; i++)
			d[i] = z[i] + beta * d[i];
	}
	return 0;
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

/* Direction of most negative curvature of H, by inverse iteration with the
 * current (shifted, positive definite) factor of H + lam I: at most 40
 * solves, fewer once the eigenvalue estimate 1 / (v . (H + lam I)^-1 v) -
 * lam is negative and has settled to 1 % (the direction need not be an
 * eigenvector, only of clearly negative curvature).  Starts from dir if
 * from_dir (and dir is not zero), else from a random vector.  Returns the
 * Rayleigh quotient of H; the unit direction is left in dir. */
static double neg_curvature(struct dc_newton *w, double *dir, double *tmp, int from_dir)
{
	const int nc = w->H.ncol;
	double *b = w->b->x;
	if (!from_dir || !(dot(nc, dir, dir) > 0.0))
		for (int k = 0; k < nc; k++)
			dir[k] = dc_rng_uniform(&w->rng) - 0.5;
	double nrm = sqrt(dot(nc, dir, dir));
	for (int k = 0; k < nc; k++)
		dir[k] /= nrm;
	double est_prev = 0.0;
	for (int it = 0; it < 40; it++) {
		memcpy(b, dir, (size_t)nc * sizeof *b);
		if (solve(w) < 0)
			return 0.0;
		const double rho = dot(nc, dir, b);
		nrm = sqrt(dot(nc, b, b));
		for (int k = 0; k < nc; k++)
			dir[k] = b[k] / nrm;
		const double est = 1.0 / rho - w->lam_factor;
		if (it >= 3 && est < 0.0 && fabs(est - est_prev) <= 0.01 * fabs(est))
			break;
		est_prev = est;
	}
	hmul(&w->H, dir, tmp);
	return dot(nc, dir, tmp);
}

/* Moves x along the unit direction d of negative curvature, turned so that
 * the force f at x does not oppose it, as far as the force at the trial
 * point still pushes along d: trial moves 2^-30, 2^-29, ... of max_step
 * (the largest particle's; at most 31 trials and one evaluation of the
 * point taken, each far cheaper than a factorization), stopping at the first where it does not, or
 * where the energy is measurably above e0 (1e-12 relative: the sum's
 * round-off).  The test is on the force, not the energy, because beside a
 * saddle whose negative curvature is small the energy gained is below the
 * round-off of the energy sum while the force along d is not.  Leaves the
 * point reached in w->xt, its force in w->ft and energy in *et; returns
 * 1 if it moved, 0 if not (the first trial already met no push along d,
 * or its evaluation failed). */
static int escape(struct dc_newton *w, const struct dc_model *m, const double *x,
                  const double *f, double e0, double *d, double max_step, double ftol,
                  double *tmp, struct dc_energy *et)
{
	const struct dc_hess *H = &w->H;
	const int nc = H->ncol;
	gather(H, f, tmp);
	if (dot(nc, tmp, d) < 0.0)
		for (int k = 0; k < nc; k++)
			d[k] = -d[k];
	const double tmax = max_step / max_disp(H, d);
	double best = 0.0;
	for (double t = tmax / 1073741824.0; t <= tmax * (1.0 + 1e-12); t *= 2.0) {
		trial(H, m, x, d, t, ftol, w->xt);
		struct dc_energy e;
		if (eval(w, m, w->xt, w->ft, &e) != DC_OK)
			break;
		gather(H, w->ft, tmp);
		if (!(dot(nc, tmp, d) > 0.0) || e.total > e0 + 1e-12 * fabs(e0))
			break;
		best = t;
	}
	if (best == 0.0)
		return 0;
	trial(H, m, x, d, best, ftol, w->xt);
	return eval(w, m, w->xt, w->ft, et) == DC_OK;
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
	for (int k = 0; k < w->nwhole; k++)
		info->bytes_factor += dc_cholmod_factor_bytes(w->wh[k].L, w->wh[k].cm.lnz);
	if (w->split) {
		struct dc_split_info si;
		dc_split_info(w->split, &si);
		info->nnz_factor = si.nnz_factor;
		info->flops_factor = si.flops_factor;
		info->bytes_factor += si.bytes_factor;
		info->supernodal = 1;
		info->ordering = CHOLMOD_METIS;
		info->split = 1;
		return;
	}
	const struct whole *h = &w->wh[0];
	info->nnz_factor = h->cm.lnz;
	info->flops_factor = h->cm.fl;
	info->supernodal = h->L->is_super;
	info->ordering = h->L->ordering;
}

int dc_newton_is_stable(struct dc_newton *w, const struct dc_model *m, const double *x)
{
	hessian(w, m, x);
	return factor(w, 0.0);
}

/* The outcome and message of a failed factorization. */
static void factor_failed(const struct dc_newton *w, struct dc_min_result *r, char *err)
{
	char st[64];
	r->outcome = DC_MIN_SOLVER;
	solver_status(w, st, sizeof st);
	snprintf(err, DC_ERRLEN, "CHOLMOD factorization failed (%s)", st);
}

/* The trial point (w->xt, its force w->ft, energy *et) becomes the iterate
 * x (force w->f, energy *e). */
static void take_trial(struct dc_newton *w, const struct dc_model *m, double *x,
                       struct dc_energy *e, const struct dc_energy *et)
{
	const size_t n3 = 3 * (size_t)m->sheet->n;
	memcpy(x, w->xt, n3 * sizeof *x);
	memcpy(w->f, w->ft, n3 * sizeof *x);
	*e = *et;
}

/* x is farther than max_travel from the starting point (if one is set). */
static int left_start(const struct dc_newton *w, const struct dc_model *m, const double *x,
                      const struct dc_newton_opts *o)
{
	return o->max_travel > 0.0 && dc_model_max_distance(m, x, w->x0) > o->max_travel;
}

/* A most negative curvature mu measured with the factor of H + lam I:
 * where |mu| is far below lam (MU_SHIFT) the next shifted factorizations
 * start at 2 |mu| (factor_shifted).  Returns whether it was. */
static int far_below_shift(struct dc_newton *w, double mu, double lam)
{
	const int far = mu < 0.0 && -mu < MU_SHIFT * lam;
	if (far)
		w->mu_neg = -mu;
	return far;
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
	/* the last step was a shifted one that raised the residual (rising),
	 * that did not halve it (slow) */
	int rising = 0, slow = 0;
	/* fresh: the factor held is the Hessian's at x (this iteration's);
	 * reuse: the factor held, of an earlier x, may serve for the next
	 * step (a chord step), which the previous step's contraction decides;
	 * cg_off: this iterate factorizes, conjugate gradients or a step on
	 * an earlier factorization having failed on it; h_at_x: H is the
	 * Hessian at x (assembled once per iterate) */
	int fresh = 0, reuse = o->reuse && w->have_factor, cg_off = 0, h_at_x = 0;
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
		/* conjugate gradients on this Hessian, preconditioned by the
		 * factor held, while it is of an unshifted (positive definite)
		 * Hessian; convergence is only certified by a factorization of
		 * the Hessian at x itself */
		const int cg = o->pcg_max > 0 && !small && !fresh && !cg_off && w->have_factor &&
		               w->lam_factor == 0.0;
		if (!fresh && !cg && (small || !reuse || cg_off)) {
			if (!h_at_x)
				hessian(w, m, x);
			h_at_x = 1;
			double lam = 0.0;
			if (factor_shifted(w, &lam, &r->factorizations, 0) < 0) {
				factor_failed(w, r, err);
				break;
			}
			fresh = 1;
			cg_off = 0;
		}
		double lam = w->lam_factor;
		if (small) {
			if (lam == 0.0) {
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 1;
				break;
			}
			/* a saddle (or a maximum): leave it downhill */
			double mu = neg_curvature(w, p, tmp, 0);
			far_below_shift(w, mu, lam);
			if (!(mu < 0.0) || escapes >= 20 || r->iterations >= o->max_iter) {
				/* no negative curvature the factor can resolve: a
				 * marginal point; report it converged but not stable */
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 0;
				break;
			}
			gather(H, w->f, tmp);
			if (dot(nc, tmp, p) < 0.0)
				for (int k = 0; k < nc; k++)
					p[k] = -p[k];
			/* the longest step (max_step halved) that lowers the
			 * energy measurably, either way; else as far as the force
			 * follows the direction (escape, above) */
			double md = max_disp(H, p);
			int moved = 0;
			for (double step = o->max_step; step > 1e-6 * o->max_step; step *= 0.5) {
				for (int sgn = 1; sgn >= -1 && !moved; sgn -= 2) {
					trial(H, m, x, p, sgn * step / md, o->ftol, w->xt);
					if (eval(w, m, w->xt, w->ft, &et) == DC_OK &&
					    et.total < e.total - 1e-12 * fabs(e.total))
						moved = 1;
				}
				if (moved)
					break;
			}
			if (!moved)
				moved = escape(w, m, x, w->f, e.total, p, o->max_step, o->ftol, tmp, &et);
			escapes++;
			r->n_negcurv++;
			r->iterations++;
			if (!moved) {
				r->outcome = DC_MIN_CONVERGED;
				r->stable = 0;
				break;
			}
			take_trial(w, m, x, &e, &et);
			res = dc_model_residual(m, w->f);
			fresh = h_at_x = reuse = 0;
			continue;
		}
		/* H indefinite here, away from equilibrium, and the last
		 * (shifted) step did not halve the residual: the most negative
		 * curvature mu of H, by a few solves with the shifted factor
		 * (from that step where it raised the residual: mostly along the
		 * unstable mode then). */
		if (fresh && lam > 0.0 && slow) {
			double mu = neg_curvature(w, p, tmp, rising);
			/* a shift far above |mu| makes the step a short gradient
			 * step along the unstable mode: the next shifted
			 * factorizations start at 2 |mu| (on the paper's thinnest
			 * sheet mu was -1e-9 to -3e-9 N/mm, the smallest shift of
			 * the sequence 1e-8 of the mean diagonal, 7.9e-7) */
			const int far = far_below_shift(w, mu, lam);
			/* Where the residual grew, first along the direction of
			 * negative curvature as far as the force follows it.  The
			 * shifted step alone leaves such a region slowly: its
			 * component along the unstable mode grows by about 1 +
			 * |mu| / lam an iteration (1.27 measured at a snap of the
			 * default experiment, 15 iterations of 3 factorizations
			 * each). */
			if (mu < 0.0 && rising && escapes < 20 &&
			    escape(w, m, x, w->f, e.total, p, o->max_step, o->ftol, tmp, &et)) {
				escapes++;
				r->n_negcurv++;
				r->n_shifted++;
				r->iterations++;
				take_trial(w, m, x, &e, &et);
				res = dc_model_residual(m, w->f);
				fresh = h_at_x = reuse = 0;
				if (left_start(w, m, x, o)) {
					r->outcome = DC_MIN_TRAVEL;
					break;
				}
				continue;
			}
			/* else this step on H + 2 |mu| I */
			if (far) {
				if (factor_shifted(w, &lam, &r->factorizations, 1) < 0) {
					factor_failed(w, r, err);
					break;
				}
				lam = w->lam_factor;
			}
		}
		if (lam > 0.0)
			r->n_shifted++;
		int cg_ok = 0;
		if (cg) {
			if (!h_at_x)
				hessian(w, m, x);
			h_at_x = 1;
			gather(H, w->f, tmp);
			int its = 0;
			int c = pcg(w, tmp, p, o->pcg_max, &its);
			r->n_cg += its;
			if (c < 0) {
				r->outcome = DC_MIN_SOLVER;
				snprintf(err, DC_ERRLEN, "conjugate gradients failed (a solve with "
				         "the factor held, or out of memory)");
				break;
			}
			/* not converged, or no descent direction: factorize here */
			cg_ok = c == 1 && dot(nc, tmp, p) > 0.0;
			if (!cg_ok) {
				cg_off = 1;
				continue;
			}
		}
		if (!fresh)
			r->n_reused++;
		if (!cg_ok) {
			gather(H, w->f, w->b->x);
			if (solve(w) < 0) {
				r->outcome = DC_MIN_SOLVER;
				char st[64];
				solver_status(w, st, sizeof st);
				snprintf(err, DC_ERRLEN, "CHOLMOD solve failed (%s)", st);
				break;
			}
			memcpy(p, w->b->x, (size_t)nc * sizeof *p);
		}
		/* a step as good as Newton's: the exact one, or conjugate
		 * gradients' on this Hessian; else a chord step */
		const int newton = fresh || cg_ok;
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
			trial(H, m, x, p, alpha, o->ftol, w->xt);
			if (eval(w, m, w->xt, w->ft, &et) != DC_OK) {
				if (!newton)
					break;
				continue;
			}
			double dE = et.total - e.total;
			res_t = dc_model_residual(m, w->ft);
			int armijo = dE <= -1e-4 * alpha * slope;
			if (!newton) {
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
			/* on an earlier factorization: factorize here */
			if (!fresh) {
				reuse = 0;
				cg_off = 1;
				continue;
			}
			r->outcome = DC_MIN_STALLED;
			break;
		}
		take_trial(w, m, x, &e, &et);
		h_at_x = 0;
		if (left_start(w, m, x, o)) {
			r->outcome = DC_MIN_TRAVEL;
			break;
		}
		/* keep the factorization for the next step only while a full
		 * step contracts the residual fast enough to beat a new one */
		reuse = o->reuse && alpha == 1.0 && res_t <= o->reuse_rate * res;
		rising = lam > 0.0 && res_t > res;
		slow = lam > 0.0 && res_t > 0.5 * res;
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
