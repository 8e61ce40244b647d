/* The clamp: every particle whose reference radius from the sheet centre
 * is <= R_c (and the centre particle; the lattice marks them, struct
 * dc_sheet's clamped) stays at its reference position in plane and moves
 * rigidly up by the load d.  It reports the reaction on it, dE/dd =
 * -sum of the clamped particles' f_z [N]: what LAMMPS's table reports too
 * (minus fz of the clamp group), in a relaxed state and during damped
 * dynamics.  Its load: the clamped particles' mean height [mm]. */
#include "support/support.h"

static int clamp_init(struct dc_support *s, const struct dc_params *p, char *err)
{
	(void)p;
	(void)err;
	s->fixed = s->sheet->clamped;
	return DC_OK;
}

const struct dc_support_ops dc_support_clamp = {
	.name = "clamp",
	.held = "clamped",
	.how = "clamped at its centre",
	.shape = DC_SUPPORT_SHAPE_DISK,
	.init = clamp_init,
	.place = dc_support_rigid_place,
	.force = dc_support_rigid_force,
	.load = dc_support_rigid_load,
};
