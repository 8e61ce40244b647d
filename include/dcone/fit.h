/* Log-log fits of the observables of a sweep (docs/output.md, fits.json):
 * ordinary least squares of ln y on ln x, the slope's confidence interval
 * from Student's t, the expressions that name x and y in terms of the
 * columns of sweep.csv, and the built-in relations of the paper.
 *
 * The fit: with X = ln x, Y = ln y over n points,
 *   slope b = Sxy / Sxx,  intercept a = mean(Y) - b mean(X),
 *   s^2 = sum (Y - a - b X)^2 / (n - 2),  se(b) = s / sqrt(Sxx),
 *   CI = b -+ t_{(1+conf)/2, n-2} se(b),
 * Sxx = sum (X - mean X)^2, Sxy = sum (X - mean X)(Y - mean Y); y = e^a x^b. */
#ifndef DCONE_FIT_H
#define DCONE_FIT_H

#include "dcone/dcone.h"

/* ---- Student's t ------------------------------------------------------------ */

/* The regularized incomplete beta function I_x(a, b), a, b > 0, x in [0, 1]
 * (continued fraction, relative error ~1e-14). */
double dc_betainc(double a, double b, double x);
/* P(T <= t) for Student's t with dof > 0 degrees of freedom. */
double dc_student_t_cdf(double t, double dof);
/* The t with P(T <= t) = p, p in (0, 1); NAN outside. */
double dc_student_t_quantile(double p, double dof);

/* ---- the fit ---------------------------------------------------------------- */

struct dc_fit {
	int n;                    /* points fitted */
	int linear;               /* 0: ln y = a + b ln x (dc_fit_loglog); 1: y = a + b x */
	double slope, intercept;  /* b, a */
	double slope_se, intercept_se;
	double t;                 /* t_{(1+conf)/2, n-2}; NAN for n = 2 */
	double slope_lo, slope_hi;  /* the confidence interval; NAN for n = 2 */
	double intercept_lo, intercept_hi;  /* a's (linear: the value at x = 0); NAN for n = 2 */
	double r2;                /* coefficient of determination of the fit */
	double prefactor;         /* e^a (log-log), a (linear) */
};

/* Fits y = C x^b to n >= 2 points with x, y > 0 and finite (DC_EINVAL
 * otherwise, or when the x are all equal).  conf in (0, 1), e.g. 0.95. */
int dc_fit_loglog(int n, const double *x, const double *y, double conf, struct dc_fit *f,
                  char *err);
/* Fits the straight line y = a + b x to n >= 2 finite points (DC_EINVAL
 * otherwise, or when the x are all equal): a is the line's value at x = 0,
 * the extrapolation an intercept's interval quantifies (the thickness
 * h -> 0 of a series in (h/R_r)^(1/3), say). */
int dc_fit_linear(int n, const double *x, const double *y, double conf, struct dc_fit *f,
                  char *err);

/* ---- expressions -----------------------------------------------------------------
 * Numbers, names, + - * / ^ (power, right-associative, binds tighter than a
 * unary minus: -x^2 = -(x^2)), parentheses and the functions sqrt, ln (also
 * log), log10, exp, abs.  A name is [A-Za-z_][A-Za-z0-9_]*; lookup maps it
 * to the index of a variable (or returns -1: unknown). */
struct dc_expr;

int dc_expr_parse(struct dc_expr **e, const char *text,
                  int (*lookup)(void *ctx, const char *name), void *ctx, char *err);
/* The value with the variables vars (indexed as lookup said). */
double dc_expr_eval(const struct dc_expr *e, const double *vars);
void dc_expr_free(struct dc_expr *e);

/* ---- the paper's relations --------------------------------------------------------
 * x and y are expressions of the columns of sweep.csv (per_point: of the
 * point's steps.csv) and of the constants nu = 1/3 (the Poisson ratio of
 * the triangular lattice) and theta_dcone = 1.21 rad (the d-cone's
 * half-angle).  held: columns that must take one value over the rows fitted
 * (comma separated, "" for none).  per_point = 0: one fit over the rows of
 * sweep.csv; 1: one fit per done point, over the rows of its steps.csv (an
 * observable against the load within each run). */
struct dc_relation {
	const char *name;
	const char *x, *y;
	double expected;          /* the slope the paper's scaling gives, NAN if none */
	const char *held;
	const char *doc;
	int per_point;
	const char *xlabel, *ylabel;   /* the axes of its figure, with units (PLplot text) */
	int linear;               /* 1: fit the straight line y = a + b x (dc_fit_linear),
	                             its intercept the extrapolation to x = 0; 0: y = C x^b */
};
/* The table; *n gets its length. */
const struct dc_relation *dc_relations(int *n);
/* The constants the expressions may name, with their values. */
extern const double dc_fit_nu, dc_fit_theta_dcone;

#endif /* DCONE_FIT_H */
