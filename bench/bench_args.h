/* The KEY=VALUE run parameters of a benchmark's command line. */
#ifndef DCONE_BENCH_ARGS_H
#define DCONE_BENCH_ARGS_H

#include <stdio.h>
#include <string.h>

#include "dcone/dcone.h"
#include "dcone/params.h"

/* Sets argv[first..argc-1], each KEY=VALUE, into p (provenance "command
 * line").  DC_OK, DC_EINVAL for an argument that is not KEY=VALUE, or
 * dc_params_set's code, with err. */
static inline int bench_set_args(struct dc_params *p, struct dc_params_prov *prov, int argc,
                                 char **argv, int first, char *err)
{
	int rc = DC_OK;
	for (int i = first; rc == DC_OK && i < argc; i++) {
		char key[64];
		const char *eq = strchr(argv[i], '=');
		if (!eq || eq - argv[i] >= (long)sizeof key) {
			snprintf(err, DC_ERRLEN, "'%s' is not KEY=VALUE", argv[i]);
			return DC_EINVAL;
		}
		memcpy(key, argv[i], (size_t)(eq - argv[i]));
		key[eq - argv[i]] = '\0';
		rc = dc_params_set(p, prov, key, eq + 1, "command line", err);
	}
	return rc;
}

#endif
