/* The ring as particles (ring_model = particles): m fixed particles on the
 * torus's centre-line (radius R_t about the z axis at height z_t, the
 * ring's axis; the sheet carries the offset), c_j = (R_t cos(j dth),
 * R_t sin(j dth), z_t), dth = 2 pi/m, m = ceil(2 pi R_t / ring_spacing).
 * Each sheet particle x_i feels each ring particle within the reach by the
 * ring's contact law (forces.h) of its own distance r_ij = |x_i - c_j|:
 *   E = sum_ij phi(reach - r_ij),  Hooke: phi = (k/2) delta^2  [mJ]
 * with k = contact_k: a particle straight above one ring particle, pressed
 * along the normal, sees the torus's law exactly while it touches that one
 * alone (docs/model.md, "The ring as particles", derives the rest: up to
 * twice the stiffness between two ring particles, a^2/(8 reach) deeper).
 * It is the same slot as the torus (its columns E_contact, n_contact): the
 * contact statistics count the sheet particles within reach of a ring
 * particle and the largest pair penetration.  Its LAMMPS deck is the ring
 * as atoms of type 3 and pair_style nm/cut with n = -1, m = -2, which is
 * (k/2)(reach - r)^2 exactly (docs/lammps.md). */
#include <math.h>
#include <string.h>

#include "core/parallel.h"
#include "terms/forces.h"
#include "terms/term.h"

/* The bound term's data (in its store: DC_TERM_STORE bytes). */
struct ringp {
	struct dc_ring ring;   /* centre-line, reach, law, k, ramp */
	int m;                 /* number of ring particles */
};
_Static_assert(sizeof(struct ringp) <= DC_TERM_STORE, "the ring's particles fit the store");

int dc_ring_particles_count(const struct dc_ring *r, double spacing)
{
	if (!(spacing > 0.0) || !(r->R_t > 0.0))
		return 0;
	const double m = ceil(2.0 * M_PI * r->R_t / spacing * (1.0 - 1e-12));
	return m < 3.0 ? 3 : m > 1e8 ? 100000000 : (int)m;
}

void dc_ring_particle_pos(const struct dc_ring *r, int m, int j, double c[3])
{
	const double a = 2.0 * M_PI * (double)j / (double)m;
	c[0] = r->R_t * cos(a);
	c[1] = r->R_t * sin(a);
	c[2] = r->z_t;
}

/* Sheet particle p against the ring's particles: returns its energy, adds
 * dE/dp into g and (B not NULL) d2E/dp2 into B[9], and sets *npair to the
 * pairs within reach and *pen to the largest penetration (both untouched
 * where there are none).  Only the ring particles whose angle is within
 * the window a distance below the reach allows are visited: with s the
 * in-plane radius of p, u = s - R_t, w = z - z_t, r^2 = u^2 + w^2 + 2 s R_t
 * (1 - cos(theta - phi)) < reach^2 needs 1 - cos(theta - phi) < (reach^2 -
 * u^2 - w^2)/(2 s R_t) (so none beyond the torus's reach); the window is
 * widened by one particle on each side and every pair is decided by the
 * exact test r < reach. */
static double ringp_particle(const struct ringp *rp, const double p[3], double g[3],
                             double *B, int *npair, double *pen)
{
	const struct dc_ring *r = &rp->ring;
	const double w = p[2] - r->z_t;
	if (fabs(w) >= r->reach)
		return 0.0;
	const double s = sqrt(p[0] * p[0] + p[1] * p[1]);
	const double u = s - r->R_t;
	const double room = r->reach * r->reach - u * u - w * w;
	if (!(room > 0.0) || !(s > 0.0))
		return 0.0;
	const int m = rp->m;
	const double dth = 2.0 * M_PI / m;
	const double c1 = 1.0 - room / (2.0 * s * r->R_t);
	const double half = c1 <= -1.0 ? M_PI : acos(c1);
	int lo, hi;
	if (2.0 * half + 2.0 * dth >= 2.0 * M_PI) {
		lo = 0;
		hi = m - 1;
	} else {
		const double phi = atan2(p[1], p[0]);
		lo = (int)floor((phi - half) / dth) - 1;
		hi = (int)ceil((phi + half) / dth) + 1;
	}
	double E = 0.0;
	for (int jj = lo; jj <= hi; jj++) {
		const int j = ((jj % m) + m) % m;
		double c[3];
		dc_ring_particle_pos(r, m, j, c);
		const double d[3] = { p[0] - c[0], p[1] - c[1], p[2] - c[2] };
		const double rr = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
		if (!(rr < r->reach) || !(rr > 0.0))
			continue;
		const double delta = r->reach - rr;
		double d1, d2;
		E += dc_contact_phi(r->law, r->k, r->ramp, delta, &d1, &d2);
		const double nv[3] = { d[0] / rr, d[1] / rr, d[2] / rr };
		for (int a = 0; a < 3; a++)
			g[a] -= d1 * nv[a];
		if (B)
			for (int a = 0; a < 3; a++)
				for (int b = 0; b < 3; b++)
					B[3 * a + b] += d2 * nv[a] * nv[b] -
					                d1 * ((a == b) - nv[a] * nv[b]) / rr;
		++*npair;
		if (delta > *pen)
			*pen = delta;
	}
	return E;
}

double dc_ring_particles_single(const struct dc_ring *r, int m, const double p[3],
                                double fp[3])
{
	const struct ringp rp = { *r, m };
	double g[3] = { 0, 0, 0 }, pen = 0.0;
	int np = 0;
	const double E = ringp_particle(&rp, p, g, NULL, &np, &pen);
	for (int a = 0; a < 3; a++)
		fp[a] -= g[a];
	return E;
}

/* ---- the term (terms/term.h) -------------------------------------------- */

static const void *ringp_bind(const struct dc_term_src *src)
{
	if (!src->ring || !src->params || src->params->ring_model != DC_RING_PARTICLES ||
	    dc_ring_particles_count(src->ring, src->params->ring_spacing) == 0)
		return NULL;
	return src->ring;
}

static const void *ringp_bind_store(const struct dc_term_src *src, void *store)
{
	struct ringp *rp = store;
	rp->ring = *src->ring;
	rp->m = dc_ring_particles_count(src->ring, src->params->ring_spacing);
	return rp;
}

static int ringp_count(const void *data, int n)
{
	(void)data;
	return n;
}

static double ringp_range(const void *data, int lo, int hi, const double *restrict x,
                          double *restrict f, struct dc_term_contact *c)
{
	double E = 0.0, pen = 0.0;
	int nc = 0;
	for (int i = lo; i < hi; i++) {
		double g[3] = { 0, 0, 0 };
		int np = 0;
		E += ringp_particle(data, x + 3 * i, g, NULL, &np, &pen);
		if (np == 0)
			continue;
		nc++;
		if (f)
			for (int a = 0; a < 3; a++)
				f[3 * i + a] -= g[a];
	}
	c->n_contact = nc;
	c->max_pen = pen;
	return E;
}

static double ringp_energy(const void *data, int n, const double *x, struct dc_term_contact *c)
{
	return ringp_range(data, 0, n, x, NULL, c);
}

/* Each sheet particle's block: sum over its pairs of
 *   phi'' n n^T - phi' (I - n n^T)/r,  n = (x_i - c_j)/r
 * (the ring's particles are fixed: no off-diagonal blocks). */
static void ringp_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                          int nthreads)
{
	const int T = dc_par_threads(nthreads);
	(void)T;
#pragma omp parallel for schedule(static) num_threads(T) if (n >= DC_PAR_MIN)
	for (int i = 0; i < n; i++) {
		if (H->dof[i] < 0)
			continue;
		double g[3] = { 0, 0, 0 }, B[9] = { 0 }, pen = 0.0;
		int np = 0;
		ringp_particle(data, x + 3 * i, g, B, &np, &pen);
		if (np > 0)
			dc_hess_add_diag(H, i, B);
	}
}

static void ringp_per_particle(const void *data, int n, const double *x, double *e)
{
	for (int i = 0; i < n; i++) {
		double g[3] = { 0, 0, 0 }, pen = 0.0;
		int np = 0;
		e[i] += ringp_particle(data, x + 3 * i, g, NULL, &np, &pen);
	}
}

static void ringp_particle_force(const void *data, int n, const double *x, double *gm)
{
	for (int i = 0; i < n; i++) {
		double g[3] = { 0, 0, 0 }, pen = 0.0;
		int np = 0;
		ringp_particle(data, x + 3 * i, g, NULL, &np, &pen);
		gm[i] = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
	}
}

/* ---- its LAMMPS deck ------------------------------------------------------ */

static int ringp_lammps_atoms(const void *data, int j, double c[3])
{
	const struct ringp *rp = data;
	if (j >= 0 && j < rp->m)
		dc_ring_particle_pos(&rp->ring, rp->m, j, c);
	return rp->m;
}

static const char *const lammps_style[] = {
	"# ---- ring contact: the ring's particles (type 3, fixed) ----------------------",
	"# pair_style nm/cut E = E0/(n - m) [m (r0/r)^n - n (r0/r)^m] with n = -1, m = -2,",
	"# r0 = the cutoff = reach and E0 = k reach^2/2, shifted to 0 at the cutoff:",
	"# E = (k/2) (reach - r)^2 for r < reach, dcone's Hooke law of each pair.  Only",
	"# sheet-ring pairs: sheet-sheet and ring-ring pairs are excluded.",
	"group           ring type 3",
	"group           sheet type 1 2",
	"pair_style      nm/cut ${reach}",
	"pair_coeff      * * $(0.5*v_k_contact*v_reach*v_reach:%.17g) ${reach} -1.0 -2.0",
	"pair_modify     shift yes",
	"neigh_modify    exclude type 1 1 exclude type 1 2 exclude type 2 2 exclude type 3 3",
	NULL
};

static const char *const lammps_fix[] = {
	"",
	"# the ring's atoms stay where they are (fix nve and fix move leave them out;",
	"# setforce keeps them in the minimizer), and the sheet atoms within reach of",
	"# a ring atom are its contacts",
	"fix             ringhold ring setforce 0.0 0.0 0.0",
	"group           ringzone type 1 2",
	"compute         ring_cn ringzone coord/atom cutoff ${reach} group ring",
	"variable        ring_on atom c_ring_cn>0",
	NULL
};

static void ringp_lammps(const void *data, enum dc_term_lammps_part part, FILE *f)
{
	const struct ringp *rp = data;
	const struct dc_ring *r = &rp->ring;
	const char *const *text = part == DC_TERM_LAMMPS_STYLE ? lammps_style
	                          : part == DC_TERM_LAMMPS_FIX ? lammps_fix : NULL;
	if (part == DC_TERM_LAMMPS_VARS) {
		fprintf(f, "# ring (ring_model = particles: %d atoms of type 3 on the centre-line "
		        "of radius %.17g mm at z = %.17g mm; contact_law = hooke)\n", rp->m, r->R_t,
		        r->z_t);
		dc_term_lammps_var(f, "reach", r->reach, "ring_lip + contact_radius [mm]");
		dc_term_lammps_var(f, "k_contact", r->k, "contact_k [N/mm]");
	}
	for (; text && *text; text++)
		fprintf(f, "%s\n", *text);
}

static const char *const ringp_keys[] = { "R_r", "ring_lip", "contact_radius", "contact_k",
	                                  "contact_law", "contact_ramp", "ring_model",
	                                  "ring_spacing", NULL };

const struct dc_term_ops dc_term_ring_particles = {
	.name = "contact",
	.legend = "ring contact",
	.log_name = "E_c",
	.keys = ringp_keys,
	.bind = ringp_bind,
	.bind_store = ringp_bind_store,
	.count = ringp_count,
	.range = ringp_range,
	.energy = ringp_energy,
	.hessian = ringp_hessian,
	.per_particle = ringp_per_particle,
	.snap_force = "f_contact",
	.particle_force = ringp_particle_force,
	.has_contact = 1,
	.lammps_energy = "evdwl",
	.lammps = ringp_lammps,
	.lammps_atoms = ringp_lammps_atoms,
};
