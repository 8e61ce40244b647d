/* The support of the sheet: the boundary condition the load acts through.
 * A support says which particles are constrained (the fixed mask the model
 * and the solvers leave out), where the load d [mm] puts them, the force it
 * reports (a row's `force`), and the load that given positions show (the
 * analysis of another program's dumps).  One implementation per file
 * (src/support/NAME.c), each an ops table listed once in
 * src/support/registry.c; a run's support is looked up by its name.
 *
 * The constrained particles' positions are written by the support alone,
 * through place: where a protocol puts them (its predictor, the
 * bisection's probes, the flat sheet) and at every time step of the damped
 * integrator (src/solve/damped.c, dc_md_opts.support), so a support that
 * moves them otherwise than the clamp is moved right under every protocol.
 *
 * Every consumer of "which particles are constrained" (the model, the
 * snapshots' and the LAMMPS files' type column, the VTU files, the 3-D
 * view, params.json, the binding API) reads fixed, never the lattice's
 * clamped disk. */
#ifndef DCONE_SUPPORT_H
#define DCONE_SUPPORT_H

#include "dcone/params.h"
#include "dcone/sheet.h"
#include "support/gauge.h"

struct dc_support;

/* What a support holds, as the figures draw it (src/plot/plot3d.c). */
enum dc_support_shape {
	DC_SUPPORT_SHAPE_NONE = 0,   /* nothing drawn */
	DC_SUPPORT_SHAPE_DISK,       /* the disk r <= R_c (R_c = 0: about one q0) */
	DC_SUPPORT_SHAPE_CIRCLE,     /* the circle r = R_c */
};

struct dc_support_ops {
	const char *name;     /* the value of the parameter; the LAMMPS group's name */
	const char *held;     /* what the outputs call the fixed particles: "clamped" */
	const char *how;      /* the sheet "clamped at its centre": how it is held */
	const char *load_on;  /* what the reported force acts on, in the figures: "clamp" */
	enum dc_support_shape shape;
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
	int n_fixed;                    /* how many (dc_support_init counts them) */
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

/* The parts of a support that moves its fixed particles rigidly with the
 * load (clamp.c, pin.c; rigid.c): each at its reference position in plane
 * (plus the offset) and at z = d; the reaction dE/dd = -sum of their f_z
 * [N]; the load: their mean height [mm] (0 with none). */
void dc_support_rigid_place(const struct dc_support *s, double d, double *x);
double dc_support_rigid_force(const struct dc_support *s, double d, const double *x,
                              const double *f);
double dc_support_rigid_load(const struct dc_support *s, const double *x);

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
