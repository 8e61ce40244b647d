/* Error bounds for the finite-difference tests of the energy terms.
 *
 * A central difference with step h of a function computed with absolute
 * rounding error at most delta differs from the derivative by at most
 *     delta / h  +  (h^2 / 6) max |f'''|          (round-off + truncation).
 * The tests compare with the analytic value, itself rounded, so the bound
 * used is round-off + truncation + the analytic value's own rounding.  This
 * file computes, for one energy term at one configuration x, the scales
 * that enter, all from a priori derivative bounds (never from the errors
 * observed), per term t and summed onto every particle the term touches:
 *
 *   G_t   bound on |grad E_t| along any unit direction,
 *   H_t   bound on the second directional derivative (so on every entry,
 *         and on the operator norm, of the term's Hessian),
 *   M3_t, M4_t  bounds on the third and fourth directional derivatives,
 *         hence on every mixed partial of that order (Banach 1938: for a
 *         symmetric multilinear form on a real Hilbert space the norm equals
 *         the sup over the diagonal v = v = ... = v),
 *   l_t   the length that sets the absolute rounding of the term's inputs.
 *
 * Derivative bounds (majorant series, valid along any unit direction v of
 * the term's coordinates):
 *   stretch, q = |d|, s = q - q0; d moves at speed sigma <= sqrt 2; along a
 *     line |q^(m)| <= m!/q^(m-1), so with E = k s^2 (Leibniz)
 *       |E^(n)| <= sigma^n k [2|s| n!/q^(n-1) + (n-1) n!/q^(n-2)],
 *   bend, E = kb (1 + a^.b^), a, b move at speed <= sqrt 2; along a line a
 *     unit vector a^ turns by psi with |psi^(m)| <= (m-1)!/|a|^m, so
 *     |a^^(m)| <= m!/|a|^m and |E^(n)| <= kb sigma^n (n+1)!/l^n,
 *     l = min(|a|, |b|),
 *   ring, E = phi(reach - dist), dist the distance to the centre-line:
 *     composing the majorants of s = |p_xy| and of |(s - R_t, z - z_t)|
 *     gives |dist^(m)| <= m! L^(m-1), L = 1/s + 1/dist, hence (Faa di Bruno)
 *       G = phi',  H = phi'' + 2L phi',  M3 = |phi'''| + 6L phi'' + 6L^2 phi',
 *       M4 = |phi''''| + 12L|phi'''| + 36L^2 phi'' + 24L^3 phi'.
 * All are evaluated at the worst point of the stencil (lengths shortened,
 * |s| and delta moved by sigma*h), so they hold over the whole stencil.
 *
 * Rounding: a term's value is a chain of fewer than 8 dependent floating-
 * point operations on each path from the coordinates, each off by at most
 * eps = 2^-53 relative, and the coordinate differences (d, a, b, s - R_t)
 * are exact up to eps*l_t, so the value of a term is off by at most
 *     C_ROUND eps (Escale_t + G_t l_t),      C_ROUND = 16 (twice 8),
 * (Escale_t = |E_t| for stretch and ring, kb for bend, whose cosine carries
 * an absolute error of a few eps even when E_t ~ 0), a gradient by
 * C_ROUND eps (G_t + H_t l_t), a Hessian block by C_ROUND eps (H_t + M3_t
 * l_t).  Accumulating m terms into one force adds (m-1) eps sum |g_t|,
 * below G_t's share of C_ROUND; summing the n terms of the energy adds at
 * most (n-1) eps sum |E_t| for any order or tree of summation. */
#ifndef DCONE_FDBOUND_H
#define DCONE_FDBOUND_H

#include "terms/forces.h"

enum { FDB_C_ROUND = 16 };

struct fdb {
	int n;            /* particles */
	int nterm;        /* terms summed into the energy */
	double Esum;      /* sum_t |E_t| */
	double Eround;    /* sum_t (Escale_t + G_t l_t) */
	double Gsum;      /* sum_t G_t */
	double *Fround;   /* n: sum over i's terms of G_t + H_t l_t */
	double *Hround;   /* n: sum over i's terms of H_t + M3_t l_t */
	double *M3;       /* n: sum over i's terms of M3_t */
	double *M4;       /* n: sum over i's terms of M4_t */
	unsigned char *skip; /* n: 1 where the term is not smooth on the stencil */
	int nskip;
};

void fdb_init(struct fdb *b, int n);
void fdb_free(struct fdb *b);

/* Adds the scales of every bond / triplet / ring contact at x for steps h. */
void fdb_stretch(struct fdb *b, const struct dc_bonds *bo, const double *x, double h);
void fdb_bend(struct fdb *b, const struct dc_triplets *t, const double *x, double h);
/* Particles within 2h of the edge of the contact zone (|delta| < 2h) are
 * marked skip: there the Hooke law's second derivative jumps and the Hertz
 * law's third derivative is unbounded, so no Taylor bound holds on the
 * stencil. */
void fdb_ring(struct fdb *b, const struct dc_ring *r, const double *x, double h);

/* Bound on |FD - F| for a coordinate of particle i, FD the central
 * difference of the energy with step h, F the computed force. */
double fdb_tol_force(const struct fdb *b, int i, double h);

/* Bound on |FD - H_rc| for rows of particle pr and columns of particle pc,
 * FD the central difference of the forces with step h, H_rc the assembled
 * Hessian entry.  Uses the terms common to pr and pc (the smaller sum). */
double fdb_tol_hess(const struct fdb *b, int pr, int pc, double h);

#endif /* DCONE_FDBOUND_H */
