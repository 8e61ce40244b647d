/* Fuzz target: a case file (case.ini, also a run directory's case.ini on
 * --resume) through dc_params_load_ini (src/io/params_ini.c over the INI
 * reader src/io/ini.c), then the rules of dc_params_resolve and the
 * fingerprint a checkpoint stores. */
#include "input.h"

#include "dcone/params.h"

static void read_case(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_params p;
	struct dc_params_prov prov;
	dc_params_defaults(&p);
	dc_params_prov_init(&prov);
	if (dc_params_load_ini(&p, &prov, path, err) == DC_OK &&
	    dc_params_resolve(&p, &prov, err) == DC_OK) {
		char fp[DC_PARAMS_FINGERPRINT_LEN];
		dc_params_fingerprint(&p, fp, sizeof fp);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_case);
}
