/* The "provenance" object of params.json and summary.json (io/json.h,
 * dcone/provenance.h, docs/output.md). */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "dcone/provenance.h"
#include "io/json.h"

/* The text fields, in the object's order (threads and git_modified apart). */
#define TEXT(key) { #key, offsetof(struct dc_provenance, key), \
	              sizeof ((struct dc_provenance *)0)->key }
static const struct { const char *key; size_t off, len; } text_fields[] = {
	TEXT(version), TEXT(git_commit), TEXT(build_type), TEXT(compiler), TEXT(flags),
	TEXT(cholmod), TEXT(suitesparse), TEXT(blas_library), TEXT(openblas),
	TEXT(openblas_kernel), TEXT(plplot), TEXT(cpu), TEXT(host),
};
#undef TEXT
enum { NTEXT = sizeof text_fields / sizeof text_fields[0] };

int dc_provenance_json_add(cJSON *o, const struct dc_provenance *pv)
{
	cJSON *j = cJSON_AddObjectToObject(o, "provenance");
	int ok = j != NULL;
	for (int k = 0; ok && k < NTEXT; k++) {
		const char *v = (const char *)pv + text_fields[k].off;
		/* OpenBLAS's fields: null for another BLAS */
		ok = v[0] ? cJSON_AddStringToObject(j, text_fields[k].key, v) != NULL
		          : cJSON_AddNullToObject(j, text_fields[k].key) != NULL;
		if (ok && strcmp(text_fields[k].key, "git_commit") == 0)
			ok = (pv->git_modified < 0 ? cJSON_AddNullToObject(j, "git_modified")
			                           : cJSON_AddBoolToObject(j, "git_modified",
			                                                   pv->git_modified)) != NULL;
	}
	return ok && cJSON_AddNumberToObject(j, "threads", pv->threads) != NULL;
}

int dc_provenance_read_json(const char *path, struct dc_provenance *pv, char *err)
{
	unsigned char *text = NULL;
	size_t len = 0;
	int rc = dc_io_read_file(path, (size_t)1 << 20, &text, &len, err);
	if (rc != DC_OK)
		return rc;
	cJSON *root = cJSON_ParseWithLength((const char *)text, len);
	free(text);
	const cJSON *j = cJSON_GetObjectItemCaseSensitive(root, "provenance");
	if (!cJSON_IsObject(j)) {
		snprintf(err, DC_ERRLEN, "%.300s has no provenance object%s", path,
		         root ? "" : " (it is not JSON)");
		cJSON_Delete(root);
		return DC_EINVAL;
	}
	memset(pv, 0, sizeof *pv);
	for (int k = 0; k < NTEXT; k++) {
		const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, text_fields[k].key);
		if (cJSON_IsString(v))
			snprintf((char *)pv + text_fields[k].off, text_fields[k].len, "%s",
			         v->valuestring);
	}
	const cJSON *m = cJSON_GetObjectItemCaseSensitive(j, "git_modified");
	pv->git_modified = cJSON_IsBool(m) ? cJSON_IsTrue(m) : -1;
	const cJSON *t = cJSON_GetObjectItemCaseSensitive(j, "threads");
	pv->threads = cJSON_IsNumber(t) ? t->valueint : 0;
	cJSON_Delete(root);
	return DC_OK;
}
