/* The shifted Cholesky factorization and its two backends (chol.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/parallel.h"
#include "dcone/dcone.h"
#include "linalg/chol.h"
#include "linalg/whole.h"
#include "linalg/split.h"

/* Two threads factorize the matrix as two domains and their separator
 * (split.h) from this many columns on.  The default sheet (5,046 free
 * particles, 15,138 columns) splits into 2 x 7,419 dofs and a separator of
 * 300: docs/performance.md, "Two domains on two threads". */
enum { SPLIT_MIN_COLS = 6000 };

/* With the split, two whole factorizations at once (dc_chol_factor_pair):
 * a failed whole factorization stops at its first non-positive pivot, a
 * failed split one waits for the other domain.  Only while two whole
 * factors fit in this many bytes. */
#define PAIR_MAX_BYTES 2e9

struct dc_chol {
	struct dc_csc A;
	int threads;
	struct dc_whole wh[2];  /* wh[0]: without the split; both: a pair */
	int nwhole;             /* 0, 1 or 2 of wh in use */
	struct dc_split *split; /* two domains on two threads, or NULL */
	int holder;             /* the last factorization: 0, 1 (wh), 2 (split) */
	int held;               /* a positive definite factorization is held */
	double lam;             /* of A + lam I */
	struct dc_chol_tally t;
};

int dc_chol_create(struct dc_chol **cp, const struct dc_csc *A, int threads, char *err)
{
	struct dc_chol *c = calloc(1, sizeof *c);
	if (!c) {
		snprintf(err, DC_ERRLEN, "out of memory for the Newton workspace");
		return DC_ENOMEM;
	}
	c->A = *A;
	c->threads = threads;
	int rc = DC_OK;
	if (threads >= 2 && A->ncol >= SPLIT_MIN_COLS) {
		/* a matrix that cannot be split is factorized whole */
		char e2[DC_ERRLEN];
		rc = dc_split_create(&c->split, A, e2);
		if (rc == DC_ENOMEM) {
			dc_chol_destroy(c);
			snprintf(err, DC_ERRLEN, "%s", e2);
			return rc;
		}
	}
	c->nwhole = 1;
	rc = dc_whole_init(&c->wh[0], A, err);
	if (rc == DC_OK && c->split) {
		if (2.0 * dc_whole_bytes(&c->wh[0]) <= PAIR_MAX_BYTES) {
			c->nwhole = 2;
			rc = dc_whole_init(&c->wh[1], A, err);
		} else {
			dc_whole_free(&c->wh[0]);
			memset(&c->wh[0], 0, sizeof c->wh[0]);
			c->nwhole = 0;
		}
	}
	if (rc != DC_OK) {
		dc_chol_destroy(c);
		return rc;
	}
	*cp = c;
	return DC_OK;
}

void dc_chol_destroy(struct dc_chol *c)
{
	if (!c)
		return;
	dc_split_destroy(c->split);
	for (int k = 0; k < c->nwhole; k++)
		dc_whole_free(&c->wh[k]);
	free(c);
}

int dc_chol_factor(struct dc_chol *c, double lam)
{
	double t0 = dc_now_seconds();
	int pd;
	if (c->split) {
		pd = dc_split_factor(c->split, c->A.val, lam, c->threads);
		c->holder = 2;
	} else {
		struct dc_par_saved lv = dc_par_serial_begin();
		pd = dc_whole_factor(&c->wh[0], &c->A, lam);
		dc_par_serial_end(lv);
		c->holder = 0;
	}
	c->t.factor += dc_now_seconds() - t0;
	c->held = pd == 1;
	c->lam = lam;
	return pd;
}

int dc_chol_pairs(const struct dc_chol *c)
{
	return c->nwhole == 2;
}

void dc_chol_factor_pair(struct dc_chol *c, double la, double lb, int pd[2])
{
	double t0 = dc_now_seconds();
	struct dc_par_saved lv = dc_par_pair_begin();
#pragma omp parallel for num_threads(2) schedule(static, 1)
	for (int k = 0; k < 2; k++)
		pd[k] = dc_whole_factor(&c->wh[k], &c->A, k ? lb : la);
	dc_par_pair_end(lv);
	c->t.factor += dc_now_seconds() - t0;
	c->held = pd[0] == 1 || pd[1] == 1;
	c->holder = pd[0] == 1 ? 0 : 1;
	c->lam = pd[0] == 1 ? la : lb;
}

int dc_chol_held(const struct dc_chol *c)
{
	return c->held;
}

double dc_chol_shift(const struct dc_chol *c)
{
	return c->lam;
}

long dc_chol_minor(const struct dc_chol *c)
{
	if (c->holder == 2 || !c->wh[c->holder].L)
		return -1;
	return (long)c->wh[c->holder].L->minor;
}

int dc_chol_solve(struct dc_chol *c, double *b)
{
	double t0 = dc_now_seconds();
	int rc;
	if (c->holder == 2) {
		rc = dc_split_solve(c->split, b, c->threads);
	} else {
		struct dc_par_saved lv = dc_par_serial_begin();
		rc = dc_whole_solve(&c->wh[c->holder], b);
		dc_par_serial_end(lv);
	}
	c->t.solve += dc_now_seconds() - t0;
	c->t.n_solve++;
	return rc;
}

void dc_chol_status(const struct dc_chol *c, char *buf, size_t len)
{
	if (c->holder == 2)
		snprintf(buf, len, "the two-domain factorization");
	else
		snprintf(buf, len, "status %d", c->wh[c->holder].cm.status);
}

struct dc_chol_tally dc_chol_tally(const struct dc_chol *c)
{
	return c->t;
}

void dc_chol_info(const struct dc_chol *c, struct dc_chol_info *info)
{
	memset(info, 0, sizeof *info);
	for (int k = 0; k < c->nwhole; k++)
		info->bytes_factor += dc_whole_bytes(&c->wh[k]);
	if (c->split) {
		struct dc_split_info si;
		dc_split_info(c->split, &si);
		info->nnz_factor = si.nnz_factor;
		info->flops_factor = si.flops_factor;
		info->bytes_factor += si.bytes_factor;
		info->supernodal = 1;
		info->ordering = CHOLMOD_METIS;
		info->split = 1;
		return;
	}
	const struct dc_whole *h = &c->wh[0];
	info->nnz_factor = h->cm.lnz;
	info->flops_factor = h->cm.fl;
	info->supernodal = h->L->is_super;
	info->ordering = h->L->ordering;
}
