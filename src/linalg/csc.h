/* A sparse symmetric matrix as the factorizations of this folder take it:
 * its upper triangle in compressed columns, rows sorted in each column (so
 * a column's last entry is its diagonal), as CHOLMOD stores a symmetric
 * matrix.  The arrays belong to the caller; the values may change between
 * calls (a new assembly on the same pattern), the pattern may not. */
#ifndef DCONE_LINALG_CSC_H
#define DCONE_LINALG_CSC_H

struct dc_csc {
	int ncol;
	long nnz;
	const long *colp;   /* ncol + 1 */
	const int *rowi;    /* nnz */
	const double *val;  /* nnz */
};

/* y = A v (ncol entries each). */
void dc_csc_mul(const struct dc_csc *A, const double *v, double *y);

/* a . b over n entries, summed in order. */
static inline double dc_dot(int n, const double *a, const double *b)
{
	double s = 0.0;
	for (int k = 0; k < n; k++)
		s += a[k] * b[k];
	return s;
}

#endif
