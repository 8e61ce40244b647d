/* Bending term of Eq. 1:  E_b = kb sum_triplets (1 + cos theta_ijk)  [mJ],
 * kb = E h^3 / (8 sqrt(3)), theta the angle at the middle particle j between
 * a = x_i - x_j and b = x_k - x_j (theta = pi, E = 0 when straight). */
#include <float.h>
#include <math.h>

#include "core/parallel.h"
#include "terms/forces.h"
#include "terms/term.h"

static inline double dot3(const double *a, const double *b)
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* With rA2 = 1/|a|^2, rB2 = 1/|b|^2 and rAB = 1/(|a||b|) = sqrt(rA2 rB2):
 * cos = (a.b) rAB, dcos/da = b rAB - cos a rA2, dcos/db = a rAB - cos b rB2
 * (two divisions and one square root per triplet). */
double dc_bend_single(double kb, const double a[3], const double b[3],
                      double ga[3], double gb[3])
{
	const double rA2 = 1.0 / dot3(a, a), rB2 = 1.0 / dot3(b, b);
	const double rAB = sqrt(rA2 * rB2);
	const double c = dot3(a, b) * rAB;
	const double kab = kb * rAB, kca = kb * c * rA2, kcb = kb * c * rB2;
	for (int m = 0; m < 3; m++) {
		ga[m] = kab * b[m] - kca * a[m];
		gb[m] = kab * a[m] - kcb * b[m];
	}
	return kb * (1.0 + c);
}

/* a = x_i - x_j, b = x_k - x_j of nb triplets, by component.  Scalar
 * loads: vector gathers (which -march=native would use here) are slower
 * when x does not fit in the cache (measured on a 1e6-particle sheet). */
DC_NO_VECTORIZE static void gather_ab(const int *ijk, int nb, const double *restrict x,
                                      double a[3][DC_TERM_BLOCK],
                                      double b[3][DC_TERM_BLOCK])
{
	for (int u = 0; u < nb; u++) {
		const int i = ijk[3 * u], j = ijk[3 * u + 1], k = ijk[3 * u + 2];
		for (int m = 0; m < 3; m++) {
			a[m][u] = x[3 * i + m] - x[3 * j + m];
			b[m][u] = x[3 * k + m] - x[3 * j + m];
		}
	}
}

/* The triplets in blocks of DC_TERM_BLOCK: gather a and b into arrays by
 * component, compute the gradients in a loop without branches or calls
 * (which the compiler vectorizes), scatter.  Every element is computed with
 * the same operations as dc_bend_single and the energies are summed in
 * term order, so the result is dc_bend_single's, term by term. */
double dc_bend_range(const struct dc_triplets *t, int lo, int hi,
                     const double *restrict x, double *restrict f)
{
	const double kb = t->k;
	double E = 0.0;
	for (int q0 = lo; q0 < hi; q0 += DC_TERM_BLOCK) {
		const int nb = hi - q0 < DC_TERM_BLOCK ? hi - q0 : DC_TERM_BLOCK;
		const int *ijk = (t->ijk_forces ? t->ijk_forces : t->ijk) + 3 * (size_t)q0;
		double a[3][DC_TERM_BLOCK], b[3][DC_TERM_BLOCK];
		double ga[3][DC_TERM_BLOCK], gb[3][DC_TERM_BLOCK], eb[DC_TERM_BLOCK];
		gather_ab(ijk, nb, x, a, b);
		for (int u = 0; u < nb; u++) {
			const double rA2 = 1.0 / (a[0][u] * a[0][u] + a[1][u] * a[1][u]
			                          + a[2][u] * a[2][u]);
			const double rB2 = 1.0 / (b[0][u] * b[0][u] + b[1][u] * b[1][u]
			                          + b[2][u] * b[2][u]);
			const double rAB = sqrt(rA2 * rB2);
			const double c = (a[0][u] * b[0][u] + a[1][u] * b[1][u]
			                  + a[2][u] * b[2][u]) * rAB;
			const double kab = kb * rAB, kca = kb * c * rA2, kcb = kb * c * rB2;
			for (int m = 0; m < 3; m++) {
				ga[m][u] = kab * b[m][u] - kca * a[m][u];
				gb[m][u] = kab * a[m][u] - kcb * b[m][u];
			}
			eb[u] = kb * (1.0 + c);
		}
		for (int u = 0; u < nb; u++) {
			const int i = ijk[3 * u], j = ijk[3 * u + 1], k = ijk[3 * u + 2];
			E += eb[u];
			for (int m = 0; m < 3; m++) {
				f[3 * i + m] -= ga[m][u];
				f[3 * k + m] -= gb[m][u];
				f[3 * j + m] += ga[m][u] + gb[m][u];
			}
		}
	}
	return E;
}

double dc_bend_compute(const struct dc_triplets *t, const double *restrict x,
                       double *restrict f)
{
	return dc_bend_range(t, 0, t->n, x, f);
}

/* Second derivatives of kb cos(theta) with respect to a and b:
 *   Haa = kb [-(b a^T + a b^T)/(A^3 B) + 3c a a^T/A^4 - c I/A^2]
 *   Hab = kb [I/(AB) - b b^T/(A B^3) - a a^T/(A^3 B) + c a b^T/(A^2 B^2)]
 *   Hbb = Haa with a and b exchanged;  Hba = Hab^T.
 * With x_i -> a, x_k -> b, x_j -> -(a + b) the blocks over (i, j, k) are
 *   ii = Haa, kk = Hbb, ik = Hab, ij = -(Haa + Hab), jk = -(Hab + Hbb),
 *   jj = Haa + Hab + Hba + Hbb. */
void dc_bend_hessian(const struct dc_triplets *t, const double *x, struct dc_hess *H,
                     int nthreads)
{
	const int T = dc_par_threads(nthreads);
	(void)T;
	for (int c = 0; c < t->ncolor; c++) {
		const int lo = t->color_start[c], hi = t->color_start[c + 1];
#pragma omp parallel for schedule(static) num_threads(T) if (hi - lo >= DC_PAR_MIN)
		for (int q = lo; q < hi; q++) {
			const int i = t->ijk[3 * q], j = t->ijk[3 * q + 1], k = t->ijk[3 * q + 2];
			const int *slot = H->trip_slot + 6 * q;
			double a[3], b[3];
			for (int m = 0; m < 3; m++) {
				a[m] = x[3 * i + m] - x[3 * j + m];
				b[m] = x[3 * k + m] - x[3 * j + m];
			}
			double A2 = dot3(a, a), B2 = dot3(b, b);
			double A = sqrt(A2), B = sqrt(B2), AB = A * B;
			double cth = dot3(a, b) / AB;
			double kb = t->k;
			double Haa[9], Hbb[9], Hab[9], Hij[9], Hjk[9], Hjj[9];
			for (int m = 0; m < 3; m++)
				for (int n = 0; n < 3; n++) {
					double I = (m == n);
					Haa[3 * m + n] = kb * (-(b[m] * a[n] + a[m] * b[n]) / (A2 * AB)
					                       + 3.0 * cth * a[m] * a[n] / (A2 * A2)
					                       - cth * I / A2);
					Hbb[3 * m + n] = kb * (-(a[m] * b[n] + b[m] * a[n]) / (B2 * AB)
					                       + 3.0 * cth * b[m] * b[n] / (B2 * B2)
					                       - cth * I / B2);
					Hab[3 * m + n] = kb * (I / AB - b[m] * b[n] / (B2 * AB)
					                       - a[m] * a[n] / (A2 * AB)
					                       + cth * a[m] * b[n] / (A2 * B2));
				}
			for (int m = 0; m < 3; m++)
				for (int n = 0; n < 3; n++) {
					Hij[3 * m + n] = -(Haa[3 * m + n] + Hab[3 * m + n]);
					/* (j, k): d/dx_j,m of dE/db_n = -(Hab + Hbb)[m][n] */
					Hjk[3 * m + n] = -(Hab[3 * m + n] + Hbb[3 * m + n]);
					Hjj[3 * m + n] = Haa[3 * m + n] + Hab[3 * m + n]
					                 + Hab[3 * n + m] + Hbb[3 * m + n];
				}
			dc_hess_add(H, slot[0], Haa);
			dc_hess_add(H, slot[1], Hjj);
			dc_hess_add(H, slot[2], Hbb);
			dc_hess_add(H, slot[3], Hij);
			dc_hess_add(H, slot[4], Hjk);
			dc_hess_add(H, slot[5], Hab);
		}
	}
}

void dc_bend_per_particle(const struct dc_triplets *t, const double *x, double *e)
{
	for (int q = 0; q < t->n; q++) {
		const int i = t->ijk[3 * q], j = t->ijk[3 * q + 1], k = t->ijk[3 * q + 2];
		double a[3], b[3], ga[3], gb[3];
		for (int m = 0; m < 3; m++) {
			a[m] = x[3 * i + m] - x[3 * j + m];
			b[m] = x[3 * k + m] - x[3 * j + m];
		}
		e[j] += dc_bend_single(t->k, a, b, ga, gb);
	}
}

/* ---- the term (terms/term.h) -------------------------------------------- */

static const void *bend_bind(const struct dc_term_src *src)
{
	return &src->sheet->trip;
}

static int bend_count(const void *data, int n)
{
	(void)n;
	return ((const struct dc_triplets *)data)->n;
}

static double bend_range(const void *data, int lo, int hi, const double *restrict x,
                         double *restrict f, struct dc_term_contact *c)
{
	(void)c;
	return dc_bend_range(data, lo, hi, x, f);
}

/* Energy only, triplet by triplet. */
static double bend_energy(const void *data, int n, const double *x,
                          struct dc_term_contact *c)
{
	const struct dc_triplets *t = data;
	double E = 0.0;
	(void)n;
	(void)c;
	for (int u = 0; u < t->n; u++) {
		const int *q = t->ijk + 3 * u;
		double a[3], b[3], ga[3], gb[3];
		for (int m = 0; m < 3; m++) {
			a[m] = x[3 * q[0] + m] - x[3 * q[1] + m];
			b[m] = x[3 * q[2] + m] - x[3 * q[1] + m];
		}
		E += dc_bend_single(t->k, a, b, ga, gb);
	}
	return E;
}

/* Each triplet's cos theta = (a . b) / (|a| |b|) carries at most about 9
 * roundings of a quantity of magnitude 1 (the dot product's three
 * products and two sums, 1/|a|^2, 1/|b|^2, the square root, the product)
 * and 1 + cos one more: |error| <= 10 DBL_EPSILON kb a triplet, whatever
 * its energy kb (1 + cos) (near zero where the sheet is nearly flat); the
 * sum of n nonnegative energies adds at most n DBL_EPSILON E.  On
 * Chaieb's sheet (R_r = 15, h = 0.1, q0 = 0.25: kb = 0.26 mJ, 42,459
 * triplets) the energy differences of trial points that differ by 1e-9 mm
 * scattered by 2e-14 mJ; this bound is 2.5e-11 mJ. */
static double bend_roundoff(const void *data, int n, const double *x, double energy)
{
	const struct dc_triplets *t = data;
	(void)n;
	(void)x;
	return (double)t->n * DBL_EPSILON * (10.0 * fabs(t->k) + fabs(energy));
}

static void bend_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                         int nthreads)
{
	(void)n;
	dc_bend_hessian(data, x, H, nthreads);
}

static void bend_per_particle(const void *data, int n, const double *x, double *e)
{
	(void)n;
	dc_bend_per_particle(data, x, e);
}

/* angle_style cosine: E = K_angle (1 + cos theta), one angle per triplet. */
static void bend_lammps(const void *data, enum dc_term_lammps_part part, FILE *f)
{
	const struct dc_triplets *t = data;
	if (part == DC_TERM_LAMMPS_VARS)
		dc_term_lammps_var(f, "K_angle", t->k,
		                   "angle_coeff [mJ] = bend_factor E h^3/(8 sqrt 3)");
	else if (part == DC_TERM_LAMMPS_STYLE)
		fprintf(f, "angle_style     cosine\nangle_coeff     1 ${K_angle}\n");
}

static const char *const bend_keys[] = { "bend_factor", "E", "h", NULL };

const struct dc_term_ops dc_term_bend = {
	.name = "bend",
	.legend = "bending",
	.log_name = "E_b",
	.keys = bend_keys,
	.bind = bend_bind,
	.count = bend_count,
	.range = bend_range,
	.energy = bend_energy,
	.hessian = bend_hessian,
	.per_particle = bend_per_particle,
	.roundoff = bend_roundoff,
	.snap_energy = "e_bend",
	.lammps_energy = "eangle",
	.lammps = bend_lammps,
};
