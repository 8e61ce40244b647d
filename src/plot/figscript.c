/* The scripts that redraw the figures with matplotlib (io.h): the texts of
 * src/plot/figscripts/ (embedded by cmake/embed.cmake), behind a line that
 * sets CONFIG, the figure's parameters as JSON. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "io/atomic.h"
#include "plot/plot.h"

extern const char dc_figscript_common[], dc_figscript_force[], dc_figscript_energy[],
	dc_figscript_top[], dc_figscript_profiles[], dc_figscript_fit[], dc_figscript_sheet3d[],
	dc_figscript_converge[];

static const struct {
	const char *kind, *text;
} scripts[] = {
	{ "force", dc_figscript_force },       { "energy", dc_figscript_energy },
	{ "top", dc_figscript_top },           { "profiles", dc_figscript_profiles },
	{ "fit", dc_figscript_fit },           { "sheet3d", dc_figscript_sheet3d },
	{ "converge", dc_figscript_converge },
};

int dc_figscript_write(const char *path, const char *kind, const struct cJSON *config,
                       char *err)
{
	const char *body = NULL;
	for (size_t k = 0; k < sizeof scripts / sizeof scripts[0]; k++)
		if (strcmp(kind, scripts[k].kind) == 0)
			body = scripts[k].text;
	if (!body) {
		snprintf(err, DC_ERRLEN, "cannot write %.300s: no script for a figure of kind '%.40s'",
		         path, kind);
		return DC_EINVAL;
	}
	char *json = cJSON_PrintUnformatted(config);
	if (!json) {
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		return DC_ENOMEM;
	}
	static const char head[] =
		"#!/usr/bin/python3\n"
		"# Redraws the figure of the same name from the files of its run (written by\n"
		"# dcone; docs/output.md, \"Figures\").  Needs matplotlib (Debian:\n"
		"# python3-matplotlib).  Usage: ./%s [png|pdf|svg]\n"
		"# Edit it freely to restyle the figure; dcone plot writes it again.\n"
		"import json\n"
		"CONFIG = json.loads(r\"\"\"%s\"\"\")\n\n";
	const char *base = strrchr(path, '/');
	base = base ? base + 1 : path;
	size_t len = sizeof head + strlen(base) + strlen(json) + strlen(dc_figscript_common) +
	             strlen(body) + 4;
	char *text = malloc(len);
	int rc = DC_OK;
	if (!text) {
		snprintf(err, DC_ERRLEN, "cannot write %.300s: out of memory", path);
		rc = DC_ENOMEM;
	} else {
		int n = snprintf(text, len, head, base, json);
		n += snprintf(text + n, len - (size_t)n, "%s\n%s", dc_figscript_common, body);
		rc = dc_atomic_write_data(path, text, (size_t)n, err);
	}
	if (rc == DC_OK && chmod(path, 0755) != 0) {
		snprintf(err, DC_ERRLEN, "cannot make %.300s executable: %s", path, strerror(errno));
		rc = DC_EIO;
	}
	free(text);
	cJSON_free(json);
	return rc;
}
