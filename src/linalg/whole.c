/* The whole-matrix CHOLMOD factorization (whole.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/parallel.h"
#include "dcone/dcone.h"
#include "linalg/whole.h"
#include "linalg/split.h"

void dc_whole_free(struct dc_whole *h)
{
	cholmod_free_factor(&h->L, &h->cm);
	cholmod_free_sparse(&h->A, &h->cm);
	cholmod_free_dense(&h->X, &h->cm);
	cholmod_free_dense(&h->Y, &h->cm);
	cholmod_free_dense(&h->E, &h->cm);
	cholmod_finish(&h->cm);
}

/* dc_whole_init, and with ldl the simplicial LDL' of dc_whole_init_ldl. */
static int init(struct dc_whole *h, const struct dc_csc *A, int ldl, char *err)
{
	memset(h, 0, sizeof *h);
	cholmod_start(&h->cm);
	dc_cholmod_settings(&h->cm);
	if (ldl) {
		/* LDL' (not LL') and simplicial (a supernodal factor is LL' only):
		 * it goes on through negative pivots, which it counts */
		h->cm.supernodal = CHOLMOD_SIMPLICIAL;
		h->cm.final_ll = 0;
		h->cm.quick_return_if_not_posdef = 0;
	}
	h->A = cholmod_allocate_sparse((size_t)A->ncol, (size_t)A->ncol, (size_t)A->nnz,
	                               1, 1, 1, CHOLMOD_REAL, &h->cm);
	if (!h->A) {
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	int *Ap = h->A->p, *Ai = h->A->i;
	for (int c = 0; c <= A->ncol; c++)
		Ap[c] = (int)A->colp[c];
	for (long k = 0; k < A->nnz; k++)
		Ai[k] = A->rowi[k];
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

int dc_whole_init(struct dc_whole *h, const struct dc_csc *A, char *err)
{
	return init(h, A, 0, err);
}

int dc_whole_init_ldl(struct dc_whole *h, const struct dc_csc *A, char *err)
{
	return init(h, A, 1, err);
}

long dc_whole_factor_ldl(struct dc_whole *h, const struct dc_csc *A)
{
	memcpy(h->A->x, A->val, (size_t)A->nnz * sizeof(double));
	int ok = cholmod_factorize(h->A, h->L, &h->cm);
	if (!ok || h->cm.status != CHOLMOD_OK || h->L->minor != h->L->n || h->L->is_ll ||
	    h->L->is_super)
		return -1;
	/* Sylvester's law of inertia: A = L D L' has as many negative
	 * eigenvalues as D has negative entries (the first of each column) */
	const int *Lp = h->L->p;
	const double *Lx = h->L->x;
	long neg = 0;
	for (size_t j = 0; j < h->L->n; j++) {
		if (!isfinite(Lx[Lp[j]]) || Lx[Lp[j]] == 0.0)
			return -1;
		neg += Lx[Lp[j]] < 0.0;
	}
	return neg;
}

int dc_whole_factor(struct dc_whole *h, const struct dc_csc *A, double lam)
{
	double beta[2] = { lam, 0.0 };
	memcpy(h->A->x, A->val, (size_t)A->nnz * sizeof(double));
	int ok = cholmod_factorize_p(h->A, beta, NULL, 0, h->L, &h->cm);
	if (h->cm.status == CHOLMOD_NOT_POSDEF)
		return 0;
	if (!ok || h->cm.status < CHOLMOD_OK)
		return -1;
	if (h->L->minor != h->L->n)
		return 0;
	/* A simplicial factor (CHOLMOD's choice for a small, sparse matrix) is
	 * LDL', which succeeds on an indefinite matrix as long as no pivot is
	 * zero: by Sylvester's law of inertia the matrix is positive definite
	 * exactly when every D_jj, the first entry of column j, is > 0. */
	if (!h->L->is_super && !h->L->is_ll) {
		const int *Lp = h->L->p;
		const double *Lx = h->L->x;
		for (size_t j = 0; j < h->L->n; j++)
			if (!(Lx[Lp[j]] > 0.0))
				return 0;
	}
	return 1;
}

int dc_whole_solve(struct dc_whole *h, double *b)
{
	/* b itself as CHOLMOD's right-hand side: no copy in */
	cholmod_dense B = {
		.nrow = h->L->n, .ncol = 1, .nzmax = h->L->n, .d = h->L->n, .x = b,
		.xtype = CHOLMOD_REAL, .dtype = CHOLMOD_DOUBLE,
	};
	int ok = cholmod_solve2(CHOLMOD_A, h->L, &B, NULL, &h->X, NULL, &h->Y, &h->E, &h->cm);
	if (ok)
		memcpy(b, h->X->x, h->L->n * sizeof(double));
	return ok ? 0 : -1;
}

double dc_whole_bytes(const struct dc_whole *h)
{
	return dc_cholmod_factor_bytes(h->L, h->cm.lnz);
}
