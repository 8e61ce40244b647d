/* The provenance of a run (dcone/provenance.h): every field is filled, the
 * thread count is the one asked for (or OpenMP's), and params.json's
 * "provenance" object reads back to the same values, which is what a
 * resume relies on to keep the provenance of the build that started the
 * run.  A file without the object is an error that names the file. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "dcone/dcone.h"
#include "dcone/params.h"
#include "dcone/provenance.h"
#include "dcone/sheet.h"
#include "tmpdir.h"

static void test_collect(void **state)
{
	(void)state;
	struct dc_provenance pv;
	dc_provenance_collect(&pv, 3);
	assert_string_equal(pv.version, dc_version());
	assert_int_equal(pv.threads, 3);
	const char *text[] = { pv.git_commit, pv.build_type, pv.compiler, pv.flags, pv.cholmod,
	                       pv.suitesparse, pv.blas_library, pv.plplot, pv.cpu, pv.host };
	for (size_t k = 0; k < sizeof text / sizeof text[0]; k++)
		assert_true(text[k][0] != '\0');
	assert_true(pv.git_modified >= -1 && pv.git_modified <= 1);
	/* OpenBLAS's two fields come together or not at all */
	assert_int_equal(pv.openblas[0] != '\0', pv.openblas_kernel[0] != '\0');
	dc_provenance_collect(&pv, 0);
	assert_true(pv.threads >= 1);
	char line[2048];
	dc_provenance_build_line(&pv, line, sizeof line);
	assert_non_null(strstr(line, pv.git_commit));
	assert_non_null(strstr(line, pv.flags));
	dc_provenance_machine_line(&pv, line, sizeof line);
	assert_non_null(strstr(line, pv.host));
}

static void test_json_round_trip(void **state)
{
	const char *dir = *state;
	struct dc_params p;
	struct dc_sheet s;
	struct dc_provenance pv, back;
	char path[TU_PATH_MAX], err[DC_ERRLEN];

	dc_params_defaults(&p);
	assert_int_equal(dc_params_resolve(&p, NULL, err), DC_OK);
	memset(&s, 0, sizeof s);
	dc_provenance_collect(&pv, 2);
	/* text that JSON must escape, and a build that is not OpenBLAS */
	snprintf(pv.flags, sizeof pv.flags, "-O2 -DX=\"a\\b\"\t-g");
	pv.openblas[0] = pv.openblas_kernel[0] = '\0';
	pv.git_modified = -1;
	tu_path(path, dir, "params.json");
	assert_int_equal(dc_params_write_json(path, &p, &s, s.n_clamped, &pv, err), DC_OK);
	memset(&back, 0x55, sizeof back);
	assert_int_equal(dc_provenance_read_json(path, &back, err), DC_OK);
	assert_true(dc_provenance_same_build(&pv, &back));
	assert_string_equal(back.flags, pv.flags);
	assert_string_equal(back.openblas, "");
	assert_int_equal(back.git_modified, -1);
	assert_string_equal(back.cpu, pv.cpu);
	assert_string_equal(back.host, pv.host);
	assert_int_equal(back.threads, 2);
	/* another commit is another build */
	back.git_commit[0] = back.git_commit[0] == '0' ? '1' : '0';
	assert_false(dc_provenance_same_build(&pv, &back));

	/* params.json of an older dcone: no provenance object */
	assert_int_equal(dc_params_write_json(path, &p, &s, s.n_clamped, NULL, err), DC_OK);
	assert_int_equal(dc_provenance_read_json(path, &back, err), DC_EINVAL);
	assert_non_null(strstr(err, path));
	assert_non_null(strstr(err, "no provenance"));
	tu_path(path, dir, "missing.json");
	assert_int_not_equal(dc_provenance_read_json(path, &back, err), DC_OK);
	assert_non_null(strstr(err, path));
}

static int setup(void **state)
{
	*state = tu_tmpdir_make("provenance");
	return 0;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_collect),
		cmocka_unit_test_setup_teardown(test_json_round_trip, setup, tu_tmpdir_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
