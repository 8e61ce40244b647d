/* The support of the sheet: the boundary condition the load acts through.
 * A support says which particles are constrained (the fixed mask the model
 * and the solvers leave out), where the load d [mm] puts them, the force it
 * reports (a row's `force`), and the load that given positions show (the
 * analysis of another program's dumps).  One implementation per file
 * (src/support/NAME.c), each an ops table listed once in
 * src/support/registry.c; a run's support is looked up by its name.
 *
 * The constrained particles' positions are written by the support only
 * where a protocol places them (its predictor, the bisection's probes, the
 * flat sheet); the damped integrator (src/solve/damped.c) moves them
 * rigidly along z between two loads, as the clamp does. */
#ifndef DCONE_SUPPORT_H
#define DCONE_SUPPORT_H

#include "dcone/params.h"
#include "dcone/sheet.h"
#include "support/gauge.h"

struct dc_support;

struct dc_support_ops {
	const char *name;
	/* Sets s->fixed and the rigid modes it leaves (s->modes, s->n_modes:
	 * gauge.h; s->sheet and s->off are set); may set s->data. */
	int (*init)(struct dc_support *s, const struct dc_params *p, char *err);
	void (*release)(struct dc_support *s);           /* NULL: nothing to free */
	/* Writes the constrained particles of x (3n) at load d [mm]. */
	void (*place)(const struct dc_support *s, double d, double *x);
	/* The force the support reports [N] at load d [mm] from the positions
	 * x and the forces f = -dE/dx (3n each). */
	double (*force)(const struct dc_support *s, double d, const double *x, const double *f);
	/* The load d [mm] that positions x (3n, of the support's sheet) show. */
	double (*load)(const struct dc_support *s, const double *x);
};

struct dc_support {
	const struct dc_support_ops *ops;
	const struct dc_sheet *sheet;
	double off[2];                  /* sheet centre in the ring frame [mm] */
	const unsigned char *fixed;     /* n: 1 for the constrained particles */
	/* the rigid motions of the sheet that the support and the ring leave
	 * without stiffness or next to none: the set-up gauges them (gauge.h) */
	int n_modes;
	struct dc_mode modes[DC_MAX_MODES];
	void *data;                     /* the implementation's own */
};

/* The support called name, or NULL with a message naming the known ones. */
const struct dc_support_ops *dc_support_find(const char *name, char *err);
/* Sets up support name for sheet (its centre at off in the ring frame). */
int dc_support_init(struct dc_support *s, const char *name, const struct dc_sheet *sheet,
                    const double off[2], const struct dc_params *p, char *err);
/* Sets up the support the parameter `support` of p names. */
int dc_support_init_of(struct dc_support *s, const struct dc_params *p, const struct dc_sheet *sheet,
                       const double off[2], char *err);
void dc_support_free(struct dc_support *s);

static inline void dc_support_place(const struct dc_support *s, double d, double *x)
{
	s->ops->place(s, d, x);
}

static inline double dc_support_force(const struct dc_support *s, double d, const double *x,
                                      const double *f)
{
	return s->ops->force(s, d, x, f);
}

static inline double dc_support_load(const struct dc_support *s, const double *x)
{
	return s->ops->load(s, x);
}

#endif /* DCONE_SUPPORT_H */
