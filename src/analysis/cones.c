/* Cones: the arcs of the ring that the sheet has lifted off, from touching
 * particles or from the sheet-ring gap profile, classified as major cones
 * or narrow sectors. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dcone/analysis.h"

void dc_cone_opts_default(struct dc_cone_opts *o, double q0, double R_t, double h)
{
	o->contact_gap_min = 3.0 * q0 / R_t;
	o->gap_min = q0 / R_t;
	o->touch = h / 4.0;
	o->lift_min = h;
	o->narrow_frac = 0.5;
	o->narrow_abs = 0.0;
}

/* Angle wrapped into [-pi, pi). */
static double wrap_angle(double a)
{
	a = fmod(a + M_PI, 2.0 * M_PI);
	if (a < 0)
		a += 2.0 * M_PI;
	return a - M_PI;
}

struct arcs {
	struct dc_cone *cone;
	int cap, n;
};

static void emit(struct arcs *A, double lo, double width, double lift)
{
	if (A->n < A->cap) {
		struct dc_cone *c = &A->cone[A->n];
		c->lo = lo;
		c->hi = lo + width;
		c->half_angle = 0.5 * width;
		c->centre = wrap_angle(lo + 0.5 * width);
		c->lift = lift;
		c->major = 1;
	}
	A->n++;
}

static int cmp_centre(const void *a, const void *b)
{
	double x = ((const struct dc_cone *)a)->centre, y = ((const struct dc_cone *)b)->centre;
	return (x > y) - (x < y);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Sorts, classifies and sums up the stored arcs. */
static int finish(struct arcs *A, int n_touch, const struct dc_cone_opts *o,
                  struct dc_cone_set *res, char *err)
{
	res->n_touch = n_touch;
	res->n_arcs = A->n;
	res->n_major = res->n_narrow = 0;
	res->theta_mean = res->theta_max = NAN;
	if (A->n > A->cap) {
		snprintf(err, DC_ERRLEN, "cones: %d lifted arcs found but room for only %d", A->n,
		         A->cap);
		return DC_EINVAL;
	}
	if (A->n == 0)
		return DC_OK;
	qsort(A->cone, (size_t)A->n, sizeof *A->cone, cmp_centre);
	double tmax = 0, sum = 0;
	for (int k = 0; k < A->n; k++)
		if (A->cone[k].half_angle > tmax)
			tmax = A->cone[k].half_angle;
	for (int k = 0; k < A->n; k++) {
		double t = A->cone[k].half_angle;
		A->cone[k].major = !(t < o->narrow_frac * tmax || t < o->narrow_abs);
		if (A->cone[k].major) {
			res->n_major++;
			sum += t;
		} else {
			res->n_narrow++;
		}
	}
	res->theta_max = tmax;
	res->theta_mean = res->n_major ? sum / res->n_major : NAN;
	return DC_OK;
}

static int check_common(const struct dc_cone_opts *o, char *err)
{
	if (!(o->narrow_frac >= 0 && o->narrow_frac <= 1) || !(o->narrow_abs >= 0)) {
		snprintf(err, DC_ERRLEN,
		         "cones: narrow_frac = %g must be in [0, 1] and narrow_abs = %g >= 0",
		         o->narrow_frac, o->narrow_abs);
		return DC_EINVAL;
	}
	return DC_OK;
}

int dc_ring_contact_mask(const struct dc_ring *r, int n, const double *x, double tol,
                         unsigned char *contact)
{
	int nc = 0;
	double lim = r->reach + tol;
	for (int i = 0; i < n; i++) {
		const double *p = x + 3 * i;
		double u = hypot(p[0], p[1]) - r->R_t, w = p[2] - r->z_t;
		contact[i] = hypot(u, w) < lim;
		nc += contact[i];
	}
	return nc;
}

int dc_cones_from_contacts(int n, const double *x, const unsigned char *contact,
                           const struct dc_cone_opts *o, double *work,
                           struct dc_cone *cone, int cap, struct dc_cone_set *res,
                           char *err)
{
	int rc = check_common(o, err);
	if (rc != DC_OK)
		return rc;
	if (!(o->contact_gap_min > 0)) {
		snprintf(err, DC_ERRLEN, "cones: contact_gap_min = %g rad must be positive",
		         o->contact_gap_min);
		return DC_EINVAL;
	}
	int m = 0;
	for (int i = 0; i < n; i++)
		if (contact[i])
			work[m++] = atan2(x[3 * i + 1], x[3 * i]);
	struct arcs A = { cone, cap, 0 };
	if (m > 0) {
		qsort(work, (size_t)m, sizeof *work, cmp_double);
		for (int j = 0; j < m; j++) {
			double next = j + 1 < m ? work[j + 1] : work[0] + 2.0 * M_PI;
			double gap = next - work[j];
			if (gap > o->contact_gap_min)
				emit(&A, work[j], gap, NAN);
		}
	}
	return finish(&A, m, o, res, err);
}

int dc_ring_gap_profile(const struct dc_lattice_map *m, const struct dc_ring *r,
                        const double *x, const double *x_ref, int nbin, double *g,
                        char *err)
{
	if (nbin < 1) {
		snprintf(err, DC_ERRLEN, "gap profile: nbin = %d must be positive", nbin);
		return DC_EINVAL;
	}
	for (int b = 0; b < nbin; b++)
		g[b] = INFINITY;
	const double band = r->reach + 2.0 * m->q0;
	enum { K = 4 }; /* samples at spacing q0 / K on each triangle */
	/* the two triangles of the rhombus at (a, b): (a,b) (a+1,b) (a,b+1) and
	 * (a+1,b) (a+1,b+1) (a,b+1) */
	static const int tri[2][3][2] = { { { 0, 0 }, { 1, 0 }, { 0, 1 } },
	                                  { { 1, 0 }, { 1, 1 }, { 0, 1 } } };
	for (int jb = 0; jb < m->nb; jb++) {
		for (int ja = 0; ja < m->na; ja++) {
			if (m->id[(size_t)jb * (size_t)m->na + (size_t)ja] < 0)
				continue;
			for (int t = 0; t < 2; t++) {
				int v[3], near = 0;
				for (int c = 0; c < 3; c++) {
					int a = ja + tri[t][c][0], b = jb + tri[t][c][1];
					v[c] = a < m->na && b < m->nb ? m->id[(size_t)b * (size_t)m->na + (size_t)a] : -1;
					if (v[c] < 0)
						break;
					const double *p = x + 3 * v[c];
					double u = hypot(p[0], p[1]) - r->R_t, w = p[2] - r->z_t;
					if (hypot(u, w) < band)
						near = 1;
				}
				if (v[0] < 0 || v[1] < 0 || v[2] < 0 || !near)
					continue;
				const double *p0 = x + 3 * v[0], *p1 = x + 3 * v[1], *p2 = x + 3 * v[2];
				for (int i = 0; i <= K; i++) {
					for (int j = 0; i + j <= K; j++) {
						double w1 = (double)i / K, w2 = (double)j / K, w0 = 1.0 - w1 - w2;
						double q[3];
						for (int c = 0; c < 3; c++)
							q[c] = w0 * p0[c] + w1 * p1[c] + w2 * p2[c];
						double s = hypot(q[0], q[1]);
						double sep = hypot(s - r->R_t, q[2] - r->z_t) - r->reach;
						double phi = atan2(q[1], q[0]);
						if (x_ref) {
							const double *r0 = x_ref + 3 * v[0], *r1 = x_ref + 3 * v[1],
							             *r2 = x_ref + 3 * v[2];
							phi = atan2(w0 * r0[1] + w1 * r1[1] + w2 * r2[1],
							            w0 * r0[0] + w1 * r1[0] + w2 * r2[0]);
						}
						int bin = (int)floor((phi + M_PI) / (2.0 * M_PI) * nbin);
						if (bin < 0)
							bin = 0;
						if (bin >= nbin)
							bin = nbin - 1;
						if (sep < g[bin])
							g[bin] = sep;
					}
				}
			}
		}
	}
	return DC_OK;
}

int dc_cones_from_gap(int nbin, const double *g, const struct dc_cone_opts *o,
                      struct dc_cone *cone, int cap, struct dc_cone_set *res,
                      char *err)
{
	int rc = check_common(o, err);
	if (rc != DC_OK)
		return rc;
	if (nbin < 1 || !(o->gap_min >= 0) || !(o->lift_min >= o->touch)) {
		snprintf(err, DC_ERRLEN,
		         "cones: nbin = %d must be positive, gap_min = %g >= 0 and lift_min = %g "
		         ">= touch = %g", nbin, o->gap_min, o->lift_min, o->touch);
		return DC_EINVAL;
	}
	const double dphi = 2.0 * M_PI / nbin;
	int first = -1, n_touch = 0;
	for (int b = 0; b < nbin; b++)
		if (g[b] <= o->touch) {
			if (first < 0)
				first = b;
			n_touch++;
		}
	struct arcs A = { cone, cap, 0 };
	if (first >= 0) {
		/* walk once round from the first touching bin; a NAN bin counts as
		 * lifted by an unknown amount (fmax ignores it) */
		int last = 0;
		double peak = -INFINITY;
		for (int s = 1; s <= nbin; s++) {
			int b = (first + s) % nbin;
			if (g[b] <= o->touch) {
				double width = (s - last) * dphi;
				if (s - last > 1 && peak > o->lift_min && width > o->gap_min)
					emit(&A, -M_PI + ((first + last) % nbin + 0.5) * dphi, width, peak);
				last = s;
				peak = -INFINITY;
			} else {
				peak = isnan(g[b]) ? fmax(peak, INFINITY) : fmax(peak, g[b]);
			}
		}
	}
	return finish(&A, n_touch, o, res, err);
}
