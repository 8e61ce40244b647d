/* Fuzz target: a sweep plan (plan.ini) through dc_plan_load (src/sweep/plan.c
 * over src/io/ini.c), then the parameters of its first points
 * (dc_plan_point) and the plan compared with itself (dc_plan_same, what a
 * resumed sweep does with its stored plan.ini). */
#include "input.h"

#include "dcone/sweep.h"

/* points looked at: enough to reach every axis's values, few enough that
 * a plan of 10^6 points does not make one input slow */
enum { POINTS_MAX = 64 };

static void read_plan(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_plan pl;
	if (dc_plan_load(&pl, path, err) != DC_OK)
		return;
	for (int k = 0; k < pl.npoints && k < POINTS_MAX; k++) {
		struct dc_params p;
		struct dc_params_prov prov;
		dc_plan_point(&pl, k, &p, &prov, err);
	}
	if (pl.npoints <= POINTS_MAX)
		dc_plan_same(&pl, &pl, err);
	dc_plan_free(&pl);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_plan);
}
