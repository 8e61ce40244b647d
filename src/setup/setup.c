/* The set-up: sheet, ring, offset, support and the flat sheet (setup.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "setup/setup.h"

int dc_setup_build(struct dc_setup *su, const struct dc_params *p, char *err)
{
	memset(su, 0, sizeof *su);
	su->p = *p;
	struct dc_sheet_params sp = {
		.R_p = p->R_p, .q0 = p->q0, .R_c = p->R_c, .E = p->E, .h = p->h,
		.stretch_factor = p->stretch_factor, .bend_factor = p->bend_factor,
	};
	int rc = dc_sheet_build(&su->sheet, &sp, err);
	if (rc != DC_OK)
		return rc;
	const double a = p->offset_angle * M_PI / 180.0;
	su->off[0] = p->offset * cos(a);
	su->off[1] = p->offset * sin(a);
	const double reach = p->ring_lip + p->contact_radius;
	su->ring.R_t = p->R_r + reach;
	su->ring.z_t = reach;
	su->ring.reach = reach;
	su->ring.k = p->contact_k;
	su->ring.law = (enum dc_contact_law)p->contact_law;
	su->ring.ramp = p->contact_law == DC_CONTACT_HOOKE ? p->contact_ramp : 0.0;
	rc = dc_support_init_of(&su->support, p, &su->sheet, su->off, err);
	if (rc != DC_OK) {
		dc_sheet_free(&su->sheet);
		return rc;
	}
	su->x = malloc(3 * (size_t)su->sheet.n * sizeof *su->x);
	if (!su->x) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", su->sheet.n);
		dc_setup_free(su);
		return DC_ENOMEM;
	}
	for (int i = 0; i < su->sheet.n; i++)
		dc_setup_place(su, i, 0.0, su->x + 3 * i);
	/* each mode held at the flat sheet by a spring as stiff as a bond */
	rc = dc_gauge_build(&su->gauge, &su->sheet, su->support.fixed, su->support.modes,
	                    su->support.n_modes, su->x, 2.0 * su->sheet.bonds.k, err);
	if (rc != DC_OK) {
		dc_setup_free(su);
		return rc;
	}
	return DC_OK;
}

void dc_setup_free(struct dc_setup *su)
{
	dc_support_free(&su->support);
	dc_sheet_free(&su->sheet);
	free(su->x);
	su->x = NULL;
}

double dc_setup_rest_fraction(const struct dc_setup *su)
{
	const double R_t = su->ring.R_t;
	int nbin = (int)ceil(2.0 * M_PI * R_t / su->p.q0);
	if (nbin < 8)
		nbin = 8;
	char *reach = calloc((size_t)nbin, 1);
	if (!reach)
		return NAN;
	for (int i = 0; i < su->sheet.n; i++) {
		const double *xi = su->x + 3 * i;
		if (hypot(xi[0], xi[1]) < R_t)
			continue;
		int b = (int)floor((atan2(xi[1], xi[0]) + M_PI) / (2.0 * M_PI) * nbin);
		reach[b < 0 ? 0 : b >= nbin ? nbin - 1 : b] = 1;
	}
	int n = 0;
	for (int b = 0; b < nbin; b++)
		n += reach[b];
	free(reach);
	return (double)n / nbin;
}

void dc_setup_add_noise(const struct dc_setup *su, double *x)
{
	const struct dc_params *p = &su->p;
	if (!(p->noise > 0))
		return;
	unsigned long s = 0x9E3779B97F4A7C15UL ^ (unsigned long)p->seed;
	for (int i = 0; i < su->sheet.n; i++) {
		double u = dc_rng_uniform(&s);
		if (!su->support.fixed[i])
			x[3 * i + 2] += p->noise * (2.0 * u - 1.0);
	}
}
