/* Ring contact: frictionless repulsion between sheet particles and a rigid
 * torus about the z axis (centre-line radius R_t at height z_t).  With r the
 * distance of a particle from the centre-line and delta = reach - r > 0:
 *   Hooke:  E = (k/2) delta^2          [mJ], k in N/mm
 *   Hertz:  E = (2/5) k delta^(5/2)    [mJ], k in N/mm^1.5
 * Hooke with a ramp w > 0 (forces.h): the stiffness grows linearly from 0
 * to k over 0 < delta < w, so that it is continuous at first contact:
 *   delta < w:   E = k delta^3 / (6 w)
 *   delta >= w:  E = (k/2) (delta - w/2)^2 + k w^2 / 24 */
#include <math.h>

#include "core/parallel.h"
#include "terms/forces.h"
#include "terms/term.h"

/* phi(delta) and its first two derivatives (forces.h's law). */
static inline double contact_law(const struct dc_ring *r, double delta,
                                 double *d1, double *d2)
{
	return dc_contact_phi(r->law, r->k, r->ramp, delta, d1, d2);
}

/* Geometry of one particle: s = in-plane radius, u = s - R_t, w = z - z_t,
 * dist = sqrt(u^2 + w^2).  Returns 0 if out of reach.  Most particles are
 * far from the ring: they are turned away on z and on s^2 before any square
 * root, by bounds widened by 1e-12 so that the exact tests below decide
 * every case near the edge (the result is that of the exact tests alone). */
static inline int ring_geom(const struct dc_ring *r, const double p[3], double *s,
                            double *u, double *w, double *dist)
{
	*w = p[2] - r->z_t;
	if (fabs(*w) >= r->reach)
		return 0;
	const double s2 = p[0] * p[0] + p[1] * p[1];
	const double lo = r->R_t - r->reach, hi = r->R_t + r->reach;
	if ((lo > 0.0 && s2 < lo * lo * (1.0 - 1e-12)) || s2 > hi * hi * (1.0 + 1e-12))
		return 0;
	*s = sqrt(s2);
	*u = *s - r->R_t;
	if (fabs(*u) >= r->reach)
		return 0;
	*dist = sqrt(*u * *u + *w * *w);
	return *dist < r->reach && *s > 0.0;
}

int dc_ring_normal(const struct dc_ring *r, const double p[3], double *dist, double n[3])
{
	double s, u, w, d;
	if (!ring_geom(r, p, &s, &u, &w, &d) || !(d > 0.0))
		return 0;
	*dist = d;
	if (n) {
		n[0] = u / d * p[0] / s;
		n[1] = u / d * p[1] / s;
		n[2] = w / d;
	}
	return 1;
}

void dc_ring_place(const struct dc_ring *r, double p[3], double dist)
{
	double s = sqrt(p[0] * p[0] + p[1] * p[1]);
	double u = s - r->R_t, w = p[2] - r->z_t;
	double d = sqrt(u * u + w * w);
	if (!(s > 0.0) || !(d > 0.0) || !(dist > 0.0))
		return;
	double g = dist / d, sn = r->R_t + g * u;
	p[0] *= sn / s;
	p[1] *= sn / s;
	p[2] = r->z_t + g * w;
}

double dc_ring_single(const struct dc_ring *r, const double p[3], double fp[3])
{
	double s, u, w, dist;
	if (!ring_geom(r, p, &s, &u, &w, &dist))
		return 0.0;
	double d1, d2;
	double E = contact_law(r, r->reach - dist, &d1, &d2);
	/* dE/dp = -phi'(delta) n, n = d(dist)/dp = (u/dist e_s, w/dist) */
	double cn = d1 / dist;
	fp[0] += cn * u * p[0] / s;
	fp[1] += cn * u * p[1] / s;
	fp[2] += cn * w;
	return E;
}

double dc_ring_range(const struct dc_ring *r, int lo, int hi, const double *restrict x,
                     double *restrict f, int *n_contact, double *max_pen)
{
	double E = 0.0, pen = 0.0;
	int nc = 0;
	for (int i = lo; i < hi; i++) {
		double s, u, w, dist;
		if (!ring_geom(r, x + 3 * i, &s, &u, &w, &dist))
			continue;
		double delta = r->reach - dist;
		double d1, d2;
		E += contact_law(r, delta, &d1, &d2);
		if (f) {
			double cn = d1 / dist;
			f[3 * i] += cn * u * x[3 * i] / s;
			f[3 * i + 1] += cn * u * x[3 * i + 1] / s;
			f[3 * i + 2] += cn * w;
		}
		nc++;
		if (delta > pen)
			pen = delta;
	}
	if (n_contact)
		*n_contact = nc;
	if (max_pen)
		*max_pen = pen;
	return E;
}

double dc_ring_compute(const struct dc_ring *r, int n, const double *restrict x,
                       double *restrict f, int *n_contact, double *max_pen)
{
	return dc_ring_range(r, 0, n, x, f, n_contact, max_pen);
}

/* E = phi(reach - dist(s(x, y), z)).  With n = grad dist,
 *   Hdist = J^T [[w^2, -u w], [-u w, u^2]] J / dist^3 + (u/dist) (I2 - e e^T)/s
 * (J maps (x, y, z) to (s, z), e the in-plane unit radial vector), and
 *   H = phi'' n n^T - phi' Hdist. */
void dc_ring_hessian(const struct dc_ring *r, int n, const double *x,
                     struct dc_hess *H, int nthreads)
{
	const int T = dc_par_threads(nthreads);
	(void)T;
#pragma omp parallel for schedule(static) num_threads(T) if (n >= DC_PAR_MIN)
	for (int i = 0; i < n; i++) {
		if (H->dof[i] < 0)
			continue;
		const double *p = x + 3 * i;
		double s, u, w, dist;
		if (!ring_geom(r, p, &s, &u, &w, &dist))
			continue;
		double d1, d2;
		contact_law(r, r->reach - dist, &d1, &d2);
		double e[2] = { p[0] / s, p[1] / s };
		double nn[3] = { u / dist * e[0], u / dist * e[1], w / dist };
		double d3 = dist * dist * dist;
		/* (s, z) second derivatives of dist */
		double Hss = w * w / d3, Hsz = -u * w / d3, Hzz = u * u / d3;
		double J[2][3] = { { e[0], e[1], 0.0 }, { 0.0, 0.0, 1.0 } };
		double Hsz2[2][2] = { { Hss, Hsz }, { Hsz, Hzz } };
		double B[9];
		for (int a = 0; a < 3; a++)
			for (int c = 0; c < 3; c++) {
				double hd = 0.0;
				for (int m = 0; m < 2; m++)
					for (int q = 0; q < 2; q++)
						hd += J[m][a] * Hsz2[m][q] * J[q][c];
				if (a < 2 && c < 2)
					hd += (u / dist) * ((a == c) - e[a] * e[c]) / s;
				B[3 * a + c] = d2 * nn[a] * nn[c] - d1 * hd;
			}
		dc_hess_add_diag(H, i, B);
	}
}

/* ---- the term (terms/term.h) -------------------------------------------- */

/* Off where the ring is made of particles (ring_particles.c: its alt). */
static const void *contact_bind(const struct dc_term_src *src)
{
	if (src->params && src->params->ring_model == DC_RING_PARTICLES)
		return NULL;
	return src->ring;
}

static int contact_count(const void *data, int n)
{
	(void)data;
	return n;
}

static double contact_range(const void *data, int lo, int hi, const double *restrict x,
                            double *restrict f, struct dc_term_contact *c)
{
	return dc_ring_range(data, lo, hi, x, f, &c->n_contact, &c->max_pen);
}

static double contact_energy(const void *data, int n, const double *x,
                             struct dc_term_contact *c)
{
	return dc_ring_compute(data, n, x, NULL, &c->n_contact, &c->max_pen);
}

static void contact_hessian(const void *data, int n, const double *x, struct dc_hess *H,
                            int nthreads)
{
	dc_ring_hessian(data, n, x, H, nthreads);
}

static void contact_per_particle(const void *data, int n, const double *x, double *e)
{
	for (int i = 0; i < n; i++) {
		double fp[3] = { 0, 0, 0 };
		e[i] += dc_ring_single(data, x + 3 * i, fp);
	}
}

static void contact_particle_force(const void *data, int n, const double *x, double *g)
{
	for (int i = 0; i < n; i++) {
		double fp[3] = { 0, 0, 0 };
		dc_ring_single(data, x + 3 * i, fp);
		g[i] = sqrt(fp[0] * fp[0] + fp[1] * fp[1] + fp[2] * fp[2]);
	}
}

/* A particle that a trial step brings into the ring from out of reach is
 * put this fraction of the reach inside the lip (below), or shallower:
 * where its contact force is ENTRY_FORCE ftol. */
#define ENTRY_DEPTH 1e-9
#define ENTRY_FORCE 0.1

/* A particle in contact with the ring at x moves over the lip (dc_ring_normal,
 * forces.h): its distance from the ring's centre-line changes by the normal
 * part of alpha p, as in the linear model, and its tangential part follows
 * the surface.
 *
 * A particle out of reach at x that the straight step brings into the ring
 * stops at the lip: it is placed on the normal through its trial position,
 * entry = min(ENTRY_DEPTH reach, ENTRY_FORCE ftol / k) inside (3.3e-13 mm
 * on the default experiment, against equilibrium penetrations of 2e-8 to
 * 4e-7 mm; the positions' round-off there is ~1e-14 mm), so that the next iterate's
 * Hessian holds its contact stiffness and the next step gives it its
 * penetration.  H at x knows nothing of the ring there, so the straight
 * step would sink it as deep as the linear model goes, and the penalty
 * energy of that (1e-4 mm at contact_k = 3000 N/mm: 5-35 % of the sheet's
 * energy) made the line search cut the step to 1e-3-1e-1 while contacts
 * came in one or two an iteration.  Only where the stiffness is k from
 * the first contact on (Hooke without a ramp): with Hertz or a ramp it
 * vanishes at the lip, so the Hessian would not hold the contact either
 * (and with Hertz the default sheet took 368 iterations over eps 0 -> 0.2
 * instead of 351, its third cone another branch).  Measured
 * (docs/performance.md): the first load step from the flat sheet 14 -> 6
 * iterations (5,815 particles), 21 -> 6 (49,933); eps 0 -> 1 of the
 * default experiment 2,041 -> 1,880 iterations, the same events, forces
 * within 8e-9 N.  The depth's force is below ftol: a particle whose
 * equilibrium is at the lip's edge (no contact force) would otherwise be
 * put back at the depth at every step in, and feel k entry there (1.2e-6
 * N at 1e-9 reach on a coarse thin sheet, where Newton stalled at that
 * residual). */
static void contact_trial(const void *data, int nfree, const int *part, const double *x,
                          const double *p, double alpha, double ftol, double *xt)
{
	const struct dc_ring *r = data;
	const int at_lip = r->law == DC_CONTACT_HOOKE && r->ramp == 0.0;
	const double entry = at_lip ? fmin(ENTRY_DEPTH * r->reach, ENTRY_FORCE * ftol / r->k)
	                            : 0.0;
	for (int q = 0; q < nfree; q++) {
		const int i = part[q];
		double dist, nv[3];
		if (dc_ring_normal(r, x + 3 * i, &dist, nv)) {
			double dn = alpha * (nv[0] * p[3 * q] + nv[1] * p[3 * q + 1] +
			                     nv[2] * p[3 * q + 2]);
			dc_ring_place(r, xt + 3 * i, dist + dn);
		} else if (at_lip && dc_ring_normal(r, xt + 3 * i, &dist, NULL)) {
			dc_ring_place(r, xt + 3 * i, r->reach - entry);
		}
	}
}

/* A free particle in contact with the ring in x keeps its penetration in
 * xt (the secant would lift it off the lip). */
static int contact_follow(const void *data, int n, const unsigned char *fixed,
                          const double *x, double *xt)
{
	const struct dc_ring *r = data;
	int moved = 0;
	double dist, dist_t;
	for (int i = 0; i < n; i++)
		if (!fixed[i] && dc_ring_normal(r, x + 3 * i, &dist, NULL) &&
		    !(dc_ring_normal(r, xt + 3 * i, &dist_t, NULL) && dist_t == dist)) {
			dc_ring_place(r, xt + 3 * i, dist);
			moved++;
		}
	return moved;
}

/* The deck's ring: fix addforce with atom-style variables of the law. */
static const char *const lammps_ring[] = {
	"",
	"# ---- ring contact: dcone's torus -------------------------------------------",
	"# s = in-plane radius, (u, w) = offset from the centre-line in the (s, z)",
	"# plane, dist = |(u, w)|, delta = reach - dist > 0 the penetration; the",
	"# force is phi'(delta) (u/dist e_s + w/dist e_z).  The string variables are",
	"# macros, expanded into the atom-style formulas (an atom-style variable that",
	"# refers to another one re-evaluates it over all atoms, which is slow).",
	"# LAMMPS 2021 formulas have no two-argument max: (a < b) is 1 or 0; the",
	"# + 1e-300 only guards 0/0.  Only atoms of the dynamic group ringzone (the",
	"# annulus |s - R_t| < reach, |z - z_t| < reach, which holds the torus's",
	"# reach) are evaluated.",
	"variable ring_s    string sqrt(x*x+y*y)",
	"variable ring_u    string (${ring_s}-${R_t})",
	"variable ring_w    string (z-${z_t})",
	"variable ring_dist string sqrt(${ring_u}*${ring_u}+${ring_w}*${ring_w})",
	"variable ring_del  string ((${reach}-${ring_dist})*(${ring_dist}<${reach}))",
	NULL
};

static const char *const lammps_hertz[] = {
	"# Hertz: E = (2/5) k delta^(5/2), phi' = k delta^(3/2)",
	"variable ring_fn   string (${k_contact}*${ring_del}^1.5/(${ring_dist}+1e-300))",
	"variable ring_e    atom 0.4*${k_contact}*${ring_del}^2.5",
	NULL
};

static const char *const lammps_hooke[] = {
	"# Hooke: E = (k/2) delta^2, phi' = k delta",
	"variable ring_fn   string (${k_contact}*${ring_del}/(${ring_dist}+1e-300))",
	"variable ring_e    atom 0.5*${k_contact}*${ring_del}*${ring_del}",
	NULL
};

static const char *const lammps_hooke_ramp[] = {
	"# Hooke with a ramp w: E = k delta^3/(6w), phi' = k delta^2/(2w) for delta < w,",
	"# then E = (k/2)(delta - w/2)^2 + k w^2/24, phi' = k (delta - w/2)",
	"variable ring_phi1 string ((${ring_del}<${ramp})*${ring_del}*${ring_del}/(2*${ramp})+(${ring_del}>=${ramp})*(${ring_del}-0.5*${ramp}))",
	"variable ring_fn   string (${k_contact}*${ring_phi1}/(${ring_dist}+1e-300))",
	"variable ring_e    atom ${k_contact}*((${ring_del}<${ramp})*${ring_del}^3/(6*${ramp})+(${ring_del}>=${ramp})*(0.5*(${ring_del}-0.5*${ramp})^2+${ramp}*${ramp}/24))",
	NULL
};

static const char *const lammps_fix[] = {
	"variable ring_fx   atom ${ring_fn}*${ring_u}*x/(${ring_s}+1e-300)",
	"variable ring_fy   atom ${ring_fn}*${ring_u}*y/(${ring_s}+1e-300)",
	"variable ring_fz   atom ${ring_fn}*${ring_w}",
	"variable ring_on   atom ${ring_dist}<${reach}",
	"region          ring_out cylinder z 0.0 0.0 $(v_R_t+v_reach) INF INF units box",
	"region          ring_in cylinder z 0.0 0.0 $(v_R_t-v_reach) INF INF side out units box",
	"region          ring_slab block INF INF INF INF $(v_z_t-v_reach) $(v_z_t+v_reach) units box",
	"region          ring_zone intersect 3 ring_out ring_in ring_slab",
	"group           ringzone dynamic all region ring_zone every 1",
	"fix             ring ringzone addforce v_ring_fx v_ring_fy v_ring_fz energy v_ring_e",
	"fix_modify      ring energy yes",
	NULL
};

static void put_lines(FILE *f, const char *const *text)
{
	for (; *text; text++)
		fprintf(f, "%s\n", *text);
}

static void contact_lammps(const void *data, enum dc_term_lammps_part part, FILE *f)
{
	const struct dc_ring *r = data;
	const int hertz = r->law == DC_CONTACT_HERTZ;
	if (part == DC_TERM_LAMMPS_VARS) {
		fprintf(f, "# ring (contact_law = %s)\n", hertz ? "hertz" : "hooke");
		dc_term_lammps_var(f, "R_t", r->R_t, "torus centre-line radius = R_r + reach [mm]");
		dc_term_lammps_var(f, "z_t", r->z_t, "its height = reach [mm]");
		dc_term_lammps_var(f, "reach", r->reach, "ring_lip + contact_radius [mm]");
		dc_term_lammps_var(f, "k_contact", r->k,
		                   hertz ? "contact_k [N/mm^1.5]" : "contact_k [N/mm]");
		if (r->law == DC_CONTACT_HOOKE && r->ramp > 0)
			dc_term_lammps_var(f, "ramp", r->ramp, "contact_ramp [mm]");
	} else if (part == DC_TERM_LAMMPS_FIX) {
		put_lines(f, lammps_ring);
		put_lines(f, hertz ? lammps_hertz : r->ramp > 0 ? lammps_hooke_ramp : lammps_hooke);
		put_lines(f, lammps_fix);
	}
}

static const char *const contact_keys[] = { "R_r", "ring_lip", "contact_radius", "contact_k",
	                                    "contact_law", "contact_ramp", "ring_model", NULL };

const struct dc_term_ops dc_term_contact = {
	.name = "contact",
	.legend = "ring contact",
	.log_name = "E_c",
	.keys = contact_keys,
	.bind = contact_bind,
	.count = contact_count,
	.range = contact_range,
	.energy = contact_energy,
	.hessian = contact_hessian,
	.per_particle = contact_per_particle,
	.snap_force = "f_contact",
	.particle_force = contact_particle_force,
	.has_contact = 1,
	.trial = contact_trial,
	.follow = contact_follow,
	.lammps_energy = "f_ring",
	.lammps = contact_lammps,
	.alt = &dc_term_ring_particles,
};
