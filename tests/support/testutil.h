/* Helpers shared by the unit tests: sheets, a deterministic random number
 * generator, strongly deformed configurations, rigid motions and central
 * finite differences.  Compiled into every test program. */
#ifndef DCONE_TESTUTIL_H
#define DCONE_TESTUTIL_H

#include <float.h>
#include <stdint.h>

#include "terms/forces.h"
#include "linalg/hessian.h"
#include "dcone/sheet.h"

/* Unit round-off of double (2^-53): the size of one rounding error. */
#define TU_EPS (DBL_EPSILON / 2)

/* Builds a sheet of radius R_p [mm], spacing q0 [mm], clamp radius R_c [mm],
 * modulus E [MPa], thickness h [mm], stretch and bend factors 1; fails the
 * current cmocka test if the library refuses. */
void tu_sheet_build(struct dc_sheet *s, double R_p, double q0, double R_c,
                    double E, double h);

struct dc_lattice_map;

/* tu_sheet_build() and the lattice map m of the sheet (for the tests of
 * the analysis); fails the current cmocka test if the library refuses.
 * Free both with tu_sheet_map_free(). */
void tu_sheet_map_build(struct dc_sheet *s, struct dc_lattice_map *m, double R_p,
                        double q0, double R_c, double E, double h);
void tu_sheet_map_free(struct dc_sheet *s, struct dc_lattice_map *m);

/* xorshift64* (Vigna 2016): deterministic across platforms, so every test
 * sees the same configurations on every run. */
struct tu_rng {
	uint64_t s;
};
void tu_rng_seed(struct tu_rng *r, uint64_t seed);
uint64_t tu_rng_u64(struct tu_rng *r);
double tu_rng_uniform(struct tu_rng *r);              /* [0, 1) */
double tu_rng_range(struct tu_rng *r, double lo, double hi); /* [lo, hi) */

/* A strongly deformed configuration x (3n) of the reference sheet x0 (3n,
 * centred at the origin, z = 0), R the largest in-plane radius in x0:
 *   - a random in-plane affine stretch (diagonal strains in [-8%, +8%],
 *     shear in [-5%, +5%]),
 *   - a smooth large bending z = b1 r^2/R + b2 (x^2 - y^2)/R, b1 in
 *     [0.25, 0.35], b2 in [-0.1, 0.1] (edge slope about 0.6: bonds there
 *     are stretched by the bending alone by about 15%),
 *   - independent random displacements uniform in [-amp, amp] in each of
 *     the three components of every particle (amp = 0.2 q0 is "strong":
 *     bond lengths then range over about [0.4, 1.6] q0).
 * The bending and stretch are applied before the noise. */
void tu_random_deform(const double *x0, int n, double amp, struct tu_rng *rng,
                      double *x);

/* The sheet x (3n) beyond x = X_F folded back over itself: a hairpin about
 * the line x = X_F, z = a (each particle keeps its height's distance from
 * that line), its far side a layer at 2a - z (isometric for z = 0); tilt > 0
 * lowers the far side further by tilt times its distance from the fold (so
 * that it passes through the near one). */
void tu_fold(double *x, int n, double X_F, double a, double tilt);

/* A uniformly random rotation matrix (row-major 3x3) from a random unit
 * quaternion. */
void tu_random_rotation(struct tu_rng *rng, double Q[9]);

/* out_i = Q x_i + t for every particle (out may not alias x). */
void tu_rigid_motion(const double *x, int n, const double Q[9], const double t[3],
                     double *out);

/* Largest |x[k]| over 3n coordinates. */
double tu_max_abs(const double *x, int n3);

/* An energy term as a callback: zeroes f (3n), sets f = -dE/dx, returns E. */
typedef double (*tu_energy_fn)(void *ctx, const double *x, double *f);

/* Central difference of E along coordinate k with step h:
 * (E(x + h e_k) - E(x - h e_k)) / (x_k^+ - x_k^-), dividing by the step
 * actually taken (the difference of the two rounded coordinates, which is
 * exact), so the rounding of x_k +- h adds no error.  x is restored
 * bitwise.  f is scratch (3n). */
double tu_fd_energy(tu_energy_fn fn, void *ctx, double *x, int k, double h,
                    double *f);

/* Central difference of the forces along coordinate k with step h:
 * dF[r] = (F_r(x + h e_k) - F_r(x - h e_k)) / (x_k^+ - x_k^-) for all 3n
 * rows r, i.e. minus column k of the Hessian.  x is restored bitwise.  fp
 * and fm are scratch (3n). */
void tu_fd_force(tu_energy_fn fn, void *ctx, double *x, int k, double h, int n3,
                 double *fp, double *fm, double *dF);

/* 1 if entry (r, c) of the full symmetric matrix is in H's pattern. */
int tu_hess_has(const struct dc_hess *H, int r, int c);

/* Dense linear algebra on the free dofs (test-sized problems only; n x n
 * row-major).  tu_hess_dense: H (its upper triangle) as the full symmetric
 * matrix, malloc'd.  tu_dense_cholesky: A - shift I = L L^T, L into the
 * lower triangle of F; 0, or -1 if not positive definite.
 * tu_dense_chol_solve: b = (L L^T)^-1 b with that F. */
double *tu_hess_dense(const struct dc_hess *H);
int tu_dense_cholesky(const double *A, double shift, int n, double *F);
void tu_dense_chol_solve(const double *F, int n, double *b);

#endif /* DCONE_TESTUTIL_H */
