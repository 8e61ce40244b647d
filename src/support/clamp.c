/* The clamp: every particle whose reference radius from the sheet centre
 * is <= R_c (and the centre particle; the lattice marks them, struct
 * dc_sheet's clamped) stays at its reference position in plane and moves
 * rigidly up by the load d.  It reports the reaction on it, dE/dd =
 * -sum of the clamped particles' f_z [N]: what LAMMPS's table reports too
 * (minus fz of the clamp group), in a relaxed state and during damped
 * dynamics. */
#include "support/support.h"

static int clamp_init(struct dc_support *s, const struct dc_params *p, char *err)
{
	(void)p;
	(void)err;
	s->fixed = s->sheet->clamped;
	return DC_OK;
}

static void clamp_place(const struct dc_support *s, double d, double *x)
{
	const struct dc_sheet *sh = s->sheet;
	for (int i = 0; i < sh->n; i++)
		if (s->fixed[i]) {
			x[3 * i] = sh->x0[3 * i] + s->off[0];
			x[3 * i + 1] = sh->x0[3 * i + 1] + s->off[1];
			x[3 * i + 2] = d;
		}
}

static double clamp_force(const struct dc_support *s, const double *f)
{
	double fz = 0.0;
	for (int i = 0; i < s->sheet->n; i++)
		if (s->fixed[i])
			fz += f[3 * i + 2];
	return 0.0 - fz; /* not -fz: no "-0" for the flat sheet */
}

/* The mean height of the clamped particles [mm]. */
static double clamp_load(const struct dc_support *s, const double *x)
{
	double z = 0;
	int nc = 0;
	for (int i = 0; i < s->sheet->n; i++)
		if (s->fixed[i]) {
			z += x[3 * i + 2];
			nc++;
		}
	return nc ? z / nc : 0.0;
}

const struct dc_support_ops dc_support_clamp = {
	.name = "clamp",
	.init = clamp_init,
	.place = clamp_place,
	.force = clamp_force,
	.load = clamp_load,
};
