/* Log-log and straight-line fits with Student-t confidence intervals, and the paper's
 * relations (dcone/fit.h). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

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
	  "gap R#dr#u - R#dc#u [mm]", "critical force F#dc#u [N]", 0 },
	{ "fc_h", "h", "F_c", 3, "R_p,R_r,R_c,E",
	  "critical force against the thickness: F_c ~ h^3", 0,
	  "thickness h [mm]", "critical force F#dc#u [N]", 0 },
	{ "fc_collapse", "h*(R_p - R_c)/(R_r - R_c)^2", "F_c*(1 - nu^2)/(E*h^2)", 1, "",
	  "the collapse of F_c: slope 1 is what F_c ~ h^3 and F_c ~ (R_r - R_c)^-2 give", 0,
	  "h (R#dp#u - R#dc#u)/(R#dr#u - R#dc#u)#u2#d  [1]", "F#dc#u (1 - #gn#u2#d)/(E h#u2#d)  [1]", 0 },
	{ "nw_ratio", "R_r/(R_p - R_r)", "n_w", 0.5, "h,E",
	  "wrinkle number at the onset of cones against R_r/(R_p - R_r) (the ring or the "
	  "sheet varied)", 0,
	  "R#dr#u/(R#dp#u - R#dr#u)  [1]", "wrinkle number n#dw#u at the first cone  [1]", 0 },
	{ "thetac_rc", "1 - R_c/R_r", "theta_c/theta_dcone", 1, "",
	  "cone half-angle over the d-cone's 1.21 rad against 1 - R_c/R_r", 0,
	  "1 - R#dc#u/R#dr#u  [1]", "#gh#dc#u/#gh#dd-cone#u  [1]", 0 },
	{ "thetac_rp", "1 - R_r/R_p", "theta_c/theta_dcone", 1, "",
	  "cone half-angle over the d-cone's 1.21 rad against 1 - R_r/R_p", 0,
	  "1 - R#dr#u/R#dp#u  [1]", "#gh#dc#u/#gh#dd-cone#u  [1]", 0 },
	{ "thetac_h0", "(h/R_r)^(1/3)", "theta_c", NAN, "R_p,R_r,R_c,support,indenter_radius,eps_max",
	  "the cone half-angle against (h/R_r)^(1/3) at fixed in-plane geometry, a straight line: "
	  "its intercept is theta_c extrapolated to h -> 0 (the ideal d-cone: 1.21 rad)", 0,
	  "(h/R#dr#u)#u1/3#d  [1]", "cone half-angle #gh#dc#u [rad]", 1 },
	{ "thetac_eps", "eps", "theta_c", 0, "",
	  "per point: the major cones' mean half-angle against eps over the steps with a cone "
	  "(constant away from the d-cone limit)", 1,
	  "confinement #ge  [1]", "cone half-angle #gh#dc#u [rad]", 0 },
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

/* Least squares of v = a + b u over n points (u, v finite; the caller
 * checked n >= 2 and conf), with Student-t intervals of b and a. */
static int fit_line(int n, const double *u, const double *v, double conf, struct dc_fit *f,
                    char *err)
{
	double mu = 0, mv = 0;
	for (int i = 0; i < n; i++) {
		mu += u[i];
		mv += v[i];
	}
	mu /= n;
	mv /= n;
	double suu = 0, suv = 0, svv = 0;
	for (int i = 0; i < n; i++) {
		double du = u[i] - mu, dv = v[i] - mv;
		suu += du * du;
		suv += du * dv;
		svv += dv * dv;
	}
	if (!(suu > 0)) {
		snprintf(err, DC_ERRLEN, "the %d points have one x: no slope to fit", n);
		return DC_EINVAL;
	}
	f->n = n;
	f->slope = suv / suu;
	f->intercept = mv - f->slope * mu;
	double rss = 0;
	for (int i = 0; i < n; i++) {
		double r = v[i] - f->intercept - f->slope * u[i];
		rss += r * r;
	}
	f->r2 = svv > 0 ? 1 - rss / svv : 1;
	if (n > 2) {
		double s2 = rss / (n - 2), sumu2 = 0;
		for (int i = 0; i < n; i++)
			sumu2 += u[i] * u[i];
		f->slope_se = sqrt(s2 / suu);
		f->intercept_se = sqrt(s2 * sumu2 / (n * suu));
		f->t = dc_student_t_quantile(0.5 * (1 + conf), n - 2);
		f->slope_lo = f->slope - f->t * f->slope_se;
		f->slope_hi = f->slope + f->t * f->slope_se;
		f->intercept_lo = f->intercept - f->t * f->intercept_se;
		f->intercept_hi = f->intercept + f->t * f->intercept_se;
	} else {
		f->slope_se = f->intercept_se = f->t = f->slope_lo = f->slope_hi = NAN;
		f->intercept_lo = f->intercept_hi = NAN;
	}
	return DC_OK;
}

/* The checks both fits share: n, conf and the points (finite; > 0 for a
 * log-log fit). */
static int fit_args(int n, const double *x, const double *y, double conf, int linear,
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
	for (int i = 0; i < n; i++)
		if (!(isfinite(x[i]) && isfinite(y[i]) && (linear || (x[i] > 0 && y[i] > 0)))) {
			snprintf(err, DC_ERRLEN, "point %d (x = %g, y = %g): a %s needs finite %s", i, x[i],
			         y[i], linear ? "fit" : "log-log fit", linear ? "x and y" : "x > 0 and y > 0");
			return DC_EINVAL;
		}
	return DC_OK;
}

int dc_fit_loglog(int n, const double *x, const double *y, double conf, struct dc_fit *f,
                  char *err)
{
	int rc = fit_args(n, x, y, conf, 0, err);
	if (rc != DC_OK)
		return rc;
	double *lu = malloc(2 * (size_t)n * sizeof *lu);
	if (!lu) {
		snprintf(err, DC_ERRLEN, "out of memory for a fit of %d points", n);
		return DC_ENOMEM;
	}
	double *lv = lu + n;
	for (int i = 0; i < n; i++) {
		lu[i] = log(x[i]);
		lv[i] = log(y[i]);
	}
	rc = fit_line(n, lu, lv, conf, f, err);
	free(lu);
	if (rc == DC_OK) {
		f->linear = 0;
		f->prefactor = exp(f->intercept);
	}
	return rc;
}

int dc_fit_linear(int n, const double *x, const double *y, double conf, struct dc_fit *f,
                  char *err)
{
	int rc = fit_args(n, x, y, conf, 1, err);
	if (rc == DC_OK)
		rc = fit_line(n, x, y, conf, f, err);
	if (rc == DC_OK) {
		f->linear = 1;
		f->prefactor = f->intercept;
	}
	return rc;
}
