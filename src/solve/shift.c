/* The shift strategy (shift.h). */
#include <math.h>

#include "solve/shift.h"

/* An indefinite iterate whose most negative curvature mu is below MU_SHIFT
 * times the shift the sequence found is refactorized at 2 |mu| (below).
 * Measured: at the snaps of the default experiment lam / |mu| is about 5,
 * and a shift of 2 |mu| there (MU_SHIFT 0.1) changed where two of them
 * landed and cost 538 iterations over eps 0 -> 0.3 instead of 446; on the
 * paper's thinnest sheet it is about 400. */
#define MU_SHIFT 0.01

/* The mean of |H's diagonal| (each column's last entry: csc.h). */
static double mean_diag(const struct dc_csc *H)
{
	double s = 0.0;
	for (int c = 0; c < H->ncol; c++)
		s += fabs(H->val[H->colp[c + 1] - 1]);
	return s / (double)H->ncol;
}

/* With a pair of whole factors (dc_chol_pairs: two threads, the split), two
 * consecutive shifts of the sequence are tried at once where the first is
 * likely to fail, and the first positive definite of the two is taken: the
 * shift one at a time would take.  Likely to fail, measured on eps 0 ->
 * 0.35 of the default experiment: the shift 0 after a factorization that
 * needed a shift (95 of 128 failed; after one that did not, 33 of 735),
 * and the first shift l (92 of 122). */
int dc_shift_factor(struct dc_shift *s, struct dc_chol *c, const struct dc_csc *H, int skip0,
                    int *nfact)
{
	enum { NSHIFT = 41 };
	double shift[NSHIFT];
	shift[0] = 0.0;
	shift[1] = s->mu_neg > 0.0 ? 2.0 * s->mu_neg
	                           : fmax(s->lam_last * 0.1, 1e-8 * mean_diag(H));
	for (int k = 2; k < NSHIFT; k++)
		shift[k] = shift[k - 1] * 10.0;
	const int pairs = dc_chol_pairs(c);
	int pd = 0;
	for (int k = skip0 ? 1 : 0; k < NSHIFT && pd != 1;) {
		if (pairs && k + 1 < NSHIFT && (k == 0 ? s->prev_shifted : k == 1)) {
			int p2[2];
			dc_chol_factor_pair(c, shift[k], shift[k + 1], p2);
			*nfact += 2;
			if (p2[0] < 0 || p2[1] < 0)
				return -1;
			pd = p2[0] == 1 || p2[1] == 1;
			k += 2;
		} else {
			pd = dc_chol_factor(c, shift[k]);
			(*nfact)++;
			if (pd < 0)
				return -1;
			k++;
		}
	}
	if (pd != 1)
		return -1;
	const double lam = dc_chol_shift(c);
	if (lam == 0.0) {
		s->lam_last *= 0.1;
		s->mu_neg = 0.0;
	} else {
		s->lam_last = lam;
	}
	s->prev_shifted = lam > 0.0;
	return 1;
}

int dc_shift_far_below(struct dc_shift *s, double mu, double lam)
{
	const int far = mu < 0.0 && -mu < MU_SHIFT * lam;
	if (far)
		s->mu_neg = -mu;
	return far;
}
