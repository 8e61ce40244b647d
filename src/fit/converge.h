/* Grid convergence of an observable in the lattice spacing (src/fit/converge.c,
 * docs/convergence.md): Richardson extrapolation with the observed order of
 * Celik et al. (2008, "Procedure for estimation and reporting of uncertainty
 * due to discretization in CFD applications", J. Fluids Eng. 130, 078001)
 * and Roache's grid convergence index (Roache 1994, J. Fluids Eng. 116, 405).
 *
 * The model: f(q) = f0 + C q^p over the spacings q_1 > q_2 > ... > q_k.
 * From the three finest levels (q1 < q2 < q3 here, fine to coarse, values
 * f1, f2, f3; e21 = f2 - f1, e32 = f3 - f2, r21 = q2/q1, r32 = q3/q2,
 * s = sign(e32/e21)), the order p solves
 *   p ln r21 = ln|e32/e21| + ln((r21^p - s)/(r32^p - s))
 * by the fixed-point iteration of Celik et al. (started from the constant
 * ratio value p = ln|e32/e21|/ln r21, which it is when r21 = r32 and s = 1);
 * then f0 = f1 + (f1 - f2)/(r21^p - 1) and
 *   GCI = Fs |f1 - f2| / (r21^p - 1),  Fs = 1.25 (three levels or more),
 * the band f1 -+ GCI that holds f0 with Roache's safety factor.  With two
 * levels the order is assumed (o->p_assumed) and Fs = 3.  With four levels or
 * more every three-level subset gives its own f0; their spread (half the
 * range of those whose order is in range and not oscillatory) is reported
 * too.  The quoted uncertainty is max(GCI, spread).
 *
 * Pure functions over flat arrays; no I/O. */
#ifndef DCONE_FIT_CONVERGE_H
#define DCONE_FIT_CONVERGE_H

#include "dcone/dcone.h"

/* What an estimate has to say besides its numbers (bits of dc_conv.flags). */
enum dc_conv_flag {
	DC_CONV_MISSING = 1 << 0,      /* a level has no finite value (failed run, no cone):
	                                  left out, named in the message */
	DC_CONV_TOO_FEW = 1 << 1,      /* fewer than two finite levels (or two and no
	                                  assumed order): no estimate */
	DC_CONV_ASSUMED = 1 << 2,      /* two levels: the order is o->p_assumed, Fs = 3 */
	DC_CONV_OSCILLATORY = 1 << 3,  /* e21 and e32 differ in sign */
	DC_CONV_ORDER_RANGE = 1 << 4,  /* p outside (p_min, p_max]: divergent (p <= 0, the
	                                  differences grow as q falls), too slow to be a
	                                  discretisation's (p <= p_min), or implausibly fast */
	DC_CONV_FLAT = 1 << 5,         /* the finest two levels agree (e21 = 0): f0 = f1,
	                                  GCI = 0, the order undefined */
	DC_CONV_NO_ORDER = 1 << 6      /* the iteration for p did not converge */
};
enum { DC_CONV_NFLAGS = 7 };
/* The name of flag bit b (1 << b): "missing-level", "too-few-levels",
 * "assumed-order", "oscillatory", "order-out-of-range", "flat", "no-order";
 * NULL for another b. */
const char *dc_conv_flag_name(int b);
/* The flags as text, "oscillatory,order-out-of-range" ("" for none). */
void dc_conv_flags_text(int flags, char *buf, size_t len);

struct dc_conv_opts {
	double p_assumed;     /* the order with two levels (NAN: two levels give no estimate) */
	double p_min, p_max;  /* the plausible range of an observed order: (p_min, p_max] */
	double fs3, fs2;      /* safety factors: 1.25 with three levels or more, 3 with two */
};
/* p_assumed NAN, (0.5, 6], 1.25, 3.  Below p = 0.5 the data are not in the
 * asymptotic range of any discretisation: 1/(r^p - 1), the factor by which
 * f0 extrapolates the finest difference, exceeds 6.5 at r = 4/3. */
struct dc_conv_opts dc_conv_opts_default(void);

struct dc_conv {
	int n;                /* levels given */
	int used;             /* finite levels used */
	int fine;             /* index of the finest level used (-1: none) */
	int flags;            /* enum dc_conv_flag */
	double p;             /* observed (or assumed) order; NAN if none */
	double f0;            /* extrapolated value; NAN if none */
	double f_fine;        /* the finest level's value */
	double gci;           /* Roache's GCI on the finest level (absolute, the unit of f) */
	double spread;        /* half-range of the subsets' f0 (NAN below four levels) */
	int nsubsets;         /* subsets that gave it */
	double u;             /* quoted uncertainty: max(gci, spread) */
	char message[DC_ERRLEN];  /* what the flags mean here, with the values ("" if none) */
};

enum { DC_CONV_MAX_LEVELS = 64 };

/* Estimates f0 from n levels (1 <= n <= DC_CONV_MAX_LEVELS; q[i] strictly
 * decreasing, > 0, finite; f[i] any double: a non-finite one is a missing
 * level).  DC_EINVAL (err says why) only for another n, q that are not
 * strictly decreasing positive numbers, or options out of range; every
 * property of the data (too few levels, oscillation, an order out of
 * range, ...) is DC_OK with flags and message. */
int dc_conv_estimate(int n, const double *q, const double *f, const struct dc_conv_opts *o,
                     struct dc_conv *r, char *err);

/* The order of three levels q1 < q2 < q3 with values f1, f2, f3 (the
 * iteration above): DC_OK with *p, or DC_ENOCONV if it does not converge.
 * *osc gets 1 when e21 and e32 differ in sign. */
int dc_conv_order3(const double q[3], const double f[3], double *p, int *osc);

#endif /* DCONE_FIT_CONVERGE_H */
