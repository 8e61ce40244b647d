/* Helpers shared by the unit tests (see testutil.h). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/analysis.h"

#include "testutil.h"

void tu_sheet_build(struct dc_sheet *s, double R_p, double q0, double R_c,
                    double E, double h)
{
	struct dc_sheet_params p = { .R_p = R_p, .q0 = q0, .R_c = R_c, .E = E,
	                             .h = h, .stretch_factor = 1.0,
	                             .bend_factor = 1.0 };
	char err[DC_ERRLEN] = "";
	int rc = dc_sheet_build(s, &p, err);
	if (rc != DC_OK)
		fail_msg("dc_sheet_build(R_p = %g, q0 = %g, R_c = %g) failed: %s (%s)",
		         R_p, q0, R_c, dc_strerror(rc), err);
}

void tu_sheet_map_build(struct dc_sheet *s, struct dc_lattice_map *m, double R_p,
                        double q0, double R_c, double E, double h)
{
	tu_sheet_build(s, R_p, q0, R_c, E, h);
	char err[DC_ERRLEN] = "";
	int rc = dc_lattice_map_build(m, s, err);
	if (rc != DC_OK)
		fail_msg("dc_lattice_map_build(R_p = %g, q0 = %g) failed: %s (%s)", R_p, q0,
		         dc_strerror(rc), err);
}

void tu_sheet_map_free(struct dc_sheet *s, struct dc_lattice_map *m)
{
	dc_lattice_map_free(m);
	dc_sheet_free(s);
}

/* splitmix64, to spread a small seed over all 64 bits of the state */
static uint64_t splitmix64(uint64_t z)
{
	z += 0x9E3779B97F4A7C15ull;
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

void tu_rng_seed(struct tu_rng *r, uint64_t seed)
{
	r->s = splitmix64(seed);
	if (r->s == 0) /* the one state xorshift cannot leave */
		r->s = 0x9E3779B97F4A7C15ull;
}

uint64_t tu_rng_u64(struct tu_rng *r)
{
	uint64_t x = r->s;
	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	r->s = x;
	return x * 0x2545F4914F6CDD1Dull;
}

double tu_rng_uniform(struct tu_rng *r)
{
	return (double)(tu_rng_u64(r) >> 11) * 0x1.0p-53;
}

double tu_rng_range(struct tu_rng *r, double lo, double hi)
{
	return lo + (hi - lo) * tu_rng_uniform(r);
}

void tu_random_deform(const double *x0, int n, double amp, struct tu_rng *rng,
                      double *x)
{
	double R = 0.0;
	for (int i = 0; i < n; i++) {
		double r = hypot(x0[3 * i], x0[3 * i + 1]);
		if (r > R)
			R = r;
	}
	if (R == 0.0)
		R = 1.0;
	const double exx = tu_rng_range(rng, -0.08, 0.08);
	const double eyy = tu_rng_range(rng, -0.08, 0.08);
	const double exy = tu_rng_range(rng, -0.05, 0.05);
	const double eyx = tu_rng_range(rng, -0.05, 0.05);
	const double b1 = tu_rng_range(rng, 0.25, 0.35);
	const double b2 = tu_rng_range(rng, -0.1, 0.1);
	for (int i = 0; i < n; i++) {
		const double X = x0[3 * i], Y = x0[3 * i + 1];
		x[3 * i] = (1.0 + exx) * X + exy * Y;
		x[3 * i + 1] = eyx * X + (1.0 + eyy) * Y;
		x[3 * i + 2] = x0[3 * i + 2] + b1 * (X * X + Y * Y) / R
		               + b2 * (X * X - Y * Y) / R;
		for (int c = 0; c < 3; c++)
			x[3 * i + c] += tu_rng_range(rng, -amp, amp);
	}
}

void tu_random_rotation(struct tu_rng *rng, double Q[9])
{
	/* Shoemake's uniform unit quaternion */
	double u1 = tu_rng_uniform(rng), u2 = tu_rng_uniform(rng),
	       u3 = tu_rng_uniform(rng);
	const double pi = acos(-1.0);
	double a = sqrt(1.0 - u1), b = sqrt(u1);
	double w = a * sin(2 * pi * u2), xq = a * cos(2 * pi * u2);
	double yq = b * sin(2 * pi * u3), zq = b * cos(2 * pi * u3);
	Q[0] = 1 - 2 * (yq * yq + zq * zq);
	Q[1] = 2 * (xq * yq - zq * w);
	Q[2] = 2 * (xq * zq + yq * w);
	Q[3] = 2 * (xq * yq + zq * w);
	Q[4] = 1 - 2 * (xq * xq + zq * zq);
	Q[5] = 2 * (yq * zq - xq * w);
	Q[6] = 2 * (xq * zq - yq * w);
	Q[7] = 2 * (yq * zq + xq * w);
	Q[8] = 1 - 2 * (xq * xq + yq * yq);
}

void tu_rigid_motion(const double *x, int n, const double Q[9], const double t[3],
                     double *out)
{
	for (int i = 0; i < n; i++)
		for (int a = 0; a < 3; a++)
			out[3 * i + a] = Q[3 * a] * x[3 * i] + Q[3 * a + 1] * x[3 * i + 1]
			                 + Q[3 * a + 2] * x[3 * i + 2] + t[a];
}

double tu_max_abs(const double *x, int n3)
{
	double m = 0.0;
	for (int k = 0; k < n3; k++)
		if (fabs(x[k]) > m)
			m = fabs(x[k]);
	return m;
}

double tu_fd_energy(tu_energy_fn fn, void *ctx, double *x, int k, double h,
                    double *f)
{
	const double xk = x[k];
	const double xp = xk + h, xm = xk - h;
	x[k] = xp;
	double Ep = fn(ctx, x, f);
	x[k] = xm;
	double Em = fn(ctx, x, f);
	x[k] = xk;
	return (Ep - Em) / (xp - xm);
}

void tu_fd_force(tu_energy_fn fn, void *ctx, double *x, int k, double h, int n3,
                 double *fp, double *fm, double *dF)
{
	const double xk = x[k];
	const double xp = xk + h, xm = xk - h;
	x[k] = xp;
	fn(ctx, x, fp);
	x[k] = xm;
	fn(ctx, x, fm);
	x[k] = xk;
	const double step = xp - xm;
	for (int r = 0; r < n3; r++)
		dF[r] = (fp[r] - fm[r]) / step;
}

int tu_hess_has(const struct dc_hess *H, int r, int c)
{
	if (r > c) {
		int t = r;
		r = c;
		c = t;
	}
	long lo = H->colp[c], hi = H->colp[c + 1] - 1;
	while (lo <= hi) {
		long mid = lo + (hi - lo) / 2;
		if (H->rowi[mid] == r)
			return 1;
		if (H->rowi[mid] < r)
			lo = mid + 1;
		else
			hi = mid - 1;
	}
	return 0;
}

double *tu_hess_dense(const struct dc_hess *H)
{
	const int nc = H->ncol;
	double *A = calloc((size_t)nc * nc, sizeof *A);
	assert_non_null(A);
	for (int c = 0; c < nc; c++)
		for (long k = H->colp[c]; k < H->colp[c + 1]; k++) {
			const int r = H->rowi[k];
			A[(size_t)r * nc + c] = H->val[k];
			A[(size_t)c * nc + r] = H->val[k];
		}
	return A;
}

int tu_dense_cholesky(const double *A, double shift, int n, double *F)
{
	memcpy(F, A, (size_t)n * n * sizeof *F);
	for (int j = 0; j < n; j++) {
		double *Fj = F + (size_t)j * n;
		double d = Fj[j] - shift;
		for (int k = 0; k < j; k++)
			d -= Fj[k] * Fj[k];
		if (!(d > 0.0))
			return -1;
		d = sqrt(d);
		Fj[j] = d;
		for (int i = j + 1; i < n; i++) {
			double *Fi = F + (size_t)i * n;
			double s = Fi[j];
			for (int k = 0; k < j; k++)
				s -= Fi[k] * Fj[k];
			Fi[j] = s / d;
		}
	}
	return 0;
}

void tu_dense_chol_solve(const double *F, int n, double *b)
{
	for (int i = 0; i < n; i++) {
		double s = b[i];
		for (int k = 0; k < i; k++)
			s -= F[(size_t)i * n + k] * b[k];
		b[i] = s / F[(size_t)i * n + i];
	}
	for (int i = n - 1; i >= 0; i--) {
		double s = b[i];
		for (int k = i + 1; k < n; k++)
			s -= F[(size_t)k * n + i] * b[k];
		b[i] = s / F[(size_t)i * n + i];
	}
}

void tu_fold(double *x, int n, double X_F, double a, double tilt)
{
	for (int i = 0; i < n; i++) {
		double *p = x + 3 * i;
		const double sx = p[0] - X_F;
		if (sx <= 0.0)
			continue;
		const double th = sx / a;
		if (th < M_PI) {
			const double rr = a - p[2];
			p[0] = X_F + rr * sin(th);
			p[2] = a - rr * cos(th);
		} else {
			const double back = sx - M_PI * a;
			p[0] = X_F - back;
			p[2] = 2.0 * a - p[2] - tilt * back;
		}
	}
}
