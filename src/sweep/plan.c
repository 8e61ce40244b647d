/* Sweep plans: reading, checking and expanding them into points
 * (dcone/sweep.h, docs/sweep.md). */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/params.h"
#include "dcone/sweep.h"
#include "io/ini.h"

enum section { SEC_BASE, SEC_SWEEP, SEC_ZIP, SEC_SBATCH };

enum { MAX_ZIP = 64 };

struct plan_ctx {
	struct dc_plan *pl;
	enum section sec;
	char zip_name[128];       /* the current [zip NAME] */
	char zip_names[MAX_ZIP][128];
	int zip_axis[MAX_ZIP], zip_key[MAX_ZIP];   /* its axis and first key */
	int nzip;
	int cur_axis;             /* axis of the current zip section, -1 none yet */
	int seen[DC_PARAMS_MAX];  /* line that set each parameter, 0 if none */
};

static char *dupstr(const char *s)
{
	size_t n = strlen(s) + 1;
	char *d = malloc(n);
	if (d)
		memcpy(d, s, n);
	return d;
}

static void trim(char *s)
{
	size_t n = strlen(s), a = 0;
	while (n > 0 && isspace((unsigned char)s[n - 1]))
		s[--n] = '\0';
	while (isspace((unsigned char)s[a]))
		a++;
	memmove(s, s + a, n - a + 1);
}

/* ---- values -------------------------------------------------------------------- */

/* The values of a swept key: a list, or lin/log/range(...).  *val gets
 * *nval texts (malloc'd); an integer key's generated values are rounded
 * to the integers they miss by round-off (integer_value).  Messages start with "PATH line N: KEY = 'TEXT': ". */
struct values {
	int n, cap;
	char **v;
};

static int values_push(struct values *vs, const char *text)
{
	if (vs->n == vs->cap) {
		int cap = vs->cap ? 2 * vs->cap : 8;
		char **v = realloc(vs->v, (size_t)cap * sizeof *v);
		if (!v)
			return DC_ENOMEM;
		vs->v = v;
		vs->cap = cap;
	}
	if (!(vs->v[vs->n] = dupstr(text)))
		return DC_ENOMEM;
	vs->n++;
	return DC_OK;
}

static void values_free(struct values *vs)
{
	for (int i = 0; i < vs->n; i++)
		free(vs->v[i]);
	free(vs->v);
	memset(vs, 0, sizeof *vs);
}

static int parse_number(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	while (isspace((unsigned char)*end))
		end++;
	return end != s && *end == '\0' && isfinite(*v);
}

/* lin, log, range: the generator named by the text before '(' (or NULL). */
static const struct gen {
	const char *name, *args;
} gens[] = {
	{ "lin", "FIRST, LAST, N" },
	{ "log", "FIRST, LAST, N" },
	{ "range", "FIRST, LAST, STEP" },
};

/* For an integer key: v rounded to the integer it equals but for the
 * round-off of generator g with arguments a, else v as it is (the key's
 * rule refuses it).  The round-off, in units of DBL_EPSILON = 2u: lin's
 * a + fl(b - a) fl(k/(n - 1)) is off by at most 3u|b - a| + u|v| <= 3.5
 * eps max(|a|, |b|) (four roundings), range's a + k STEP by 1.5 eps
 * max(|a|, |v|), log's a pow(b/a, t) by (|ln(b/a)| + 4) u |v| (b/a and t
 * enter the exponent, pow and the product round once each).  Twice these
 * bounds: lin(1, 50, 50)'s 27.999999999999996 is 28, lin(1, 1e12, 3)'s
 * 500000000000.5 stays (and fails), as 2.5 does. */
static double integer_value(int g, const double a[3], double v)
{
	double r = nearbyint(v), tol;
	if (g == 1)
		tol = 2 * (fabs(log(a[1] / a[0])) + 4) * DBL_EPSILON * fabs(v);
	else
		tol = 8 * DBL_EPSILON * fmax(fmax(fabs(a[0]), fabs(a[1])), fabs(v));
	return fabs(v - r) <= tol ? r : v;
}

static int generate(const char *pre, int g, char *args, int integer, struct values *vs,
                    char *err)
{
	double a[3];
	char *arg[4];
	int na = 0;
	for (char *s = args, *c; na < 4; s = c + 1) {
		arg[na++] = s;
		c = strchr(s, ',');
		if (!c)
			break;
		*c = '\0';
	}
	if (na != 3) {
		snprintf(err, DC_ERRLEN, "%s%s() takes 3 arguments (%s), got %d", pre, gens[g].name,
		         gens[g].args, na > 3 ? 4 : na);
		return DC_EINVAL;
	}
	for (int i = 0; i < 3; i++) {
		trim(arg[i]);
		if (!parse_number(arg[i], &a[i])) {
			snprintf(err, DC_ERRLEN, "%sargument %d of %s(), '%.40s', is not a finite number",
			         pre, i + 1, gens[g].name, arg[i]);
			return DC_EINVAL;
		}
	}
	double n = a[2];
	if (g < 2 && (n != floor(n) || n < 1 || n > DC_PLAN_MAX_POINTS)) {
		snprintf(err, DC_ERRLEN, "%sN = %.40s must be a whole number from 1 to %d", pre, arg[2],
		         DC_PLAN_MAX_POINTS);
		return DC_EINVAL;
	}
	if (g == 1 && !(a[0] > 0 && a[1] > 0)) {
		snprintf(err, DC_ERRLEN, "%slog() needs FIRST > 0 and LAST > 0", pre);
		return DC_EINVAL;
	}
	if (g == 2) {
		if (a[2] == 0 || (a[1] - a[0]) / a[2] < 0) {
			snprintf(err, DC_ERRLEN, "%sSTEP = %.40s does not lead from %.40s to %.40s", pre,
			         arg[2], arg[0], arg[1]);
			return DC_EINVAL;
		}
		/* the last value may overshoot LAST by round-off only */
		n = floor((a[1] - a[0]) / a[2] * (1 + 1e-12) + 1e-9) + 1;
		if (n > DC_PLAN_MAX_POINTS) {
			snprintf(err, DC_ERRLEN, "%sgives more than %d values", pre, DC_PLAN_MAX_POINTS);
			return DC_EINVAL;
		}
	}
	for (int k = 0; k < (int)n; k++) {
		double v, t = n > 1 ? (double)k / (n - 1) : 0;
		char text[40];
		if (g == 0)
			v = k == (int)n - 1 && n > 1 ? a[1] : a[0] + (a[1] - a[0]) * t;
		else if (g == 1)
			v = k == (int)n - 1 && n > 1 ? a[1] : a[0] * pow(a[1] / a[0], t);
		else
			v = a[0] + k * a[2];
		if (integer)
			v = integer_value(g, a, v);
		/* the shortest text that reads back to v */
		for (int prec = 15; prec <= 17; prec++) {
			snprintf(text, sizeof text, "%.*g", prec, v);
			if (strtod(text, NULL) == v)
				break;
		}
		if (values_push(vs, text) != DC_OK) {
			snprintf(err, DC_ERRLEN, "out of memory");
			return DC_ENOMEM;
		}
	}
	return DC_OK;
}

static int parse_values(const char *pre, const char *value, int integer, struct values *vs,
                        char *err)
{
	char *text = dupstr(value);
	int rc = DC_OK;
	if (!text) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	trim(text);
	char *open = strchr(text, '(');
	if (open) {
		size_t nlen = (size_t)(open - text);
		while (nlen > 0 && isspace((unsigned char)text[nlen - 1]))
			nlen--;
		int g = -1;
		for (int i = 0; i < 3; i++)
			if (strlen(gens[i].name) == nlen && strncmp(text, gens[i].name, nlen) == 0)
				g = i;
		size_t tl = strlen(text);
		if (g < 0) {
			snprintf(err, DC_ERRLEN, "%s'%.*s(' is not lin(, log( or range(", pre,
			         (int)(nlen < 40 ? nlen : 40), text);
			rc = DC_EINVAL;
		} else if (text[tl - 1] != ')' || strchr(open + 1, '(') ||
		           strchr(open + 1, ')') != text + tl - 1) {
			snprintf(err, DC_ERRLEN, "%sexpected %s(%s)", pre, gens[g].name, gens[g].args);
			rc = DC_EINVAL;
		} else {
			text[tl - 1] = '\0';
			rc = generate(pre, g, open + 1, integer, vs, err);
		}
		free(text);
		return rc;
	}
	int item = 0;
	for (char *s = text, *c; rc == DC_OK; s = c + 1) {
		c = strchr(s, ',');
		if (c)
			*c = '\0';
		trim(s);
		item++;
		if (*s == '\0') {
			snprintf(err, DC_ERRLEN, "%sitem %d of the list is empty", pre, item);
			rc = DC_EINVAL;
		} else if (values_push(vs, s) != DC_OK) {
			snprintf(err, DC_ERRLEN, "out of memory");
			rc = DC_ENOMEM;
		}
		if (!c)
			break;
	}
	free(text);
	return rc;
}

/* ---- the handler --------------------------------------------------------------- */

static int set_section(struct plan_ctx *c, const char *name, int line, char *err)
{
	const char *path = c->pl->path;
	if (name[0] == '\0' || strcmp(name, "base") == 0) {
		c->sec = SEC_BASE;
	} else if (strcmp(name, "sweep") == 0) {
		c->sec = SEC_SWEEP;
	} else if (strcmp(name, "sbatch") == 0) {
		c->sec = SEC_SBATCH;
	} else if (strcmp(name, "zip") == 0 ||
	           (strncmp(name, "zip ", 4) == 0 && name[4 + strspn(name + 4, " ")] != '\0')) {
		c->sec = SEC_ZIP;
		snprintf(c->zip_name, sizeof c->zip_name, "%s", name);
		c->cur_axis = -1;
		for (int z = 0; z < c->nzip; z++)
			if (strcmp(c->zip_names[z], name) == 0)
				c->cur_axis = c->zip_axis[z];
	} else {
		snprintf(err, DC_ERRLEN, "%.300s line %d: unknown section [%.60s]: a plan has [base], "
		         "[sweep], [zip], [zip NAME] and [sbatch]", path, line, name);
		return DC_EINVAL;
	}
	return DC_OK;
}

static int add_sbatch(struct plan_ctx *c, const char *key, const char *value, int line,
                      char *err)
{
	struct dc_plan *pl = c->pl;
	char msg[DC_ERRLEN];
	if (dc_sbatch_check(key, strlen(key), value, msg) != DC_OK) {
		snprintf(err, DC_ERRLEN, "%.200s line %d: %.290s", pl->path, line, msg);
		return DC_EINVAL;
	}
	for (int i = 0; i < pl->nsbatch; i++)
		if (strcmp(pl->sbatch[i].key, key) == 0) {
			snprintf(err, DC_ERRLEN, "sbatch option %s is set twice (%.300s lines %d and %d)",
			         key, pl->path, pl->sbatch[i].line, line);
			return DC_EINVAL;
		}
	struct dc_plan_opt *o = realloc(pl->sbatch, (size_t)(pl->nsbatch + 1) * sizeof *o);
	if (!o) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	pl->sbatch = o;
	o += pl->nsbatch;
	o->key = dupstr(key);
	o->value = dupstr(value);
	o->line = line;
	if (!o->key || !o->value) {
		free(o->key);
		free(o->value);
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	pl->nsbatch++;
	return DC_OK;
}

/* A swept key of [sweep] (an axis of its own) or of the current [zip]. */
static int add_swept(struct plan_ctx *c, int param, const char *key, const char *value,
                     int line, char *err)
{
	struct dc_plan *pl = c->pl;
	char where[DC_WHERE_LEN], pre[DC_ERRLEN / 2 + 64], shown[64];
	struct values vs = { 0 };

	snprintf(where, sizeof where, "%.200s line %d", pl->path, line);
	snprintf(pre, sizeof pre, "%.150s line %d: %.40s = '%s': ", pl->path, line, key,
	         dc_escape(shown, sizeof shown, value));
	enum dc_param_type type = dc_params_info(param)->type;
	int rc = parse_values(pre, value, type == DC_PARAM_INT || type == DC_PARAM_LONG, &vs, err);
	/* every value must be one the key accepts */
	for (int i = 0; rc == DC_OK && i < vs.n; i++) {
		struct dc_params scratch = pl->base;
		rc = dc_params_set(&scratch, NULL, key, vs.v[i], where, err);
	}
	int axis = c->sec == SEC_ZIP ? c->cur_axis : -1;
	if (rc == DC_OK && axis >= 0 && vs.n != pl->axis_len[axis]) {
		int z = 0;
		while (z < c->nzip && c->zip_axis[z] != axis)
			z++;
		const struct dc_plan_key *first = &pl->key[c->zip_key[z]];
		snprintf(err, DC_ERRLEN, "%.200s line %d: %s has %d values, but %s (line %d) in "
		         "[%.60s] has %d: zipped keys need lists of equal length", pl->path, line,
		         key, vs.n, dc_params_info(first->param)->key, first->line, c->zip_name,
		         first->nval);
		rc = DC_EINVAL;
	}
	struct dc_plan_key *k = NULL;
	if (rc == DC_OK) {
		k = realloc(pl->key, (size_t)(pl->nkey + 1) * sizeof *k);
		int *al = axis < 0 ? realloc(pl->axis_len, (size_t)(pl->naxis + 1) * sizeof *al) : NULL;
		if (k)
			pl->key = k;
		if (al)
			pl->axis_len = al;
		if (!k || (axis < 0 && !al)) {
			snprintf(err, DC_ERRLEN, "out of memory");
			rc = DC_ENOMEM;
		}
	}
	if (rc == DC_OK && axis < 0) {
		axis = pl->naxis++;
		pl->axis_len[axis] = vs.n;
		if (c->sec == SEC_ZIP) {
			if (c->nzip == MAX_ZIP) {
				snprintf(err, DC_ERRLEN, "%.200s line %d: more than %d [zip] sections",
				         pl->path, line, MAX_ZIP);
				rc = DC_EINVAL;
			} else {
				snprintf(c->zip_names[c->nzip], sizeof c->zip_names[0], "%s", c->zip_name);
				c->zip_axis[c->nzip] = axis;
				c->zip_key[c->nzip++] = pl->nkey;
				c->cur_axis = axis;
			}
		}
	}
	if (rc != DC_OK) {
		values_free(&vs);
		return rc;
	}
	k = &pl->key[pl->nkey++];
	k->param = param;
	k->axis = axis;
	k->line = line;
	k->nval = vs.n;
	k->val = vs.v;
	return DC_OK;
}

static int handler(void *user, const char *section, const char *key, const char *value,
                   int line, char *err)
{
	struct plan_ctx *c = user;
	struct dc_plan *pl = c->pl;
	char where[DC_WHERE_LEN];

	if (!key)
		return set_section(c, section, line, err);
	if (c->sec == SEC_SBATCH)
		return add_sbatch(c, key, value, line, err);
	snprintf(where, sizeof where, "%.200s line %d", pl->path, line);
	int i = dc_params_index(key);
	if (i < 0) {  /* the table's message: "unknown parameter ...; did you mean ..." */
		struct dc_params scratch = pl->base;
		return dc_params_set(&scratch, NULL, key, value, where, err);
	}
	if (c->seen[i]) {
		snprintf(err, DC_ERRLEN, "%s is set twice (%.300s lines %d and %d): a parameter has "
		         "one value or one list in a plan", key, pl->path, c->seen[i], line);
		return DC_EINVAL;
	}
	c->seen[i] = line;
	if (c->sec == SEC_BASE)
		return dc_params_set(&pl->base, &pl->prov, key, value, where, err);
	return add_swept(c, i, key, value, line, err);
}

/* ---- the plan ---------------------------------------------------------------- */

void dc_plan_free(struct dc_plan *pl)
{
	for (int j = 0; j < pl->nkey; j++) {
		for (int v = 0; v < pl->key[j].nval; v++)
			free(pl->key[j].val[v]);
		free(pl->key[j].val);
	}
	for (int i = 0; i < pl->nsbatch; i++) {
		free(pl->sbatch[i].key);
		free(pl->sbatch[i].value);
	}
	free(pl->key);
	free(pl->axis_len);
	free(pl->sbatch);
	free(pl->path);
	free(pl->text);
	memset(pl, 0, sizeof *pl);
}

int dc_plan_load(struct dc_plan *pl, const char *path, char *err)
{
	return dc_plan_load_as(pl, path, path, err);
}

int dc_plan_load_as(struct dc_plan *pl, const char *path, const char *name, char *err)
{
	struct plan_ctx *c;

	memset(pl, 0, sizeof *pl);
	if (dc_sweep_check_text("the plan's path", path, err) != DC_OK)
		return DC_EINVAL;
	c = calloc(1, sizeof *c);
	pl->path = dupstr(name);
	if (!c || !pl->path) {
		free(c);
		dc_plan_free(pl);
		snprintf(err, DC_ERRLEN, "out of memory reading plan '%.300s'", path);
		return DC_ENOMEM;
	}
	dc_params_defaults(&pl->base);
	dc_params_prov_init(&pl->prov);
	c->pl = pl;
	c->cur_axis = -1;
	int rc = dc_ini_parse(path, "plan", handler, c, &pl->text, &pl->len, err);
	if (rc != DC_OK && strcmp(name, path) != 0) {
		/* the reader's messages name the file it read */
		char msg[DC_ERRLEN];
		snprintf(msg, sizeof msg, "%s", err);
		snprintf(err, DC_ERRLEN, "%.200s: %.300s", path, msg);
	}
	free(c);
	if (rc == DC_OK) {
		double n = 1;
		for (int a = 0; a < pl->naxis; a++)
			n *= pl->axis_len[a];
		if (n > DC_PLAN_MAX_POINTS) {
			snprintf(err, DC_ERRLEN, "plan '%.300s' has %.0f points, more than %d", path, n,
			         DC_PLAN_MAX_POINTS);
			rc = DC_EINVAL;
		}
		pl->npoints = (int)n;
	}
	if (rc != DC_OK)
		dc_plan_free(pl);
	return rc;
}

int dc_plan_value_index(const struct dc_plan *pl, int k, int j)
{
	int axis = pl->key[j].axis;
	for (int a = pl->naxis - 1; a > axis; a--)
		k /= pl->axis_len[a];
	return k % pl->axis_len[axis];
}

int dc_plan_point(const struct dc_plan *pl, int k, struct dc_params *p,
                  struct dc_params_prov *prov, char *err)
{
	if (k < 0 || k >= pl->npoints) {
		snprintf(err, DC_ERRLEN, "point %d is not in plan '%.300s' (%d points)", k, pl->path,
		         pl->npoints);
		return DC_EINVAL;
	}
	*p = pl->base;
	if (prov)
		*prov = pl->prov;
	for (int j = 0; j < pl->nkey; j++) {
		char where[DC_WHERE_LEN];
		const struct dc_plan_key *key = &pl->key[j];
		snprintf(where, sizeof where, "%.200s line %d", pl->path, key->line);
		int rc = dc_params_set(p, prov, dc_params_info(key->param)->key,
		                       key->val[dc_plan_value_index(pl, k, j)], where, err);
		if (rc != DC_OK)
			return rc;
	}
	return DC_OK;
}

/* The line of parameter i in plan pl: its swept key's, else [base]'s. */
static void param_line(const struct dc_plan *pl, const struct dc_params_prov *prov, int i,
                       char *buf, size_t len)
{
	for (int j = 0; j < pl->nkey; j++)
		if (pl->key[j].param == i) {
			snprintf(buf, len, "line %d", pl->key[j].line);
			return;
		}
	if (prov->where[i][0])
		snprintf(buf, len, "%s", prov->where[i]);
	else
		snprintf(buf, len, "default");
}

int dc_plan_same(const struct dc_plan *a, const struct dc_plan *b, char *err)
{
	if (a->npoints != b->npoints) {
		snprintf(err, DC_ERRLEN, "%.200s has %d points, %.200s %d", a->path, a->npoints,
		         b->path, b->npoints);
		return DC_EINVAL;
	}
	char *fa = malloc(DC_PARAMS_FINGERPRINT_LEN), *fb = malloc(DC_PARAMS_FINGERPRINT_LEN);
	struct dc_params_prov *prov = malloc(2 * sizeof *prov);
	int rc = fa && fb && prov ? DC_OK : DC_ENOMEM;
	if (rc != DC_OK)
		snprintf(err, DC_ERRLEN, "out of memory");
	for (int k = 0; rc == DC_OK && k < a->npoints; k++) {
		struct dc_params pa, pb;
		rc = dc_plan_point(a, k, &pa, &prov[0], err);
		if (rc == DC_OK)
			rc = dc_plan_point(b, k, &pb, &prov[1], err);
		if (rc == DC_OK)
			rc = dc_params_fingerprint(&pa, fa, DC_PARAMS_FINGERPRINT_LEN);
		if (rc == DC_OK)
			rc = dc_params_fingerprint(&pb, fb, DC_PARAMS_FINGERPRINT_LEN);
		if (rc != DC_OK || strcmp(fa, fb) == 0)
			continue;
		for (int i = 0; i < dc_params_count(); i++) {
			char va[32], vb[32], la[DC_WHERE_LEN], lb[DC_WHERE_LEN];
			if (!dc_params_differs(&pa, &pb, i))
				continue;
			dc_params_format_value(&pa, i, va, sizeof va);
			dc_params_format_value(&pb, i, vb, sizeof vb);
			param_line(a, &prov[0], i, la, sizeof la);
			param_line(b, &prov[1], i, lb, sizeof lb);
			snprintf(err, DC_ERRLEN, "point %d has %.40s = %s in %.120s (%.60s), %s in "
			         "%.120s (%.60s)", k, dc_params_info(i)->key, va, a->path, la, vb, b->path,
			         lb);
			break;
		}
		rc = DC_EINVAL;
	}
	free(fa);
	free(fb);
	free(prov);
	return rc;
}
