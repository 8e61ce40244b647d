/* Sparse Hessian over the free degrees of freedom, stored as the upper
 * triangle of a compressed-column matrix whose pattern is fixed for a sheet
 * (bond pairs, triplet pairs and the diagonal) and, where a term couples
 * other pairs (the self-contact's), those pairs given when it is built:
 * the symbolic analysis of the factorization is done once per pattern.
 * Energy terms add 3x3 blocks through the slots precomputed for the bonds
 * and triplets here, or the slot of any pair of the pattern
 * (dc_hess_pair_slot). */
#ifndef DCONE_HESSIAN_H
#define DCONE_HESSIAN_H

#include "dcone/sheet.h"

struct dc_hess {
	int n;          /* particles */
	int nfree;      /* free particles */
	int *dof;       /* n: free index of each particle, -1 if constrained */
	int *part;      /* nfree: particle of each free index */
	int ncol;       /* 3 * nfree */
	long nnz;
	long *colp;     /* ncol + 1 */
	int *rowi;      /* nnz */
	double *val;    /* nnz */
	/* block table: block b has 3 column bases: entry (a, c) of the block
	 * lives at val[base[3b + c] + a] (for a diagonal block only a <= c). */
	int nblock;
	long *base;     /* 3 * nblock */
	unsigned char *isdiag; /* nblock: 1 for diagonal blocks */
	int *diag_blk;  /* nfree: block id of each diagonal block */
	/* slots: for every term the block ids it writes, -1 where a particle is
	 * constrained; a negative id -2-b means block b transposed. */
	int *bond_slot; /* 3 per bond: ii, jj, ij */
	int *trip_slot; /* 6 per triplet: ii, jj, kk, ij, jk, ik */
	/* the off-diagonal blocks' pairs of free indices (p < q), sorted by
	 * column q then row p: block b is pair[b] */
	struct dc_hess_pair { int q, p; } *pair;
	int npair;
};

/* Builds the pattern for the sheet's bonds and triplets; particles with
 * fixed[i] != 0 are constrained and carry no degrees of freedom. */
int dc_hess_build(struct dc_hess *H, const struct dc_sheet *s,
                  const unsigned char *fixed, char *err);
/* The same pattern with the blocks of nextra more pairs of particles
 * (extra[2t], extra[2t + 1]; pairs already there, or with a constrained
 * particle, add nothing). */
int dc_hess_build_pairs(struct dc_hess *H, const struct dc_sheet *s,
                        const unsigned char *fixed, const int *extra, int nextra, char *err);
void dc_hess_free(struct dc_hess *H);

/* The slot of the block (rows of particle i, columns of j) for
 * dc_hess_add: -1 where either is constrained or the pattern has no such
 * block (dc_hess_has_pair says). */
int dc_hess_pair_slot(const struct dc_hess *H, int i, int j);
/* 1 if the pattern holds the block of particles i and j (or either is
 * constrained, or i = j). */
int dc_hess_has_pair(const struct dc_hess *H, int i, int j);
void dc_hess_zero(struct dc_hess *H);

/* Adds B (row-major 3x3, B[3a + c] = d2E / dx_p,a dx_q,c) through slot id. */
void dc_hess_add(struct dc_hess *H, int slot, const double B[9]);

/* Adds B to the diagonal block of particle p (no-op if p is constrained). */
void dc_hess_add_diag(struct dc_hess *H, int p, const double B[9]);

/* Dense copy of entry (r, c) of the full symmetric matrix (tests only). */
double dc_hess_get(const struct dc_hess *H, int r, int c);

#endif /* DCONE_HESSIAN_H */
