/* The clamp: every particle whose reference radius from the sheet centre
 * is <= R_c (and the centre particle; the lattice marks them, struct
 * dc_sheet's clamped) stays at its reference position in plane and moves
 * rigidly up by the load d.  It reports the reaction on it, dE/dd =
 * -sum of the clamped particles' f_z [N]: what LAMMPS's table reports too
 * (minus fz of the clamp group), in a relaxed state and during damped
 * dynamics.
 *
 * A clamp of one particle (R_c below the lattice spacing: the centre alone)
 * leaves the sheet free to turn about it: the rotation about z through it
 * is a rigid mode whose only stiffness is what the ring's offset and the
 * lattice's discreteness give it (the tilts are held by the ring): a soft
 * mode, along which Newton's steps turn the sheet exactly (gauge.h). */
#include "support/support.h"

static int clamp_init(struct dc_support *s, const struct dc_params *p, char *err)
{
	(void)p;
	(void)err;
	const struct dc_sheet *sh = s->sheet;
	s->fixed = sh->clamped;
	if (sh->n_clamped == 1) {
		const int c = sh->centre;
		s->modes[0] = (struct dc_mode){
			DC_MODE_ROTATE, { 0, 0, 1 },
			{ sh->x0[3 * c] + s->off[0], sh->x0[3 * c + 1] + s->off[1], 0 },
			"rotation about z through the clamped particle", 0 };
		s->n_modes = 1;
	}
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

static double clamp_force(const struct dc_support *s, double d, const double *x,
                          const double *f)
{
	(void)d;
	(void)x;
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
