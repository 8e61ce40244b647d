/* The triangular lattice in a disk: particles, bonds, collinear triplets,
 * clamp, the colouring of terms used by the threaded Hessian and the
 * particle order of terms used by the force kernels. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/sheet.h"

/* The three lattice directions in lattice coordinates (ia, ib):
 * (1,0) is +x, (0,1) is 60 degrees, (-1,1) is 120 degrees. */
static const int lat_dir[3][2] = { { 1, 0 }, { 0, 1 }, { -1, 1 } };

static int cmp_key(const void *a, const void *b)
{
	const long long p = *(const long long *)a, q = *(const long long *)b;
	return (p > q) - (p < q);
}

int dc_force_order(const int *idx, int nterm, int arity, int **out)
{
	*out = malloc(((size_t)nterm * (size_t)arity + 1) * sizeof **out);
	long long *key = malloc(((size_t)nterm + 1) * sizeof *key);
	if (!*out || !key) {
		free(*out);
		free(key);
		*out = NULL;
		return DC_ENOMEM;
	}
	for (int t = 0; t < nterm; t++) {
		const int *q = idx + (size_t)arity * t;
		const int kp = arity == 2 ? (q[0] < q[1] ? q[0] : q[1]) : q[1];
		key[t] = (long long)kp << 32 | (long long)t;
	}
	qsort(key, (size_t)nterm, sizeof *key, cmp_key);
	for (int u = 0; u < nterm; u++) {
		const int t = (int)(key[u] & 0xffffffffLL);
		memcpy(*out + (size_t)arity * u, idx + (size_t)arity * t,
		       (size_t)arity * sizeof **out);
	}
	free(key);
	return DC_OK;
}

int dc_color_terms(int *idx, int nterm, int arity, int npart, int *ncolor,
                   int **color_start)
{
	uint64_t *used = calloc((size_t)npart, sizeof *used);
	int *col = malloc((size_t)(nterm > 0 ? nterm : 1) * sizeof *col);
	int *tmp = malloc((size_t)(nterm > 0 ? nterm : 1) * (size_t)arity * sizeof *tmp);
	int *start = NULL;
	int nc = 0;
	if (!used || !col || !tmp)
		goto nomem;
	for (int t = 0; t < nterm; t++) {
		uint64_t m = 0;
		for (int a = 0; a < arity; a++)
			m |= used[idx[t * arity + a]];
		if (m == UINT64_MAX)
			goto nomem; /* more than 64 colours: cannot happen on a lattice */
		int c = 0;
		while (m & ((uint64_t)1 << c))
			c++;
		col[t] = c;
		for (int a = 0; a < arity; a++)
			used[idx[t * arity + a]] |= (uint64_t)1 << c;
		if (c + 1 > nc)
			nc = c + 1;
	}
	start = calloc((size_t)nc + 2, sizeof *start);
	if (!start)
		goto nomem;
	for (int t = 0; t < nterm; t++)
		start[col[t] + 1]++;
	for (int c = 0; c < nc; c++)
		start[c + 1] += start[c];
	{
		int *pos = calloc((size_t)nc + 1, sizeof *pos);
		if (!pos)
			goto nomem;
		for (int c = 0; c < nc; c++)
			pos[c] = start[c];
		for (int t = 0; t < nterm; t++) {
			int p = pos[col[t]]++;
			memcpy(tmp + (size_t)p * arity, idx + (size_t)t * arity,
			       (size_t)arity * sizeof *idx);
		}
		free(pos);
	}
	memcpy(idx, tmp, (size_t)nterm * (size_t)arity * sizeof *idx);
	free(used);
	free(col);
	free(tmp);
	*ncolor = nc;
	*color_start = start;
	return DC_OK;
nomem:
	free(used);
	free(col);
	free(tmp);
	free(start);
	return DC_ENOMEM;
}

int dc_sheet_build(struct dc_sheet *s, const struct dc_sheet_params *p, char *err)
{
	memset(s, 0, sizeof *s);
	if (!(p->R_p > 0) || !isfinite(p->R_p)) {
		snprintf(err, DC_ERRLEN, "R_p = %g must be a positive number", p->R_p);
		return DC_EINVAL;
	}
	if (!(p->q0 > 0) || !isfinite(p->q0) || p->q0 > p->R_p) {
		snprintf(err, DC_ERRLEN, "q0 = %g must be positive and at most R_p = %g",
		         p->q0, p->R_p);
		return DC_EINVAL;
	}
	if (!(p->R_c >= 0) || p->R_c >= p->R_p) {
		snprintf(err, DC_ERRLEN, "R_c = %g must be in [0, R_p = %g)", p->R_c, p->R_p);
		return DC_EINVAL;
	}
	double lim = p->R_p / p->q0;
	if (lim > DC_SHEET_RATIO_MAX) {
		snprintf(err, DC_ERRLEN,
		         "R_p/q0 = %g is too large (more than 1.5e9 particles)", lim);
		return DC_EINVAL;
	}
	s->p = *p;
	int M = (int)ceil(2.0 * lim / sqrt(3.0)) + 2;
	int W = 2 * M + 1;
	int *map = malloc((size_t)W * (size_t)W * sizeof *map);
	if (!map)
		return DC_ENOMEM;
	const double h3 = sqrt(3.0) / 2.0;
	const double R2 = (p->R_p + 1e-9 * p->q0) * (p->R_p + 1e-9 * p->q0);
	int n = 0;
	for (int ib = -M; ib <= M; ib++)
		for (int ia = -M; ia <= M; ia++) {
			double x = (ia + 0.5 * ib) * p->q0, y = ib * h3 * p->q0;
			int in = x * x + y * y <= R2;
			map[(ib + M) * W + (ia + M)] = in ? n : -1;
			n += in;
		}
	s->n = n;
	s->x0 = malloc(3 * (size_t)n * sizeof *s->x0);
	s->r0 = malloc((size_t)n * sizeof *s->r0);
	s->phi0 = malloc((size_t)n * sizeof *s->phi0);
	s->ia = malloc((size_t)n * sizeof *s->ia);
	s->ib = malloc((size_t)n * sizeof *s->ib);
	s->clamped = calloc((size_t)n, 1);
	s->bonds.ij = malloc(2 * 3 * (size_t)n * sizeof(int));
	s->trip.ijk = malloc(3 * 3 * (size_t)n * sizeof(int));
	if (!s->x0 || !s->r0 || !s->phi0 || !s->ia || !s->ib || !s->clamped ||
	    !s->bonds.ij || !s->trip.ijk) {
		free(map);
		dc_sheet_free(s);
		return DC_ENOMEM;
	}
	const double Rc2 = (p->R_c + 1e-9 * p->q0) * (p->R_c + 1e-9 * p->q0);
	for (int ib = -M; ib <= M; ib++)
		for (int ia = -M; ia <= M; ia++) {
			int i = map[(ib + M) * W + (ia + M)];
			if (i < 0)
				continue;
			double x = (ia + 0.5 * ib) * p->q0, y = ib * h3 * p->q0;
			s->x0[3 * i] = x;
			s->x0[3 * i + 1] = y;
			s->x0[3 * i + 2] = 0.0;
			s->r0[i] = sqrt(x * x + y * y);
			s->phi0[i] = atan2(y, x);
			s->ia[i] = ia;
			s->ib[i] = ib;
			if (ia == 0 && ib == 0)
				s->centre = i;
			if ((p->R_c > 0 && x * x + y * y <= Rc2) || (ia == 0 && ib == 0)) {
				s->clamped[i] = 1;
				s->n_clamped++;
			}
		}
	int nb = 0, nt = 0;
	for (int ib = -M; ib <= M; ib++)
		for (int ia = -M; ia <= M; ia++) {
			int j = map[(ib + M) * W + (ia + M)];
			if (j < 0)
				continue;
			for (int d = 0; d < 3; d++) {
				int fa = ia + lat_dir[d][0], fb = ib + lat_dir[d][1];
				int ba = ia - lat_dir[d][0], bb = ib - lat_dir[d][1];
				int k = (fa >= -M && fa <= M && fb >= -M && fb <= M)
				            ? map[(fb + M) * W + (fa + M)] : -1;
				int i = (ba >= -M && ba <= M && bb >= -M && bb <= M)
				            ? map[(bb + M) * W + (ba + M)] : -1;
				if (k >= 0) {
					s->bonds.ij[2 * nb] = j;
					s->bonds.ij[2 * nb + 1] = k;
					nb++;
				}
				if (i >= 0 && k >= 0) {
					s->trip.ijk[3 * nt] = i;
					s->trip.ijk[3 * nt + 1] = j;
					s->trip.ijk[3 * nt + 2] = k;
					nt++;
				}
			}
		}
	free(map);
	s->bonds.n = nb;
	s->trip.n = nt;
	s->bonds.q0 = p->q0;
	s->bonds.k = p->stretch_factor * sqrt(3.0) / 4.0 * p->E * p->h;
	s->trip.k = p->bend_factor * p->E * p->h * p->h * p->h / (8.0 * sqrt(3.0));
	int rc = dc_color_terms(s->bonds.ij, nb, 2, n, &s->bonds.ncolor,
	                        &s->bonds.color_start);
	if (rc == DC_OK)
		rc = dc_color_terms(s->trip.ijk, nt, 3, n, &s->trip.ncolor,
		                    &s->trip.color_start);
	if (rc == DC_OK)
		rc = dc_force_order(s->bonds.ij, nb, 2, &s->bonds.ij_forces);
	if (rc == DC_OK)
		rc = dc_force_order(s->trip.ijk, nt, 3, &s->trip.ijk_forces);
	if (rc != DC_OK) {
		dc_sheet_free(s);
		return rc;
	}
	return DC_OK;
}

void dc_sheet_free(struct dc_sheet *s)
{
	free(s->x0);
	free(s->r0);
	free(s->phi0);
	free(s->ia);
	free(s->ib);
	free(s->clamped);
	free(s->bonds.ij);
	free(s->bonds.color_start);
	free(s->bonds.ij_forces);
	free(s->trip.ijk);
	free(s->trip.color_start);
	free(s->trip.ijk_forces);
	memset(s, 0, sizeof *s);
}

int dc_sheet_triangles(const struct dc_sheet *s, int **tri, int *ntri, char *err)
{
	*tri = NULL;
	*ntri = 0;
	if (s->n < 1)
		return DC_OK;
	int amin = s->ia[0], amax = s->ia[0], bmin = s->ib[0], bmax = s->ib[0];
	for (int i = 1; i < s->n; i++) {
		amin = s->ia[i] < amin ? s->ia[i] : amin;
		amax = s->ia[i] > amax ? s->ia[i] : amax;
		bmin = s->ib[i] < bmin ? s->ib[i] : bmin;
		bmax = s->ib[i] > bmax ? s->ib[i] : bmax;
	}
	/* a column more on either side and a row more above: every neighbour
	 * looked up below is inside the map */
	const size_t W = (size_t)(amax - amin) + 3, H = (size_t)(bmax - bmin) + 2;
	int *map = malloc(W * H * sizeof *map);
	/* every particle is the lowest vertex of at most two triangles */
	int *t = malloc(6 * (size_t)s->n * sizeof *t);
	if (!map || !t) {
		free(map);
		free(t);
		snprintf(err, DC_ERRLEN, "out of memory for the triangles of %d particles", s->n);
		return DC_ENOMEM;
	}
	for (size_t k = 0; k < W * H; k++)
		map[k] = -1;
	for (int i = 0; i < s->n; i++)
		map[(size_t)(s->ib[i] - bmin) * W + (size_t)(s->ia[i] - amin) + 1] = i;
	/* each triangle once, from its lowest vertex (the left one of the two
	 * of a triangle pointing up) */
	int nt = 0;
	for (int i = 0; i < s->n; i++) {
		const size_t a = (size_t)(s->ia[i] - amin) + 1, b = (size_t)(s->ib[i] - bmin);
		const int right = map[b * W + a + 1], up = map[(b + 1) * W + a];
		const int upleft = map[(b + 1) * W + a - 1];
		if (right >= 0 && up >= 0) {          /* up: (a,b) (a+1,b) (a,b+1) */
			t[3 * nt] = i;
			t[3 * nt + 1] = right;
			t[3 * nt + 2] = up;
			nt++;
		}
		if (up >= 0 && upleft >= 0) {         /* down: (a,b) (a,b+1) (a-1,b+1) */
			t[3 * nt] = i;
			t[3 * nt + 1] = up;
			t[3 * nt + 2] = upleft;
			nt++;
		}
	}
	free(map);
	*tri = t;
	*ntri = nt;
	return DC_OK;
}
