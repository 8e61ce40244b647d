/* Stretching term of Eq. 1:  E_s = k sum_bonds (|x_i - x_j| - q0)^2  [mJ],
 * k = (sqrt(3)/4) E h [N/mm], q0 the rest length [mm]. */
#include <math.h>

#include "core/parallel.h"
#include "terms/forces.h"
#include "terms/term.h"

double dc_stretch_single(double k, double q0, const double d[3], double g[3])
{
	double q = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
	double s = q - q0;
	double c = 2.0 * k * s / q;
	g[0] = c * d[0];
	g[1] = c * d[1];
	g[2] = c * d[2];
	return k * s * s;
}

/* d = x_i - x_j of nb bonds, by component, with scalar loads (bend.c). */
DC_NO_VECTORIZE static void gather_d(const int *ij, int nb, const double *restrict x,
                                     double d[3][DC_TERM_BLOCK])
{
	for (int u = 0; u < nb; u++) {
		const int i = ij[2 * u], j = ij[2 * u + 1];
		for (int a = 0; a < 3; a++)
			d[a][u] = x[3 * i + a] - x[3 * j + a];
	}
}

/* In blocks of DC_TERM_BLOCK, as dc_bend_range: gather, a vectorizable
 * loop of dc_stretch_single's operations, scatter in term order. */
double dc_stretch_range(const struct dc_bonds *b, int lo, int hi,
                        const double *restrict x, double *restrict f)
{
	const double k = b->k, q0 = b->q0;
	double E = 0.0;
	for (int t0 = lo; t0 < hi; t0 += DC_TERM_BLOCK) {
		const int nb = hi - t0 < DC_TERM_BLOCK ? hi - t0 : DC_TERM_BLOCK;
		const int *ij = (b->ij_forces ? b->ij_forces : b->ij) + 2 * (size_t)t0;
		double d[3][DC_TERM_BLOCK], g[3][DC_TERM_BLOCK], es[DC_TERM_BLOCK];
		gather_d(ij, nb, x, d);
		for (int u = 0; u < nb; u++) {
			const double q = sqrt(d[0][u] * d[0][u] + d[1][u] * d[1][u]
			                      + d[2][u] * d[2][u]);
			const double s = q - q0;
			const double c = 2.0 * k * s / q;
			for (int a = 0; a < 3; a++)
				g[a][u] = c * d[a][u];
			es[u] = k * s * s;
		}
		for (int u = 0; u < nb; u++) {
			const int i = ij[2 * u], j = ij[2 * u + 1];
			E += es[u];
			for (int a = 0; a < 3; a++) {
				f[3 * i + a] -= g[a][u];
				f[3 * j + a] += g[a][u];
			}
		}
	}
	return E;
}

double dc_stretch_compute(const struct dc_bonds *b, const double *restrict x,
                          double *restrict f)
{
	return dc_stretch_range(b, 0, b->n, x, f);
}

void dc_stretch_hessian(const struct dc_bonds *b, const double *x, struct dc_hess *H,
                        int nthreads)
{
	const int T = dc_par_threads(nthreads);
	(void)T;
	for (int c = 0; c < b->ncolor; c++) {
		const int lo = b->color_start[c], hi = b->color_start[c + 1];
#pragma omp parallel for schedule(static) num_threads(T) if (hi - lo >= DC_PAR_MIN)
		for (int t = lo; t < hi; t++) {
			const int i = b->ij[2 * t], j = b->ij[2 * t + 1];
			const int *slot = H->bond_slot + 3 * t;
			double d[3] = { x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1],
			                x[3 * i + 2] - x[3 * j + 2] };
			double q = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
			double u[3] = { d[0] / q, d[1] / q, d[2] / q };
			/* d2E/dxi2 = 2k [u u^T + (1 - q0/q)(I - u u^T)] */
			double t1 = 2.0 * b->k, t2 = 2.0 * b->k * (1.0 - b->q0 / q);
			double K[9], N[9];
			for (int a = 0; a < 3; a++)
				for (int e = 0; e < 3; e++) {
					double uu = u[a] * u[e];
					K[3 * a + e] = t1 * uu + t2 * ((a == e) - uu);
					N[3 * a + e] = -K[3 * a + e];
				}
			dc_hess_add(H, slot[0], K);
			dc_hess_add(H, slot[1], K);
			dc_hess_add(H, slot[2], N);
		}
	}
}

void dc_stretch_per_particle(const struct dc_bonds *b, const double *x, double *e)
{
	for (int t = 0; t < b->n; t++) {
		const int i = b->ij[2 * t], j = b->ij[2 * t + 1];
		double d[3] = { x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1],
		                x[3 * i + 2] - x[3 * j + 2] };
		double g[3];
		double E = dc_stretch_single(b->k, b->q0, d, g);
		e[i] += 0.5 * E;
		e[j] += 0.5 * E;
	}
}

/* ---- the term (terms/term.h) -------------------------------------------- */

static const void *stretch_bind(const struct dc_term_src *src)
{
	return &src->sheet->bonds;
}

static int stretch_count(const void *data, int n)
{
	(void)n;
	return ((const struct dc_bonds *)data)->n;
}

static double stretch_range(const void *data, int lo, int hi, const double *restrict x,
                            double *restrict f, struct dc_term_contact *c)
{
	(void)c;
	return dc_stretch_range(data, lo, hi, x, f);
}

/* Energy only, bond by bond (no force array to accumulate into). */
static double stretch_energy(const void *data, int n, const double *x,
                             struct dc_term_contact *c)
{
	const struct dc_bonds *b = data;
	double E = 0.0;
	(void)n;
	(void)c;
	for (int t = 0; t < b->n; t++) {
		const int i = b->ij[2 * t], j = b->ij[2 * t + 1];
		double d[3] = { x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1],
		                x[3 * i + 2] - x[3 * j + 2] }, g[3];
		E += dc_stretch_single(b->k, b->q0, d, g);
	}
	return E;
}

static void stretch_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                            int nthreads)
{
	(void)n;
	dc_stretch_hessian(data, x, H, nthreads);
}

static void stretch_per_particle(const void *data, int n, const double *x, double *e)
{
	(void)n;
	dc_stretch_per_particle(data, x, e);
}

/* bond_style harmonic has no 1/2, nor has Eq. 1: K_bond = k. */
static void stretch_lammps(const void *data, enum dc_term_lammps_part part, FILE *f)
{
	const struct dc_bonds *b = data;
	if (part == DC_TERM_LAMMPS_VARS) {
		dc_term_lammps_var(f, "K_bond", b->k,
		                   "bond_coeff [N/mm] = stretch_factor (sqrt 3/4) E h");
		dc_term_lammps_var(f, "r0", b->q0, "bond rest length = q0 [mm]");
	} else if (part == DC_TERM_LAMMPS_STYLE) {
		fprintf(f, "bond_style      harmonic\nbond_coeff      1 ${K_bond} ${r0}\n");
	}
}

static const char *const stretch_keys[] = { "stretch_factor", "E", "h", "q0", NULL };

const struct dc_term_ops dc_term_stretch = {
	.name = "stretch",
	.legend = "stretching",
	.log_name = "E_s",
	.keys = stretch_keys,
	.bind = stretch_bind,
	.count = stretch_count,
	.range = stretch_range,
	.energy = stretch_energy,
	.hessian = stretch_hessian,
	.per_particle = stretch_per_particle,
	.snap_energy = "e_stretch",
	.lammps_energy = "ebond",
	.lammps = stretch_lammps,
};
