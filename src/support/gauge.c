/* The gauge of a support's rigid modes (gauge.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "support/gauge.h"

static double norm3(const double v[3])
{
	return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* M_mc = v_m(x_{j_c}) . n_c. */
static void mode_matrix(const struct dc_gauge *g, const double *x, double M[DC_MAX_MODES][DC_MAX_MODES])
{
	for (int m = 0; m < g->n; m++)
		for (int c = 0; c < g->n; c++) {
			double v[3];
			dc_mode_motion(&g->mode[m], x + 3 * g->part[c], v);
			M[m][c] = v[0] * g->dir[c][0] + v[1] * g->dir[c][1] + v[2] * g->dir[c][2];
		}
}

/* |M^-1| (entrywise absolute values) into A by Gauss-Jordan with partial
 * pivoting; 0 if M is singular (a pivot below 1e-12 of M's largest entry). */
static int abs_inverse(int n, double M[DC_MAX_MODES][DC_MAX_MODES],
                       double A[DC_MAX_MODES][DC_MAX_MODES])
{
	double big = 0.0;
	for (int r = 0; r < n; r++)
		for (int c = 0; c < n; c++) {
			A[r][c] = r == c;
			big = fmax(big, fabs(M[r][c]));
		}
	for (int c = 0; c < n; c++) {
		int p = c;
		for (int r = c + 1; r < n; r++)
			if (fabs(M[r][c]) > fabs(M[p][c]))
				p = r;
		if (!(fabs(M[p][c]) > 1e-12 * big))
			return 0;
		for (int k = 0; k < n; k++) {
			double t = M[c][k]; M[c][k] = M[p][k]; M[p][k] = t;
			t = A[c][k]; A[c][k] = A[p][k]; A[p][k] = t;
		}
		const double d = M[c][c];
		for (int k = 0; k < n; k++) {
			M[c][k] /= d;
			A[c][k] /= d;
		}
		for (int r = 0; r < n; r++)
			if (r != c) {
				const double s = M[r][c];
				for (int k = 0; k < n; k++) {
					M[r][k] -= s * M[c][k];
					A[r][k] -= s * A[c][k];
				}
			}
	}
	for (int r = 0; r < n; r++)
		for (int c = 0; c < n; c++)
			A[r][c] = fabs(A[r][c]);
	return 1;
}

int dc_gauge_build(struct dc_gauge *g, const struct dc_sheet *s, const unsigned char *fixed,
                   const struct dc_mode *modes, int nm, const double *x, double k, char *err)
{
	memset(g, 0, sizeof *g);
	if (nm > DC_MAX_MODES) {
		snprintf(err, DC_ERRLEN, "%d rigid modes: at most %d", nm, DC_MAX_MODES);
		return DC_EINVAL;
	}
	g->k = k;
	struct dc_mode held[DC_MAX_MODES];
	int nh = 0;
	for (int m = 0; m < nm; m++) {
		if (modes[m].held)
			held[nh++] = modes[m];
		else
			g->soft[g->n_soft++] = modes[m];
	}
	modes = held;
	nm = nh;
	for (int c = 0; c < nm; c++) {
		/* the free particle where the mode moves most, the nearest the
		 * sheet centre of equals */
		int best = -1;
		double vbest = 0.0;
		for (int i = 0; i < s->n; i++) {
			if (fixed[i])
				continue;
			double v[3];
			dc_mode_motion(&modes[c], x + 3 * i, v);
			const double a = norm3(v);
			if (best < 0 || a > vbest * (1.0 + 1e-12) ||
			    (a >= vbest * (1.0 - 1e-12) && s->r0[i] < s->r0[best] - 1e-12)) {
				best = i;
				vbest = a;
			}
		}
		if (best < 0 || !(vbest > 0.0)) {
			snprintf(err, DC_ERRLEN, "the rigid mode '%s' moves no free particle",
			         modes[c].name);
			return DC_EINVAL;
		}
		double v[3];
		dc_mode_motion(&modes[c], x + 3 * best, v);
		g->mode[c] = modes[c];
		g->part[c] = best;
		for (int a = 0; a < 3; a++)
			g->dir[c][a] = v[a] / vbest;
		const double *xi = x + 3 * best;
		g->b[c] = g->dir[c][0] * xi[0] + g->dir[c][1] * xi[1] + g->dir[c][2] * xi[2];
		g->n = c + 1;
	}
	double M[DC_MAX_MODES][DC_MAX_MODES], A[DC_MAX_MODES][DC_MAX_MODES];
	mode_matrix(g, x, M);
	if (!abs_inverse(g->n, M, A)) {
		snprintf(err, DC_ERRLEN, "the gauge of %d rigid modes does not hold them "
		         "independently (its matrix is singular)", g->n);
		g->n = 0;
		return DC_EINVAL;
	}
	return DC_OK;
}

void dc_gauge_turn(const struct dc_gauge *g, int nfree, const int *part, const double *x,
                   const double *p, double alpha, double *xt)
{
	for (int m = 0; m < g->n_soft; m++) {
		const struct dc_mode *md = &g->soft[m];
		if (md->kind != DC_MODE_ROTATE)
			continue;
		double pv = 0.0, vv = 0.0;
		for (int q = 0; q < nfree; q++) {
			double v[3];
			dc_mode_motion(md, x + 3 * part[q], v);
			pv += p[3 * q] * v[0] + p[3 * q + 1] * v[1] + p[3 * q + 2] * v[2];
			vv += v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
		}
		if (!(vv > 0.0))
			continue;
		const double th = alpha * pv / vv, c1 = cos(th) - 1.0, s1 = sin(th) - th;
		const double *a = md->axis;
		for (int q = 0; q < nfree; q++) {
			const double *xi = x + 3 * part[q];
			const double r[3] = { xi[0] - md->point[0], xi[1] - md->point[1],
			                      xi[2] - md->point[2] };
			const double ar = a[0] * r[0] + a[1] * r[1] + a[2] * r[2];
			double v[3];
			dc_mode_motion(md, xi, v);
			for (int k = 0; k < 3; k++)
				xt[3 * part[q] + k] += c1 * (r[k] - ar * a[k]) + s1 * v[k];
		}
	}
}

/* r turned by theta about the unit axis ax: into out. */
static void turn(const double ax[3], double theta, const double r[3], double out[3])
{
	const double c = cos(theta), s = sin(theta);
	const double ar = ax[0] * r[0] + ax[1] * r[1] + ax[2] * r[2];
	const double x[3] = { ax[1] * r[2] - ax[2] * r[1], ax[2] * r[0] - ax[0] * r[2],
	                      ax[0] * r[1] - ax[1] * r[0] };
	for (int k = 0; k < 3; k++)
		out[k] = c * r[k] + s * x[k] + (1.0 - c) * ar * ax[k];
}

void dc_gauge_fit(const struct dc_gauge *g, int n, const unsigned char *fixed, const double *a,
                  const double *b, double th[DC_MAX_MODES])
{
	for (int m = 0; m < DC_MAX_MODES; m++)
		th[m] = 0.0;
	for (int m = 0; m < g->n_soft; m++) {
		const struct dc_mode *md = &g->soft[m];
		if (md->kind != DC_MODE_ROTATE)
			continue;
		/* the angle of the best fit: atan2(sum (ax x r) . r', sum r_perp . r') */
		double sn = 0.0, cs = 0.0;
		for (int i = 0; i < n; i++) {
			if (fixed[i])
				continue;
			double v[3], r[3], rp[3];
			for (int k = 0; k < 3; k++) {
				r[k] = a[3 * i + k] - md->point[k];
				rp[k] = b[3 * i + k] - md->point[k];
			}
			dc_mode_motion(md, a + 3 * i, v);
			const double ar = md->axis[0] * r[0] + md->axis[1] * r[1] + md->axis[2] * r[2];
			for (int k = 0; k < 3; k++) {
				sn += v[k] * rp[k];
				cs += (r[k] - ar * md->axis[k]) * rp[k];
			}
		}
		th[m] = atan2(sn, cs);
	}
}

void dc_gauge_turned(const struct dc_gauge *g, const double th[DC_MAX_MODES], const double *ai,
                     double out[3])
{
	for (int k = 0; k < 3; k++)
		out[k] = ai[k];
	for (int m = 0; m < g->n_soft; m++) {
		const struct dc_mode *md = &g->soft[m];
		if (md->kind != DC_MODE_ROTATE)
			continue;
		const double r[3] = { out[0] - md->point[0], out[1] - md->point[1],
		                      out[2] - md->point[2] };
		double o[3];
		turn(md->axis, th[m], r, o);
		for (int k = 0; k < 3; k++)
			out[k] = o[k] + md->point[k];
	}
}

double dc_gauge_distance(const struct dc_gauge *g, int n, const unsigned char *fixed,
                         const double *a, const double *b)
{
	double th[DC_MAX_MODES];
	dc_gauge_fit(g, n, fixed, a, b, th);
	double c2 = 0.0;
	for (int i = 0; i < n; i++) {
		if (fixed[i])
			continue;
		double p[3];
		dc_gauge_turned(g, th, a + 3 * i, p);
		double s = 0.0;
		for (int k = 0; k < 3; k++)
			s += (p[k] - b[3 * i + k]) * (p[k] - b[3 * i + k]);
		c2 = fmax(c2, s);
	}
	return sqrt(c2);
}

double dc_gauge_eval(const struct dc_gauge *g, const double *x, double *f)
{
	double E = 0.0;
	for (int c = 0; c < g->n; c++) {
		const double R = dc_gauge_reaction(g, c, x);
		E += 0.5 * R * R / g->k;
		if (f)
			for (int a = 0; a < 3; a++)
				f[3 * g->part[c] + a] += R * g->dir[c][a];
	}
	return E;
}

double dc_gauge_check(const struct dc_gauge *g, const struct dc_sheet *s,
                      const unsigned char *fixed, const double *x, double res, double *bound)
{
	double rmax = 0.0;
	for (int c = 0; c < g->n; c++)
		rmax = fmax(rmax, fabs(dc_gauge_reaction(g, c, x)));
	double M[DC_MAX_MODES][DC_MAX_MODES], A[DC_MAX_MODES][DC_MAX_MODES];
	double sv[DC_MAX_MODES] = { 0 };
	mode_matrix(g, x, M);
	*bound = 0.0;
	if (!abs_inverse(g->n, M, A)) {
		*bound = NAN;
		return rmax;
	}
	for (int m = 0; m < g->n; m++)
		for (int i = 0; i < s->n; i++)
			if (!fixed[i]) {
				double v[3];
				dc_mode_motion(&g->mode[m], x + 3 * i, v);
				sv[m] += norm3(v);
			}
	for (int c = 0; c < g->n; c++) {
		double b = 0.0;
		for (int m = 0; m < g->n; m++)
			b += A[c][m] * res * sv[m];
		*bound = fmax(*bound, b);
	}
	return rmax;
}
