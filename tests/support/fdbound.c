/* Error bounds for the finite-difference tests (see fdbound.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fdbound.h"
#include "testutil.h"

void fdb_init(struct fdb *b, int n)
{
	memset(b, 0, sizeof *b);
	b->n = n;
	b->Fround = calloc((size_t)n, sizeof *b->Fround);
	b->Hround = calloc((size_t)n, sizeof *b->Hround);
	b->M3 = calloc((size_t)n, sizeof *b->M3);
	b->M4 = calloc((size_t)n, sizeof *b->M4);
	b->skip = calloc((size_t)n, 1);
}

void fdb_free(struct fdb *b)
{
	free(b->Fround);
	free(b->Hround);
	free(b->M3);
	free(b->M4);
	free(b->skip);
	memset(b, 0, sizeof *b);
}

static void add_term(struct fdb *b, const int *parts, int np, double E, double Escale,
                     double G, double H, double M3, double M4, double l)
{
	b->nterm++;
	b->Esum += fabs(E);
	b->Eround += Escale + G * l;
	b->Gsum += G;
	for (int a = 0; a < np; a++) {
		int i = parts[a];
		b->Fround[i] += G + H * l;
		b->Hround[i] += H + M3 * l;
		b->M3[i] += M3;
		b->M4[i] += M4;
	}
}

static double norm3(const double *v)
{
	return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void fdb_stretch(struct fdb *b, const struct dc_bonds *bo, const double *x, double h)
{
	const double sig = sqrt(2.0), k = bo->k;
	for (int t = 0; t < bo->n; t++) {
		const int *ij = bo->ij + 2 * t;
		double d[3];
		for (int c = 0; c < 3; c++)
			d[c] = x[3 * ij[0] + c] - x[3 * ij[1] + c];
		double q = norm3(d), s = q - bo->q0;
		double E = k * s * s;
		/* worst point of the stencil */
		double ql = q - sig * h, sa = fabs(s) + sig * h;
		double G = sig * k * 2.0 * sa;
		double H = sig * sig * k * (2.0 * sa * 2.0 / ql + 2.0);
		double M3 = pow(sig, 3) * k * (2.0 * sa * 6.0 / (ql * ql) + 12.0 / ql);
		double M4 = pow(sig, 4) * k * (2.0 * sa * 24.0 / (ql * ql * ql)
		                               + 72.0 / (ql * ql));
		add_term(b, ij, 2, E, fabs(E), G, H, M3, M4, q);
	}
}

void fdb_bend(struct fdb *b, const struct dc_triplets *t, const double *x, double h)
{
	const double sig = sqrt(2.0), kb = t->k;
	for (int q = 0; q < t->n; q++) {
		const int *ijk = t->ijk + 3 * q;
		double a[3], bb[3];
		for (int c = 0; c < 3; c++) {
			a[c] = x[3 * ijk[0] + c] - x[3 * ijk[1] + c];
			bb[c] = x[3 * ijk[2] + c] - x[3 * ijk[1] + c];
		}
		double A = norm3(a), B = norm3(bb);
		double cth = (a[0] * bb[0] + a[1] * bb[1] + a[2] * bb[2]) / (A * B);
		double E = kb * (1.0 + cth);
		double l = (A < B ? A : B) - sig * h, L = A > B ? A : B;
		double G = kb * sig * 2.0 / l;
		double H = kb * sig * sig * 6.0 / (l * l);
		double M3 = kb * pow(sig, 3) * 24.0 / (l * l * l);
		double M4 = kb * pow(sig, 4) * 120.0 / (l * l * l * l);
		add_term(b, ijk, 3, E, kb, G, H, M3, M4, L);
	}
}

void fdb_ring(struct fdb *b, const struct dc_ring *r, const double *x, double h)
{
	const double k = r->k;
	for (int i = 0; i < b->n; i++) {
		const double *p = x + 3 * i;
		double s = hypot(p[0], p[1]);
		double u = s - r->R_t, w = p[2] - r->z_t;
		double dist = hypot(u, w);
		double delta = r->reach - dist;
		/* the stencil must not straddle first contact nor, with a ramp,
		 * the end of the ramp (the third derivative jumps there) */
		if (fabs(delta) < 2.0 * h || (r->ramp > 0 && fabs(delta - r->ramp) < 2.0 * h)) {
			b->skip[i] = 1;
			b->nskip++;
			continue;
		}
		if (delta < 0)
			continue; /* out of reach on the whole stencil: E = 0 */
		double dh = delta + h, dl = delta - h; /* stencil extremes of delta */
		double L = 1.0 / (s - h) + 1.0 / (dist - h);
		double E, p1, p2, p3, p4;
		if (r->law == DC_CONTACT_HERTZ) {
			E = 0.4 * k * pow(delta, 2.5);
			p1 = k * pow(dh, 1.5);
			p2 = 1.5 * k * sqrt(dh);
			p3 = 0.75 * k / sqrt(dl);
			p4 = 0.375 * k / pow(dl, 1.5);
		} else if (r->ramp > 0 && delta < r->ramp) {
			const double wr = r->ramp;
			E = k * delta * delta * delta / (6.0 * wr);
			p1 = 0.5 * k * dh * dh / wr;
			p2 = k * dh / wr;
			p3 = k / wr;
			p4 = 0.0;
		} else if (r->ramp > 0) {
			const double wr = r->ramp;
			E = 0.5 * k * (delta - 0.5 * wr) * (delta - 0.5 * wr) + k * wr * wr / 24.0;
			p1 = k * (dh - 0.5 * wr);
			p2 = k;
			p3 = 0.0;
			p4 = 0.0;
		} else {
			E = 0.5 * k * delta * delta;
			p1 = k * dh;
			p2 = k;
			p3 = 0.0;
			p4 = 0.0;
		}
		double G = p1;
		double H = p2 + 2.0 * L * p1;
		double M3 = p3 + 6.0 * L * p2 + 6.0 * L * L * p1;
		double M4 = p4 + 12.0 * L * p3 + 36.0 * L * L * p2 + 24.0 * L * L * L * p1;
		add_term(b, &i, 1, E, E, G, H, M3, M4, s + r->R_t + fabs(p[2]) + fabs(r->z_t));
	}
}

double fdb_tol_force(const struct fdb *b, int i, double h)
{
	const double C = FDB_C_ROUND, eps = TU_EPS;
	/* each of the two energies is off by dE; their difference over 2h by dE/h */
	double dE = eps * ((b->nterm > 1 ? b->nterm - 1 : 0) * b->Esum + C * b->Eround);
	double trunc = h * h / 6.0 * b->M3[i];
	double analytic = C * eps * b->Fround[i];
	return dE / h + trunc + analytic;
}

double fdb_tol_hess(const struct fdb *b, int pr, int pc, double h)
{
	const double C = FDB_C_ROUND, eps = TU_EPS;
	double dF = C * eps * b->Fround[pr];
	double m4 = b->M4[pr] < b->M4[pc] ? b->M4[pr] : b->M4[pc];
	double hr = b->Hround[pr] < b->Hround[pc] ? b->Hround[pr] : b->Hround[pc];
	return dF / h + h * h / 6.0 * m4 + C * eps * hr;
}
