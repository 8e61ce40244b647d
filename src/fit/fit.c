/* Log-log fits with Student-t confidence intervals, and the paper's
 * relations (dcone/fit.h). */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "dcone/fit.h"

const double dc_fit_nu = 1.0 / 3.0;
const double dc_fit_theta_dcone = 1.21;

/* Expected slopes: the paper's scalings (fc_gap -2, its simulations' fit
 * -2.08; fc_h 3, fit 3.23; fc_collapse 1, fit 1.008), the guide line of its
 * Fig. 5a for n_w (slope 1/2), and its trends theta_c/theta_dcone ~
 * 1 - R_c/R_r and ~ 1 - R_r/R_p (Fig. 6), slope 1 on log-log axes. */
static const struct dc_relation relations[] = {
	{ "fc_gap", "R_r - R_c", "F_c", -2, "h,E,R_p",
	  "critical force against the gap between clamp and ring: F_c ~ (R_r - R_c)^-2", 0,
	  "gap R#dr#u - R#dc#u [mm]", "critical force F#dc#u [N]" },
	{ "fc_h", "h", "F_c", 3, "R_p,R_r,R_c,E",
	  "critical force against the thickness: F_c ~ h^3", 0,
	  "thickness h [mm]", "critical force F#dc#u [N]" },
	{ "fc_collapse", "h*(R_p - R_c)/(R_r - R_c)^2", "F_c*(1 - nu^2)/(E*h^2)", 1, "",
	  "the collapse of F_c: slope 1 is what F_c ~ h^3 and F_c ~ (R_r - R_c)^-2 give", 0,
	  "h (R#dp#u - R#dc#u)/(R#dr#u - R#dc#u)#u2#d  [1]", "F#dc#u (1 - #gn#u2#d)/(E h#u2#d)  [1]" },
	{ "nw_ratio", "R_r/(R_p - R_r)", "n_w", 0.5, "h,E",
	  "wrinkle number at the onset of cones against R_r/(R_p - R_r) (the ring or the "
	  "sheet varied)", 0,
	  "R#dr#u/(R#dp#u - R#dr#u)  [1]", "wrinkle number n#dw#u at the first cone  [1]" },
	{ "thetac_rc", "1 - R_c/R_r", "theta_c/theta_dcone", 1, "",
	  "cone half-angle over the d-cone's 1.21 rad against 1 - R_c/R_r", 0,
	  "1 - R#dc#u/R#dr#u  [1]", "#gh#dc#u/#gh#dd-cone#u  [1]" },
	{ "thetac_rp", "1 - R_r/R_p", "theta_c/theta_dcone", 1, "",
	  "cone half-angle over the d-cone's 1.21 rad against 1 - R_r/R_p", 0,
	  "1 - R#dr#u/R#dp#u  [1]", "#gh#dc#u/#gh#dd-cone#u  [1]" },
	{ "thetac_eps", "eps", "theta_c", 0, "",
	  "per point: the major cones' mean half-angle against eps over the steps with a cone "
	  "(constant away from the d-cone limit)", 1,
	  "confinement #ge  [1]", "cone half-angle #gh#dc#u [rad]" },
};

const struct dc_relation *dc_relations(int *n)
{
	*n = (int)(sizeof relations / sizeof relations[0]);
	return relations;
}

/* ---- Student's t ---------------------------------------------------------------- */

/* The continued fraction of I_x(a, b) (modified Lentz). */
static double betacf(double a, double b, double x)
{
	const double tiny = 1e-300;
	double qab = a + b, qap = a + 1, qam = a - 1;
	double c = 1, d = 1 - qab * x / qap;
	if (fabs(d) < tiny)
		d = tiny;
	d = 1 / d;
	double h = d;
	for (int m = 1; m <= 10000; m++) {
		double m2 = 2.0 * m;
		double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
		d = 1 + aa * d;
		if (fabs(d) < tiny)
			d = tiny;
		c = 1 + aa / c;
		if (fabs(c) < tiny)
			c = tiny;
		d = 1 / d;
		h *= d * c;
		aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
		d = 1 + aa * d;
		if (fabs(d) < tiny)
			d = tiny;
		c = 1 + aa / c;
		if (fabs(c) < tiny)
			c = tiny;
		d = 1 / d;
		double del = d * c;
		h *= del;
		if (fabs(del - 1) < 1e-16)
			break;
	}
	return h;
}

double dc_betainc(double a, double b, double x)
{
	if (!(a > 0 && b > 0) || !(x >= 0 && x <= 1))
		return NAN;
	if (x == 0 || x == 1)
		return x;
	double lbt = lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x);
	/* the fraction converges fast for x < (a + 1) / (a + b + 2) */
	if (x < (a + 1) / (a + b + 2))
		return exp(lbt) * betacf(a, b, x) / a;
	return 1 - exp(lbt) * betacf(b, a, 1 - x) / b;
}

double dc_student_t_cdf(double t, double dof)
{
	if (!(dof > 0) || isnan(t))
		return NAN;
	if (isinf(t))
		return t > 0 ? 1 : 0;
	double tail = 0.5 * dc_betainc(0.5 * dof, 0.5, dof / (dof + t * t));
	return t > 0 ? 1 - tail : tail;
}

double dc_student_t_quantile(double p, double dof)
{
	if (!(p > 0 && p < 1) || !(dof > 0))
		return NAN;
	if (p == 0.5)
		return 0;
	if (p < 0.5)
		return -dc_student_t_quantile(1 - p, dof);
	/* the upper tail 1 - p is computed directly, so p near 1 keeps its
	 * digits: bisect on the tail 0.5 I_{dof/(dof+t^2)}(dof/2, 1/2) */
	double q = 1 - p, lo = 0, hi = 1;
	while (0.5 * dc_betainc(0.5 * dof, 0.5, dof / (dof + hi * hi)) > q && hi < 1e300)
		hi *= 2;
	for (int it = 0; it < 2000 && hi - lo > 4 * DBL_EPSILON * hi; it++) {
		double mid = 0.5 * (lo + hi);
		if (0.5 * dc_betainc(0.5 * dof, 0.5, dof / (dof + mid * mid)) > q)
			lo = mid;
		else
			hi = mid;
	}
	return 0.5 * (lo + hi);
}

/* ---- the fit -------------------------------------------------------------------- */

int dc_fit_loglog(int n, const double *x, const double *y, double conf, struct dc_fit *f,
                  char *err)
{
	if (n < 2) {
		snprintf(err, DC_ERRLEN, "a fit needs at least 2 points, got %d", n);
		return DC_EINVAL;
	}
	if (!(conf > 0 && conf < 1)) {
		snprintf(err, DC_ERRLEN, "confidence %g must be in (0, 1)", conf);
		return DC_EINVAL;
	}
	double mx = 0, my = 0;
	for (int i = 0; i < n; i++) {
		if (!(x[i] > 0 && y[i] > 0 && isfinite(x[i]) && isfinite(y[i]))) {
			snprintf(err, DC_ERRLEN, "point %d (x = %g, y = %g): a log-log fit needs finite "
			         "x > 0 and y > 0", i, x[i], y[i]);
			return DC_EINVAL;
		}
		mx += log(x[i]);
		my += log(y[i]);
	}
	mx /= n;
	my /= n;
	double sxx = 0, sxy = 0, syy = 0;
	for (int i = 0; i < n; i++) {
		double dx = log(x[i]) - mx, dy = log(y[i]) - my;
		sxx += dx * dx;
		sxy += dx * dy;
		syy += dy * dy;
	}
	if (!(sxx > 0)) {
		snprintf(err, DC_ERRLEN, "the %d points have one x: no slope to fit", n);
		return DC_EINVAL;
	}
	f->n = n;
	f->slope = sxy / sxx;
	f->intercept = my - f->slope * mx;
	f->prefactor = exp(f->intercept);
	double rss = 0;
	for (int i = 0; i < n; i++) {
		double r = log(y[i]) - f->intercept - f->slope * log(x[i]);
		rss += r * r;
	}
	f->r2 = syy > 0 ? 1 - rss / syy : 1;
	if (n > 2) {
		double s2 = rss / (n - 2), sumx2 = 0;
		for (int i = 0; i < n; i++)
			sumx2 += log(x[i]) * log(x[i]);
		f->slope_se = sqrt(s2 / sxx);
		f->intercept_se = sqrt(s2 * sumx2 / (n * sxx));
		f->t = dc_student_t_quantile(0.5 * (1 + conf), n - 2);
		f->slope_lo = f->slope - f->t * f->slope_se;
		f->slope_hi = f->slope + f->t * f->slope_se;
	} else {
		f->slope_se = f->intercept_se = f->t = f->slope_lo = f->slope_hi = NAN;
	}
	return DC_OK;
}
