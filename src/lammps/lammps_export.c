/* Export to LAMMPS: the sheet as a data file (atom_style angle) and the
 * experiment as an input deck with two protocols, damped dynamics and
 * quasi-static load steps relaxed by FIRE.  src/lammps/lammps.h has the
 * API and the mapping of constants; docs/lammps.md the user's guide. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "dcone/dcone.h"
#include "io/atomic.h"
#include "io/dump.h"
#include "lammps/lammps.h"
#include "dcone/params.h"
#include "terms/term.h"
#include "setup/setup.h"

const char dc_lammps_data_file[] = "data.dcone";
const char dc_lammps_deck_file[] = "in.dcone";
const char *const dc_lammps_protocol_names[] = { "damped", "fire", NULL };

void dc_lammps_opts_defaults(struct dc_lammps_opts *o)
{
	memset(o, 0, sizeof *o);
	o->protocol = DC_LAMMPS_DAMPED;
	/* 0: the value dcone's damped protocol uses (md_mass, pull_speed,
	 * md_damping, md_dt of the resolved parameters) */
	o->density = 0.0;
	o->pull_speed = 0.0;
	o->damping_time = 0.0;
	o->dt = 0.0;
	o->data_name = dc_lammps_data_file;
}

/* ---- data file ----------------------------------------------------------- */

struct data_ctx {
	const struct dc_support *sup;
	const double *x;
	double mass;
	const double *box;
	/* the fixed atoms of a term (type 3: the ring's particles), or none */
	const struct dc_term *extra;
	int n_extra;
};

static int write_data(FILE *f, const char *path, void *ctx, char *err)
{
	const struct data_ctx *c = ctx;
	const struct dc_support *sup = c->sup;
	const struct dc_sheet *s = sup->sheet;
	(void)path;
	(void)err;

	fprintf(f, "LAMMPS data file: dcone sheet, %d particles, %d bonds, %d triplets, "
	        "%d %s (dcone %s)\n\n", s->n, s->bonds.n, s->trip.n, sup->n_fixed,
	        sup->ops->held, dc_version());
	fprintf(f, "%d atoms\n%d atom types\n%d bonds\n1 bond types\n%d angles\n"
	        "1 angle types\n\n", s->n + c->n_extra, c->n_extra > 0 ? 3 : 2, s->bonds.n,
	        s->trip.n);
	fprintf(f, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n",
	        c->box[0], c->box[1], c->box[2], c->box[3], c->box[4], c->box[5]);
	fprintf(f, "Masses\n\n1 %.17g # free\n2 %.17g # %s\n", c->mass, c->mass,
	        sup->ops->held);
	if (c->n_extra > 0)
		fprintf(f, "3 %.17g # the ring's particles (fixed)\n", c->mass);
	fprintf(f, "\nAtoms # angle\n\n");
	for (int i = 0; i < s->n; i++)
		fprintf(f, "%d 1 %d %.17g %.17g %.17g\n", i + 1, sup->fixed[i] ? 2 : 1,
		        c->x[3 * i], c->x[3 * i + 1], c->x[3 * i + 2]);
	for (int j = 0; j < c->n_extra; j++) {
		double p[3];
		c->extra->ops->lammps_atoms(c->extra->data, j, p);
		fprintf(f, "%d 0 3 %.17g %.17g %.17g\n", s->n + j + 1, p[0], p[1], p[2]);
	}
	fprintf(f, "\nBonds\n\n");
	for (int b = 0; b < s->bonds.n; b++)
		fprintf(f, "%d 1 %d %d\n", b + 1, s->bonds.ij[2 * b] + 1, s->bonds.ij[2 * b + 1] + 1);
	fprintf(f, "\nAngles\n\n");
	for (int t = 0; t < s->trip.n; t++)
		fprintf(f, "%d 1 %d %d %d\n", t + 1, s->trip.ijk[3 * t] + 1,
		        s->trip.ijk[3 * t + 1] + 1, s->trip.ijk[3 * t + 2] + 1);
	return DC_OK;
}

/* The data file with the fixed atoms of term t (NULL: none). */
static int write_data_atoms(const char *path, const struct dc_support *sup,
                            const double *x, double mass, const double box[6],
                            const struct dc_term *t, char *err);

int dc_lammps_write_data(const char *path, const struct dc_support *sup,
                         const double *x, double mass, const double box[6],
                         char *err)
{
	return write_data_atoms(path, sup, x, mass, box, NULL, err);
}

static int write_data_atoms(const char *path, const struct dc_support *sup,
                            const double *x, double mass, const double box[6],
                            const struct dc_term *t, char *err)
{
	const struct dc_sheet *s = sup->sheet;
	for (int i = 0; i < 3 * s->n; i++) {
		const int a = i % 3;
		if (!isfinite(x[i]) || x[i] < box[2 * a] || x[i] > box[2 * a + 1]) {
			snprintf(err, DC_ERRLEN, "cannot write %.300s: coordinate %c of particle %d "
			         "(%.6g mm) is not inside the box [%.6g, %.6g]", path, "xyz"[a],
			         i / 3, x[i], box[2 * a], box[2 * a + 1]);
			return DC_EINVAL;
		}
	}
	if (!(mass > 0) || !isfinite(mass)) {
		snprintf(err, DC_ERRLEN, "cannot write %.300s: mass = %g g must be > 0", path, mass);
		return DC_EINVAL;
	}
	struct data_ctx c = { sup, x, mass, box, t, t ? t->ops->lammps_atoms(t->data, -1, NULL) : 0 };
	for (int j = 0; j < c.n_extra; j++) {
		double p[3];
		t->ops->lammps_atoms(t->data, j, p);
		for (int a = 0; a < 3; a++)
			if (!(p[a] >= box[2 * a] && p[a] <= box[2 * a + 1])) {
				snprintf(err, DC_ERRLEN, "cannot write %.300s: coordinate %c of the "
				         "ring's particle %d (%.6g mm) is not inside the box [%.6g, %.6g]",
				         path, "xyz"[a], j, p[a], box[2 * a], box[2 * a + 1]);
				return DC_EINVAL;
			}
	}
	return dc_atomic_write(path, write_data, &c, err);
}

/* ---- derived quantities -------------------------------------------------- */

static int bad_opt(char *err, const char *name, double v, const char *rule)
{
	snprintf(err, DC_ERRLEN, "%s = %g must be %s", name, v, rule);
	return DC_EINVAL;
}

/* What the model has that no deck holds: refused before anything is
 * written. */
static int refuse_model(const struct dc_params *p, const struct dc_ring *ring, char *err)
{
	if (p->self_contact) {
		snprintf(err, DC_ERRLEN, "export-lammps has no deck for self_contact = on (the "
		         "self-contact's exclusions by rest distance are no LAMMPS pair style): "
		         "export with self_contact = off");
		return DC_EINVAL;
	}
	if (p->ring_model == DC_RING_PARTICLES &&
	    (ring->law != DC_CONTACT_HOOKE || ring->ramp > 0.0)) {
		snprintf(err, DC_ERRLEN, "export-lammps writes the ring's particles (ring_model = "
		         "particles) as pair_style nm/cut, Hooke's law without a ramp: contact_law "
		         "= %s, contact_ramp = %g mm (auto for protocol = damped) has no such pair "
		         "style; export with contact_law = hooke and --protocol fire (no ramp; "
		         "its deck also runs -var protocol damped), or ring_model = torus",
		         ring->law == DC_CONTACT_HOOKE ? "hooke" : "hertz", ring->ramp);
		return DC_EINVAL;
	}
	return DC_OK;
}

int dc_lammps_derive(const struct dc_params *p, const struct dc_sheet *s,
                     const struct dc_ring *ring, const struct dc_lammps_opts *o,
                     struct dc_lammps_derived *dv, char *err)
{
	int rc = refuse_model(p, ring, err);
	if (rc != DC_OK)
		return rc;
	if (o->protocol != DC_LAMMPS_DAMPED && o->protocol != DC_LAMMPS_FIRE) {
		snprintf(err, DC_ERRLEN, "protocol = %d must be damped or fire", o->protocol);
		return DC_EINVAL;
	}
	if (!(o->pull_speed >= 0) || !isfinite(o->pull_speed))
		return bad_opt(err, "pull speed", o->pull_speed, ">= 0 (mm/ms; 0: pull_speed)");
	if (!(o->damping_time >= 0) || !isfinite(o->damping_time))
		return bad_opt(err, "damping time", o->damping_time, ">= 0 (ms; 0: 1/md_damping)");
	if (!(o->density >= 0) || !isfinite(o->density))
		return bad_opt(err, "density", o->density, ">= 0 (g/mm^3; 0: md_mass)");
	if (!(o->dt >= 0) || !isfinite(o->dt))
		return bad_opt(err, "dt", o->dt, ">= 0 (ms; 0: auto)");

	/* the deck holds the damped protocol whatever p's: its values, derived
	 * here when p's protocol left them auto */
	struct dc_params pd = *p;
	rc = dc_params_resolve_damped(&pd, NULL, err);
	if (rc != DC_OK)
		return rc;
	p = &pd;
	memset(dv, 0, sizeof *dv);
	const double q0 = s->bonds.q0;
	dv->mass = o->density > 0 ? o->density * p->h * sqrt(3.0) / 2.0 * q0 * q0 : p->md_mass;
	dv->pull_speed = o->pull_speed > 0 ? o->pull_speed : p->pull_speed;
	dv->K_bond = s->bonds.k;
	dv->r0 = q0;
	dv->K_angle = s->trip.k;
	/* dcone's bound (dc_md_omega_max, for md_mass), for this deck's mass */
	dv->omega_max = dc_md_omega_max(p) * sqrt(p->md_mass / dv->mass);
	dv->span = p->R_r - p->R_c;
	dv->d_max = p->eps_max * dv->span;
	dv->dd = dv->d_max / p->steps;
	const double dt_want = o->dt > 0 ? o->dt : p->md_dt;
	/* a whole number of MD steps per load step, so the damped table's rows
	 * fall on dcone's load steps: lower dt to fit */
	const double n_per = ceil(dv->dd / (dv->pull_speed * dt_want) * (1.0 - 1e-12));
	if (n_per > 1e15 / p->steps) {
		snprintf(err, DC_ERRLEN, "the damped run would take %.3g MD steps (pull speed "
		         "%g mm/ms, dt %g ms): raise the pull speed", n_per * p->steps,
		         dv->pull_speed, dt_want);
		return DC_EINVAL;
	}
	dv->md_per_step = n_per < 1 ? 1 : (long)n_per;
	dv->dt = dv->dd / (dv->pull_speed * (double)dv->md_per_step);
	dv->md_steps = dv->md_per_step * p->steps;
	dv->gamma = o->damping_time > 0 ? dv->mass / o->damping_time : dv->mass * p->md_damping;
	const long frames_every = p->dump_every > 0 ? p->dump_every
	                          : (p->steps >= 10 ? p->steps / 10 : 1);
	dv->dump_every = dv->md_per_step * frames_every;
	dv->comm_cutoff = 3.0 * q0;
	dv->skin = 0.5 * q0;

	/* the box: the sheet's disk (it only shrinks in projection) and, in z,
	 * from a flap hanging straight down from the ring to the clamp's
	 * highest point */
	const double off = p->offset;
	const double m = 2.0 * q0 + 0.05 * p->R_p;
	const double L = p->R_p + off + m;
	dv->box[0] = -L;
	dv->box[1] = L;
	dv->box[2] = -L;
	dv->box[3] = L;
	dv->box[4] = -(p->R_p + off) - m;
	dv->box[5] = dv->d_max + ring->z_t + ring->reach + m;
	return DC_OK;
}

/* ---- the deck ------------------------------------------------------------ */

struct deck_ctx {
	const struct dc_params *p;
	const struct dc_support *sup;   /* its name is the group of its atoms (@G) */
	const struct dc_sheet *s;
	const struct dc_ring *ring;
	const struct dc_lammps_opts *o;
	const struct dc_lammps_derived *dv;
	/* the terms on in this experiment (bound once), and by registry slot */
	struct dc_term t[DC_NTERMS];
	int nt;
	unsigned char on[DC_NTERMS];
	const struct dc_term_ops *ops[DC_NTERMS];  /* each slot's bound table (or the
	                                              registry's where off) */
	int extra_atoms;       /* a term's fixed atoms are in the data file: the
	                          sheet's atoms are the group sheet (@A), not all */
};

/* "variable NAME index VALUE   # comment" with aligned columns. */
static void var_d(FILE *f, const char *name, double v, const char *comment)
{
	dc_term_lammps_var(f, name, v, comment);
}

static void var_l(FILE *f, const char *name, long v, const char *comment)
{
	char val[40];
	snprintf(val, sizeof val, "%ld", v);
	fprintf(f, "variable %-13s index %-24s # %s\n", name, val, comment);
}

static void var_s(FILE *f, const char *name, const char *v, const char *comment)
{
	fprintf(f, "variable %-13s index %-24s # %s\n", name, v, comment);
}

/* The deck's lines: a line that begins with ?g is written only for a
 * support that holds atoms (its group, moved), ?i only for one that holds
 * none (the indenter: the load is the variable d), ?t only without a term's
 * atoms (the torus), ?p only with them (the ring's particles; @A the sheet's
 * group: all, or sheet beside the ring's atoms); @G the support's group
 * (its name: clamp), and the
 * energy terms: @E their columns (E_stretch
 * E_bend ...), @$ the values of those columns in a print, @Q the LAMMPS
 * quantities they are, @V (a whole line) their definitions.  A term that
 * is off in this experiment (on[k] = 0: not bound, as the ring's contact
 * without a ring or an optional force not asked for) keeps its column,
 * as in steps.csv, as a variable equal to 0. */
static void put_terms(FILE *f, char what, const struct deck_ctx *dc)
{
	const unsigned char *on = dc->on;
	for (int k = 0; k < DC_NTERMS; k++) {
		const struct dc_term_ops *o = dc->ops[k];
		const char *sep = k ? " " : "";
		if (what == 'E')
			fprintf(f, "%sE_%s", sep, o->name);
		else if (what == '$')
			fprintf(f, "%s$(v_E_%s:%%.17g)", sep, o->name);
		else if (what == 'Q' && on[k])
			fprintf(f, "%s%s", sep, o->lammps_energy);
		else if (what == 'Q')
			fprintf(f, "%sv_E_%s", sep, o->name);
		else
			fprintf(f, "variable        E_%s equal %s\n", o->name,
			        on[k] ? o->lammps_energy : "0");
	}
}

static void lines(FILE *f, const char *const *text, const struct deck_ctx *dc)
{
	/* a support that holds atoms is moved as their group; one that holds
	 * none (the indenter, a term of its own) follows the load variable d */
	const int group = dc->sup->n_fixed > 0;
	for (; *text; text++) {
		const char *line = *text;
		if (line[0] == '?' && (line[1] == 'g' || line[1] == 'i')) {
			if ((line[1] == 'g') != group)
				continue;
			line += 2;
		}
		if (line[0] == '?' && (line[1] == 't' || line[1] == 'p')) {
			if ((line[1] == 'p') != dc->extra_atoms)
				continue;
			line += 2;
		}
		if (strcmp(line, "@V") == 0) {
			put_terms(f, 'V', dc);
			continue;
		}
		for (const char *c = line; *c; c++) {
			if (c[0] == '@' && (c[1] == 'E' || c[1] == '$' || c[1] == 'Q'))
				put_terms(f, *++c, dc);
			else if (c[0] == '@' && c[1] == 'G') {
				fputs(dc->sup->ops->name, f);
				c++;
			} else if (c[0] == '@' && c[1] == 'A') {
				fputs(dc->extra_atoms ? "sheet" : "all", f);
				c++;
			} else
				fputc(*c, f);
		}
		fputc('\n', f);
	}
}

static const char *const deck_usage[] = {
	"#",
	"# Run it in the directory of the data file, with -in (the deck jumps to its",
	"# own labels, which LAMMPS cannot do on standard input):",
	"#   lmp -in in.dcone                          the default protocol (below)",
	"#   lmp -in in.dcone -var protocol fire       quasi-static load steps (FIRE)",
	"#   lmp -in in.dcone -var protocol damped     damped dynamics",
	"#   mpirun -np 2 lmp -in in.dcone ...         the same on 2 MPI ranks",
	"#   lmp -in in.dcone -var md_steps 5000       a short damped run; any variable",
	"#                                             below is set the same way",
	"#",
	"# Units: LAMMPS's 'lj' units read as mm (length), g (mass), ms (time) and",
	"# mJ = N mm (energy): forces are in N, velocities in mm/ms = m/s, gamma in",
	"# g/ms, the same numbers as dcone's (mm, MPa, N, mJ).",
	"#",
	"# Model (the paper's Eq. 1, as dcone):",
	"#   bond_style harmonic  E = K_bond (r - r0)^2, K_bond = stretch_factor (sqrt 3/4) E h",
	"#                        (LAMMPS's harmonic has no 1/2, nor has Eq. 1)",
	"#   angle_style cosine   E = K_angle (1 + cos theta), K_angle = bend_factor E h^3/(8 sqrt 3)",
	"#                        one angle per collinear triplet, the middle particle second",
	"?t#   no pair style: the sheet does not touch itself (as in dcone); ghost atoms for",
	"?t#   the bonds come from comm_modify cutoff",
	"?t#   ring: dcone's rigid torus about the z axis (centre-line radius R_t at height",
	"?t#   z_t, reach = ring_lip + contact_radius), applied by fix addforce with",
	"?t#   atom-style variables that evaluate dcone's contact law; its energy is the",
	"?t#   fix's energy (fix_modify energy yes), so minimize and pe include it",
	"?p#   the sheet does not touch itself (as in dcone): sheet-sheet pairs are",
	"?p#   excluded; ghost atoms for the bonds come from comm_modify cutoff",
	"?p#   ring: dcone's ring_model = particles, fixed atoms of type 3 on the torus's",
	"?p#   centre-line (radius R_t at height z_t), each pushing a sheet atom within",
	"?p#   the reach by (k/2)(reach - r)^2 (pair_style nm/cut); its energy is evdwl",
	"#",
	"# Protocols:",
	"?g#   damped  fix nve on the free atoms, fix viscous gamma, the @G moved up at",
	"?g#           pull_speed by fix move linear; md_steps = md_per_step * load_steps",
	"?g#           MD steps take it to d_max",
	"?g#   fire    for k = 0..load_steps: set the @G to d = k dd (displace_atoms by",
	"?g#           dd), then minimize with min_style fire until the largest force on an",
	"?g#           atom (min_modify norm max) is below ftol or max_iter iterations",
	"?i#   damped  fix nve on all atoms, fix viscous gamma, the indenter's travel",
	"?i#           d = pull_speed time; md_steps = md_per_step * load_steps MD steps",
	"?i#           take it to d_max",
	"?i#   fire    for k = 0..load_steps: set the indenter to d = k dd, then minimize",
	"?i#           with min_style fire until the largest force on an atom",
	"?i#           (min_modify norm max) is below ftol or max_iter iterations.  No atom",
	"?i#           is held: the sheet's rotation about the axis (which dcone gauges",
	"?i#           for a sphere) and its sliding are left free, as FIRE leaves them",
	"#",
	"# Output (in the current directory):",
	"#   damped.txt    one row every md_per_step MD steps (at each load step's d):",
	"#                 md_step time d eps F @E n_contact",
	"#                 residual ke",
	"#   damped.dump   frames every dump_every MD steps: id type x y z",
	"#   fire.txt      one row per load step after its minimization:",
	"#                 step d eps F @E n_contact residual",
	"#                 iterations converged",
	"#   snapshots/step_NNNNNN.dump  (fire) load steps 0, dump_steps, ..., load_steps",
	"#   log.lammps    LAMMPS's log (thermo output)",
	"?g# d is the @G's height [mm], eps = d / (R_r - R_c), F = -(sum of the z forces",
	"?g# on the @G atoms) [N] (dcone's reaction dE/dd at equilibrium), energies",
	"?g# in mJ, residual the largest |f| on a free atom [N]; the dumps are LAMMPS",
	"?g# text dumps that dcone's dump reader (dc_dump_read) and OVITO open.",
	"?i# d is the indenter's travel [mm], eps = d / R_r, F = the z force the sheet",
	"?i# puts on the indenter, reversed (dcone's dE/dd) [N], energies in mJ,",
	"?i# residual the largest |f| on an atom [N]; the dumps are LAMMPS text dumps",
	"?i# that dcone's dump reader (dc_dump_read) and OVITO open.",
	NULL
};

static const char *const deck_system[] = {
	"",
	"# ---- system ----------------------------------------------------------------",
	"units           lj",
	"atom_style      angle",
	"boundary        f f f",
	"processors      * * 1",
	"read_data       ${data_file}",
	"mass            * ${mass}",
	"group           free type 1",
	"?ggroup           @G type 2",
	NULL
};

/* after the terms' styles (DC_TERM_LAMMPS_STYLE) */
static const char *const deck_system_end[] = {
	"comm_modify     cutoff ${comm_cutoff}",
	"neighbor        ${skin} bin",
	"neigh_modify    delay 0 every 1 check yes",
	"atom_modify     sort 1000 ${r0}",
	"timestep        ${dt}",
	NULL
};

/* after the terms' fixes (DC_TERM_LAMMPS_FIX) */
static const char *const deck_common[] = {
	"",
	"# ---- measurements ----------------------------------------------------------",
	"?g# the forces before any constraint (fix hold of the fire protocol zeroes the",
	"?g# @G's), for the reaction on the @G",
	"?gfix             fstore all store/force",
	"?gcompute         f@G @G reduce sum f_fstore[3]",
	"compute         ncontact ringzone reduce sum v_ring_on",
	"variable        fmag atom sqrt(fx*fx+fy*fy+fz*fz)",
	"compute         fres free reduce max v_fmag",
	"?gvariable        d equal xcm(@G,z)",
	"?i# the indenter's travel: pull_speed time (damped; fire sets it per load step)",
	"?ivariable        d equal ${pull_speed}*time",
	"variable        eps equal v_d/${span}",
	"?gvariable        F equal -c_f@G",
	"?ivariable        F equal v_F_indenter",
	"@V",
	"variable        n_contact equal c_ncontact",
	"variable        residual equal c_fres",
	"thermo_style    custom step time v_d v_F @Q c_ncontact c_fres ke",
	"thermo_modify   norm no format float %.10g",
	"",
	"if \"${protocol} == damped\" then \"jump SELF damped\" &",
	"   elif \"${protocol} == fire\" \"jump SELF fire\" &",
	"   else \"print 'in.dcone: protocol = ${protocol}: use damped or fire'\" \"quit 2\"",
	"",
	"# ---- damped dynamics --------------------------------------------------------",
	"label           damped",
	"fix             integrate free nve",
	"fix             damp free viscous ${gamma}",
	"?gfix             pull @G move linear 0.0 0.0 ${pull_speed}",
	"fix             table all print ${md_per_step} \"$(step) $(time:%.10g) "
	"$(v_d:%.17g) $(v_eps:%.17g) $(v_F:%.17g) @$ "
	"$(v_n_contact:%.0f) $(v_residual:%.10g) $(ke:%.10g)\" &",
	"                file damped.txt screen no title &",
	"                \"# md_step time d eps F @E n_contact "
	"residual ke\"",
	"dump            sheet @A custom ${dump_every} damped.dump id type x y z",
	"dump_modify     sheet sort id format float %.17g",
	"thermo          ${md_per_step}",
	"run             ${md_steps}",
	"jump            SELF end",
	"",
	"# ---- quasi-static load steps relaxed by FIRE ---------------------------------",
	"label           fire",
	"?gfix             hold @G setforce 0.0 0.0 0.0",
	"min_style       fire",
	"min_modify      norm max",
	"thermo          ${fire_thermo}",
	"shell           mkdir snapshots",
	"print           \"# step d eps F @E n_contact residual "
	"iterations converged\" file fire.txt screen no",
	"variable        kk equal 0",
	"variable        kname format kk %06.0f",
	"variable        k loop 0 ${load_steps}",
	"label           fire_step",
	"variable        kk equal ${k}",
	"?gif \"${k} > 0\" then \"displace_atoms @G move 0.0 0.0 ${dd} units box\"",
	"?ivariable        d equal ${k}*${dd}",
	"variable        it0 equal $(step)",
	"minimize        0.0 ${ftol} ${max_iter} ${max_eval}",
	"?i# LAMMPS sets a dynamic group (the ring's zone) at a run's or a minimization's",
	"?i# set-up, not during its iterations: run 0 sets it for the positions reached,",
	"?i# so that the row below is the energy of the snapshot's positions",
	"?irun             0",
	"variable        conv equal v_residual<=${ftol}",
	"print           \"${k} $(v_d:%.17g) $(v_eps:%.17g) $(v_F:%.17g) @$ "
	"$(v_n_contact:%.0f) $(v_residual:%.10g) "
	"$(step-v_it0:%.0f) $(v_conv:%.0f)\" append fire.txt screen no",
	"if \"$(v_kk%v_dump_steps) == 0 || ${k} == ${load_steps}\" then &",
	"   \"write_dump @A custom snapshots/step_${kname}.dump id type x y z modify sort id "
	"format float %.17g\"",
	"next            k",
	"jump            SELF fire_step",
	"",
	"label           end",
	"print           \"in.dcone: protocol ${protocol} done\"",
	NULL
};

/* Each term's lines of one part of the deck (terms/term.h). */
static void terms_part(const struct deck_ctx *c, enum dc_term_lammps_part part, FILE *f)
{
	for (int k = 0; k < c->nt; k++)
		if (c->t[k].ops->lammps)
			c->t[k].ops->lammps(c->t[k].data, part, f);
}

static int write_deck(FILE *f, const char *path, void *ctx, char *err)
{
	const struct deck_ctx *c = ctx;
	const struct dc_params *p = c->p;
	const struct dc_sheet *s = c->s;
	const struct dc_lammps_derived *dv = c->dv;
	(void)path;
	(void)err;

	fprintf(f, "# in.dcone: dcone's experiment in LAMMPS (written by dcone %s "
	        "export-lammps)\n", dc_version());
	fprintf(f, "#\n# The sheet, %s, is %s up through a rigid ring.\n"
	        "# %s: %d particles (%d %s, type 2; the rest type 1), %d bonds,\n"
	        "# %d collinear triplets, as dcone builds them.\n", c->sup->ops->how,
	        c->sup->n_fixed > 0 ? "pulled" : "pushed",
	        c->o->data_name, s->n, c->sup->n_fixed, c->sup->ops->held, s->bonds.n, s->trip.n);
	lines(f, deck_usage, c);
	fprintf(f, "#\n# The dcone parameters it was exported from (dcone run's case.ini):\n");
	for (int i = 0; i < dc_params_count(); i++) {
		char val[64];
		const struct dc_param_info *pi = dc_params_info(i);
		dc_params_format_value(p, i, val, sizeof val);
		fprintf(f, "#   %-15s = %-22s %s\n", pi->key, val,
		        strcmp(pi->unit, "-") == 0 ? "" : pi->unit);
	}
	fprintf(f, "# Not exported: noise/seed (dcone's initial out-of-plane noise; the\n"
	        "# offset breaks the symmetry here), the solver settings but ftol and\n"
	        "# fire_max_iter, threads.\n");

	fprintf(f, "\n# ---- parameters (index variables: -var NAME VALUE overrides) ---------------\n");
	var_s(f, "protocol", dc_lammps_protocol_names[c->o->protocol], "damped or fire");
	var_s(f, "data_file", c->o->data_name, "the sheet");
	fprintf(f, "# model\n");
	terms_part(c, DC_TERM_LAMMPS_VARS, f);
	fprintf(f, "# load\n");
	var_d(f, "span", dv->span, "R_r - R_c [mm]: eps = d / span");
	char note[96];
	snprintf(note, sizeof note, "eps_max span: the final %s height [mm]", c->sup->ops->name);
	var_d(f, "d_max", dv->d_max, note);
	var_l(f, "load_steps", p->steps, "dcone's steps");
	var_d(f, "dd", dv->dd, "d_max / load_steps [mm]");
	if (c->o->density > 0)
		fprintf(f, "# dynamics (mass = density h (sqrt 3/2) q0^2, density %.17g g/mm^3)\n",
		        c->o->density);
	else
		fprintf(f, "# dynamics (mass = dcone's md_mass)\n");
	var_d(f, "mass", dv->mass, "per atom [g]");
	var_d(f, "dt", dv->dt, "time step [ms]");
	fprintf(f, "#   (omega_max <= %.6g 1/ms: dt omega_max = %.3g)\n", dv->omega_max,
	        dv->dt * dv->omega_max);
	var_d(f, "comm_cutoff", dv->comm_cutoff, "ghost-atom cutoff, 3 q0 [mm]");
	var_d(f, "skin", dv->skin, "neighbour skin, q0/2 [mm]");
	fprintf(f, "# damped protocol\n");
	snprintf(note, sizeof note, "%s speed [mm/ms = m/s]", c->sup->ops->name);
	var_d(f, "pull_speed", dv->pull_speed, note);
	var_d(f, "gamma", dv->gamma, "fix viscous [g/ms] = mass / damping time");
	fprintf(f, "#   (damping time m/gamma = %.6g ms)\n", dv->mass / dv->gamma);
	var_l(f, "md_per_step", dv->md_per_step, "MD steps per load step dd: table rows");
	var_l(f, "md_steps", dv->md_steps, "md_per_step load_steps: the whole pull");
	var_l(f, "dump_every", dv->dump_every, "MD steps between damped.dump frames");
	fprintf(f, "# fire protocol\n");
	var_d(f, "ftol", p->ftol, "largest force on an atom at convergence [N]");
	var_l(f, "max_iter", p->fire_max_iter, "FIRE iterations per load step");
	var_l(f, "max_eval", p->fire_max_iter, "force evaluations per load step");
	var_l(f, "fire_thermo", 10000, "thermo output every ... iterations");
	var_l(f, "dump_steps", p->dump_every > 0 ? p->dump_every : p->steps,
	      "load steps between snapshots");

	lines(f, deck_system, c);
	terms_part(c, DC_TERM_LAMMPS_STYLE, f);
	lines(f, deck_system_end, c);
	terms_part(c, DC_TERM_LAMMPS_FIX, f);
	lines(f, deck_common, c);
	return DC_OK;
}

int dc_lammps_write_deck(const char *path, const struct dc_params *p,
                         const struct dc_support *sup, const struct dc_ring *ring,
                         const struct dc_lammps_opts *o,
                         const struct dc_lammps_derived *dv, char *err)
{
	const struct dc_sheet *s = sup->sheet;
	struct deck_ctx c = { p, sup, s, ring, o, dv, .nt = 0 };
	const struct dc_term_src src = { s, ring, p, NULL, 0.0 };
	c.nt = dc_terms_bind(&src, c.t);
	memset(c.on, 0, sizeof c.on);
	for (int k = 0; k < DC_NTERMS; k++)
		c.ops[k] = dc_term_registry[k];
	c.extra_atoms = 0;
	for (int k = 0; k < c.nt; k++) {
		c.on[c.t[k].slot] = 1;
		c.ops[c.t[k].slot] = c.t[k].ops;
		c.extra_atoms |= c.t[k].ops->lammps_atoms != NULL;
	}
	return dc_atomic_write(path, write_deck, &c, err);
}

int dc_lammps_export(const char *dir, const struct dc_setup *su,
                     const struct dc_lammps_opts *o, char *err)
{
	const struct dc_params *p = &su->p;
	const struct dc_sheet *s = &su->sheet;
	const struct dc_ring *ring = &su->ring;
	struct dc_lammps_opts oo = *o;
	struct dc_lammps_derived dv;
	char path[4096];

	if (!oo.data_name || !*oo.data_name)
		oo.data_name = dc_lammps_data_file;
	o = &oo;
	int rc = dc_lammps_derive(p, s, ring, o, &dv, err);
	if (rc != DC_OK)
		return rc;
	if (snprintf(path, sizeof path, "%s/%s", dir, o->data_name) >= (int)sizeof path) {
		snprintf(err, DC_ERRLEN, "directory name too long: %.300s", dir);
		return DC_EINVAL;
	}
	/* the fixed atoms of a term (the ring's particles) */
	const struct dc_term_src src = { s, ring, p, NULL, 0.0 };
	struct dc_term t[DC_NTERMS];
	const struct dc_term *extra = NULL;
	const int nt = dc_terms_bind(&src, t);
	for (int k = 0; k < nt; k++)
		if (t[k].ops->lammps_atoms)
			extra = &t[k];
	rc = write_data_atoms(path, &su->support, su->x, dv.mass, dv.box, extra, err);
	if (rc != DC_OK)
		return rc;
	snprintf(path, sizeof path, "%s/%s", dir, dc_lammps_deck_file);
	return dc_lammps_write_deck(path, p, &su->support, ring, o, &dv, err);
}
