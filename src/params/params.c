/* The parameters of a run: the one table of keys (generated from
 * dcone/params_list.h), their parsing, their provenance, the resolution of
 * the "auto" values (declared in src/params/derive.c) and the rules between
 * keys. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/dcone.h"
#include "dcone/params.h"
#include "params/derive.h"

static const char *const law_names[] = { "hooke", "hertz", NULL };
static const char *const ring_model_names[] = { "torus", "particles", NULL };
static const char *const solver_names[] = { "newton", "fire", NULL };
static const char *const on_fail_names[] = { "continue", "stop", NULL };
static const char *const support_names[] = { "clamp", "pin", "indent", NULL };
static const char *const protocol_names[] = { "quasistatic", "damped", "continuation", NULL };
static const char *const predictor_names[] = { "guarded", "secant", NULL };
static const char *const cone_angle_names[] = { "ring", "sheet", NULL };
static const char *const off_on_names[] = { "off", "on", NULL };

/* Enum names must sit at the index of their value. */
_Static_assert(DC_CONTACT_HOOKE == 0 && DC_CONTACT_HERTZ == 1, "law_names order");
_Static_assert(DC_RING_TORUS == 0 && DC_RING_PARTICLES == 1, "ring_model_names order");
_Static_assert(DC_SOLVER_NEWTON == 0 && DC_SOLVER_FIRE == 1, "solver_names order");
_Static_assert(DC_ON_FAIL_CONTINUE == 0 && DC_ON_FAIL_STOP == 1, "on_fail_names order");
_Static_assert(DC_SUPPORT_CLAMP == 0 && DC_SUPPORT_PIN == 1 && DC_SUPPORT_INDENT == 2,
               "support_names order");
_Static_assert(DC_PROTOCOL_QUASISTATIC == 0 && DC_PROTOCOL_DAMPED == 1 &&
               DC_PROTOCOL_CONTINUATION == 2, "protocol_names order");
_Static_assert(DC_PREDICTOR_GUARDED == 0 && DC_PREDICTOR_SECANT == 1, "predictor_names order");
_Static_assert(DC_CONE_ANGLE_RING == 0 && DC_CONE_ANGLE_SHEET == 1, "cone_angle_names order");

/* THE table: one row per line of dcone/params_list.h, as struct dc_params
 * has one field per line of it. */
static const struct dc_param_info table[] = {
#define X(kind, key, unit, dflt, rule, names, description) \
	{ #key, DC_PARAM_##kind, offsetof(struct dc_params, key), unit, dflt, DC_RULE_##rule, \
	  names, description },
#include "dcone/params_list.h"
#undef X
};

enum { NPARAMS = (int)(sizeof table / sizeof table[0]) };
_Static_assert((int)NPARAMS == (int)DC_ROW_COUNT, "a row per key");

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

const char *dc_params_auto_text(int i)
{
	const struct dc_derivation *d = dc_derivation_of(i);
	return d ? d->text : NULL;
}

static int has_auto(const struct dc_param_info *pi)
{
	return dc_params_auto_text(dc_params_index(pi->key)) != NULL;
}

/* ---- typed access -------------------------------------------------------- */

static int rule_ok(const struct dc_param_info *pi, double v);
static int parse_value(const struct dc_param_info *pi, const char *text, const char *from,
                       double *v, char *err);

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

/* Each default is its text as a case file would give it: the same parser,
 * so the text shown and the value cannot differ (tests/unit/test_params.c
 * parses every one). */
void dc_params_defaults(struct dc_params *p)
{
	char err[DC_ERRLEN];
	memset(p, 0, sizeof *p);
	for (int i = 0; i < NPARAMS; i++) {
		double v;
		if (parse_value(&table[i], table[i].default_text, "(default)", &v, err) == DC_OK)
			put_num(p, &table[i], v);
	}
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
	const char *suffix = has_auto(pi) ? " or auto" : "";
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
	const char *suffix = with_auto && has_auto(pi) ? " or auto" : "";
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
		snprintf(buf, len, "auto: %s", dc_params_auto_text(i));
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
		if (!has_auto(pi)) {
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

/* Fills the auto value of d's key, from the keys d reads, and marks it
 * derived.  A value that breaks the key's rule (an overflow, an underflow,
 * a 0 from bend_factor = 0) is refused, naming the inputs, their values
 * and where each came from. */
static int derive(struct dc_params *p, struct dc_params_prov *prov,
                  const struct dc_derivation *d, char *err)
{
	char rule[128], val[40], inputs[251];
	size_t used = 0;
	const int i = d->row;
	const double v = d->value(p);

	put_num(p, &table[i], v);
	if (prov)
		prov->derived[i] = 1;
	if (rule_ok(&table[i], v))
		return DC_OK;
	broken_rule(&table[i], v, 0, rule, sizeof rule);
	fmt_double(v, val, sizeof val);  /* auto keys are doubles */
	inputs[0] = '\0';
	for (int k = 0; k < d->n_reads; k++) {
		char x[40];
		dc_params_format_value(p, d->reads[k], x, sizeof x);
		int w = snprintf(inputs + used, sizeof inputs - used, "%s%s = %s", k ? ", " : "",
		                 table[d->reads[k]].key, x);
		if (w < 0 || (size_t)w >= sizeof inputs - used)
			break;
		used += (size_t)w;
	}
	snprintf(err, DC_ERRLEN, "%.20s = %.40s (auto, from %.250s) must be %.40s: set %.20s, or "
	         "change what it is derived from", table[i].key, val, inputs, rule, table[i].key);
	add_sources(err, prov, d->reads, d->n_reads);
	return DC_EINVAL;
}

/* Derives every auto value of the stage that is still auto (0) and that
 * applies to p, in the order of the derivations. */
static int derive_stage(struct dc_params *p, struct dc_params_prov *prov,
                        enum dc_derive_stage stage, char *err)
{
	for (int k = 0; k < dc_derivation_count(); k++) {
		const struct dc_derivation *d = dc_derivation_get(k);
		if (d->stage != stage || get_num(p, &table[d->row]) != 0.0 ||
		    (d->applies && !d->applies(p)))
			continue;
		int rc = derive(p, prov, d, err);
		if (rc != DC_OK)
			return rc;
	}
	return DC_OK;
}

int dc_params_unresolved(const struct dc_params *p, int i)
{
	return i >= 0 && i < NPARAMS && dc_derivation_of(i) && get_num(p, &table[i]) == 0.0 &&
	       !rule_ok(&table[i], 0.0);
}

/* A rule between the keys rows[0..n-1] is broken: the message, then their
 * sources. */
__attribute__((format(printf, 5, 6)))
static int refuse(char *err, const struct dc_params_prov *prov, const int *rows, int n,
                  const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, DC_ERRLEN, fmt, ap);
	va_end(ap);
	add_sources(err, prov, rows, n);
	return DC_EINVAL;
}
/* The rows and their count, as refuse takes them. */
#define ROWS(...) (const int[]){ __VA_ARGS__ }, \
	(int)(sizeof((const int[]){ __VA_ARGS__ }) / sizeof(int))

/* The rules between the sizes, once q0 and cone_touch are known. */
static int check_sizes(const struct dc_params *p, const struct dc_params_prov *prov,
                       char *err)
{
	/* a cone is a lifted arc whose gap rises above h somewhere (lift_min,
	 * dcone/analysis.h); the touching threshold must lie below that */
	if (!(p->cone_touch <= p->h))
		return refuse(err, prov, ROWS(DC_ROW_cone_touch, DC_ROW_h),
		              "cone_touch = %.15g must not exceed h = %.15g: a cone's lifted arc "
		              "must rise above h, so the sheet cannot touch the ring at gaps beyond "
		              "it", p->cone_touch, p->h);
	if (!(p->R_c < p->R_r))
		return refuse(err, prov, ROWS(DC_ROW_R_c, DC_ROW_R_r),
		              "R_c = %.15g must be smaller than R_r = %.15g", p->R_c, p->R_r);
	if (!(p->R_r < p->R_p))
		return refuse(err, prov, ROWS(DC_ROW_R_r, DC_ROW_R_p),
		              "R_r = %.15g must be smaller than R_p = %.15g", p->R_r, p->R_p);
	/* The span R_r - R_c sets eps and the force.  The clamp's edge and
	 * the contact line are each placed only to within a lattice spacing
	 * (the clamp is a set of sites, the ring touches particles), and a
	 * bending triplet spans 2 q0: with 3 spacings or more across the span
	 * at least two rows of free particles lie between clamp and ring, so
	 * the sheet can curve there; with fewer, eps and the force are mostly
	 * discretisation. */
	if ((p->R_r - p->R_c) / p->q0 < 3.0)
		return refuse(err, prov, ROWS(DC_ROW_q0, DC_ROW_R_r, DC_ROW_R_c),
		              "q0 = %.15g is too coarse for R_r - R_c = %.15g - %.15g = %.6g: at "
		              "least 3 lattice spacings must fit between clamp and ring, so q0 <= "
		              "%.6g", p->q0, p->R_r, p->R_c, p->R_r - p->R_c, (p->R_r - p->R_c) / 3.0);
	/* Beyond the ring the sheet must have at least one row of particles
	 * all round, or the ring may hold nothing in some directions. */
	if (p->R_p - p->R_r < p->q0)
		return refuse(err, prov, ROWS(DC_ROW_R_p, DC_ROW_R_r, DC_ROW_q0),
		              "R_p = %.15g must exceed R_r = %.15g by at least one lattice spacing "
		              "q0 = %.6g, so that the sheet reaches under the ring all round",
		              p->R_p, p->R_r, p->q0);
	/* The lattice (dc_sheet_build) holds at most 1.5e9 particles. */
	if (p->R_p / p->q0 > DC_SHEET_RATIO_MAX)
		return refuse(err, prov, ROWS(DC_ROW_R_p, DC_ROW_q0),
		              "R_p / q0 = %.15g / %.6g = %.6g must be at most %g: the sheet would "
		              "hold %.3g particles, more than the lattice's 1.5e9", p->R_p, p->q0,
		              p->R_p / p->q0, DC_SHEET_RATIO_MAX,
		              2.0 * M_PI / sqrt(3.0) * (p->R_p / p->q0) * (p->R_p / p->q0));
	/* The clamp moves up through the ring, offset from its axis. */
	if (!(p->R_c + p->offset < p->R_r))
		return refuse(err, prov, ROWS(DC_ROW_R_c, DC_ROW_offset, DC_ROW_R_r),
		              "R_c + offset = %.15g + %.15g = %.6g must be smaller than R_r = %.15g, "
		              "or the clamp cannot pass through the ring",
		              p->R_c, p->offset, p->R_c + p->offset, p->R_r);
	/* The pin holds the particles within q0/2 of the circle r = R_c
	 * (src/support/pin.c): a ring, with the centre free, only if R_c >
	 * q0/2 (the lattice's 1e-9 q0 slack aside). */
	if (p->support == DC_SUPPORT_PIN && !(p->R_c > (0.5 + 1e-9) * p->q0))
		return refuse(err, prov, ROWS(DC_ROW_R_c, DC_ROW_q0, DC_ROW_support),
		              "R_c = %.15g must exceed q0/2 = %.6g for support = pin: the pinned "
		              "circle r = R_c (its particles within q0/2) would hold the centre "
		              "particle, not a ring around a free centre", p->R_c, 0.5 * p->q0);
	return DC_OK;
}

/* The rules on the contact reach ring_lip + contact_radius, once
 * contact_radius is known. */
static int check_reach(const struct dc_params *p, const struct dc_params_prov *prov,
                       char *err)
{
	const double reach = p->ring_lip + p->contact_radius;
	/* The lip's centre-line crosses the sheet's plane at some point of a
	 * lattice triangle, at most q0/sqrt(3) (the circumradius) from its
	 * nearest particle.  With a reach larger than that, the ring cannot
	 * pass between particles of the undeformed lattice. */
	if (!(reach > p->q0 / sqrt(3.0)))
		return refuse(err, prov, ROWS(DC_ROW_ring_lip, DC_ROW_contact_radius, DC_ROW_q0),
		              "ring_lip + contact_radius = %.15g + %.15g = %.6g must exceed "
		              "q0/sqrt(3) = %.6g (q0 = %.15g), the circumradius of a lattice "
		              "triangle, or the ring can slip between particles",
		              p->ring_lip, p->contact_radius, reach, p->q0 / sqrt(3.0), p->q0);
	/* A lip that is not small against the span changes the span itself
	 * (the contact slides inward as the sheet tilts); one as large as the
	 * span leaves no free sheet between clamp and ring. */
	if (!(reach < p->R_r - p->R_c))
		return refuse(err, prov,
		              ROWS(DC_ROW_ring_lip, DC_ROW_contact_radius, DC_ROW_R_r, DC_ROW_R_c),
		              "ring_lip + contact_radius = %.15g + %.15g = %.6g must be smaller than "
		              "R_r - R_c = %.15g - %.15g = %.6g", p->ring_lip, p->contact_radius,
		              reach, p->R_r, p->R_c, p->R_r - p->R_c);
	/* the same argument for a particle of one layer of the sheet and a
	 * triangle of another (docs/model.md, "Self-contact") */
	if (p->self_contact && !(p->self_radius > p->q0 / sqrt(3.0)))
		return refuse(err, prov, ROWS(DC_ROW_self_radius, DC_ROW_q0, DC_ROW_self_contact),
		              "self_radius = %.15g must exceed q0/sqrt(3) = %.6g (q0 = %.15g) "
		              "with self_contact = on, or a particle can pass between three "
		              "particles of another layer of the sheet", p->self_radius,
		              p->q0 / sqrt(3.0), p->q0);
	return DC_OK;
}

/* The damped protocol's auto values (docs/model.md "The damped protocol")
 * and its rule, of otherwise resolved p. */
static int resolve_damped(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	int rc = derive_stage(p, prov, DC_DERIVE_DAMPED, err);
	if (rc == DC_OK && !(p->hold_at_eps <= p->eps_max))
		rc = refuse(err, prov, ROWS(DC_ROW_hold_at_eps, DC_ROW_eps_max),
		            "hold_at_eps = %.15g must not exceed eps_max = %.15g", p->hold_at_eps,
		            p->eps_max);
	return rc;
}

/* dc_params_resolve on p and prov (which may be NULL), in place: each
 * key's own rule, then the auto values, each stage before the rules
 * between keys that read it.  A derived value is checked as it is
 * derived, so every key then satisfies its rule, apart from the damped
 * protocol's for another protocol (left unresolved). */
static int resolve(struct dc_params *p, struct dc_params_prov *prov, char *err)
{
	int rc;

	/* auto fields may still be 0 here */
	for (int i = 0; i < NPARAMS; i++) {
		double v = get_num(p, &table[i]);
		if (dc_derivation_of(i) && v == 0.0)
			continue;
		if (!rule_ok(&table[i], v))
			return rule_error(p, prov, i, err);
	}
	/* support = indent has no clamp: the load's span R_r - R_c is R_r
	 * (eps = d / R_r), R_c's default 0 there */
	if (p->support == DC_SUPPORT_INDENT && p->R_c != 0.0) {
		if (prov && prov->where[DC_ROW_R_c][0])
			return refuse(err, prov, ROWS(DC_ROW_R_c, DC_ROW_support),
			              "R_c = %.15g must be 0 for support = indent: the indenter "
			              "holds no particle (eps = d / R_r)", p->R_c);
		p->R_c = 0.0;
		if (prov)
			snprintf(prov->where[DC_ROW_R_c], DC_WHERE_LEN, "support = indent (no clamp)");
	}
	if ((rc = derive_stage(p, prov, DC_DERIVE_SIZES, err)) != DC_OK ||
	    (rc = check_sizes(p, prov, err)) != DC_OK ||
	    (rc = derive_stage(p, prov, DC_DERIVE_REACH, err)) != DC_OK ||
	    (rc = check_reach(p, prov, err)) != DC_OK ||
	    (rc = derive_stage(p, prov, DC_DERIVE_LAST, err)) != DC_OK)
		return rc;
	/* damped dynamics: its keys matter (and are derived) for it alone */
	if (p->protocol == DC_PROTOCOL_DAMPED)
		return resolve_damped(p, prov, err);
	return DC_OK;
}

/* refuse, with the sources only where prov says them. */
#define REFUSE_CONT(rows, ...) \
	(prov ? refuse(err, prov, rows, __VA_ARGS__) \
	      : (snprintf(err, DC_ERRLEN, __VA_ARGS__), DC_EINVAL))

int dc_params_check_continuation(const struct dc_params *p, const struct dc_params_prov *prov,
                                 char *err)
{
	/* the indenter's load is a term's, not a placed support's: at d = 0
	 * its branch starts with the sheet not yet touched (the tangent's
	 * load component at round-off) */
	if (p->support == DC_SUPPORT_INDENT)
		return REFUSE_CONT(ROWS(DC_ROW_support, DC_ROW_protocol),
		                   "support = indent does not work with protocol = continuation "
		                   "(its branch from the flat sheet has no load direction): use "
		                   "support = clamp or pin, or protocol = quasistatic");
	if (p->threads != 1)
		return REFUSE_CONT(ROWS(DC_ROW_threads, DC_ROW_protocol),
		                   "threads = %d must be 1 for protocol = continuation (its LDL' "
		                   "factorization is serial)", p->threads);
	if (p->cont_ds_min > 0 && p->cont_ds_max > 0 && p->cont_ds_min > p->cont_ds_max)
		return REFUSE_CONT(ROWS(DC_ROW_cont_ds_min, DC_ROW_cont_ds_max),
		                   "cont_ds_min = %.15g must not exceed cont_ds_max = %.15g",
		                   p->cont_ds_min, p->cont_ds_max);
	if (p->cont_ds > 0 && p->cont_ds_min > 0 && p->cont_ds < p->cont_ds_min)
		return REFUSE_CONT(ROWS(DC_ROW_cont_ds, DC_ROW_cont_ds_min),
		                   "cont_ds = %.15g must not be below cont_ds_min = %.15g",
		                   p->cont_ds, p->cont_ds_min);
	/* |dd/ds| <= 1 on a unit tangent: a tolerance of 1 or more takes
	 * every point for a fold */
	if (!(p->cont_fold_tol < 1.0))
		return REFUSE_CONT(ROWS(DC_ROW_cont_fold_tol),
		                   "cont_fold_tol = %.15g must be below 1 (|dd/ds| <= 1 on the unit "
		                   "tangent: every point would be a fold)", p->cont_fold_tol);
	return DC_OK;
}
#undef REFUSE_CONT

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
	return i >= 0 && i < NPARAMS && i != DC_ROW_vtk;
}

/* Keys added after checkpoints and sweeps first stored fingerprints: each is
 * written only where it differs from its default, so that a run started
 * before the key existed (which had that default's behaviour) still resumes,
 * and a new key at its default changes no existing fingerprint. */
static const char *const late_keys[] = { "support", "self_contact", "self_radius", "indenter_radius",
                                         "indenter_k", "cont_ds", "cont_ds_max", "cont_ds_min",
                                         "cont_fold_tol", "cont_unstable_extent", "cont_points",
                                         "ring_model", "ring_spacing", NULL };

static int late_key(const char *key)
{
	for (int k = 0; late_keys[k]; k++)
		if (strcmp(late_keys[k], key) == 0)
			return 1;
	return 0;
}

int dc_params_late(int i)
{
	return i >= 0 && i < NPARAMS && late_key(table[i].key);
}

/* Late key i has its default in p (val: its text): the default's text, or
 * for an auto default the value derived, or left unresolved (0) where the
 * derivation does not apply. */
static int late_at_default(const struct dc_params *p, int i, const char *val)
{
	if (strcmp(val, table[i].default_text) == 0)
		return 1;
	if (table[i].type != DC_PARAM_DOUBLE)
		return 0;
	const double v = get_num(p, &table[i]);
	/* a number's text differs from its default's ("0.0001" for "1e-4") */
	char *end;
	const double def = strtod(table[i].default_text, &end);
	if (end != table[i].default_text && *end == '\0')
		return v == def;
	const struct dc_derivation *d = dc_derivation_of(i);
	if (!d)
		return 0;
	if (d->applies && !d->applies(p))
		return v == 0.0;
	return v == d->value(p);
}

int dc_params_fingerprint(const struct dc_params *p, char *buf, size_t len)
{
	size_t used = 0;
	if (len)
		buf[0] = '\0';
	for (int i = 0; i < NPARAMS; i++) {
		char val[64];
		if (!dc_params_fingerprinted(i))
			continue;
		if (table[i].type == DC_PARAM_DOUBLE)
			snprintf(val, sizeof val, "%.17g", get_num(p, &table[i]));
		else
			dc_params_format_value(p, i, val, sizeof val);
		if (late_key(table[i].key) && late_at_default(p, i, val))
			continue;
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
		if (dc_params_auto_text(i))
			fprintf(out, "; auto: %s", dc_params_auto_text(i));
		fputc('\n', out);
	}
	return ferror(out) ? DC_EIO : DC_OK;
}
