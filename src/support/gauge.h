/* The rigid modes of a support and their gauge.  A support declares the
 * rigid motions of the sheet that it and the (axisymmetric, frictionless)
 * ring leave without stiffness, or with next to none (struct dc_mode: a
 * translation, or a rotation about an axis through a point), of two kinds:
 *
 * - held (exact zero modes, by symmetry: the rotation about the common
 *   axis of a ring and an indenter).  The Hessian is singular along them.
 *   The gauge removes each by holding one coordinate of one free particle
 *   on which the mode acts: the particle's position along the unit vector
 *   n (the mode's motion there, at the start) stays b = n . x_start, by a
 *   spring of stiffness k (a bond's, 2 k_bond):
 *     E_gauge = (k/2) sum_c (n_c . x_{j_c} - b_c)^2        [mJ].
 *   A mode with no stiffness leaves the gauge nothing to hold: at every
 *   equilibrium its reaction R_c = -k (n_c . x_{j_c} - b_c) vanishes to the
 *   solver's tolerance (dc_gauge_check's bound).  A larger one says the
 *   gauge did work: the mode was not a zero mode of the set-up (a warning
 *   in the run's log).
 *
 * - soft (a real stiffness, but next to none: the rotation about z of a
 *   sheet held at one particle, whose only stiffness is the torque of the
 *   ring's contact forces about the clamp, the ring's offset times their
 *   in-plane sum).  The equilibrium has its own angle, which Newton finds;
 *   but Newton's step is straight, and a straight step along a rotation
 *   by theta stretches every bond by theta^2 / 2 of its length: an energy
 *   of order k_bond N theta^4 q0^2 against the theta tau / 2 the torque
 *   tau gains (3.5e-6 against 1e-7 mJ at theta = 2.5e-3 on a 15 mm sheet),
 *   so the line search cut every step to a quarter and Newton crawled
 *   (500 iterations without converging).  The step's component along a
 *   soft rotation is therefore made an exact rotation (dc_gauge_turn,
 *   which the model's trial points apply): a change of second order in the
 *   step, so Newton's quadratic convergence is kept.
 *
 * Pure functions over flat arrays; the model (model/model.h) adds the
 * gauge's energy, forces and Hessian blocks and turns the trial points. */
#ifndef DCONE_SUPPORT_GAUGE_H
#define DCONE_SUPPORT_GAUGE_H

#include "dcone/sheet.h"

/* Rigid modes a support may declare, at most. */
#define DC_MAX_MODES 6

enum dc_mode_kind { DC_MODE_TRANSLATE, DC_MODE_ROTATE };

struct dc_mode {
	enum dc_mode_kind kind;
	double axis[3];     /* unit: the translation's direction, the rotation's axis */
	double point[3];    /* a point of the rotation's axis, ring frame [mm] */
	const char *name;   /* "rotation about z" */
	int held;           /* 1: an exact zero mode, gauged; 0: soft */
};

struct dc_gauge {
	int n;                          /* constraints (held modes), 0: none */
	struct dc_mode mode[DC_MAX_MODES];  /* the held modes */
	int n_soft;                     /* soft rotations */
	struct dc_mode soft[DC_MAX_MODES];
	int part[DC_MAX_MODES];         /* the particle each holds */
	double dir[DC_MAX_MODES][3];    /* n_c (unit) */
	double b[DC_MAX_MODES];         /* n_c . x_j held [mm] */
	double k;                       /* [N/mm] */
};

/* The motion of mode m at position xi (3): v = axis, or axis x (xi - point). */
static inline void dc_mode_motion(const struct dc_mode *m, const double xi[3], double v[3])
{
	const double *a = m->axis;
	if (m->kind == DC_MODE_TRANSLATE) {
		v[0] = a[0], v[1] = a[1], v[2] = a[2];
		return;
	}
	const double r[3] = { xi[0] - m->point[0], xi[1] - m->point[1], xi[2] - m->point[2] };
	v[0] = a[1] * r[2] - a[2] * r[1];
	v[1] = a[2] * r[0] - a[0] * r[2];
	v[2] = a[0] * r[1] - a[1] * r[0];
}

/* The gauge of the nm modes at positions x (3n) of sheet s, the particles
 * with fixed[i] constrained: each held mode holds the free particle where
 * its motion is largest (of equals the nearest the sheet centre, then the
 * lowest index), stiffness k [N/mm];
 * the soft ones are kept for dc_gauge_turn.  DC_EINVAL with a message when
 * a held mode moves no free particle, the held modes are not held
 * independently, or nm > DC_MAX_MODES. */
int dc_gauge_build(struct dc_gauge *g, const struct dc_sheet *s, const unsigned char *fixed,
                   const struct dc_mode *modes, int nm, const double *x, double k, char *err);

/* Makes the straight trial step xt = x + alpha p (p by free index q of
 * particle part[q], nfree of them; xt set on those particles) turn exactly
 * along each soft rotation: with theta = alpha (p . v) / (v . v), v the
 * rotation's motion at x, each free particle moves on by
 * R(theta) r - r - theta a x r, r = x_i - point. */
void dc_gauge_turn(const struct dc_gauge *g, int nfree, const int *part, const double *x,
                   const double *p, double alpha, double *xt);

/* The angles th[m] [rad] about each soft rotation m that turn a (3n) to
 * fit b best (least squares over the free particles; 0 for the other
 * modes), and a's particle i (3) turned by them into out (3). */
void dc_gauge_fit(const struct dc_gauge *g, int n, const unsigned char *fixed, const double *a,
                  const double *b, double th[DC_MAX_MODES]);
void dc_gauge_turned(const struct dc_gauge *g, const double th[DC_MAX_MODES], const double *ai,
                     double out[3]);

/* The largest distance [mm] between the free particles of a and b (3n
 * each) once a is turned about each soft rotation by the angle that fits
 * it best to b (least squares): how far b lies from a beyond a free turn
 * (the snap criterion of the quasi-static protocol). */
double dc_gauge_distance(const struct dc_gauge *g, int n, const unsigned char *fixed,
                         const double *a, const double *b);

/* E_gauge at x, its forces added into f (NULL: energy only). */
double dc_gauge_eval(const struct dc_gauge *g, const double *x, double *f);

/* The reaction of constraint c at x [N] (signed, along n_c). */
static inline double dc_gauge_reaction(const struct dc_gauge *g, int c, const double *x)
{
	const double *xi = x + 3 * g->part[c], *nv = g->dir[c];
	return -g->k * (nv[0] * xi[0] + nv[1] * xi[1] + nv[2] * xi[2] - g->b[c]);
}

/* The largest reaction of the gauge at x [N], and (bound) the largest
 * any of them may be at a point whose free particles' forces f (all terms
 * and the gauge) are all below res [N] if every mode has no stiffness: the
 * modes' forces v_m . f_gauge = sum_c R_c v_m(x_{j_c}) . n_c = v_m . f
 * (v_m . f_terms = 0, a zero mode), and |v_m . f| <= res sum_i |v_m(x_i)|
 * over the free particles, so |R| <= |M^-1| (res sum_i |v_m(x_i)|), M_mc =
 * v_m(x_{j_c}) . n_c.  NAN bound where M is singular. */
double dc_gauge_check(const struct dc_gauge *g, const struct dc_sheet *s,
                      const unsigned char *fixed, const double *x, double res, double *bound);

#endif /* DCONE_SUPPORT_GAUGE_H */
