/* The parameters of a run: struct dc_params and one table of its keys,
 * with each key's type, unit, default, rule and meaning, both generated
 * from the one declaration of every parameter (dcone/params_list.h).
 * Every list of keys (case files, KEY=VALUE, the JSON and INI outputs, the
 * fingerprint, `dcone run -h`, docs/parameters.md) is generated from, or
 * checked against, that table (src/params/params.c).  This is the ground
 * floor of the library: it includes and calls nothing above it.
 *
 * Where a value came from is kept in a provenance record, so that an error
 * can say so: `R_c = 16 must be smaller than R_r = 15 (from case.ini line 4)`.
 *
 * Typical use:
 *	struct dc_params p;  struct dc_params_prov prov;
 *	dc_params_defaults(&p);  dc_params_prov_init(&prov);
 *	dc_params_load_ini(&p, &prov, "case.ini", err);          (optional)
 *	dc_params_set(&p, &prov, "h", "0.1", "the command line", err);
 *	dc_params_resolve(&p, &prov, err);    fills "auto", checks cross rules
 */
#ifndef DCONE_PARAMS_H
#define DCONE_PARAMS_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"

/* The values of the ENUM keys (their names: params.c). */
enum dc_solver_kind { DC_SOLVER_NEWTON = 0, DC_SOLVER_FIRE = 1 };
/* The initial guess of a quasi-static load step (from step 2 on): the
 * secant through the last two equilibria; guarded: not through a snap,
 * a step whose equilibrium lay more than DC_SNAP_CORRECTION (experiment.h)
 * times the clamp's increment from its initial guess (the next step then
 * starts from that equilibrium with only the clamp moved). */
enum dc_predictor { DC_PREDICTOR_GUARDED = 0, DC_PREDICTOR_SECANT = 1 };
enum dc_on_fail { DC_ON_FAIL_CONTINUE = 0, DC_ON_FAIL_STOP = 1 };
/* quasistatic: each row relaxed to equilibrium (the solver); damped: the
 * authors' damped molecular dynamics (src/solve/damped.c), each row the
 * state when the clamp, moving at pull_speed, reaches that row's d;
 * continuation: each row a point of the equilibrium branch followed in
 * arclength (src/protocol/continuation.c), stable or not. */
/* The supports (src/support/registry.c lists their implementations). */
enum dc_support_kind { DC_SUPPORT_CLAMP = 0, DC_SUPPORT_PIN = 1, DC_SUPPORT_INDENT = 2 };
enum dc_protocol { DC_PROTOCOL_QUASISTATIC = 0, DC_PROTOCOL_DAMPED = 1, DC_PROTOCOL_CONTINUATION = 2 };
/* The ring's contact law (terms/forces.h). */
enum dc_contact_law { DC_CONTACT_HOOKE = 0, DC_CONTACT_HERTZ = 1 };
/* The ring's model (terms/ring.c, terms/ring_particles.c). */
enum dc_ring_model { DC_RING_TORUS = 0, DC_RING_PARTICLES = 1 };
/* The cones' angles (dc_ring_gap_profile, dcone/analysis.h). */
enum dc_cone_angle { DC_CONE_ANGLE_RING = 0, DC_CONE_ANGLE_SHEET = 1 };

#define DC_PARAM_CTYPE_DOUBLE double
#define DC_PARAM_CTYPE_INT int
#define DC_PARAM_CTYPE_LONG long
#define DC_PARAM_CTYPE_ENUM int

/* Every parameter of a run, one field per row of dcone/params_list.h, in
 * its order: a double, int or long (an ENUM key is an int holding one of
 * the enums above).  Zero in a field whose default is "auto" means: derive
 * it (dc_params_resolve). */
struct dc_params {
#define X(kind, key, unit, dflt, rule, names, description) DC_PARAM_CTYPE_##kind key;
#include "dcone/params_list.h"
#undef X
};

/* The defaults of every key (the "default" column of dcone/params_list.h). */
void dc_params_defaults(struct dc_params *p);

/* The largest R_p/q0 that dc_sheet_build takes: a sheet of about
 * (2 pi/sqrt 3) (R_p/q0)^2 = 1.5e9 particles. */
#define DC_SHEET_RATIO_MAX 2e4

enum dc_param_type {
	DC_PARAM_DOUBLE,
	DC_PARAM_INT,
	DC_PARAM_LONG,
	DC_PARAM_ENUM      /* an int field; written and read as one of names[] */
};

/* The rule a value must satisfy on its own (cross rules: dc_params_resolve). */
enum dc_param_rule {
	DC_RULE_POSITIVE,  /* > 0 */
	DC_RULE_NONNEG,    /* >= 0 */
	DC_RULE_SCALE,     /* in [DC_SCALE_MIN, DC_SCALE_MAX] (a size, a modulus) */
	DC_RULE_SCALE0,    /* 0 or in [DC_SCALE_MIN, DC_SCALE_MAX] */
	DC_RULE_FRACTION,  /* in [0, 1) */
	DC_RULE_ANGLE,     /* in [0, 360) */
	DC_RULE_INT,       /* any integer */
	DC_RULE_INT_POS,   /* integer >= 1 */
	DC_RULE_INT_NONNEG,/* integer >= 0 */
	DC_RULE_NAME       /* one of names[] */
};

/* The range of a size or modulus (DC_RULE_SCALE) in its unit: a product
 * of ten of them stays within a double's range (1e-308 to 1e308), so the
 * stiffnesses, masses and rates derived from them neither overflow nor
 * underflow to 0 (docs/parameters.md). */
#define DC_SCALE_MIN 1e-30
#define DC_SCALE_MAX 1e30

struct dc_param_info {
	const char *key;          /* the field's name in struct dc_params */
	enum dc_param_type type;
	size_t offset;            /* offsetof(struct dc_params, key) */
	const char *unit;         /* "mm", "MPa", "N", "deg"; "-" if none */
	const char *default_text; /* as printed: "30", "hertz", "auto" */
	enum dc_param_rule rule;  /* an explicit value must satisfy it (auto
	                             fields: explicit values, the resolved one) */
	const char *const *names; /* DC_PARAM_ENUM: names by value, NULL-ended */
	const char *description;  /* one line */
};

/* The table: dc_params_count() rows, in the order of struct dc_params. */
int dc_params_count(void);
const struct dc_param_info *dc_params_info(int i);
/* Row of key (exact, case-sensitive), or -1. */
int dc_params_index(const char *key);
/* What "auto" resolves to for row i, as shown ("10 h"), or NULL if the key
 * has no auto value: the text of its derivation (src/params/derive.c). */
const char *dc_params_auto_text(int i);
/* The rule as text: "> 0", "integer >= 1", "hooke or hertz", ... */
void dc_params_rule_text(const struct dc_param_info *pi, char *buf, size_t len);

/* Where each value came from.  where[i] is what follows "from" in a
 * message ("case.ini line 4", "the command line"); "" means the default.
 * derived[i] is 1 when dc_params_resolve filled an "auto" value. */
enum { DC_PARAMS_MAX = 64, DC_WHERE_LEN = 256 };
struct dc_params_prov {
	char where[DC_PARAMS_MAX][DC_WHERE_LEN];
	unsigned char derived[DC_PARAMS_MAX];
};
void dc_params_prov_init(struct dc_params_prov *prov);
/* One phrase for row i: "from case.ini line 4", "default", "auto: 10 h". */
void dc_params_source(const struct dc_params_prov *prov, int i, char *buf,
                      size_t len);

/* Sets key to the value written as text (a number; "auto" for keys that
 * have one; a name for enums) and records where (e.g. "case.ini line 4",
 * "the command line") in prov (which may be NULL).  Errors (DC_EINVAL, p
 * and prov untouched):
 *   unknown parameter 'Rp' (from the command line); did you mean 'R_p'?
 *   h = 'abc' is not a number (from case.ini line 4)
 *   h = -1 must be > 0 (from case.ini line 4)                             */
int dc_params_set(struct dc_params *p, struct dc_params_prov *prov,
                  const char *key, const char *value_text, const char *where,
                  char *err);

/* Reads an INI case file (inih; src/io/params_ini.c): one `KEY = VALUE`
 * per line, comments starting with ';' or '#' at the start of a line, or
 * with ' ;' after a value.  [Sections] may group the keys for the
 * reader's sake but do not change their meaning: a key means the same in
 * the global section and in any section, and a key may be set only once
 * per file.  Leading blanks are ignored (there are no multi-line values).
 * The source of each key is "PATH line N".  On error (DC_EIO: cannot read the file,
 * DC_EINVAL: a bad line or value) p and prov are untouched and err names
 * the file and line. */
int dc_params_load_ini(struct dc_params *p, struct dc_params_prov *prov,
                       const char *path, char *err);

/* Fills the "auto" values (q0 = 10 h, contact_radius = q0/2, contact_k from
 * the contact law, max_step = q0, cone_touch = h/4, each declared once in
 * src/params/derive.c), marks them derived in prov (which may be
 * NULL: every value then counts as a default) and checks every key's rule
 * and the cross rules: 0 <= R_c < R_r < R_p, at least 3 lattice spacings
 * across R_r - R_c and one beyond the ring, R_p/q0 <= DC_SHEET_RATIO_MAX,
 * the clamp inside the ring, q0/sqrt(3) < ring_lip + contact_radius <
 * R_r - R_c.  A derived value that breaks its key's rule is refused naming
 * the values it was derived from and their sources.  Each error names the
 * values and their sources.  Idempotent. */
int dc_params_resolve(struct dc_params *p, struct dc_params_prov *prov,
                      char *err);

/* The keys that only protocol = damped reads (md_mass, md_dt, md_damping,
 * pull_speed, hold_at_eps) are derived by dc_params_resolve for that
 * protocol alone; for another they stay unresolved (0, "auto").  This
 * derives them for resolved parameters of any protocol (a LAMMPS deck holds
 * both) and checks them; an error names the derived key, its inputs and
 * where each came from, e.g.
 *   md_damping = 0 (auto: omega_min ..., from bend_factor = 0, E = 3600, ...)
 *   must be > 0: set md_damping, or change what it is derived from
 *   (bend_factor from the command line, ...)
 * On error p and prov are untouched. */
int dc_params_resolve_damped(struct dc_params *p, struct dc_params_prov *prov,
                             char *err);
/* The rules of protocol = continuation on resolved p (docs/parameters.md,
 * "Continuation"): support = clamp or pin, threads = 1, cont_ds_min <=
 * cont_ds_max and cont_ds >= cont_ds_min where given, cont_fold_tol < 1.
 * An error names the keys, their values and, where prov is not NULL,
 * where each came from, e.g.
 *   cont_ds_min = 0.01 must not exceed cont_ds_max = 0.001 (cont_ds_min
 *   from the command line, cont_ds_max from case.ini line 7) */
int dc_params_check_continuation(const struct dc_params *p, const struct dc_params_prov *prov,
                                 char *err);
/* 1 if row i has an auto value that is still unresolved (0, which its rule
 * refuses): after dc_params_resolve, a damped-only key of another protocol,
 * or self_radius without self-contact. */
int dc_params_unresolved(const struct dc_params *p, int i);
/* Where such a key's auto value is derived: "protocol = damped" or
 * "self_contact = on". */
const char *dc_params_derived_when(int i);

/* The value of row i as text: the shortest decimal that reads back to the
 * same double, an integer, an enum's name, or "auto" for an auto value
 * still unresolved (dc_params_unresolved). */
void dc_params_format_value(const struct dc_params *p, int i, char *buf,
                            size_t len);
/* 1 if a and b differ in row i (bitwise for doubles), else 0. */
int dc_params_differs(const struct dc_params *a, const struct dc_params *b,
                      int i);

/* The self-contact radius of resolved p [mm]: self_radius, derived only
 * with self_contact = on, else (auto, unresolved) the value it would
 * derive, sqrt(h^2 + q0^2/3): the pass-through check's radius. */
double dc_params_self_radius(const struct dc_params *p);

/* "key=value\n" for every key that dc_params_fingerprinted, doubles with
 * %.17g, enums by name: equal texts mean bit-identical parameters (for
 * checkpoints).  DC_EINVAL if len is too small; DC_PARAMS_FINGERPRINT_LEN
 * always suffices. */
enum { DC_PARAMS_FINGERPRINT_LEN = 4096 };
int dc_params_fingerprint(const struct dc_params *p, char *buf, size_t len);
/* 1 if row i is in the fingerprint; 0 for the outputs that follow from the
 * snapshots (vtk), which a resume may change and which runs written before
 * the key existed lack. */
/* 1 if key i came after fingerprints were first stored: it is in a
 * fingerprint only where its value is not its default. */
int dc_params_late(int i);
int dc_params_fingerprinted(int i);

/* The table for `dcone run -h`: key, unit, default, rule, description. */
int dc_params_print_help(FILE *out);

/* src/io/params_ini.c: writes every key as `KEY = VALUE` (round-trip
 * exact), each with its unit and source as a comment, to path, atomically.  A value derived by
 * dc_params_resolve (prov->derived) or left unresolved is written as
 * `auto`, with the derived value in the comment, so that a case derived from
 * the file derives it anew.  dc_params_load_ini and dc_params_resolve read
 * it back to the same values. */
int dc_params_write_ini(const char *path, const struct dc_params *p,
                        const struct dc_params_prov *prov, char *err);

/* src/io/params_json.c: every resolved parameter at the top level under its
 * key (enums by name), plus "version", "n_particles", "n_bonds" and
 * "n_triplets" of sheet s, "n_fixed": n_fixed, the particles the support
 * holds (the clamped disk, the pinned circle), and "n_clamped", the same
 * number under its first name, and (pv not NULL) the "provenance" object
 * of pv (dcone/provenance.h), written atomically. */
struct dc_provenance;
struct dc_sheet;
int dc_params_write_json(const char *path, const struct dc_params *p,
                         const struct dc_sheet *s, int n_fixed,
                         const struct dc_provenance *pv, char *err);

/* The damped protocol's scales (docs/model.md, "The damped protocol"), from
 * p's material, geometry, contact and md_mass (resolved or not; an md_mass
 * of 0 counts as its auto value), src/params/derive.c:
 * omega_max bounds the highest angular frequency of the sheet [1/ms],
 *   omega_max^2 = (12 (2 k_bond) + 36 k_bend/q0^2 + k_c) / m
 * (Gershgorin over six neighbours, k_c the contact stiffness at a
 * penetration of h/10; the LAMMPS deck's bound, dc_lammps_derive);
 * omega_min estimates the slowest bending mode of the free annulus [1/ms],
 *   omega_min = sqrt(B / (rho h)) (pi / (R_p - R_c))^2,
 * B = bend_factor 3 E h^3/32, rho h = m / ((sqrt3/2) q0^2). */
extern const double dc_md_density;  /* default density 1.39e-3 g/mm^3 (PET) */
double dc_md_omega_max(const struct dc_params *p);
double dc_md_omega_min(const struct dc_params *p);

#endif /* DCONE_PARAMS_H */
