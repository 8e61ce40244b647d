/* What the supports that move their fixed particles rigidly with the load
 * share (support.h): the clamp (clamp.c) and the pin (pin.c) differ only in
 * which particles they fix. */
#include "support/support.h"

void dc_support_rigid_place(const struct dc_support *s, double d, double *x)
{
	const struct dc_sheet *sh = s->sheet;
	for (int i = 0; i < sh->n; i++)
		if (s->fixed[i]) {
			x[3 * i] = sh->x0[3 * i] + s->off[0];
			x[3 * i + 1] = sh->x0[3 * i + 1] + s->off[1];
			x[3 * i + 2] = d;
		}
}

double dc_support_rigid_force(const struct dc_support *s, double d, const double *x,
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

double dc_support_rigid_load(const struct dc_support *s, const double *x)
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
