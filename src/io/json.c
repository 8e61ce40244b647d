/* JSON output shared by the writers of src/io (io/json.h). */
#include <math.h>
#include <stdio.h>

#include "io/atomic.h"
#include "io/json.h"

int dc_json_add_num(cJSON *o, const char *key, double v)
{
	char t[40];
	if (!isfinite(v))
		return cJSON_AddNullToObject(o, key) != NULL;
	snprintf(t, sizeof t, "%.17g", v);
	return cJSON_AddRawToObject(o, key, t) != NULL;
}

static int write_text(FILE *f, const char *path, void *ctx, char *err)
{
	if (fputs(ctx, f) == EOF || fputc('\n', f) == EOF)
		return dc_io_errno(err, "cannot write", path);
	return DC_OK;
}

int dc_json_write(const char *path, cJSON *o, char *err)
{
	char *text = o ? cJSON_Print(o) : NULL;
	cJSON_Delete(o);
	if (!text) {
		snprintf(err, DC_ERRLEN, "out of memory writing %.300s", path);
		return DC_ENOMEM;
	}
	int rc = dc_atomic_write(path, write_text, text, err);
	cJSON_free(text);
	return rc;
}
