/* support = indent: the sheet lies free on the ring (no particle is held)
 * and a rigid, frictionless indenter on the ring's axis pushes it up
 * through the ring under displacement control: its travel d is the load
 * (eps = d / R_r; R_c is 0).  The indenter is the energy term
 * src/terms/indenter.c (its law: support/indent.h); the sheet's centre
 * sits at the offset from the axis, as it does for the clamp, so that the
 * offset breaks the axial symmetry alike.  It reports the force on the
 * indenter, dE/dd = sum_i K delta_i^2 n_z,i [N] (positive when it pushes
 * the sheet up).
 *
 * Its rigid modes (gauge.h): the sphere and the ring share their axis, so
 * the sheet's rotation about it has no stiffness at all (held: gauged);
 * the point indenter pushes the centre particle wherever it is, so the
 * rotation about z through that particle is soft (its stiffness the
 * ring's offset torque, as for a clamp of one particle), and so, for
 * both, are the sheet's translations in its plane (only the sheet's edge
 * and the ring's offset resist them; a straight step moves along them
 * exactly, so they need nothing). */
#include <stdio.h>
#include <stdlib.h>

#include "support/indent.h"
#include "support/support.h"

struct indent {
	unsigned char *fixed;     /* n zeros: nothing is held */
	struct dc_indenter in;    /* R, K (d set per call) */
};

static int indent_init(struct dc_support *s, const struct dc_params *p, char *err)
{
	const struct dc_sheet *sh = s->sheet;
	struct indent *ind = calloc(1, sizeof *ind);
	if (ind)
		ind->fixed = calloc((size_t)sh->n, 1);
	if (!ind || !ind->fixed) {
		free(ind);
		snprintf(err, DC_ERRLEN, "out of memory for the indenter's support of %d particles",
		         sh->n);
		return DC_ENOMEM;
	}
	ind->in = (struct dc_indenter){ p->indenter_radius, p->indenter_k, 0.0, sh->centre };
	s->data = ind;
	s->fixed = ind->fixed;
	const int c = sh->centre;
	const double pc[3] = { sh->x0[3 * c] + s->off[0], sh->x0[3 * c + 1] + s->off[1], 0 };
	int m = 0;
	if (p->indenter_radius > 0.0)
		s->modes[m++] = (struct dc_mode){ DC_MODE_ROTATE, { 0, 0, 1 }, { 0, 0, 0 },
		                                  "rotation about the axis of ring and indenter", 1 };
	else
		s->modes[m++] = (struct dc_mode){ DC_MODE_ROTATE, { 0, 0, 1 },
		                                  { pc[0], pc[1], pc[2] },
		                                  "rotation about z through the centre particle", 0 };
	s->modes[m++] = (struct dc_mode){ DC_MODE_TRANSLATE, { 1, 0, 0 }, { 0, 0, 0 },
	                                  "translation along x", 0 };
	s->modes[m++] = (struct dc_mode){ DC_MODE_TRANSLATE, { 0, 1, 0 }, { 0, 0, 0 },
	                                  "translation along y", 0 };
	s->n_modes = m;
	return DC_OK;
}

static void indent_release(struct dc_support *s)
{
	struct indent *ind = s->data;
	if (ind)
		free(ind->fixed);
	free(ind);
}

/* Nothing is held: the load is the indenter's, the model's (model.h). */
static void indent_place(const struct dc_support *s, double d, double *x)
{
	(void)s;
	(void)d;
	(void)x;
}

static double indent_force(const struct dc_support *s, double d, const double *x,
                           const double *f)
{
	(void)f;
	const struct indent *ind = s->data;
	struct dc_indenter in = ind->in;
	in.d = d;
	double F = 0.0;
	const int n = in.R == 0.0 ? 1 : s->sheet->n;
	for (int q = 0; q < n; q++) {
		const int i = in.R == 0.0 ? in.centre : q;
		double g[3] = { 0, 0, 0 }, dEdd, pen;
		dc_indenter_single(&in, x + 3 * i, g, &dEdd, &pen);
		F += dEdd;
	}
	return F;
}

/* The height of the centre particle [mm]: the indenter's travel, less its
 * penetration there ((F/K)^(1/2) for the point). */
static double indent_load(const struct dc_support *s, const double *x)
{
	return x[3 * s->sheet->centre + 2];
}

const struct dc_support_ops dc_support_indent = {
	.name = "indent",
	.held = "held",
	.how = "lying free on the ring, pushed by an indenter at its centre",
	.load_on = "indenter",
	.shape = DC_SUPPORT_SHAPE_NONE,
	.init = indent_init,
	.release = indent_release,
	.place = indent_place,
	.force = indent_force,
	.load = indent_load,
};
