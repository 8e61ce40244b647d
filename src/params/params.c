/* The parameters of a run: the one table of keys, their parsing, their
 * provenance, the "auto" values and the rules between them. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/analysis.h"
#include "dcone/ring.h"
#include "io/atomic.h"
#include "dcone/params.h"
#include "io/ini.h"

static const char *const law_names[] = { "hooke", "hertz", NULL };
static const char *const solver_names[] = { "newton", "fire", NULL };
static const char *const on_fail_names[] = { "continue", "stop", NULL };
static const char *const protocol_names[] = { "quasistatic", "damped", NULL };
static const char *const predictor_names[] = { "guarded", "secant", NULL };
static const char *const cone_angle_names[] = { "ring", "sheet", NULL };
static const char *const off_on_names[] = { "off", "on", NULL };

/* Enum names must sit at the index of their value. */
_Static_assert(DC_CONTACT_HOOKE == 0 && DC_CONTACT_HERTZ == 1, "law_names order");
_Static_assert(DC_SOLVER_NEWTON == 0 && DC_SOLVER_FIRE == 1, "solver_names order");
_Static_assert(DC_ON_FAIL_CONTINUE == 0 && DC_ON_FAIL_STOP == 1, "on_fail_names order");
_Static_assert(DC_PROTOCOL_QUASISTATIC == 0 && DC_PROTOCOL_DAMPED == 1, "protocol_names order");
_Static_assert(DC_PREDICTOR_GUARDED == 0 && DC_PREDICTOR_SECANT == 1, "predictor_names order");
_Static_assert(DC_CONE_ANGLE_RING == 0 && DC_CONE_ANGLE_SHEET == 1, "cone_angle_names order");

#define F(field) offsetof(struct dc_params, field)

/* THE table.  Defaults: the paper's representative case (Methods), with a
 * ring lip and particle contact radius small against R_r - R_c. */
static const struct dc_param_info table[] = {
	/* geometry and material */
	{ "R_p", DC_PARAM_DOUBLE, F(R_p), "mm", "30", 30, NULL, DC_RULE_SCALE, NULL,
	  "sheet radius" },
	{ "R_r", DC_PARAM_DOUBLE, F(R_r), "mm", "15", 15, NULL, DC_RULE_SCALE, NULL,
	  "ring radius: the innermost, as the sheet's mid-surface sees it" },
	{ "R_c", DC_PARAM_DOUBLE, F(R_c), "mm", "11", 11, NULL, DC_RULE_SCALE0, NULL,
	  "clamp radius (0: the centre particle only)" },
	{ "h", DC_PARAM_DOUBLE, F(h), "mm", "0.075", 0.075, NULL, DC_RULE_SCALE, NULL,
	  "sheet thickness" },
	{ "E", DC_PARAM_DOUBLE, F(E), "MPa", "3600", 3600, NULL, DC_RULE_SCALE, NULL,
	  "Young's modulus" },
	{ "q0", DC_PARAM_DOUBLE, F(q0), "mm", "auto", 0, "10 h", DC_RULE_SCALE, NULL,
	  "lattice spacing (bond rest length)" },
	{ "offset", DC_PARAM_DOUBLE, F(offset), "mm", "0.1", 0.1, NULL, DC_RULE_SCALE0, NULL,
	  "in-plane offset of the sheet centre from the ring axis" },
	{ "offset_angle", DC_PARAM_DOUBLE, F(offset_angle), "deg", "15", 15, NULL, DC_RULE_ANGLE,
	  NULL, "direction of the offset from the lattice x axis (0 and 30: mirror lines)" },
	{ "stretch_factor", DC_PARAM_DOUBLE, F(stretch_factor), "-", "1", 1, NULL,
	  DC_RULE_SCALE, NULL, "multiplies Eq. 1's stretching constant (sqrt(3)/4) E h" },
	{ "bend_factor", DC_PARAM_DOUBLE, F(bend_factor), "-", "1", 1, NULL, DC_RULE_SCALE0,
	  NULL, "multiplies Eq. 1's bending constant E h^3 / (8 sqrt(3))" },
	{ "noise", DC_PARAM_DOUBLE, F(noise), "mm", "0", 0, NULL, DC_RULE_NONNEG, NULL,
	  "amplitude of the initial out-of-plane noise" },
	{ "seed", DC_PARAM_INT, F(seed), "-", "1", 1, NULL, DC_RULE_INT, NULL,
	  "seed of that noise" },
	/* ring contact */
	{ "ring_lip", DC_PARAM_DOUBLE, F(ring_lip), "mm", "0.25", 0.25, NULL, DC_RULE_SCALE0,
	  NULL, "lip (tube) radius of the ring" },
	{ "contact_radius", DC_PARAM_DOUBLE, F(contact_radius), "mm", "auto", 0, "q0/2",
	  DC_RULE_SCALE, NULL, "contact radius of a sheet particle" },
	{ "contact_law", DC_PARAM_ENUM, F(contact_law), "-", "hooke", DC_CONTACT_HOOKE, NULL,
	  DC_RULE_NAME, law_names, "ring contact law: hooke (k/2) delta^2, hertz (2/5) k delta^2.5" },
	{ "contact_k", DC_PARAM_DOUBLE, F(contact_k), "N/mm | N/mm^1.5", "auto", 0,
	  "(4/3) E reach hooke, (4/3) E sqrt(reach) hertz",
	  DC_RULE_SCALE, NULL, "ring contact stiffness (N/mm for hooke, N/mm^1.5 for hertz)" },
	{ "contact_ramp", DC_PARAM_DOUBLE, F(contact_ramp), "mm", "auto", 0,
	  "1e-5 h damped, 0 (none) quasistatic", DC_RULE_NONNEG, NULL,
	  "hooke: the stiffness ramps from 0 to contact_k over this penetration (0 = auto)" },
	/* load protocol */
	{ "eps_max", DC_PARAM_DOUBLE, F(eps_max), "-", "1", 1, NULL, DC_RULE_POSITIVE, NULL,
	  "final packing parameter eps = d / (R_r - R_c)" },
	{ "steps", DC_PARAM_INT, F(steps), "-", "200", 200, NULL, DC_RULE_INT_POS, NULL,
	  "load steps from eps = 0 to eps_max" },
	{ "protocol", DC_PARAM_ENUM, F(protocol), "-", "quasistatic", DC_PROTOCOL_QUASISTATIC,
	  NULL, DC_RULE_NAME, protocol_names,
	  "quasistatic (each step relaxed) or damped (damped MD, clamp at pull_speed)" },
	/* damped dynamics: units mm, g, ms (N, mJ), as the LAMMPS deck */
	{ "md_mass", DC_PARAM_DOUBLE, F(md_mass), "g", "auto", 0,
	  "rho h (sqrt3/2) q0^2, rho = 1.39e-3 g/mm^3 (PET)", DC_RULE_POSITIVE, NULL,
	  "damped: mass of a particle" },
	{ "md_dt", DC_PARAM_DOUBLE, F(md_dt), "ms", "auto", 0,
	  "0.5/omega_max, omega_max^2 = (24 k_bond + 36 k_bend/q0^2 + k_contact)/m",
	  DC_RULE_POSITIVE, NULL,
	  "damped: largest time step (lowered to a whole number of steps per load step)" },
	{ "md_damping", DC_PARAM_DOUBLE, F(md_damping), "1/ms", "auto", 0,
	  "omega_min = sqrt(B/(rho h)) (pi/(R_p - R_c))^2", DC_RULE_POSITIVE, NULL,
	  "damped: gamma of the viscous force -gamma m v (LAMMPS fix viscous m gamma)" },
	{ "pull_speed", DC_PARAM_DOUBLE, F(pull_speed), "mm/ms", "auto", 0,
	  "0.0005 (R_p - R_c) omega_min", DC_RULE_POSITIVE, NULL,
	  "damped: speed of the clamp (mm/ms = m/s)" },
	{ "hold_at_eps", DC_PARAM_DOUBLE, F(hold_at_eps), "-", "auto", 0, "eps_max",
	  DC_RULE_POSITIVE, NULL,
	  "damped: the clamp stops at the first step with eps >= this, for hold_time" },
	{ "hold_time", DC_PARAM_DOUBLE, F(hold_time), "ms", "0", 0, NULL, DC_RULE_NONNEG, NULL,
	  "damped: time the clamp is held still (0: no hold); one more row at its end" },
	/* solver */
	{ "solver", DC_PARAM_ENUM, F(solver), "-", "newton", DC_SOLVER_NEWTON, NULL,
	  DC_RULE_NAME, solver_names, "minimizer: newton (sparse Cholesky) or fire" },
	{ "ftol", DC_PARAM_DOUBLE, F(ftol), "N", "1e-8", 1e-8, NULL, DC_RULE_POSITIVE, NULL,
	  "converged when every free particle's force is below this" },
	{ "max_iter", DC_PARAM_INT, F(max_iter), "-", "500", 500, NULL, DC_RULE_INT_POS, NULL,
	  "Newton iterations per load step" },
	{ "fire_max_iter", DC_PARAM_LONG, F(fire_max_iter), "-", "200000", 200000, NULL,
	  DC_RULE_INT_POS, NULL, "FIRE iterations per load step" },
	{ "max_step", DC_PARAM_DOUBLE, F(max_step), "mm", "auto", 0, "q0", DC_RULE_POSITIVE,
	  NULL, "largest move of a particle in one iteration" },
	{ "newton_reuse", DC_PARAM_DOUBLE, F(newton_reuse), "-", "0", 0, NULL,
	  DC_RULE_FRACTION, NULL, "Newton: reuse a factorization while a full step lowers the "
	  "residual below this fraction of what it was (0: factorize every iteration)" },
	{ "newton_pcg", DC_PARAM_INT, F(newton_pcg), "-", "0", 0, NULL, DC_RULE_INT_NONNEG,
	  NULL, "Newton: solve an iteration by at most this many conjugate-gradient iterations "
	  "preconditioned with an earlier factorization, else factorize (0: always factorize)" },
	{ "predictor", DC_PARAM_ENUM, F(predictor), "-", "guarded", DC_PREDICTOR_GUARDED, NULL,
	  DC_RULE_NAME, predictor_names, "initial guess of a step: secant through the last two "
	  "equilibria; guarded: not through a snap (a step that ended > 10 dd from its guess)" },
	{ "unstable_bisect", DC_PARAM_INT, F(unstable_bisect), "-", "0", 0, NULL,
	  DC_RULE_INT_NONNEG, NULL, "Newton: bisections of the load after a snap for the eps at "
	  "which the branch was lost (events.csv eps_unstable; 0: the snap step's eps)" },
	{ "on_fail", DC_PARAM_ENUM, F(on_fail), "-", "continue", DC_ON_FAIL_CONTINUE, NULL,
	  DC_RULE_NAME, on_fail_names, "after a step that did not converge: continue or stop" },
	/* output */
	{ "dump_every", DC_PARAM_INT, F(dump_every), "-", "10", 10, NULL, DC_RULE_INT_NONNEG,
	  NULL, "snapshot every k steps, and the first and last (0: only those)" },
	{ "vtk", DC_PARAM_ENUM, F(vtk), "-", "on", 1, NULL, DC_RULE_NAME, off_on_names,
	  "each snapshot also as vtk/step_NNNNNN.vtu, listed in vtk/series.pvd (ParaView)" },
	{ "threads", DC_PARAM_INT, F(threads), "-", "1", 1, NULL, DC_RULE_INT_NONNEG, NULL,
	  "OpenMP threads (0: OpenMP's default, all cores)" },
	/* analysis */
	{ "cone_touch", DC_PARAM_DOUBLE, F(cone_touch), "mm", "auto", 0, "h/4", DC_RULE_POSITIVE,
	  NULL, "cones: the sheet touches the ring where their gap is at most this; the "
	  "lifted arcs between touching points are the cones" },
	{ "cone_angle", DC_PARAM_ENUM, F(cone_angle), "-", "ring", DC_CONE_ANGLE_RING, NULL,
	  DC_RULE_NAME, cone_angle_names, "cones: angles about the ring's axis in the deformed "
	  "sheet (ring) or of the same material points in the flat sheet (sheet)" },
};

enum { NPARAMS = (int)(sizeof table / sizeof table[0]) };
_Static_assert((int)NPARAMS <= (int)DC_PARAMS_MAX, "raise DC_PARAMS_MAX");

int dc_params_count(void) { return NPARAMS; }

const struct dc_param_info *dc_params_info(int i)
{
	return i >= 0 && i < NPARAMS ? &table[i] : NULL;
}

int dc_params_index(const char *key)
{
	for (int i = 0; i < NPARAMS; i++)
		if (strcmp(table[i].key, key) == 0)
			return i;
	return -1;
}

/* Row of a field: offsetof is checked by the compiler, a key string is not. */
static int row_of(size_t offset)
{
	for (int i = 0; i < NPARAMS; i++)
		if (table[i].offset == offset)
			return i;
	return -1;  /* not reached: every field has a row (tests/unit/test_params.c) */
}
#define ROW(field) row_of(F(field))

/* ---- typed access -------------------------------------------------------- */

static int rule_ok(const struct dc_param_info *pi, double v);

static double get_num(const struct dc_params *p, const struct dc_param_info *pi)
{
	const char *base = (const char *)p + pi->offset;
	switch (pi->type) {
	case DC_PARAM_DOUBLE: { double v; memcpy(&v, base, sizeof v); return v; }
	case DC_PARAM_LONG: { long v; memcpy(&v, base, sizeof v); return (double)v; }
	case DC_PARAM_INT:
	case DC_PARAM_ENUM: { int v; memcpy(&v, base, sizeof v); return v; }
	}
	return 0.0;
}

/* v has been checked to fit the field's type. */
static void put_num(struct dc_params *p, const struct dc_param_info *pi, double v)
{
	char *base = (char *)p + pi->offset;
	switch (pi->type) {
	case DC_PARAM_DOUBLE: memcpy(base, &v, sizeof v); break;
	case DC_PARAM_LONG: { long l = (long)v; memcpy(base, &l, sizeof l); break; }
	case DC_PARAM_INT:
	case DC_PARAM_ENUM: { int n = (int)v; memcpy(base, &n, sizeof n); break; }
	}
}

void dc_params_defaults(struct dc_params *p)
{
	memset(p, 0, sizeof *p);
	for (int i = 0; i < NPARAMS; i++)
		put_num(p, &table[i], table[i].default_value);
}

static void fmt_double(double v, char *buf, size_t len)
{
	/* the shortest of %.15g..%.17g that reads back to v */
	for (int prec = 15; prec <= 17; prec++) {
		snprintf(buf, len, "%.*g", prec, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

void dc_params_format_value(const struct dc_params *p, int i, char *buf, size_t len)
{
	const struct dc_param_info *pi = &table[i];
	double v = get_num(p, pi);
	if (dc_params_unresolved(p, i)) {
		snprintf(buf, len, "auto");
		return;
	}
	switch (pi->type) {
	case DC_PARAM_DOUBLE: fmt_double(v, buf, len); break;
	case DC_PARAM_INT: snprintf(buf, len, "%d", (int)v); break;
	case DC_PARAM_LONG: {
		long l;
		memcpy(&l, (const char *)p + pi->offset, sizeof l);
		snprintf(buf, len, "%ld", l);
		break;
	}
	case DC_PARAM_ENUM: {
		int n = (int)v, k = 0;
		while (pi->names[k] && k < n)
			k++;
		if (n >= 0 && pi->names[k])
			snprintf(buf, len, "%s", pi->names[k]);
		else
			snprintf(buf, len, "%d", n);  /* out of range: resolve rejects it */
		break;
	}
	}
}

int dc_params_differs(const struct dc_params *a, const struct dc_params *b, int i)
{
	const struct dc_param_info *pi = &table[i];
	size_t size = pi->type == DC_PARAM_DOUBLE ? sizeof(double)
	            : pi->type == DC_PARAM_LONG ? sizeof(long) : sizeof(int);
	return memcmp((const char *)a + pi->offset, (const char *)b + pi->offset, size) != 0;
}

/* ---- rules ----------------------------------------------------------------- */

#define TEXT(x) #x
#define TEXT_OF(x) TEXT(x)
static const char scale_range[] = "[" TEXT_OF(DC_SCALE_MIN) ", " TEXT_OF(DC_SCALE_MAX) "]";

void dc_params_rule_text(const struct dc_param_info *pi, char *buf, size_t len)
{
	const char *suffix = pi->auto_text ? " or auto" : "";
	switch (pi->rule) {
	case DC_RULE_POSITIVE: snprintf(buf, len, "> 0%s", suffix); return;
	case DC_RULE_NONNEG: snprintf(buf, len, ">= 0%s", suffix); return;
	case DC_RULE_SCALE: snprintf(buf, len, "in %s%s", scale_range, suffix); return;
	case DC_RULE_SCALE0: snprintf(buf, len, "0 or in %s", scale_range); return;
	case DC_RULE_FRACTION: snprintf(buf, len, "in [0, 1)"); return;
	case DC_RULE_ANGLE: snprintf(buf, len, "in [0, 360)"); return;
	case DC_RULE_INT: snprintf(buf, len, "an integer"); return;
	case DC_RULE_INT_POS: snprintf(buf, len, "an integer >= 1"); return;
	case DC_RULE_INT_NONNEG: snprintf(buf, len, "an integer >= 0"); return;
	case DC_RULE_NAME: {
		size_t used = 0;
		buf[0] = '\0';
		for (int k = 0; pi->names[k]; k++) {
			const char *sep = k == 0 ? "" : pi->names[k + 1] ? ", " : " or ";
			int w = snprintf(buf + used, len - used, "%s%s", sep, pi->names[k]);
			if (w < 0 || (size_t)w >= len - used)
				return;
			used += (size_t)w;
		}
		return;
	}
	}
}

/* Does v satisfy row pi's own rule?  (Integers have been checked to be
 * integers by the parser.) */
static int rule_ok(const struct dc_param_info *pi, double v)
{
	if (!isfinite(v))
		return 0;
	switch (pi->rule) {
	case DC_RULE_POSITIVE: return v > 0;
	case DC_RULE_NONNEG: return v >= 0;
	case DC_RULE_SCALE: return v >= DC_SCALE_MIN && v <= DC_SCALE_MAX;
	case DC_RULE_SCALE0: return v == 0 || (v >= DC_SCALE_MIN && v <= DC_SCALE_MAX);
	case DC_RULE_FRACTION: return v >= 0 && v < 1;
	case DC_RULE_ANGLE: return v >= 0 && v < 360;
	case DC_RULE_INT: return 1;
	case DC_RULE_INT_POS: return v >= 1;
	case DC_RULE_INT_NONNEG: return v >= 0;
	case DC_RULE_NAME: {
		int k = 0;
		while (pi->names[k])
			k++;
		return v >= 0 && v < k;
	}
	}
	return 0;
}

/* The rule that v breaks, for a message: for a scale "> 0" (">= 0") when v
 * is not positive (negative), its range when it is; " or auto" for a key
 * that has an auto value when with_auto. */
static void broken_rule(const struct dc_param_info *pi, double v, int with_auto, char *buf,
                        size_t len)
{
	const char *suffix = with_auto && pi->auto_text ? " or auto" : "";
	if (pi->rule == DC_RULE_SCALE && !(v > 0)) {
		snprintf(buf, len, "> 0%s", suffix);
	} else if (pi->rule == DC_RULE_SCALE0 && !(v >= 0)) {
		snprintf(buf, len, ">= 0");
	} else {
		dc_params_rule_text(pi, buf, len);
		size_t n = strlen(buf);
		if (!with_auto && n > 8 && strcmp(buf + n - 8, " or auto") == 0)
			buf[n - 8] = '\0';
	}
}

/* ---- provenance ------------------------------------------------------------ */

void dc_params_prov_init(struct dc_params_prov *prov)
{
	memset(prov, 0, sizeof *prov);
}

void dc_params_source(const struct dc_params_prov *prov, int i, char *buf, size_t len)
{
	if (prov && prov->derived[i])
		snprintf(buf, len, "auto: %s", table[i].auto_text);
	else if (prov && prov->where[i][0])
		snprintf(buf, len, "from %s", prov->where[i]);
	else
		snprintf(buf, len, "default");
}

/* "(from case.ini line 4)" for one key; for several, "(from X)" when all
 * share a source, else "(R_c from case.ini line 4, R_r default)", keys with
 * the same source grouped: "(q0 from the command line, R_r and R_c default)". */
static void sources(const struct dc_params_prov *prov, const int *rows, int n,
                    char *buf, size_t len)
{
	char src[8][DC_WHERE_LEN + 32];
	int done[8] = { 0 }, all_same = 1;
	size_t used = 0;

	if (n > 8)
		n = 8;
	for (int a = 0; a < n; a++) {
		dc_params_source(prov, rows[a], src[a], sizeof src[a]);
		if (strcmp(src[a], src[0]) != 0)
			all_same = 0;
	}
	if (all_same) {
		snprintf(buf, len, "(%s%s)", n > 1 && strcmp(src[0], "default") == 0 ? "all " : "",
		         src[0]);
		return;
	}
	buf[0] = '\0';
	for (int a = 0; a < n; a++) {
		if (done[a])
			continue;
		int group[8], ng = 0;
		for (int b = a; b < n; b++)
			if (!done[b] && strcmp(src[b], src[a]) == 0) {
				group[ng++] = b;
				done[b] = 1;
			}
		int w = snprintf(buf + used, len - used, "%s", used ? ", " : "(");
		for (int g = 0; g < ng && w >= 0 && (size_t)w < len - used; g++) {
			used += (size_t)w;
			const char *sep = g == 0 ? "" : g == ng - 1 ? " and " : ", ";
			w = snprintf(buf + used, len - used, "%s%s", sep, table[rows[group[g]]].key);
		}
		if (w < 0 || (size_t)w >= len - used)
			return;
		used += (size_t)w;
		w = snprintf(buf + used, len - used, " %s", src[a]);
		if (w < 0 || (size_t)w >= len - used)
			return;
		used += (size_t)w;
	}
	snprintf(buf + used, len - used, ")");
}

/* Appends " " and the sources of rows to the message in err (DC_ERRLEN),
 * cutting what does not fit. */
static void add_sources(char *err, const struct dc_params_prov *prov, const int *rows,
                        int n)
{
	char src[4 * DC_WHERE_LEN + 64];
	size_t used = strlen(err);

	sources(prov, rows, n, src, sizeof src);
	if (used + 1 < DC_ERRLEN)
		err[used++] = ' ';
	size_t w = strlen(src);
	if (w > DC_ERRLEN - 1 - used)
		w = DC_ERRLEN - 1 - used;
	memcpy(err + used, src, w);
	err[used + w] = '\0';
}

/* ---- parsing one value ---------------------------------------------------- */

/* Levenshtein distance, ignoring case, of two short strings. */
static int distance(const char *a, const char *b)
{
	int la = (int)strlen(a), lb = (int)strlen(b);
	int row[64], prev;
	if (la > 63 || lb > 63)
		return INT_MAX;
	for (int j = 0; j <= lb; j++)
		row[j] = j;
	for (int i = 1; i <= la; i++) {
		prev = row[0];
		row[0] = i;
		for (int j = 1; j <= lb; j++) {
			int cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
			int best = prev + cost;
			if (row[j] + 1 < best)
				best = row[j] + 1;
			if (row[j - 1] + 1 < best)
				best = row[j - 1] + 1;
			prev = row[j];
			row[j] = best;
		}
	}
	return row[lb];
}

/* The key the user most likely meant: one that starts with what was typed
 * ("contact_rad"), else the one at the smallest edit distance. */
static const char *nearest_key(const char *key)
{
	int best = INT_MAX;
	const char *name = table[0].key;
	size_t len = strlen(key);
	for (int i = 0; i < NPARAMS; i++) {
		int prefix = len >= 3 && strlen(table[i].key) > len;
		for (size_t k = 0; prefix && k < len; k++)
			prefix = tolower((unsigned char)key[k]) == tolower((unsigned char)table[i].key[k]);
		int d = prefix ? 0 : distance(key, table[i].key);
		if (d < best) {
			best = d;
			name = table[i].key;
		}
	}
	return name;
}

/* "(from WHERE)" or "(default)" for a value being set. */
static void from_text(const char *where, char *buf, size_t len)
{
	if (where && where[0])
		snprintf(buf, len, "(from %s)", where);
	else
		snprintf(buf, len, "(default)");
}

/* Parses text for row pi into *v; on error fills err. */
static int parse_value(const struct dc_param_info *pi, const char *text, const char *from,
                       double *v, char *err)
{
	char *end;
	char rule[128], shown[80];  /* shown: text for a message */

	dc_escape(shown, sizeof shown, text);

	if (text[0] == '\0') {
		snprintf(err, DC_ERRLEN, "%s has no value %s", pi->key, from);
		return DC_EINVAL;
	}
	if (pi->type == DC_PARAM_ENUM) {
		for (int k = 0; pi->names[k]; k++)
			if (strcmp(text, pi->names[k]) == 0) {
				*v = k;
				return DC_OK;
			}
		dc_params_rule_text(pi, rule, sizeof rule);
		snprintf(err, DC_ERRLEN, "%s = '%s' must be %s %s", pi->key, shown, rule, from);
		return DC_EINVAL;
	}
	if (strcmp(text, "auto") == 0) {
		if (!pi->auto_text) {
			snprintf(err, DC_ERRLEN, "%s = auto: %s has no automatic value %s", pi->key,
			         pi->key, from);
			return DC_EINVAL;
		}
		*v = 0.0;
		return DC_OK;
	}
	errno = 0;
	*v = strtod(text, &end);
	if (end == text || *end != '\0' || isspace((unsigned char)text[0])) {
		snprintf(err, DC_ERRLEN, "%s = '%s' is not a number %s", pi->key, shown, from);
		return DC_EINVAL;
	}
	if (!isfinite(*v) || (errno == ERANGE && fabs(*v) > 1.0)) {
		snprintf(err, DC_ERRLEN, "%s = %s is not a finite number %s", pi->key, shown, from);
		return DC_EINVAL;
	}
	if (pi->type == DC_PARAM_INT || pi->type == DC_PARAM_LONG) {
		double lim = pi->type == DC_PARAM_INT ? (double)INT_MAX : 9007199254740992.0;
		if (*v != floor(*v)) {
			snprintf(err, DC_ERRLEN, "%s = %s must be %s %s", pi->key, shown,
			         pi->rule == DC_RULE_INT ? "an integer"
			         : pi->rule == DC_RULE_INT_POS ? "an integer >= 1" : "an integer >= 0",
			         from);
			return DC_EINVAL;
		}
		if (fabs(*v) > lim) {
			snprintf(err, DC_ERRLEN, "%s = %s is too large for an integer %s", pi->key,
			         shown, from);
			return DC_EINVAL;
		}
	}
	if (!rule_ok(pi, *v)) {
		broken_rule(pi, *v, 1, rule, sizeof rule);
		snprintf(err, DC_ERRLEN, "%s = %s must be %s %s", pi->key, shown, rule, from);
		return DC_EINVAL;
	}
	return DC_OK;
}

int dc_params_set(struct dc_params *p, struct dc_params_prov *prov, const char *key,
                  const char *value_text, const char *where, char *err)
{
	char from[DC_WHERE_LEN + 16], shown[80];
	double v;
	int i = dc_params_index(key);

	from_text(where, from, sizeof from);
	if (i < 0) {
		if (key[0] == '\0')
			snprintf(err, DC_ERRLEN, "no parameter name before '=' %s", from);
		else
			snprintf(err, DC_ERRLEN, "unknown parameter '%s' %s; did you mean '%s'?",
			         dc_escape(shown, sizeof shown, key), from, nearest_key(key));
		return DC_EINVAL;
	}
	int rc = parse_value(&table[i], value_text, from, &v, err);
	if (rc != DC_OK)
		return rc;
	put_num(p, &table[i], v);
	if (prov) {
		snprintf(prov->where[i], DC_WHERE_LEN, "%s", where ? where : "");
		prov->derived[i] = 0;
	}
	return DC_OK;
}

/* ---- INI case files --------------------------------------------------------- */

/* What dc_params_load_ini's handler works on: copies, so that p and prov
 * are untouched on error. */
struct ini_ctx {
	const char *path;
	struct dc_params p;
	struct dc_params_prov prov;
	int seen[DC_PARAMS_MAX];  /* line that set each key, 0 if none */
};

static int ini_handler_fn(void *user, const char *section, const char *name,
                          const char *value, int line, char *err)
{
	struct ini_ctx *c = user;
	char where[DC_WHERE_LEN], path[200];
	(void)section;  /* sections only group keys: see params.h */

	if (!name)
		return DC_OK;
	dc_escape(path, sizeof path, c->path);
	snprintf(where, sizeof where, "%s line %d", path, line);
	int i = dc_params_index(name);
	if (i >= 0 && c->seen[i]) {
		snprintf(err, DC_ERRLEN, "%s is set twice (%s lines %d and %d)", name,
		         path, c->seen[i], line);
		return DC_EINVAL;
	}
	int rc = dc_params_set(&c->p, &c->prov, name, value, where, err);
	if (rc != DC_OK)
		return rc;
	c->seen[i] = line;
	return DC_OK;
}

int dc_params_load_ini(struct dc_params *p, struct dc_params_prov *prov, const char *path,
                       char *err)
{
	struct ini_ctx *c = calloc(1, sizeof *c);

	if (!c) {
		snprintf(err, DC_ERRLEN, "out of memory reading case file '%.300s'", path);
		return DC_ENOMEM;
	}
	c->path = path;
	c->p = *p;
	if (prov)
		c->prov = *prov;
	int rc = dc_ini_parse(path, "case file", ini_handler_fn, c, NULL, NULL, err);
	if (rc == DC_OK) {
		*p = c->p;
		if (prov)
			*prov = c->prov;
	}
	free(c);
	return rc;
}

/* ---- resolve --------------------------------------------------------------- */

/* "KEY = VALUE must be RULE (SOURCE)" for row i, which breaks its rule. */
static int rule_error(const struct dc_params *p, const struct dc_params_prov *prov, int i,
                      char *err)
{
	char rule[128], val[40];
	broken_rule(&table[i], get_num(p, &table[i]), 1, rule, sizeof rule);
	dc_params_format_value(p, i, val, sizeof val);
	snprintf(err, DC_ERRLEN, "%s = %s must be %s", table[i].key, val, rule);
	add_sources(err, prov, &i, 1);
	return DC_EINVAL;
}

/* Sets the auto value of row i to v, derived from rows from[0..n-1] (at
 * most 8), and marks it derived.  A value that breaks the row's rule (an
 * overflow, an underflow, a 0 from bend_factor = 0) is refused, naming the
 * inputs, their values and where each came from. */
static int derive(struct dc_params *p, struct dc_params_prov *prov, int i, double v,
                  const int *from, int n, char *err)
{
	char rule[128], val[40], inputs[251];
	size_t used = 0;

	put_num(p, &table[i], v);
	if (prov)
		prov->derived[i] = 1;
	if (rule_ok(&table[i], v))
		return DC_OK;
	broken_rule(&table[i], v, 0, rule, sizeof rule);
	fmt_double(v, val, sizeof val);  /* auto keys are doubles */
	inputs[0] = '\0';
	for (int k = 0; k < n; k++) {
		char x[40];
		dc_params_format_value(p, from[k], x, sizeof x);
		int w = snprintf(inputs + used, sizeof inputs - used, "%s%s = %s", k ? ", " : "",
		                 table[from[k]].key, x);
		if (w < 0 || (size_t)w >= sizeof inputs - used)
			break;
		used += (size_t)w;
	}
	snprintf(err, DC_ERRLEN, "%.20s = %.40s (auto, from %.250s) must be %.40s: set %.20s, or "
	         "change what it is derived from", table[i].key, val, inputs, rule, table[i].key);
	add_sources(err, prov, from, n);
	return DC_EINVAL;
}

/* Keys that only the damped protocol reads (their auto values are derived
 * for it alone: resolve_damped). */
static int damped_only(int i)
{
	const size_t o = table[i].offset;
	return o == F(md_mass) || o == F(md_dt) || o == F(md_damping) || o == F(pull_speed) ||
	       o == F(hold_at_eps);
}

int dc_params_unresolved(const struct dc_params *p, int i)
{
	return i >= 0 && i < NPARAMS && table[i].auto_text && get_num(p, &table[i]) == 0.0 &&
	       !rule_ok(&table[i], 0.0);
}

/* The damped protocol's auto values (experiment.h, docs/model.md "The
 * damped protocol"), of otherwise resolved p. */
static int resolve_damped(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	const int iE = ROW(E), ih = ROW(h), iq0 = ROW(q0), isf = ROW(stretch_factor);
	const int ibf = ROW(bend_factor), ik = ROW(contact_k), ilaw = ROW(contact_law);
	const int imass = ROW(md_mass), iRp = ROW(R_p), iRc = ROW(R_c);
	const int ihold = ROW(hold_at_eps), ieps = ROW(eps_max);
	int rc = DC_OK;

	if (p->md_mass == 0.0) {
		const int from[] = { ih, iq0 };
		rc = derive(p, prov, imass, dc_md_density * p->h * sqrt(3.0) / 2.0 * p->q0 * p->q0,
		            from, 2, err);
	}
	if (rc == DC_OK && p->md_dt == 0.0) {
		const int from[] = { iE, ih, iq0, isf, ibf, ik, ilaw, imass };
		rc = derive(p, prov, ROW(md_dt), 0.5 / dc_md_omega_max(p), from, 8, err);
	}
	/* omega_min, the slowest bending mode's rate, sets both */
	const int from_omega[] = { ibf, iE, ih, iq0, imass, iRp, iRc };
	if (rc == DC_OK && p->md_damping == 0.0)
		rc = derive(p, prov, ROW(md_damping), dc_md_omega_min(p), from_omega, 7, err);
	if (rc == DC_OK && p->pull_speed == 0.0)
		rc = derive(p, prov, ROW(pull_speed),
		            0.0005 * (p->R_p - p->R_c) * dc_md_omega_min(p), from_omega, 7, err);
	if (rc == DC_OK && p->hold_at_eps == 0.0)
		rc = derive(p, prov, ihold, p->eps_max, &ieps, 1, err);
	if (rc == DC_OK && !(p->hold_at_eps <= p->eps_max)) {
		int rows[] = { ihold, ieps };
		snprintf(err, DC_ERRLEN, "hold_at_eps = %.15g must not exceed eps_max = %.15g",
		         p->hold_at_eps, p->eps_max);
		add_sources(err, prov, rows, 2);
		rc = DC_EINVAL;
	}
	return rc;
}

/* dc_params_resolve on p and prov (which may be NULL), in place. */
static int resolve(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	const int iRp = ROW(R_p), iRr = ROW(R_r), iRc = ROW(R_c), iq0 = ROW(q0), ih = ROW(h);
	const int ilip = ROW(ring_lip), icr = ROW(contact_radius), ik = ROW(contact_k);
	const int ioff = ROW(offset), iE = ROW(E), ilaw = ROW(contact_law);
	int rc;

	/* each key's own rule; auto fields may still be 0 here */
	for (int i = 0; i < NPARAMS; i++) {
		double v = get_num(p, &table[i]);
		if (table[i].auto_text && v == 0.0)
			continue;
		if (!rule_ok(&table[i], v))
			return rule_error(p, prov, i, err);
	}

	/* q0 = 10 h: the paper's choice ("the lattice spacing, which is ten
	 * times the thickness", Methods). */
	if (p->q0 == 0.0 && (rc = derive(p, prov, iq0, 10.0 * p->h, &ih, 1, err)) != DC_OK)
		return rc;
	if (p->cone_touch == 0.0 &&
	    (rc = derive(p, prov, ROW(cone_touch), p->h / 4.0, &ih, 1, err)) != DC_OK)
		return rc;
	/* a cone is a lifted arc whose gap rises above h somewhere (lift_min,
	 * dcone/analysis.h); the touching threshold must lie below that */
	if (!(p->cone_touch <= p->h)) {
		int rows[] = { ROW(cone_touch), ih };
		snprintf(err, DC_ERRLEN, "cone_touch = %.15g must not exceed h = %.15g: a cone's "
		         "lifted arc must rise above h, so the sheet cannot touch the ring at gaps "
		         "beyond it", p->cone_touch, p->h);
		add_sources(err, prov, rows, 2);
		return DC_EINVAL;
	}

	if (!(p->R_c < p->R_r)) {
		int rows[] = { iRc, iRr };
		snprintf(err, DC_ERRLEN, "R_c = %.15g must be smaller than R_r = %.15g",
		         p->R_c, p->R_r);
		add_sources(err, prov, rows, 2);
		return DC_EINVAL;
	}
	if (!(p->R_r < p->R_p)) {
		int rows[] = { iRr, iRp };
		snprintf(err, DC_ERRLEN, "R_r = %.15g must be smaller than R_p = %.15g",
		         p->R_r, p->R_p);
		add_sources(err, prov, rows, 2);
		return DC_EINVAL;
	}
	/* The span R_r - R_c sets eps and the force.  The clamp's edge and
	 * the contact line are each placed only to within a lattice spacing
	 * (the clamp is a set of sites, the ring touches particles), and a
	 * bending triplet spans 2 q0: with 3 spacings or more across the span
	 * at least two rows of free particles lie between clamp and ring, so
	 * the sheet can curve there; with fewer, eps and the force are mostly
	 * discretisation. */
	if ((p->R_r - p->R_c) / p->q0 < 3.0) {
		int rows[] = { iq0, iRr, iRc };
		snprintf(err, DC_ERRLEN,
		         "q0 = %.15g is too coarse for R_r - R_c = %.15g - %.15g = %.6g: at least "
		         "3 lattice spacings must fit between clamp and ring, so q0 <= %.6g",
		         p->q0, p->R_r, p->R_c, p->R_r - p->R_c, (p->R_r - p->R_c) / 3.0);
		add_sources(err, prov, rows, 3);
		return DC_EINVAL;
	}
	/* Beyond the ring the sheet must have at least one row of particles
	 * all round, or the ring may hold nothing in some directions. */
	if (p->R_p - p->R_r < p->q0) {
		int rows[] = { iRp, iRr, iq0 };
		snprintf(err, DC_ERRLEN,
		         "R_p = %.15g must exceed R_r = %.15g by at least one lattice spacing "
		         "q0 = %.6g, so that the sheet reaches under the ring all round",
		         p->R_p, p->R_r, p->q0);
		add_sources(err, prov, rows, 3);
		return DC_EINVAL;
	}
	/* The lattice (dc_sheet_build) holds at most 1.5e9 particles. */
	if (p->R_p / p->q0 > DC_SHEET_RATIO_MAX) {
		int rows[] = { iRp, iq0 };
		snprintf(err, DC_ERRLEN,
		         "R_p / q0 = %.15g / %.6g = %.6g must be at most %g: the sheet would hold "
		         "%.3g particles, more than the lattice's 1.5e9", p->R_p, p->q0,
		         p->R_p / p->q0, DC_SHEET_RATIO_MAX,
		         2.0 * M_PI / sqrt(3.0) * (p->R_p / p->q0) * (p->R_p / p->q0));
		add_sources(err, prov, rows, 2);
		return DC_EINVAL;
	}
	/* The clamp moves up through the ring, offset from its axis. */
	if (!(p->R_c + p->offset < p->R_r)) {
		int rows[] = { iRc, ioff, iRr };
		snprintf(err, DC_ERRLEN,
		         "R_c + offset = %.15g + %.15g = %.6g must be smaller than R_r = %.15g, "
		         "or the clamp cannot pass through the ring",
		         p->R_c, p->offset, p->R_c + p->offset, p->R_r);
		add_sources(err, prov, rows, 3);
		return DC_EINVAL;
	}

	if (p->contact_radius == 0.0 &&
	    (rc = derive(p, prov, icr, p->q0 / 2.0, &iq0, 1, err)) != DC_OK)
		return rc;
	const double reach = p->ring_lip + p->contact_radius;
	/* The lip's centre-line crosses the sheet's plane at some point of a
	 * lattice triangle, at most q0/sqrt(3) (the circumradius) from its
	 * nearest particle.  With a reach larger than that, the ring cannot
	 * pass between particles of the undeformed lattice. */
	if (!(reach > p->q0 / sqrt(3.0))) {
		int rows[] = { ilip, icr, iq0 };
		snprintf(err, DC_ERRLEN,
		         "ring_lip + contact_radius = %.15g + %.15g = %.6g must exceed "
		         "q0/sqrt(3) = %.6g (q0 = %.15g), the circumradius of a lattice triangle, "
		         "or the ring can slip between particles",
		         p->ring_lip, p->contact_radius, reach, p->q0 / sqrt(3.0), p->q0);
		add_sources(err, prov, rows, 3);
		return DC_EINVAL;
	}
	/* A lip that is not small against the span changes the span itself
	 * (the contact slides inward as the sheet tilts); one as large as the
	 * span leaves no free sheet between clamp and ring. */
	if (!(reach < p->R_r - p->R_c)) {
		int rows[] = { ilip, icr, iRr, iRc };
		snprintf(err, DC_ERRLEN,
		         "ring_lip + contact_radius = %.15g + %.15g = %.6g must be smaller than "
		         "R_r - R_c = %.15g - %.15g = %.6g",
		         p->ring_lip, p->contact_radius, reach, p->R_r, p->R_c, p->R_r - p->R_c);
		add_sources(err, prov, rows, 4);
		return DC_EINVAL;
	}

	/* Hertz: a sphere of radius reach on a half-space of modulus E,
	 * F = (4/3) E sqrt(reach) delta^1.5.  Hooke: the spring with Hertz's
	 * force at delta = reach (and stiffer below), F = (4/3) E reach delta. */
	if (p->contact_k == 0.0) {
		const int from[] = { iE, ilip, icr, ilaw };
		rc = derive(p, prov, ik, p->contact_law == DC_CONTACT_HERTZ
		                         ? 4.0 / 3.0 * p->E * sqrt(reach)
		                         : 4.0 / 3.0 * p->E * reach, from, 4, err);
		if (rc != DC_OK)
			return rc;
	}
	/* velocity Verlet at a stiffness step keeps a particle at the contact's
	 * edge chattering under damping (docs/model.md); a ramp of 1e-5 h is
	 * resolved once the chatter's amplitude falls below it and moves the
	 * equilibrium by ramp/2.  Newton needs none. */
	if (p->contact_ramp == 0.0 && p->protocol == DC_PROTOCOL_DAMPED &&
	    p->contact_law == DC_CONTACT_HOOKE &&
	    (rc = derive(p, prov, ROW(contact_ramp), 1e-5 * p->h, &ih, 1, err)) != DC_OK)
		return rc;
	if (p->max_step == 0.0 && (rc = derive(p, prov, ROW(max_step), p->q0, &iq0, 1, err)) != DC_OK)
		return rc;
	/* damped dynamics: its keys matter (and are derived) for it alone */
	if (p->protocol == DC_PROTOCOL_DAMPED && (rc = resolve_damped(p, prov, err)) != DC_OK)
		return rc;
	for (int i = 0; i < NPARAMS; i++)
		if (!rule_ok(&table[i], get_num(p, &table[i])) &&
		    !(damped_only(i) && dc_params_unresolved(p, i)))
			return rule_error(p, prov, i, err);
	return DC_OK;
}

/* Runs f on copies of p and prov, so that a failure leaves them as they
 * were. */
static int on_copies(int (*f)(struct dc_params *, struct dc_params_prov *, char *),
                     struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	struct dc_params r = *p;
	struct dc_params_prov *rp = NULL;
	if (prov) {
		rp = malloc(sizeof *rp);
		if (!rp) {
			snprintf(err, DC_ERRLEN, "out of memory resolving the parameters");
			return DC_ENOMEM;
		}
		*rp = *prov;
	}
	int rc = f(&r, rp, err);
	if (rc == DC_OK) {
		*p = r;
		if (prov)
			*prov = *rp;
	}
	free(rp);
	return rc;
}

int dc_params_resolve(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	return on_copies(resolve, p, prov, err);
}

int dc_params_resolve_damped(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	return on_copies(resolve_damped, p, prov, err);
}

/* ---- text outputs ------------------------------------------------------------ */

int dc_params_fingerprinted(int i)
{
	return i >= 0 && i < NPARAMS && table[i].offset != F(vtk);
}

int dc_params_fingerprint(const struct dc_params *p, char *buf, size_t len)
{
	size_t used = 0;
	for (int i = 0; i < NPARAMS; i++) {
		char val[64];
		if (!dc_params_fingerprinted(i))
			continue;
		if (table[i].type == DC_PARAM_DOUBLE)
			snprintf(val, sizeof val, "%.17g", get_num(p, &table[i]));
		else
			dc_params_format_value(p, i, val, sizeof val);
		int w = snprintf(buf + used, len - used, "%s=%s\n", table[i].key, val);
		if (w < 0 || (size_t)w >= len - used)
			return DC_EINVAL;
		used += (size_t)w;
	}
	return DC_OK;
}

int dc_params_print_help(FILE *out)
{
	fprintf(out, "  %-15s %-16s %-9s %-24s %s\n", "KEY", "UNIT", "DEFAULT", "RULE",
	        "MEANING");
	for (int i = 0; i < NPARAMS; i++) {
		const struct dc_param_info *pi = &table[i];
		char rule[128];
		dc_params_rule_text(pi, rule, sizeof rule);
		const char *r = strncmp(rule, "an ", 3) == 0 ? rule + 3 : rule;
		fprintf(out, "  %-15s %-16s %-9s %-24s %s", pi->key, pi->unit, pi->default_text, r,
		        pi->description);
		if (pi->auto_text)
			fprintf(out, "; auto: %s", pi->auto_text);
		fputc('\n', out);
	}
	return ferror(out) ? DC_EIO : DC_OK;
}

int dc_params_write_ini(const char *path, const struct dc_params *p,
                        const struct dc_params_prov *prov, char *err)
{
	size_t cap = 8192 + (size_t)NPARAMS * 200, used = 0;
	char *text = malloc(cap);
	int w;

	if (!text) {
		snprintf(err, DC_ERRLEN, "out of memory writing '%.300s'", path);
		return DC_ENOMEM;
	}
	w = snprintf(text, cap,
	             "; dcone %s: the parameters of this run, one 'KEY = VALUE' a line ('dcone run\n"
	             "; --resume' reads them back); auto values as auto, so that a case derived from\n"
	             "; this one derives them anew.  Comments: unit, where the value came from.\n",
	             dc_version());
	used = (size_t)w;
	for (int i = 0; i < NPARAMS; i++) {
		char val[64], src[DC_WHERE_LEN + 64], line[256];
		dc_params_format_value(p, i, val, sizeof val);
		if (prov && prov->derived[i]) {
			snprintf(src, sizeof src, "auto = %s: %s", val, table[i].auto_text);
			snprintf(val, sizeof val, "auto");
		} else {
			dc_params_source(prov, i, src, sizeof src);
			if (dc_params_unresolved(p, i)) {
				size_t n = strlen(src);
				snprintf(src + n, sizeof src - n, "; derived for protocol = damped alone");
			}
		}
		for (char *c = src; *c; c++)  /* a path could hold a newline */
			if (*c == '\n' || *c == '\r')
				*c = '?';
		/* one line must fit inih's buffer (200 bytes with the newline) */
		int n = snprintf(line, sizeof line, "%-15s = %-22s ; %s, %s", table[i].key, val,
		                 table[i].unit, src);
		if (n > 190)
			n = 190;
		w = snprintf(text + used, cap - used, "%.*s\n", n, line);
		if (w < 0 || (size_t)w >= cap - used) {
			free(text);
			snprintf(err, DC_ERRLEN, "parameters too long for '%.300s'", path);
			return DC_EINVAL;
		}
		used += (size_t)w;
	}
	int rc = dc_atomic_write_data(path, text, used, err);
	free(text);
	return rc;
}
