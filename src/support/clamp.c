/* The clamp: every particle whose reference radius from the sheet centre
 * is <= R_c (and the centre particle; the lattice marks them, struct
 * dc_sheet's clamped) stays at its reference position in plane and moves
 * rigidly up by the load d.  It reports the reaction on it, dE/dd =
 * -sum of the clamped particles' f_z [N]: what LAMMPS's table reports too
 * (minus fz of the clamp group), in a relaxed state and during damped
 * dynamics.  Its load: the clamped particles' mean height [mm].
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

const struct dc_support_ops dc_support_clamp = {
	.name = "clamp",
	.held = "clamped",
	.how = "clamped at its centre",
	.load_on = "clamp",
	.shape = DC_SUPPORT_SHAPE_DISK,
	.init = clamp_init,
	.place = dc_support_rigid_place,
	.force = dc_support_rigid_force,
	.load = dc_support_rigid_load,
};
