/* DIR/params.json: the resolved parameters of a run and the size of its
 * sheet, for programs that read a run (one flat object, keys as in the
 * parameter table, enums by name). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "io/atomic.h"
#include "dcone/params.h"
#include "io/json.h"
#include "dcone/provenance.h"
#include "dcone/sheet.h"

/* Numbers go in as text of their own: cJSON prints a double with 15
 * digits whenever that reads back to within an ulp, which is not exact;
 * dc_params_format_value's text reads back to the same double. */
static int add_param(cJSON *obj, const struct dc_params *p, int i)
{
	const struct dc_param_info *pi = dc_params_info(i);
	char text[64];

	dc_params_format_value(p, i, text, sizeof text);
	if (dc_params_unresolved(p, i))  /* a damped-only key of another protocol */
		return cJSON_AddNullToObject(obj, pi->key) != NULL;
	if (pi->type == DC_PARAM_ENUM)
		return cJSON_AddStringToObject(obj, pi->key, text) != NULL;
	if (pi->type == DC_PARAM_DOUBLE) {
		double v;
		memcpy(&v, (const char *)p + pi->offset, sizeof v);
		if (!isfinite(v))  /* not after dc_params_resolve; JSON has no NaN */
			return cJSON_AddNullToObject(obj, pi->key) != NULL;
	}
	return cJSON_AddRawToObject(obj, pi->key, text) != NULL;
}

/* The JSON text and a final newline. */
static int write_text(FILE *f, const char *path, void *ctx, char *err)
{
	if (fputs(ctx, f) == EOF || fputc('\n', f) == EOF)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

int dc_params_write_json(const char *path, const struct dc_params *p,
                         const struct dc_sheet *s, int n_fixed,
                         const struct dc_provenance *pv, char *err)
{
	cJSON *obj = cJSON_CreateObject();
	int ok = obj != NULL;

	ok = ok && cJSON_AddStringToObject(obj, "version", dc_version()) != NULL;
	for (int i = 0; ok && i < dc_params_count(); i++)
		ok = add_param(obj, p, i);
	ok = ok && cJSON_AddNumberToObject(obj, "n_particles", s->n) != NULL;
	ok = ok && cJSON_AddNumberToObject(obj, "n_bonds", s->bonds.n) != NULL;
	ok = ok && cJSON_AddNumberToObject(obj, "n_triplets", s->trip.n) != NULL;
	ok = ok && cJSON_AddNumberToObject(obj, "n_clamped", n_fixed) != NULL;
	ok = ok && cJSON_AddNumberToObject(obj, "n_fixed", n_fixed) != NULL;
	ok = ok && (!pv || dc_provenance_json_add(obj, pv));
	char *text = ok ? cJSON_Print(obj) : NULL;
	cJSON_Delete(obj);
	if (!text) {
		if (err)
			snprintf(err, DC_ERRLEN, "out of memory writing %s", path);
		return DC_ENOMEM;
	}
	int rc = dc_atomic_write(path, write_text, text, err);
	cJSON_free(text);
	return rc;
}
