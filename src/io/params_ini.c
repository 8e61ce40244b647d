/* The parameters as an INI file: a case file read into struct dc_params
 * (dc_params_load_ini, through inih) and DIR/params.ini written from it
 * (dc_params_write_ini), both through the parameter table's public
 * interface (dcone/params.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "dcone/params.h"
#include "io/ini.h"
#include "params/derive.h"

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

int dc_params_write_ini(const char *path, const struct dc_params *p,
                        const struct dc_params_prov *prov, char *err)
{
	size_t cap = 8192 + (size_t)dc_params_count() * 200, used = 0;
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
	for (int i = 0; i < dc_params_count(); i++) {
		const struct dc_param_info *pi = dc_params_info(i);
		char val[64], src[DC_WHERE_LEN + 64], line[256];
		dc_params_format_value(p, i, val, sizeof val);
		if (prov && prov->derived[i]) {
			snprintf(src, sizeof src, "auto = %s: %s", val, dc_params_auto_text(i));
			snprintf(val, sizeof val, "auto");
		} else {
			dc_params_source(prov, i, src, sizeof src);
			if (dc_params_unresolved(p, i)) {
				size_t n = strlen(src);
				snprintf(src + n, sizeof src - n, "; derived for %s alone",
				         dc_params_derived_when(i));
			}
		}
		for (char *c = src; *c; c++)  /* a path could hold a newline */
			if (*c == '\n' || *c == '\r')
				*c = '?';
		/* one line must fit inih's buffer (200 bytes with the newline) */
		int n = snprintf(line, sizeof line, "%-15s = %-22s ; %s, %s", pi->key, val,
		                 pi->unit, src);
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
