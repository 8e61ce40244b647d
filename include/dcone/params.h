/* The parameters of a run: one table of every key of struct dc_params
 * (experiment.h), with its type, unit, default, rule and meaning.  Every
 * list of keys (case files, KEY=VALUE, the JSON and INI outputs, the
 * fingerprint, `dcone run -h`, docs/parameters.md) is generated from, or
 * checked against, that one table in src/params/params.c.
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

#include "dcone/experiment.h"
#include "dcone/sheet.h"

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
	double default_value;     /* 0 for auto; an enum's value for names */
	const char *auto_text;    /* what "auto" resolves to ("10 h"), or NULL
	                             if the key has no auto value */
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

/* Reads an INI case file (inih): one `KEY = VALUE` per line, comments
 * starting with ';' or '#' at the start of a line, or with ' ;' after a
 * value.  [Sections] may group the keys for the reader's sake but do not
 * change their meaning: a key means the same in the global section and in
 * any section, and a key may be set only once per file.  Leading blanks
 * are ignored (there are no multi-line values).  The source of
 * each key is "PATH line N".  On error (DC_EIO: cannot read the file,
 * DC_EINVAL: a bad line or value) p and prov are untouched and err names
 * the file and line. */
int dc_params_load_ini(struct dc_params *p, struct dc_params_prov *prov,
                       const char *path, char *err);

/* Fills the "auto" values (q0 = 10 h, contact_radius = q0/2, contact_k from
 * the contact law, max_step = q0), marks them derived in prov (which may be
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
/* 1 if row i has an auto value that is still unresolved (0, which its rule
 * refuses): after dc_params_resolve, a damped-only key of another protocol. */
int dc_params_unresolved(const struct dc_params *p, int i);

/* The value of row i as text: the shortest decimal that reads back to the
 * same double, an integer, an enum's name, or "auto" for an auto value
 * still unresolved (dc_params_unresolved). */
void dc_params_format_value(const struct dc_params *p, int i, char *buf,
                            size_t len);
/* 1 if a and b differ in row i (bitwise for doubles), else 0. */
int dc_params_differs(const struct dc_params *a, const struct dc_params *b,
                      int i);

/* "key=value\n" for every key that dc_params_fingerprinted, doubles with
 * %.17g, enums by name: equal texts mean bit-identical parameters (for
 * checkpoints).  DC_EINVAL if len is too small; DC_PARAMS_FINGERPRINT_LEN
 * always suffices. */
enum { DC_PARAMS_FINGERPRINT_LEN = 4096 };
int dc_params_fingerprint(const struct dc_params *p, char *buf, size_t len);
/* 1 if row i is in the fingerprint; 0 for the outputs that follow from the
 * snapshots (vtk), which a resume may change and which runs written before
 * the key existed lack. */
int dc_params_fingerprinted(int i);

/* The table for `dcone run -h`: key, unit, default, rule, description. */
int dc_params_print_help(FILE *out);

/* Writes every key as `KEY = VALUE` (round-trip exact), each with its unit
 * and source as a comment, to path, atomically.  A value derived by
 * dc_params_resolve (prov->derived) or left unresolved is written as
 * `auto`, with the derived value in the comment, so that a case derived from
 * the file derives it anew.  dc_params_load_ini and dc_params_resolve read
 * it back to the same values. */
int dc_params_write_ini(const char *path, const struct dc_params *p,
                        const struct dc_params_prov *prov, char *err);

/* src/io/params_json.c: every resolved parameter at the top level under its
 * key (enums by name), plus "version", "n_particles", "n_bonds",
 * "n_triplets" and "n_clamped" of sheet s, and (pv not NULL) the
 * "provenance" object of pv (dcone/provenance.h), written atomically. */
struct dc_provenance;
int dc_params_write_json(const char *path, const struct dc_params *p,
                         const struct dc_sheet *s, const struct dc_provenance *pv,
                         char *err);

#endif /* DCONE_PARAMS_H */
