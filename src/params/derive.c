/* The "auto" values: each key's one derivation, with the text that shows
 * it ("auto: 10 h") and the keys it reads; and the damped protocol's scales
 * (dc_md_omega_max, dc_md_omega_min) those of the damped keys rest on. */
#include <math.h>
#include <stddef.h>

#include "params/derive.h"

/* ---- the damped protocol's scales ------------------------------------------ */

const double dc_md_density = 1.39e-3;

/* md_mass's auto value: rho h times a particle's area (sqrt3/2) q0^2. */
static double md_mass_auto(const struct dc_params *p)
{
	return dc_md_density * p->h * sqrt(3.0) / 2.0 * p->q0 * p->q0;
}

static double particle_mass(const struct dc_params *p)
{
	return p->md_mass > 0 ? p->md_mass : md_mass_auto(p);
}

double dc_md_omega_max(const struct dc_params *p)
{
	const double k_bond = p->stretch_factor * sqrt(3.0) / 4.0 * p->E * p->h;
	const double k_bend = p->bend_factor * p->E * p->h * p->h * p->h / (8.0 * sqrt(3.0));
	const double pen = 0.1 * p->h;
	const double kc = p->contact_law == DC_CONTACT_HERTZ ? 1.5 * p->contact_k * sqrt(pen)
	                                                     : p->contact_k;
	return sqrt((12.0 * 2.0 * k_bond + 36.0 * k_bend / (p->q0 * p->q0) + kc) /
	            particle_mass(p));
}

double dc_md_omega_min(const struct dc_params *p)
{
	const double B = p->bend_factor * 3.0 * p->E * p->h * p->h * p->h / 32.0;
	const double rho_h = particle_mass(p) / (sqrt(3.0) / 2.0 * p->q0 * p->q0);
	const double k = M_PI / (p->R_p - p->R_c);
	return sqrt(B / rho_h) * k * k;
}

/* ---- the derivations ------------------------------------------------------- */

/* q0 = 10 h: the paper's choice ("the lattice spacing, which is ten times
 * the thickness", Methods). */
static double q0_auto(const struct dc_params *p) { return 10.0 * p->h; }

/* A cone is a lifted arc whose gap rises above h somewhere (lift_min,
 * dcone/analysis.h); the touching threshold lies well below that. */
static double cone_touch_auto(const struct dc_params *p) { return p->h / 4.0; }

static double contact_radius_auto(const struct dc_params *p) { return p->q0 / 2.0; }

/* Two parallel layers of the lattice touch, in any registry, at a distance
 * between sqrt(r^2 - q0^2/3) (a particle over the centre of a triangle of
 * the other layer, q0/sqrt(3) from its corners) and r (over a particle):
 * with r^2 = h^2 + q0^2/3 their mid-surfaces come no closer than the
 * thickness h (docs/model.md, "Self-contact"). */
static double self_radius_auto(const struct dc_params *p)
{
	return sqrt(p->h * p->h + p->q0 * p->q0 / 3.0);
}

static int self_contact_on(const struct dc_params *p) { return p->self_contact; }

double dc_params_self_radius(const struct dc_params *p)
{
	return p->self_radius > 0.0 ? p->self_radius : self_radius_auto(p);
}

/* Hertz: a sphere of radius reach on a half-space of modulus E,
 * F = (4/3) E sqrt(reach) delta^1.5.  Hooke: the spring with Hertz's force
 * at delta = reach (and stiffer below), F = (4/3) E reach delta. */
static double contact_k_auto(const struct dc_params *p)
{
	const double reach = p->ring_lip + p->contact_radius;
	return p->contact_law == DC_CONTACT_HERTZ ? 4.0 / 3.0 * p->E * sqrt(reach)
	                                          : 4.0 / 3.0 * p->E * reach;
}

/* Velocity Verlet at a stiffness step keeps a particle at the contact's
 * edge chattering under damping (docs/model.md); a ramp of 1e-5 h is
 * resolved once the chatter's amplitude falls below it and moves the
 * equilibrium by ramp/2.  Newton needs none (the key keeps 0). */
static double contact_ramp_auto(const struct dc_params *p) { return 1e-5 * p->h; }

static int damped_hooke(const struct dc_params *p)
{
	return p->protocol == DC_PROTOCOL_DAMPED && p->contact_law == DC_CONTACT_HOOKE;
}

static double max_step_auto(const struct dc_params *p) { return p->q0; }

static double md_dt_auto(const struct dc_params *p) { return 0.5 / dc_md_omega_max(p); }

/* omega_min, the slowest bending mode's rate, sets both the damping and
 * the pull speed. */
static double md_damping_auto(const struct dc_params *p) { return dc_md_omega_min(p); }

static double pull_speed_auto(const struct dc_params *p)
{
	return 0.0005 * (p->R_p - p->R_c) * dc_md_omega_min(p);
}

static double hold_at_eps_auto(const struct dc_params *p) { return p->eps_max; }

/* .reads and .n_reads of a list of rows. */
#define READS(...) .reads = { __VA_ARGS__ }, \
	.n_reads = (int)(sizeof((const int[]){ __VA_ARGS__ }) / sizeof(int))

/* What dc_md_omega_min reads. */
#define OMEGA_MIN_READS READS(DC_ROW_bend_factor, DC_ROW_E, DC_ROW_h, DC_ROW_q0, \
	DC_ROW_md_mass, DC_ROW_R_p, DC_ROW_R_c)

/* The indenter's stiffness where there is one: 100 E, so that its
 * penetration (F/K)^(1/2) under a force F is 1.7e-3 mm at 1 N on the
 * default sheet and its stiffness 2 (K F)^(1/2) that of the ring's contact
 * (contact_k, 1.4e3 N/mm) there. */
static double indenter_k_auto(const struct dc_params *p) { return 100.0 * p->E; }

static int indenting(const struct dc_params *p) { return p->support == DC_SUPPORT_INDENT; }

/* A twentieth of the reach: a sheet particle pressed onto the ring between
 * two of its particles touches them (spacing a) a^2/(8 reach) = reach/3200
 * deeper than over one (2e-4 mm on the default experiment, against the
 * sheet's thickness 0.075 mm), and it touches one alone while its
 * penetration is below a^2/(2 reach) = reach/800 (docs/model.md, "The ring
 * as particles"). */
static double ring_spacing_auto(const struct dc_params *p)
{
	return (p->ring_lip + p->contact_radius) / 20.0;
}

static int ring_particles(const struct dc_params *p) { return p->ring_model == DC_RING_PARTICLES; }

static const struct dc_derivation derivations[] = {
	{ DC_ROW_q0, "10 h", READS(DC_ROW_h), DC_DERIVE_SIZES, q0_auto, NULL },
	{ DC_ROW_cone_touch, "h/4", READS(DC_ROW_h), DC_DERIVE_SIZES, cone_touch_auto, NULL },
	{ DC_ROW_contact_radius, "q0/2", READS(DC_ROW_q0), DC_DERIVE_REACH,
	  contact_radius_auto, NULL },
	{ DC_ROW_self_radius, "sqrt(h^2 + q0^2/3)", READS(DC_ROW_h, DC_ROW_q0), DC_DERIVE_REACH,
	  self_radius_auto, self_contact_on },
	{ DC_ROW_contact_k, "(4/3) E reach hooke, (4/3) E sqrt(reach) hertz",
	  READS(DC_ROW_E, DC_ROW_ring_lip, DC_ROW_contact_radius, DC_ROW_contact_law),
	  DC_DERIVE_LAST, contact_k_auto, NULL },
	{ DC_ROW_contact_ramp, "1e-5 h damped, 0 (none) quasistatic", READS(DC_ROW_h),
	  DC_DERIVE_LAST, contact_ramp_auto, damped_hooke },
	{ DC_ROW_ring_spacing, "reach/20 for ring_model = particles (none otherwise)",
	  READS(DC_ROW_ring_lip, DC_ROW_contact_radius, DC_ROW_ring_model), DC_DERIVE_LAST,
	  ring_spacing_auto, ring_particles },
	{ DC_ROW_max_step, "q0", READS(DC_ROW_q0), DC_DERIVE_LAST, max_step_auto, NULL },
	{ DC_ROW_indenter_k, "100 E for support = indent (none otherwise)",
	  READS(DC_ROW_E, DC_ROW_support), DC_DERIVE_LAST, indenter_k_auto, indenting },
	{ DC_ROW_md_mass, "rho h (sqrt3/2) q0^2, rho = 1.39e-3 g/mm^3 (PET)",
	  READS(DC_ROW_h, DC_ROW_q0), DC_DERIVE_DAMPED, md_mass_auto, NULL },
	{ DC_ROW_md_dt, "0.5/omega_max, omega_max^2 = (24 k_bond + 36 k_bend/q0^2 + "
	  "k_contact)/m", READS(DC_ROW_E, DC_ROW_h, DC_ROW_q0, DC_ROW_stretch_factor,
	  DC_ROW_bend_factor, DC_ROW_contact_k, DC_ROW_contact_law, DC_ROW_md_mass),
	  DC_DERIVE_DAMPED, md_dt_auto, NULL },
	{ DC_ROW_md_damping, "omega_min = sqrt(B/(rho h)) (pi/(R_p - R_c))^2",
	  OMEGA_MIN_READS, DC_DERIVE_DAMPED, md_damping_auto, NULL },
	{ DC_ROW_pull_speed, "0.0005 (R_p - R_c) omega_min",
	  OMEGA_MIN_READS, DC_DERIVE_DAMPED, pull_speed_auto, NULL },
	{ DC_ROW_hold_at_eps, "eps_max", READS(DC_ROW_eps_max), DC_DERIVE_DAMPED,
	  hold_at_eps_auto, NULL },
};

enum { NDERIVATIONS = (int)(sizeof derivations / sizeof derivations[0]) };

const char *dc_params_derived_when(int i)
{
	const struct dc_derivation *d = dc_derivation_of(i);
	if (d && d->applies == self_contact_on)
		return "self_contact = on";
	if (d && d->applies == indenting)
		return "support = indent";
	if (d && d->applies == ring_particles)
		return "ring_model = particles";
	return "protocol = damped";
}

int dc_derivation_count(void) { return NDERIVATIONS; }

const struct dc_derivation *dc_derivation_get(int k)
{
	return k >= 0 && k < NDERIVATIONS ? &derivations[k] : NULL;
}

const struct dc_derivation *dc_derivation_of(int row)
{
	for (int k = 0; k < NDERIVATIONS; k++)
		if (derivations[k].row == row)
			return &derivations[k];
	return NULL;
}
