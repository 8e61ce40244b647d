/* Grid convergence: Richardson extrapolation with the observed order and
 * Roache's grid convergence index (converge.h states the formulas). */
#include "fit/converge.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

struct dc_conv_opts dc_conv_opts_default(void)
{
	return (struct dc_conv_opts){ NAN, 0.5, 6.0, 1.25, 3.0 };
}

const char *dc_conv_flag_name(int b)
{
	static const char *const names[DC_CONV_NFLAGS] = { "missing-level", "too-few-levels",
	                                                   "assumed-order", "oscillatory",
	                                                   "order-out-of-range", "flat", "no-order" };
	return b >= 0 && b < DC_CONV_NFLAGS ? names[b] : NULL;
}

void dc_conv_flags_text(int flags, char *buf, size_t len)
{
	size_t at = 0;
	buf[0] = '\0';
	for (int b = 0; b < DC_CONV_NFLAGS; b++) {
		if (!(flags & (1 << b)))
			continue;
		int w = snprintf(buf + at, len - at, "%s%s", at ? "," : "", dc_conv_flag_name(b));
		if (w < 0 || (size_t)w >= len - at)
			return;
		at += (size_t)w;
	}
}

/* Celik et al.'s fixed point p = (ln|e32/e21| + ln((r21^p - s)/(r32^p - s)))/ln r21,
 * started from its constant-ratio value.  Without the absolute value of
 * Celik's Eq. 3 a divergent sequence (|e32| < |e21|) keeps its negative p. */
int dc_conv_order3(const double q[3], const double f[3], double *p, int *osc)
{
	const double e21 = f[1] - f[0], e32 = f[2] - f[1];
	const double r21 = q[1] / q[0], r32 = q[2] / q[1];
	const double s = (e32 / e21 < 0) ? -1.0 : 1.0;
	const double lr = log(fabs(e32 / e21));
	*osc = s < 0;
	double x = lr / log(r21);
	if (!isfinite(x))
		return DC_ENOCONV;
	for (int it = 0; it < 500; it++) {
		double a = pow(r21, x) - s, b = pow(r32, x) - s;
		/* at p = 0 (equal differences) the monotone ratio is 0/0: its limit */
		double ab = (s > 0 && fabs(x) < 1e-9) ? log(r21) / log(r32) : a / b;
		double xn = (ab > 0) ? (lr + log(ab)) / log(r21) : NAN;
		if (!isfinite(xn))
			return DC_ENOCONV;
		/* damped by half once it jumps far (Celik's iteration is a
		 * contraction near the root for ratios close to each other) */
		if (fabs(xn - x) > 1.0)
			xn = 0.5 * (x + xn);
		if (fabs(xn - x) <= 1e-14 * fmax(1.0, fabs(xn))) {
			*p = xn;
			return DC_OK;
		}
		x = xn;
	}
	return DC_ENOCONV;
}

/* f0 and GCI from the finest value f1, the next f2, their ratio r21 and the order p. */
static void richardson(double f1, double f2, double r21, double p, double fs, double *f0,
                       double *gci)
{
	double d = pow(r21, p) - 1.0;
	*f0 = f1 + (f1 - f2) / d;
	*gci = fs * fabs(f1 - f2) / d;
}

/* The estimate from three levels (fine to coarse) without the spread:
 * flags and p, f0, gci. */
static int three_levels(const double q[3], const double f[3], const struct dc_conv_opts *o,
                        double *p, double *f0, double *gci)
{
	int flags = 0, osc = 0;
	*p = *f0 = *gci = NAN;
	if (f[1] == f[0]) {
		*p = INFINITY;
		*f0 = f[0];
		*gci = 0.0;
		return DC_CONV_FLAT;
	}
	if (f[2] == f[1]) {     /* the coarse two agree, the finest moved: divergent */
		*p = -INFINITY;
		return DC_CONV_ORDER_RANGE;
	}
	if (dc_conv_order3(q, f, p, &osc) != DC_OK) {
		*p = NAN;
		return DC_CONV_NO_ORDER | (osc ? DC_CONV_OSCILLATORY : 0);
	}
	if (osc)
		flags |= DC_CONV_OSCILLATORY;
	if (!(*p > o->p_min && *p <= o->p_max))
		flags |= DC_CONV_ORDER_RANGE;
	if (*p > 0)
		richardson(f[0], f[1], q[1] / q[0], *p, o->fs3, f0, gci);
	return flags;
}

__attribute__((format(printf, 2, 3)))
static void append(char *msg, const char *fmt, ...)
{
	size_t at = strlen(msg);
	va_list ap;
	va_start(ap, fmt);
	if (at + 2 < DC_ERRLEN)
		vsnprintf(msg + at, DC_ERRLEN - at, fmt, ap);
	va_end(ap);
}

int dc_conv_estimate(int n, const double *q, const double *f, const struct dc_conv_opts *o,
                     struct dc_conv *r, char *err)
{
	memset(r, 0, sizeof *r);
	r->n = n;
	r->fine = -1;
	r->p = r->f0 = r->f_fine = r->gci = r->spread = r->u = NAN;
	if (n < 1 || n > DC_CONV_MAX_LEVELS) {
		snprintf(err, DC_ERRLEN, "%d levels: the estimate takes 1 to %d", n, DC_CONV_MAX_LEVELS);
		return DC_EINVAL;
	}
	for (int i = 0; i < n; i++) {
		if (!(isfinite(q[i]) && q[i] > 0) || (i > 0 && !(q[i] < q[i - 1]))) {
			snprintf(err, DC_ERRLEN, "the spacings must be positive and strictly decreasing, "
			         "got q[%d] = %g after q[%d] = %g", i, q[i], i - 1, i > 0 ? q[i - 1] : 0.0);
			return DC_EINVAL;
		}
	}
	if (!(o->p_min < o->p_max) || !(o->fs3 >= 1) || !(o->fs2 >= 1) ||
	    (!isnan(o->p_assumed) && !(o->p_assumed > 0 && isfinite(o->p_assumed)))) {
		snprintf(err, DC_ERRLEN, "bad options: p range (%g, %g], Fs %g and %g, assumed "
		         "order %g", o->p_min, o->p_max, o->fs3, o->fs2, o->p_assumed);
		return DC_EINVAL;
	}
	/* the finite levels, fine to coarse */
	double qq[3], ff[3];
	int idx[DC_CONV_MAX_LEVELS], m = 0;
	for (int i = n - 1; i >= 0; i--) {
		if (!isfinite(f[i])) {
			if (!(r->flags & DC_CONV_MISSING))
				snprintf(r->message, DC_ERRLEN, "no value at q =");
			r->flags |= DC_CONV_MISSING;
			append(r->message, " %g", q[i]);
		} else {
			idx[m++] = i;
		}
	}
	if (r->flags & DC_CONV_MISSING)
		append(r->message, " (left out); ");
	r->used = m;
	if (m >= 1) {
		r->fine = idx[0];
		r->f_fine = f[idx[0]];
	}
	if (m < 2 || (m == 2 && isnan(o->p_assumed))) {
		r->flags |= DC_CONV_TOO_FEW;
		if (m < 2)
			append(r->message, "%d finite level(s): no estimate", m);
		else
			append(r->message, "two finite levels and no assumed order: no estimate");
		return DC_OK;
	}
	if (m == 2) {
		r->flags |= DC_CONV_ASSUMED;
		r->p = o->p_assumed;
		richardson(f[idx[0]], f[idx[1]], q[idx[1]] / q[idx[0]], r->p, o->fs2, &r->f0, &r->gci);
		append(r->message, "two levels: order %g assumed, Fs = %g", r->p, o->fs2);
		r->u = r->gci;
		return DC_OK;
	}
	for (int j = 0; j < 3; j++) {
		qq[j] = q[idx[j]];
		ff[j] = f[idx[j]];
	}
	int fl = three_levels(qq, ff, o, &r->p, &r->f0, &r->gci);
	r->flags |= fl;
	if (fl & DC_CONV_FLAT)
		append(r->message, "the finest two levels agree (f = %g): f0 = f1, order undefined; ",
		       ff[0]);
	if (fl & DC_CONV_OSCILLATORY)
		append(r->message, "oscillatory: f2 - f1 = %g, f3 - f2 = %g differ in sign; ",
		       ff[1] - ff[0], ff[2] - ff[1]);
	if (fl & DC_CONV_NO_ORDER)
		append(r->message, "the order's iteration did not converge; ");
	if (fl & DC_CONV_ORDER_RANGE)
		append(r->message, "order p = %.3g outside (%g, %g]; ", r->p, o->p_min, o->p_max);
	/* every three-level subset, for the spread */
	if (m >= 4) {
		double lo = INFINITY, hi = -INFINITY;
		for (int a = 0; a < m; a++)
			for (int b = a + 1; b < m; b++)
				for (int c = b + 1; c < m; c++) {
					double sq[3] = { q[idx[a]], q[idx[b]], q[idx[c]] };
					double sf[3] = { f[idx[a]], f[idx[b]], f[idx[c]] };
					double p, f0, g;
					int sfl = three_levels(sq, sf, o, &p, &f0, &g);
					if ((sfl & (DC_CONV_OSCILLATORY | DC_CONV_ORDER_RANGE | DC_CONV_NO_ORDER)) ||
					    !isfinite(f0))
						continue;
					lo = fmin(lo, f0);
					hi = fmax(hi, f0);
					r->nsubsets++;
				}
		if (r->nsubsets >= 2)
			r->spread = 0.5 * (hi - lo);
	}
	r->u = isfinite(r->spread) ? fmax(r->gci, r->spread) : r->gci;
	/* the message without its last "; " */
	size_t len = strlen(r->message);
	if (len >= 2 && strcmp(r->message + len - 2, "; ") == 0)
		r->message[len - 2] = '\0';
	return DC_OK;
}
