/* The indenter's contact (support = indent): a rigid, frictionless sphere
 * of radius R on the ring's axis, its top at the travel d (the model's
 * load), or for R = 0 a point force on the sheet's centre particle along z
 * (support/indent.h, its law):
 *   sphere:  E = (K/3) sum_i (R - |x_i - C|)^3 over |x_i - C| < R,
 *            C = (0, 0, d - R)                                      [mJ]
 *   point:   E = (K/3) (d - z_c)^3 where z_c < d
 * K = indenter_k [N/mm^2], R = indenter_radius [mm].  On where the
 * parameters give it a stiffness (indenter_k > 0: for support = indent its
 * auto value; for another support it stays unresolved, 0); its items are the particles (the sphere) or
 * the centre particle alone (the point). */
#include <math.h>

#include "dcone/params.h"
#include "support/indent.h"
#include "terms/term.h"

_Static_assert(sizeof(struct dc_indenter) <= DC_TERM_STORE, "the indenter fits a term's store");

static const void *indenter_bind(const struct dc_term_src *src)
{
	if (!src->params || !(src->params->indenter_k > 0.0) || !src->sheet)
		return NULL;
	return src->params;
}

static const void *indenter_bind_store(const struct dc_term_src *src, void *store)
{
	struct dc_indenter *in = store;
	*in = (struct dc_indenter){ src->params->indenter_radius, src->params->indenter_k,
	                            src->load, src->sheet->centre };
	return in;
}

static int indenter_count(const void *data, int n)
{
	const struct dc_indenter *in = data;
	return in->R == 0.0 ? 1 : n;
}

/* The particle of item q. */
static inline int item(const struct dc_indenter *in, int q)
{
	return in->R == 0.0 ? in->centre : q;
}

static double indenter_range(const void *data, int lo, int hi, const double *restrict x,
                             double *restrict f, struct dc_term_contact *c)
{
	const struct dc_indenter *in = data;
	double E = 0.0;
	for (int q = lo; q < hi; q++) {
		const int i = item(in, q);
		double g[3] = { 0, 0, 0 }, dEdd, pen;
		E += dc_indenter_single(in, x + 3 * i, g, &dEdd, &pen);
		if (!(pen > 0.0))
			continue;
		if (f)
			for (int a = 0; a < 3; a++)
				f[3 * i + a] += g[a];
		c->n_contact++;
		if (pen > c->max_pen)
			c->max_pen = pen;
	}
	return E;
}

static double indenter_energy(const void *data, int n, const double *x,
                              struct dc_term_contact *c)
{
	return indenter_range(data, 0, indenter_count(data, n), x, NULL, c);
}

static void indenter_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                             int nthreads)
{
	const struct dc_indenter *in = data;
	(void)nthreads;
	for (int q = 0; q < indenter_count(data, n); q++) {
		const int i = item(in, q);
		if (H->dof[i] < 0)
			continue;
		double B[9];
		dc_indenter_block(in, x + 3 * i, B);
		if (B[0] != 0.0 || B[4] != 0.0 || B[8] != 0.0)
			dc_hess_add_diag(H, i, B);
	}
}

static void indenter_per_particle(const void *data, int n, const double *x, double *e)
{
	const struct dc_indenter *in = data;
	for (int q = 0; q < indenter_count(data, n); q++) {
		const int i = item(in, q);
		double g[3] = { 0, 0, 0 }, dEdd, pen;
		e[i] += dc_indenter_single(in, x + 3 * i, g, &dEdd, &pen);
	}
}

/* The deck's indenter: LAMMPS's fix indent, the same law (E = (K/3)
 * delta^3, its energy f_indent, in the minimizer's energy by fix_modify),
 * moved by the deck's load v_d (the travel [mm], which the deck defines);
 * v_F_indenter the force on it along z, dE/dd [N] (fix indent's vector is
 * the force the atoms put on the indenter: its z component is -dE/dd).
 * The sphere's centre is (0, 0, d - R) on all atoms; the point is a plane
 * z = d below which the centre particle alone (group centre) is pushed. */
static void indenter_lammps(const void *data, enum dc_term_lammps_part part, FILE *f)
{
	const struct dc_indenter *in = data;
	if (part == DC_TERM_LAMMPS_VARS) {
		fprintf(f, "# indenter (indenter_radius = %.17g mm: %s)\n", in->R,
		        in->R == 0.0 ? "a point force on the centre particle" : "a sphere");
		dc_term_lammps_var(f, "indenter_k", in->K, "indenter_k [N/mm^2]: E = (K/3) delta^3");
		if (in->R > 0.0)
			dc_term_lammps_var(f, "indenter_R", in->R, "indenter_radius [mm]");
	} else if (part == DC_TERM_LAMMPS_FIX) {
		fprintf(f, "\n# ---- indenter: fix indent ---------------------------------------------------\n"
		        "# its top at the travel d (variable d, the load); F_indenter = dE/dd [N]\n");
		if (in->R > 0.0)
			fprintf(f, "variable        zc equal v_d-${indenter_R}\n"
			        "fix             indent all indent ${indenter_k} sphere 0.0 0.0 v_zc "
			        "${indenter_R} side out units box\n");
		else
			fprintf(f, "group           centre id %d\n"
			        "fix             indent centre indent ${indenter_k} plane z v_d lo "
			        "units box\n", in->centre + 1);
		fprintf(f, "fix_modify      indent energy yes\n"
		        "variable        F_indenter equal -f_indent[3]\n");
	}
}

static const char *const indenter_keys[] = { "indenter_radius", "indenter_k", NULL };

const struct dc_term_ops dc_term_indenter = {
	.name = "indenter",
	.legend = "indenter contact",
	.log_name = "E_i",
	.keys = indenter_keys,
	.bind = indenter_bind,
	.bind_store = indenter_bind_store,
	.count = indenter_count,
	.range = indenter_range,
	.energy = indenter_energy,
	.hessian = indenter_hessian,
	.per_particle = indenter_per_particle,
	.has_contact = 1,
	.lammps_energy = "f_indent",
	.lammps = indenter_lammps,
};
