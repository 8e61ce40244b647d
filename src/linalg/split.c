/* Two-domain Cholesky factorization of the Newton Hessian (split.h says
 * what and why).  Dense separator work is in "reversed" coordinates: with
 * J the reversal of the separator's ns positions, U = J L_SS J is upper
 * triangular, LAPACK's dlauum forms U U' = J (L_SS L_SS') J in place at a
 * third of a general product's cost, and S is held and factorized as
 * J S J (upper), which is positive definite iff S is. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "core/parallel.h"
#include "dcone/dcone.h"
#include "linalg/split.h"

/* LAPACK and BLAS (Fortran interface; CHOLMOD links the same libraries) */
void dpotrf_(const char *uplo, const int *n, double *a, const int *lda, int *info);
void dpotrs_(const char *uplo, const int *n, const int *nrhs, const double *a, const int *lda,
             double *b, const int *ldb, int *info);
void dlauum_(const char *uplo, const int *n, double *a, const int *lda, int *info);
void dtrmv_(const char *uplo, const char *trans, const char *diag, const int *n,
            const double *a, const int *lda, double *x, const int *incx);

/* One bordered domain M = [A_ii A_iS; A_Si c I]: m = nd + ns columns, the
 * domain's nd dofs first (local order), the separator's ns last. */
struct domain {
	cholmod_common cm;
	cholmod_sparse *M;
	cholmod_factor *L;
	cholmod_dense *v, *X, *Y, *E;
	int nd, m;
	long *src;       /* M->nzmax: index into H->val, or -1 (separator diagonal: c) */
	int *glob;       /* nd: dof of A of each domain dof */
	double *U;       /* ns x ns: J L_SS J (upper), kept for the solves */
	double *P;       /* ns x ns: U U' (upper), the domain's part of S */
	int pd;          /* last factorization: 1, 0 or -1 */
};

struct dc_split {
	int ns;
	struct domain d[2];
	int *sglob;      /* ns: dof of A of each separator position */
	long nss;        /* entries of H inside the separator block */
	long *ss_src;    /* nss: index into H->val */
	int *ss_r, *ss_c;/* nss: separator positions (r <= c as in H) */
	double *S;       /* ns x ns: J S J, upper, then its Cholesky factor */
	double *rs;      /* ns: right-hand side / solution on the separator */
	double *rowsum;  /* ns: Gershgorin sums of |ASS| */
	int have;        /* S holds a positive definite factorization */
};

void dc_cholmod_settings(cholmod_common *cm)
{
	cm->quick_return_if_not_posdef = 1;
	cm->print = 0;
	/* METIS nested dissection: on the default sheet (15,138 free dofs) it
	 * gives L 2.70e6 nonzeros and 0.71 GFlop per factorization, against
	 * 3.02e6 and 1.03 GFlop with CHOLMOD's default choice (AMD), and a
	 * factorization 28 % faster (55 against 76 ms CPU, supernodal; the
	 * simplicial factorization takes 280-440 ms).  CHOLMOD's own nested
	 * dissection (NESDIS): 2.64e6, 0.70 GFlop, 54 against 52 ms. */
	cm->nmethods = 1;
	cm->method[0].ordering = CHOLMOD_METIS;
	/* Relaxed amalgamation coarser than CHOLMOD's default (nrelax 4, 16,
	 * 48; zrelax 0.8, 0.1, 0.05): bigger supernodes with a few explicit
	 * zeros, which the dense kernels run faster than they cost.  Measured
	 * on eps 0 -> 0.35 of the default experiment (955 factorizations, the
	 * same iterates, forces within 1.5e-13): factorizations 60.0-60.2 s ->
	 * 51.2-52.7 s; the factor takes 5,235 B per particle against 4,579.
	 * Coarser still (16, 64, 256; 0.9, 0.5, 0.2) was slower. */
	cm->nrelax[0] = 8;
	cm->nrelax[1] = 32;
	cm->nrelax[2] = 96;
	cm->zrelax[0] = 0.9;
	cm->zrelax[1] = 0.3;
	cm->zrelax[2] = 0.1;
}

double dc_cholmod_factor_bytes(const cholmod_factor *L, double lnz)
{
	if (L->is_super)
		return (double)L->xsize * sizeof(double) + (double)L->ssize * sizeof(int) +
		       (double)L->nsuper * 4.0 * sizeof(int);
	return lnz * (sizeof(double) + sizeof(int)) + (double)L->n * 4.0 * sizeof(int);
}

static void domain_free(struct domain *d)
{
	cholmod_free_factor(&d->L, &d->cm);
	cholmod_free_sparse(&d->M, &d->cm);
	cholmod_free_dense(&d->v, &d->cm);
	cholmod_free_dense(&d->X, &d->cm);
	cholmod_free_dense(&d->Y, &d->cm);
	cholmod_free_dense(&d->E, &d->cm);
	cholmod_finish(&d->cm);
	free(d->src);
	free(d->glob);
	free(d->U);
	free(d->P);
}

void dc_split_destroy(struct dc_split *s)
{
	if (!s)
		return;
	for (int i = 0; i < 2; i++)
		domain_free(&s->d[i]);
	free(s->sglob);
	free(s->ss_src);
	free(s->ss_r);
	free(s->ss_c);
	free(s->S);
	free(s->rs);
	free(s->rowsum);
	free(s);
}

/* Sorts column entries rows[0..n) with their sources (insertion sort: a
 * column holds a few dozen entries). */
static void sort_column(int *rows, long *src, long n)
{
	for (long a = 1; a < n; a++) {
		int r = rows[a];
		long q = src[a], b = a - 1;
		for (; b >= 0 && rows[b] > r; b--) {
			rows[b + 1] = rows[b];
			src[b + 1] = src[b];
		}
		rows[b + 1] = r;
		src[b + 1] = q;
	}
}

/* Domain i's bordered matrix from H: local index of dof g is loc[g] for
 * the domain's own dofs and nd + loc[g] for the separator's. */
static int domain_build(struct dc_split *s, int i, const struct dc_csc *H, const int *part,
                        const int *loc, const int *nd, char *err)
{
	struct domain *d = &s->d[i];
	const int ns = s->ns;
	d->nd = nd[i];
	d->m = nd[i] + ns;
	cholmod_start(&d->cm);
	dc_cholmod_settings(&d->cm);
	long *cnt = calloc((size_t)d->m + 1, sizeof *cnt);
	d->glob = malloc((size_t)(d->nd > 0 ? d->nd : 1) * sizeof *d->glob);
	if (!cnt || !d->glob) {
		free(cnt);
		snprintf(err, DC_ERRLEN, "out of memory for the split Hessian");
		return DC_ENOMEM;
	}
	/* local index of an entry's dof in this domain, -1 if not in it */
#define LOCAL(g) (part[(g) / 3] == i ? loc[g] : part[(g) / 3] == 2 ? d->nd + loc[g] : -1)
	long nz = ns; /* the border's diagonal */
	for (int c = 0; c < H->ncol; c++)
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++) {
			int r = H->rowi[k], lr = LOCAL(r), lc = LOCAL(c);
			if (lr < 0 || lc < 0 || (lr >= d->nd && lc >= d->nd))
				continue;
			cnt[lr > lc ? lr : lc]++;
			nz++;
		}
	for (int a = 0; a < ns; a++)
		cnt[d->nd + a]++;
	d->M = cholmod_allocate_sparse((size_t)d->m, (size_t)d->m, (size_t)nz, 1, 1, 1, CHOLMOD_REAL,
	                               &d->cm);
	d->src = malloc((size_t)nz * sizeof *d->src);
	if (!d->M || !d->src) {
		free(cnt);
		snprintf(err, DC_ERRLEN, "out of memory for the split Hessian (%ld entries)", nz);
		return DC_ENOMEM;
	}
	int *Mp = d->M->p, *Mi = d->M->i;
	Mp[0] = 0;
	for (int c = 0; c < d->m; c++)
		Mp[c + 1] = Mp[c] + (int)cnt[c];
	for (int c = 0; c < d->m; c++)
		cnt[c] = Mp[c];
	for (int c = 0; c < H->ncol; c++) {
		if (part[c / 3] == i)
			d->glob[loc[c]] = c;
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++) {
			int r = H->rowi[k], lr = LOCAL(r), lc = LOCAL(c);
			if (lr < 0 || lc < 0 || (lr >= d->nd && lc >= d->nd))
				continue;
			int col = lr > lc ? lr : lc, row = lr > lc ? lc : lr;
			Mi[cnt[col]] = row;
			d->src[cnt[col]++] = k;
		}
	}
#undef LOCAL
	for (int a = 0; a < ns; a++) {
		int col = d->nd + a;
		Mi[cnt[col]] = col;
		d->src[cnt[col]++] = -1;
	}
	for (int c = 0; c < d->m; c++)
		sort_column(Mi + Mp[c], d->src + Mp[c], Mp[c + 1] - Mp[c]);
	free(cnt);

	/* METIS on the domain alone, then the separator last in its own order */
	int *perm = malloc((size_t)d->m * sizeof *perm);
	if (!perm) {
		snprintf(err, DC_ERRLEN, "out of memory for the split ordering");
		return DC_ENOMEM;
	}
	cholmod_sparse D = *d->M;
	D.nrow = D.ncol = (size_t)d->nd;
	D.nzmax = (size_t)Mp[d->nd];
	cholmod_factor *LD = cholmod_analyze(&D, &d->cm);
	if (!LD) {
		free(perm);
		snprintf(err, DC_ERRLEN, "CHOLMOD could not order split domain %d (status %d)", i + 1,
		         d->cm.status);
		return DC_ESOLVER;
	}
	memcpy(perm, LD->Perm, (size_t)d->nd * sizeof *perm);
	cholmod_free_factor(&LD, &d->cm);
	for (int a = 0; a < ns; a++)
		perm[d->nd + a] = d->nd + a;
	d->cm.nmethods = 1;
	d->cm.method[0].ordering = CHOLMOD_GIVEN;
	d->cm.postorder = 0;
	d->cm.supernodal = CHOLMOD_SUPERNODAL; /* the separator is read from supernodes */
	d->L = cholmod_analyze_p(d->M, perm, NULL, 0, &d->cm);
	int ok = d->L && d->L->is_super;
	for (int k = 0; ok && k < d->m; k++)
		ok = ((int *)d->L->Perm)[k] == perm[k];
	free(perm);
	if (!ok) {
		snprintf(err, DC_ERRLEN, "CHOLMOD could not analyse split domain %d with its separator "
		         "last (status %d)", i + 1, d->cm.status);
		return DC_ESOLVER;
	}
	d->v = cholmod_zeros((size_t)d->m, 1, CHOLMOD_REAL, &d->cm);
	d->U = malloc((size_t)ns * ns * sizeof *d->U);
	d->P = malloc((size_t)ns * ns * sizeof *d->P);
	if (!d->v || !d->U || !d->P) {
		snprintf(err, DC_ERRLEN, "out of memory for the split separator (%d dofs)", ns);
		return DC_ENOMEM;
	}
	return DC_OK;
}

int dc_split_create(struct dc_split **sp, const struct dc_csc *H, char *err)
{
	*sp = NULL;
	const int nf = H->ncol / 3;
	struct dc_split *s = calloc(1, sizeof *s);
	int *part = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *part);
	int *loc = malloc((size_t)(H->ncol > 0 ? H->ncol : 1) * sizeof *loc);
	cholmod_common cm;
	cholmod_start(&cm);
	cm.print = 0;
	int rc = DC_OK;
	if (!s || !part || !loc) {
		snprintf(err, DC_ERRLEN, "out of memory for the split Hessian");
		rc = DC_ENOMEM;
		goto out;
	}
	/* the block graph: column 3q + 2 holds every block row r <= q */
	long ne = 0;
	for (int q = 0; q < nf; q++)
		ne += H->colp[3 * q + 3] - H->colp[3 * q + 2];
	cholmod_sparse *G = cholmod_allocate_sparse((size_t)nf, (size_t)nf, (size_t)ne, 1, 1, 1,
	                                            CHOLMOD_PATTERN, &cm);
	if (!G) {
		snprintf(err, DC_ERRLEN, "out of memory for the Hessian's block graph");
		rc = DC_ENOMEM;
		goto out;
	}
	int *Gp = G->p, *Gi = G->i;
	long e = 0;
	for (int q = 0; q < nf; q++) {
		Gp[q] = (int)e;
		for (long k = H->colp[3 * q + 2]; k < H->colp[3 * q + 3]; k++)
			if (H->rowi[k] % 3 == 0)
				Gi[e++] = H->rowi[k] / 3;
	}
	Gp[nf] = (int)e;
	struct dc_par_saved lv = dc_par_serial_begin();
	long nsep = cholmod_bisect(G, NULL, 0, 1, part, &cm);
	dc_par_serial_end(lv);
	cholmod_free_sparse(&G, &cm);
	int nd[3] = { 0, 0, 0 };
	for (int q = 0; q < nf && nsep >= 0; q++)
		for (int a = 0; a < 3; a++)
			loc[3 * q + a] = nd[part[q]]++;
	if (nsep <= 0 || nd[0] == 0 || nd[1] == 0) {
		snprintf(err, DC_ERRLEN, "no two-domain split of the Hessian (%d free particles; "
		         "separator %ld, status %d)", nf, nsep, cm.status);
		rc = DC_ESOLVER;
		goto out;
	}
	/* the separator must separate: no term joins the two domains */
	for (int c = 0; c < H->ncol; c++)
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++) {
			int pr = part[H->rowi[k] / 3], pc = part[c / 3];
			if (pr != 2 && pc != 2 && pr != pc) {
				snprintf(err, DC_ERRLEN, "the Hessian's separator does not separate "
				         "(dofs %d and %d)", H->rowi[k], c);
				rc = DC_ESOLVER;
				goto out;
			}
		}
	const int ns = s->ns = nd[2];
	s->sglob = malloc((size_t)ns * sizeof *s->sglob);
	s->S = malloc((size_t)ns * ns * sizeof *s->S);
	s->rs = malloc((size_t)ns * sizeof *s->rs);
	s->rowsum = malloc((size_t)ns * sizeof *s->rowsum);
	if (!s->sglob || !s->S || !s->rs || !s->rowsum) {
		snprintf(err, DC_ERRLEN, "out of memory for the separator (%d dofs)", ns);
		rc = DC_ENOMEM;
		goto out;
	}
	for (int c = 0; c < H->ncol; c++) {
		if (part[c / 3] == 2)
			s->sglob[loc[c]] = c;
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++)
			s->nss += part[H->rowi[k] / 3] == 2 && part[c / 3] == 2;
	}
	s->ss_src = malloc((size_t)s->nss * sizeof *s->ss_src);
	s->ss_r = malloc((size_t)s->nss * sizeof *s->ss_r);
	s->ss_c = malloc((size_t)s->nss * sizeof *s->ss_c);
	if (!s->ss_src || !s->ss_r || !s->ss_c) {
		snprintf(err, DC_ERRLEN, "out of memory for the separator (%ld entries)", s->nss);
		rc = DC_ENOMEM;
		goto out;
	}
	long t = 0;
	for (int c = 0; c < H->ncol; c++)
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++)
			if (part[H->rowi[k] / 3] == 2 && part[c / 3] == 2) {
				s->ss_src[t] = k;
				s->ss_r[t] = loc[H->rowi[k]];
				s->ss_c[t++] = loc[c];
			}
	lv = dc_par_serial_begin();
	for (int i = 0; i < 2 && rc == DC_OK; i++)
		rc = domain_build(s, i, H, part, loc, nd, err);
	dc_par_serial_end(lv);
out:
	cholmod_finish(&cm);
	free(part);
	free(loc);
	if (rc != DC_OK) {
		dc_split_destroy(s);
		return rc;
	}
	*sp = s;
	return DC_OK;
}

/* Factorizes domain d's border with diagonal c and shift lam; on success
 * leaves U = J L_SS J and P = U U' (upper). */
static void domain_factor(struct domain *d, const double *val, double lam, double c, int ns)
{
	double *Mx = d->M->x;
	const long nz = ((int *)d->M->p)[d->m];
	for (long k = 0; k < nz; k++)
		Mx[k] = d->src[k] >= 0 ? val[d->src[k]] : c;
	double beta[2] = { lam, 0.0 };
	int ok = cholmod_factorize_p(d->M, beta, NULL, 0, d->L, &d->cm);
	if (d->cm.status == CHOLMOD_NOT_POSDEF || (ok && d->L->minor < d->L->n)) {
		d->pd = 0;
		return;
	}
	if (!ok || d->cm.status < CHOLMOD_OK) {
		d->pd = -1;
		return;
	}
	/* the separator's columns are the last ns of every supernodal factor
	 * here (dc_split_create checked the order); their rows too */
	const cholmod_factor *L = d->L;
	const int *super = L->super, *pi = L->pi, *Ls = L->s;
	const int *px = L->px;
	const double *Lx = L->x;
	memset(d->U, 0, (size_t)ns * ns * sizeof *d->U);
	for (size_t k = 0; k < L->nsuper; k++) {
		const int k1 = super[k], k2 = super[k + 1];
		if (k2 <= d->nd)
			continue;
		const int nrow = pi[k + 1] - pi[k];
		for (int j = k1 > d->nd ? k1 : d->nd; j < k2; j++) {
			const int cl = j - k1, cb = ns - 1 - (j - d->nd);
			for (int rl = cl; rl < nrow; rl++) {
				const int rb = ns - 1 - (Ls[pi[k] + rl] - d->nd);
				d->U[rb + (size_t)ns * cb] = Lx[px[k] + rl + (long)cl * nrow];
			}
		}
	}
	memcpy(d->P, d->U, (size_t)ns * ns * sizeof *d->P);
	int info = 0;
	dlauum_("U", &ns, d->P, &ns, &info);
	d->pd = info == 0 ? 1 : -1;
}

/* Forward substitution in domain d: v = [b_d; 0] in factor order, solved
 * with L; adds U w_S (= J L_SS w_S) into rs. */
static int domain_forward(struct domain *d, const double *b, double *rs, int ns)
{
	const int *perm = d->L->Perm;
	double *v = d->v->x;
	for (int k = 0; k < d->nd; k++)
		v[k] = b[d->glob[perm[k]]];
	memset(v + d->nd, 0, (size_t)ns * sizeof *v);
	if (!cholmod_solve2(CHOLMOD_L, d->L, d->v, NULL, &d->X, NULL, &d->Y, &d->E, &d->cm))
		return -1;
	const double *w = d->X->x;
	for (int a = 0; a < ns; a++)
		rs[a] = w[d->nd + ns - 1 - a];
	const int one = 1;
	dtrmv_("U", "N", "N", &ns, d->U, &ns, rs, &one);
	return 0;
}

/* Back substitution in domain d from its forward result (d->X) and the
 * separator's solution xs (reversed); writes the domain's dofs of x. */
static int domain_back(struct domain *d, const double *xs, double *t, double *x, int ns)
{
	memcpy(t, xs, (size_t)ns * sizeof *t);
	const int one = 1;
	dtrmv_("U", "T", "N", &ns, d->U, &ns, t, &one);
	double *v = d->v->x;
	memcpy(v, d->X->x, (size_t)d->nd * sizeof *v);
	for (int a = 0; a < ns; a++)
		v[d->nd + ns - 1 - a] = t[a];
	if (!cholmod_solve2(CHOLMOD_Lt, d->L, d->v, NULL, &d->X, NULL, &d->Y, &d->E, &d->cm))
		return -1;
	const int *perm = d->L->Perm;
	const double *y = d->X->x;
	for (int k = 0; k < d->nd; k++)
		x[d->glob[perm[k]]] = y[k];
	return 0;
}

/* What both domains do at once (both_domains): factorize (val, lam, c),
 * substitute forward from b into their P, or back from rs into x. */
enum task { FACTOR, FORWARD, BACK };
struct task_args {
	enum task what;
	const double *val;
	double lam, c;
	const double *b;
	double *x;
};

/* Domain i's part of the task; nonzero on a solver failure. */
static int domain_task(struct dc_split *s, int i, const struct task_args *a)
{
	struct domain *d = &s->d[i];
	switch (a->what) {
	case FACTOR:
		domain_factor(d, a->val, a->lam, a->c, s->ns);
		return d->pd < 0;
	case FORWARD:
		return domain_forward(d, a->b, d->P, s->ns) != 0;
	case BACK:
		return domain_back(d, s->rs, d->P, a->x, s->ns) != 0;
	}
	return 1;
}

/* The task for both domains: at once on two threads when threads >= 2
 * (dc_par_pair_begin: each CHOLMOD call on its own thread), else one after
 * the other on the calling thread.  Nonzero if either failed. */
static int both_domains(struct dc_split *s, int threads, const struct task_args *a)
{
	int fail = 0;
	if (threads >= 2) {
		struct dc_par_saved lv = dc_par_pair_begin();
#pragma omp parallel for num_threads(2) schedule(static, 1) reduction(| : fail)
		for (int i = 0; i < 2; i++)
			fail |= domain_task(s, i, a);
		dc_par_pair_end(lv);
	} else {
		struct dc_par_saved lv = dc_par_serial_begin();
		for (int i = 0; i < 2; i++)
			fail |= domain_task(s, i, a);
		dc_par_serial_end(lv);
	}
	return fail;
}

int dc_split_factor(struct dc_split *s, const double *val, double lam, int threads)
{
	const int ns = s->ns;
	s->have = 0;
	/* c: twice the Gershgorin bound of ASS */
	memset(s->rowsum, 0, (size_t)ns * sizeof *s->rowsum);
	for (long t = 0; t < s->nss; t++) {
		double a = fabs(val[s->ss_src[t]]);
		s->rowsum[s->ss_r[t]] += a;
		if (s->ss_r[t] != s->ss_c[t])
			s->rowsum[s->ss_c[t]] += a;
	}
	double g = 0.0;
	for (int a = 0; a < ns; a++)
		if (s->rowsum[a] > g)
			g = s->rowsum[a];
	const double c = g > 0.0 ? 2.0 * g : 1.0;
	const struct task_args fa = { .what = FACTOR, .val = val, .lam = lam, .c = c };
	if (both_domains(s, threads, &fa))
		return -1;
	for (int i = 0; i < 2; i++)
		if (s->d[i].pd == 0)
			return 0;
	/* J S J = J ASS J + lam - sum_i (c + lam - U_i U_i') (upper) */
	double *S = s->S;
	for (size_t k = 0; k < (size_t)ns * ns; k++)
		S[k] = s->d[0].P[k] + s->d[1].P[k];
	for (int a = 0; a < ns; a++)
		S[a + (size_t)ns * a] += lam - 2.0 * (c + lam);
	for (long t = 0; t < s->nss; t++) {
		/* ASS(r, c) with r <= c: reversed, row ns-1-c <= column ns-1-r */
		int rb = ns - 1 - s->ss_c[t], cb = ns - 1 - s->ss_r[t];
		S[rb + (size_t)ns * cb] += val[s->ss_src[t]];
	}
	int info = 0;
	struct dc_par_saved lv = dc_par_serial_begin();
	dpotrf_("U", &ns, S, &ns, &info);
	dc_par_serial_end(lv);
	if (info < 0)
		return -1;
	if (info > 0)
		return 0;
	s->have = 1;
	return 1;
}

int dc_split_solve(struct dc_split *s, double *b, int threads)
{
	if (!s->have)
		return -1;
	const int ns = s->ns;
	/* each domain's P is free until the next factorization */
	const struct task_args fw = { .what = FORWARD, .b = b }, bk = { .what = BACK, .x = b };
	if (both_domains(s, threads, &fw))
		return -1;
	const double *r1 = s->d[0].P, *r2 = s->d[1].P;
	for (int a = 0; a < ns; a++)
		s->rs[a] = b[s->sglob[ns - 1 - a]] + r1[a] + r2[a];
	const int one = 1;
	int info = 0;
	struct dc_par_saved lv = dc_par_serial_begin();
	dpotrs_("U", &ns, &one, s->S, &ns, s->rs, &ns, &info);
	dc_par_serial_end(lv);
	if (info != 0 || both_domains(s, threads, &bk))
		return -1;
	for (int a = 0; a < ns; a++)
		b[s->sglob[ns - 1 - a]] = s->rs[a];
	return 0;
}

void dc_split_info(const struct dc_split *s, struct dc_split_info *info)
{
	memset(info, 0, sizeof *info);
	const double ns = s->ns;
	info->ndof[0] = s->d[0].nd;
	info->ndof[1] = s->d[1].nd;
	info->ndof[2] = s->ns;
	info->nnz_factor = ns * (ns + 1) / 2;
	info->flops_factor = ns * ns * ns; /* dpotrf and two dlauum, ns^3 / 3 each */
	info->bytes_factor = 5.0 * ns * ns * sizeof(double);
	for (int i = 0; i < 2; i++) {
		const struct domain *d = &s->d[i];
		info->nnz_factor += d->cm.lnz;
		info->flops_factor += d->cm.fl;
		info->bytes_factor += dc_cholmod_factor_bytes(d->L, d->cm.lnz);
	}
}
