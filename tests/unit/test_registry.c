/* The registries of supports and protocols, and the clamp through the
 * support interface on the small sheet (smallcase.h):
 *  - a name not in a registry is refused with a message naming it and the
 *    known ones; every protocol the parameter table names is registered;
 *  - the set-up's clamp constrains the sheet's clamped particles, places
 *    them at the load rigidly (reference position in plane, z = d), reads
 *    back the load it placed (to rounding), and reports -sum f_z over them;
 *  - an experiment's positions start as the set-up's flat sheet. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dcone/params.h"
#include "protocol/protocol.h"
#include "setup/setup.h"
#include "support/support.h"

#include "smallcase.h"

static void test_unknown_names(void **state)
{
	(void)state;
	char err[DC_ERRLEN] = "";
	assert_null(dc_support_find("hinge", err));
	assert_non_null(strstr(err, "'hinge'"));
	assert_non_null(strstr(err, "clamp"));
	assert_null(dc_protocol_find("creep", err));
	assert_non_null(strstr(err, "'creep'"));
	assert_non_null(strstr(err, "quasistatic"));
	assert_non_null(strstr(err, "damped"));
	struct dc_params p;
	dc_params_defaults(&p);
	p.protocol = 99;
	assert_null(dc_protocol_of(&p, err));
	assert_non_null(strstr(err, "99"));
}

static void test_known_names(void **state)
{
	(void)state;
	char err[DC_ERRLEN];
	const struct dc_support_ops *s = dc_support_find("clamp", err);
	assert_non_null(s);
	assert_string_equal(s->name, "clamp");
	const struct dc_param_info *pi = dc_params_info(dc_params_index("protocol"));
	struct dc_params p;
	dc_params_defaults(&p);
	for (int k = 0; pi->names[k]; k++) {
		p.protocol = k;
		const struct dc_protocol_ops *o = dc_protocol_of(&p, err);
		assert_non_null(o);
		assert_string_equal(o->name, pi->names[k]);
	}
}

static void test_clamp(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_setup su;
	tu_small_setup(&su, &p, DC_SUPPORT_CLAMP);
	const struct dc_sheet *s = &su.sheet;
	const struct dc_support *c = &su.support;
	int nfix = 0;
	for (int i = 0; i < s->n; i++) {
		assert_int_equal(!!c->fixed[i], !!s->clamped[i]);
		nfix += c->fixed[i] != 0;
	}
	assert_int_equal(nfix, s->n_clamped);
	const size_t n3 = 3 * (size_t)s->n;
	double *x = malloc(n3 * sizeof *x), *f = malloc(n3 * sizeof *f);
	assert_non_null(x);
	assert_non_null(f);
	memcpy(x, su.x, n3 * sizeof *x);
	assert_true(dc_support_load(c, x) == 0.0);   /* the flat sheet: z = 0 */
	const double d = 0.37;
	dc_support_place(c, d, x);
	double F = 0;
	for (int i = 0; i < s->n; i++) {
		f[3 * i] = f[3 * i + 1] = 0.5;
		f[3 * i + 2] = 1e-3 * (i % 7) - 2e-3;
		double ref[3];
		dc_setup_place(&su, i, c->fixed[i] ? d : 0.0, ref);
		for (int k = 0; k < 3; k++)
			assert_true(x[3 * i + k] == ref[k]);
		if (c->fixed[i])
			F -= f[3 * i + 2];
	}
	assert_true(fabs(dc_support_load(c, x) - d) <= 1e-12 * d);
	assert_true(fabs(dc_support_force(c, d, x, f) - F) <= 1e-12 * (fabs(F) + 1e-3));
	free(x);
	free(f);
	dc_setup_free(&su);
}

static void test_experiment_starts_flat(void **state)
{
	(void)state;
	struct dc_params p;
	tu_small_case(&p);
	tu_params_resolve(&p);
	struct dc_experiment *ex;
	char err[DC_ERRLEN];
	assert_int_equal(dc_experiment_create(&ex, &p, err), DC_OK);
	const struct dc_setup *su = dc_experiment_setup(ex);
	assert_ptr_equal(dc_experiment_sheet(ex), &su->sheet);
	assert_memory_equal(dc_experiment_positions(ex), su->x,
	                    3 * (size_t)su->sheet.n * sizeof *su->x);
	dc_experiment_destroy(ex);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_unknown_names),
		cmocka_unit_test(test_known_names),
		cmocka_unit_test(test_clamp),
		cmocka_unit_test(test_experiment_starts_flat),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
