/* The symmetric matrix's product (csc.h). */
#include <string.h>

#include "linalg/csc.h"

void dc_csc_mul(const struct dc_csc *A, const double *v, double *y)
{
	memset(y, 0, (size_t)A->ncol * sizeof *y);
	for (int c = 0; c < A->ncol; c++)
		for (long k = A->colp[c]; k < A->colp[c + 1]; k++) {
			int r = A->rowi[k];
			y[r] += A->val[k] * v[c];
			if (r != c)
				y[c] += A->val[k] * v[r];
		}
}
