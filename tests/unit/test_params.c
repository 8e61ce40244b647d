/* The parameter table and its parsing: the table covers struct dc_params
 * field by field (both are generated from dcone/params_list.h), every key
 * is in `dcone run -h`'s table and in docs/parameters.md, the defaults are
 * the paper's case and are their texts, values parse and are refused with messages naming key, value and source,
 * case files record file and line, "auto" values resolve by their formulas,
 * cross rules name both sides, and the INI, JSON and fingerprint outputs
 * read back to bit-identical values. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <cjson/cJSON.h>

#include "dcone/params.h"
#include "dcone/sheet.h"
#include "params/derive.h"

/* ---- helpers -------------------------------------------------------------- */

static const char *source_dir(void)
{
	const char *d = getenv("DCONE_SOURCE_DIR");
	return d && *d ? d : ".";
}

/* The whole file, NUL-terminated (malloc'd), or NULL. */
static char *slurp(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	char *buf = NULL;
	size_t len = 0, cap = 0, got;
	do {
		if (len + 4096 + 1 > cap) {
			cap = 2 * cap + 8192;
			char *nb = realloc(buf, cap);
			if (!nb) {
				free(buf);
				fclose(f);
				return NULL;
			}
			buf = nb;
		}
		got = fread(buf + len, 1, 4096, f);
		len += got;
	} while (got > 0);
	fclose(f);
	buf[len] = '\0';
	return buf;
}

/* A scratch directory per test program run. */
static char scratch[256];

static void scratch_path(char *buf, size_t len, const char *name)
{
	snprintf(buf, len, "%s/%s", scratch, name);
}

static void write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	assert_int_equal(fputs(text, f) >= 0, 1);
	assert_int_equal(fclose(f), 0);
}

static void params_ok(struct dc_params *p, struct dc_params_prov *prov)
{
	dc_params_defaults(p);
	if (prov)
		dc_params_prov_init(prov);
}


/* Does text contain needle? (with a readable failure) */
static void assert_contains(const char *text, const char *needle)
{
	if (!strstr(text, needle))
		fail_msg("'%s' does not contain '%s'", text, needle);
}

/* ---- the table ------------------------------------------------------------ */

/* Field names, offsets and sizes of struct dc_params, in order, from the
 * one list both it and the table are generated from. */
struct field { const char *name; size_t offset, size; };
static const struct field fields[] = {
#define X(kind, key, unit, dflt, rule, names, description) \
	{ #key, offsetof(struct dc_params, key), sizeof(((struct dc_params *)0)->key) },
#include "dcone/params_list.h"
#undef X
};
enum { NFIELDS = (int)(sizeof fields / sizeof fields[0]) };

static void test_table_covers_struct(void **state)
{
	(void)state;
	const int n = NFIELDS;
	assert_int_equal(n, dc_params_count());
	size_t prev_end = 0;
	for (int i = 0; i < n; i++) {
		const struct dc_param_info *pi = dc_params_info(i);
		assert_string_equal(pi->key, fields[i].name);
		assert_int_equal(pi->offset, fields[i].offset);
		assert_int_equal(dc_params_index(pi->key), i);
		size_t size = pi->type == DC_PARAM_DOUBLE ? sizeof(double)
		            : pi->type == DC_PARAM_LONG ? sizeof(long) : sizeof(int);
		assert_int_equal(size, fields[i].size);
		/* in struct order, no overlap, inside the struct, and no room for
		 * a field the table lacks: a gap is padding, shorter than the
		 * field after it */
		assert_true(pi->offset >= prev_end);
		assert_true(pi->offset - prev_end < size);
		assert_true(pi->offset + size <= sizeof(struct dc_params));
		prev_end = pi->offset + size;
		assert_non_null(pi->unit);
		assert_non_null(pi->description);
		assert_true(strlen(pi->description) > 0);
		assert_int_equal(pi->type == DC_PARAM_ENUM, pi->names != NULL);
		assert_int_equal(pi->type == DC_PARAM_ENUM, pi->rule == DC_RULE_NAME);
		/* "auto" in the default text exactly when there is an auto rule */
		assert_int_equal(strcmp(pi->default_text, "auto") == 0, dc_params_auto_text(i) != NULL);
	}
	/* and after the last field, only the padding to the struct's alignment */
	assert_true(sizeof(struct dc_params) - prev_end < _Alignof(struct dc_params));
	assert_null(dc_params_info(n));
	assert_null(dc_params_info(-1));
	assert_int_equal(dc_params_index("nope"), -1);
	assert_int_equal(dc_params_index("r_p"), -1); /* keys are case-sensitive */
}

/* Every key as a whole word in text (not only as part of a longer key). */
static void assert_every_key_in(const char *text, const char *what)
{
	for (int i = 0; i < dc_params_count(); i++) {
		const char *key = dc_params_info(i)->key;
		size_t len = strlen(key);
		int found = 0;
		for (const char *s = strstr(text, key); s && !found; s = strstr(s + 1, key)) {
			char before = s == text ? ' ' : s[-1], after = s[len];
			int word = !(before == '_' || (before >= 'A' && before <= 'Z') ||
			             (before >= 'a' && before <= 'z') || (before >= '0' && before <= '9'));
			int word2 = !(after == '_' || (after >= 'A' && after <= 'Z') ||
			              (after >= 'a' && after <= 'z') || (after >= '0' && after <= '9'));
			found = word && word2;
		}
		if (!found)
			fail_msg("key '%s' is missing from %s", key, what);
	}
}

static void test_help_and_docs_list_every_key(void **state)
{
	(void)state;
	char path[1024];
	FILE *f = tmpfile();
	assert_non_null(f);
	assert_int_equal(dc_params_print_help(f), DC_OK);
	long len = ftell(f);
	assert_true(len > 0);
	rewind(f);
	char *help = calloc((size_t)len + 1, 1);
	assert_non_null(help);
	assert_int_equal(fread(help, 1, (size_t)len, f), (size_t)len);
	fclose(f);
	assert_every_key_in(help, "dc_params_print_help (dcone run -h)");
	/* every row shows its unit and default */
	for (int i = 0; i < dc_params_count(); i++)
		assert_contains(help, dc_params_info(i)->default_text);
	free(help);

	snprintf(path, sizeof path, "%s/docs/parameters.md", source_dir());
	char *docs = slurp(path);
	if (!docs)
		fail_msg("cannot read %s", path);
	/* in the docs, each key must have a row of the table: "| `key` |" */
	for (int i = 0; i < dc_params_count(); i++) {
		char row[96];
		snprintf(row, sizeof row, "| `%s` |", dc_params_info(i)->key);
		if (!strstr(docs, row))
			fail_msg("docs/parameters.md has no table row for '%s'", dc_params_info(i)->key);
	}
	free(docs);
}

static void test_defaults(void **state)
{
	(void)state;
	struct dc_params p;
	memset(&p, 0x5a, sizeof p);
	dc_params_defaults(&p);
	assert_true(p.R_p == 30 && p.R_r == 15 && p.R_c == 11);
	assert_true(p.h == 0.075 && p.E == 3600);
	assert_true(p.q0 == 0 && p.contact_radius == 0 && p.contact_k == 0 && p.max_step == 0);
	assert_true(p.offset == 0.1 && p.offset_angle == 15);
	assert_true(p.stretch_factor == 1 && p.bend_factor == 1 && p.noise == 0);
	assert_int_equal(p.seed, 1);
	assert_true(p.ring_lip == 0.25);
	assert_int_equal(p.contact_law, DC_CONTACT_HOOKE);
	assert_true(p.eps_max == 1);
	assert_int_equal(p.steps, 200);
	assert_int_equal(p.solver, DC_SOLVER_NEWTON);
	assert_true(p.ftol == 1e-8);
	assert_int_equal(p.max_iter, 500);
	assert_int_equal(p.fire_max_iter, 200000L);
	assert_int_equal(p.on_fail, DC_ON_FAIL_CONTINUE);
	assert_int_equal(p.dump_every, 10);
	assert_int_equal(p.threads, 1);

	/* every default is its text: setting a key to it changes nothing */
	for (int i = 0; i < dc_params_count(); i++) {
		struct dc_params q = p;
		char e[DC_ERRLEN];
		const struct dc_param_info *pi = dc_params_info(i);
		assert_int_equal(dc_params_set(&q, NULL, pi->key, pi->default_text, NULL, e), DC_OK);
		assert_false(dc_params_differs(&p, &q, i));
	}

	/* the defaults resolve, to the documented auto values */
	struct dc_params_prov prov;
	char err[DC_ERRLEN];
	dc_params_prov_init(&prov);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	assert_true(p.q0 == 10 * 0.075);
	assert_true(p.contact_radius == p.q0 / 2);
	assert_true(p.contact_k == 4.0 / 3.0 * 3600 * (0.25 + p.q0 / 2)); /* hooke: (4/3) E reach */
	assert_true(p.max_step == p.q0);
	assert_int_equal(prov.derived[dc_params_index("q0")], 1);
	assert_int_equal(prov.derived[dc_params_index("R_p")], 0);
	char src[DC_WHERE_LEN + 32];
	dc_params_source(&prov, dc_params_index("q0"), src, sizeof src);
	assert_string_equal(src, "auto: 10 h");
	dc_params_source(&prov, dc_params_index("R_p"), src, sizeof src);
	assert_string_equal(src, "default");
}

/* ---- dc_params_set ------------------------------------------------------------ */

static void test_set_values(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	char err[DC_ERRLEN], src[DC_WHERE_LEN + 32];
	params_ok(&p, &prov);

	assert_int_equal(dc_params_set(&p, &prov, "h", "0.1", "the command line", err), DC_OK);
	assert_true(p.h == 0.1);
	dc_params_source(&prov, dc_params_index("h"), src, sizeof src);
	assert_string_equal(src, "from the command line");
	assert_int_equal(dc_params_set(&p, &prov, "steps", "2e2", "x", err), DC_OK);
	assert_int_equal(p.steps, 200);
	assert_int_equal(dc_params_set(&p, &prov, "steps", "+7", "x", err), DC_OK);
	assert_int_equal(p.steps, 7);
	assert_int_equal(dc_params_set(&p, &prov, "fire_max_iter", "3000000000", "x", err), DC_OK);
	assert_int_equal(p.fire_max_iter, 3000000000L);
	assert_int_equal(dc_params_set(&p, &prov, "seed", "-5", "x", err), DC_OK);
	assert_int_equal(p.seed, -5);
	assert_int_equal(dc_params_set(&p, &prov, "contact_law", "hooke", "x", err), DC_OK);
	assert_int_equal(p.contact_law, DC_CONTACT_HOOKE);
	assert_int_equal(dc_params_set(&p, &prov, "solver", "fire", "x", err), DC_OK);
	assert_int_equal(p.solver, DC_SOLVER_FIRE);
	assert_int_equal(dc_params_set(&p, &prov, "on_fail", "stop", "x", err), DC_OK);
	assert_int_equal(p.on_fail, DC_ON_FAIL_STOP);
	assert_int_equal(dc_params_set(&p, &prov, "q0", "0.5", "x", err), DC_OK);
	assert_true(p.q0 == 0.5);
	assert_int_equal(dc_params_set(&p, &prov, "q0", "auto", "y", err), DC_OK);
	assert_true(p.q0 == 0);
	assert_int_equal(dc_params_set(&p, &prov, "R_c", "0", "x", err), DC_OK);
	assert_true(p.R_c == 0);
	assert_int_equal(dc_params_set(&p, &prov, "offset_angle", "359.5", "x", err), DC_OK);
	/* the last source wins, also in the provenance */
	assert_int_equal(dc_params_set(&p, &prov, "h", "0.2", "case.ini line 9", err), DC_OK);
	dc_params_source(&prov, dc_params_index("h"), src, sizeof src);
	assert_string_equal(src, "from case.ini line 9");
	/* prov may be NULL */
	assert_int_equal(dc_params_set(&p, NULL, "h", "0.3", "z", err), DC_OK);
	assert_true(p.h == 0.3);
}

/* set must fail with exactly msg and leave p and prov as they were. */
static void expect_set_error(const char *key, const char *value, const char *where,
                             const char *msg)
{
	struct dc_params p, p0;
	struct dc_params_prov prov, prov0;
	char err[DC_ERRLEN];
	params_ok(&p, &prov);
	p0 = p;
	prov0 = prov;
	assert_int_equal(dc_params_set(&p, &prov, key, value, where, err), DC_EINVAL);
	assert_string_equal(err, msg);
	assert_memory_equal(&p, &p0, sizeof p);
	assert_memory_equal(&prov, &prov0, sizeof prov);
}

static void test_set_errors(void **state)
{
	(void)state;
	const char *cl = "the command line";
	expect_set_error("h", "-1", "case.ini line 4", "h = -1 must be > 0 (from case.ini line 4)");
	expect_set_error("h", "abc", cl, "h = 'abc' is not a number (from the command line)");
	expect_set_error("h", "1 2", cl, "h = '1 2' is not a number (from the command line)");
	expect_set_error("h", " 1", cl, "h = ' 1' is not a number (from the command line)");
	expect_set_error("h", "", cl, "h has no value (from the command line)");
	expect_set_error("h", "inf", cl, "h = inf is not a finite number (from the command line)");
	expect_set_error("h", "1e400", cl, "h = 1e400 is not a finite number (from the command line)");
	expect_set_error("R_c", "-0.5", cl, "R_c = -0.5 must be >= 0 (from the command line)");
	expect_set_error("q0", "0", cl, "q0 = 0 must be > 0 or auto (from the command line)");
	expect_set_error("R_p", "auto", cl,
	                 "R_p = auto: R_p has no automatic value (from the command line)");
	expect_set_error("offset_angle", "360", cl,
	                 "offset_angle = 360 must be in [0, 360) (from the command line)");
	expect_set_error("steps", "0", cl, "steps = 0 must be an integer >= 1 (from the command line)");
	expect_set_error("steps", "2.5", cl,
	                 "steps = 2.5 must be an integer >= 1 (from the command line)");
	expect_set_error("seed", "0.5", cl, "seed = 0.5 must be an integer (from the command line)");
	expect_set_error("steps", "1e10", cl,
	                 "steps = 1e10 is too large for an integer (from the command line)");
	expect_set_error("threads", "-1", "option -j",
	                 "threads = -1 must be an integer >= 0 (from option -j)");
	expect_set_error("contact_law", "Hertz", cl,
	                 "contact_law = 'Hertz' must be hooke or hertz (from the command line)");
	expect_set_error("on_fail", "abort", cl,
	                 "on_fail = 'abort' must be continue or stop (from the command line)");
	expect_set_error("Rp", "3", cl,
	                 "unknown parameter 'Rp' (from the command line); did you mean 'R_p'?");
	expect_set_error("r_c", "3", "a.ini line 2",
	                 "unknown parameter 'r_c' (from a.ini line 2); did you mean 'R_c'?");
	expect_set_error("contact_rad", "3", cl,
	                 "unknown parameter 'contact_rad' (from the command line); did you mean "
	                 "'contact_radius'?");
	expect_set_error("step", "3", cl,
	                 "unknown parameter 'step' (from the command line); did you mean 'steps'?");
	expect_set_error("", "3", cl, "no parameter name before '=' (from the command line)");
	expect_set_error("h", "-1", NULL, "h = -1 must be > 0 (default)");
	/* sizes and moduli within [1e-30, 1e30], so that what is derived from
	 * them neither underflows nor overflows: each refused by its own key */
	expect_set_error("E", "1e-320", cl,
	                 "E = 1e-320 must be in [1e-30, 1e30] (from the command line)");
	expect_set_error("E", "1e308", cl,
	                 "E = 1e308 must be in [1e-30, 1e30] (from the command line)");
	expect_set_error("h", "1e-320", cl,
	                 "h = 1e-320 must be in [1e-30, 1e30] (from the command line)");
	expect_set_error("q0", "1e-320", cl,
	                 "q0 = 1e-320 must be in [1e-30, 1e30] or auto (from the command line)");
	expect_set_error("R_p", "1e308", cl,
	                 "R_p = 1e308 must be in [1e-30, 1e30] (from the command line)");
	expect_set_error("bend_factor", "1e-40", cl,
	                 "bend_factor = 1e-40 must be 0 or in [1e-30, 1e30] (from the command line)");
	/* newton_reuse is a fraction of the residual */
	expect_set_error("newton_reuse", "1", cl,
	                 "newton_reuse = 1 must be in [0, 1) (from the command line)");
	expect_set_error("newton_reuse", "-0.1", cl,
	                 "newton_reuse = -0.1 must be in [0, 1) (from the command line)");
	/* control characters of the input are escaped: one line */
	expect_set_error("h", "0.05\nX", cl, "h = '0.05\\nX' is not a number (from the command line)");
	expect_set_error("h\x01", "1", cl,
	                 "unknown parameter 'h\\x01' (from the command line); did you mean 'h'?");
}

/* ---- case files ------------------------------------------------------------- */

static void test_load_ini(void **state)
{
	(void)state;
	char path[512], where[600], src[DC_WHERE_LEN + 32], err[DC_ERRLEN];
	struct dc_params p;
	struct dc_params_prov prov;
	scratch_path(path, sizeof path, "good.ini");
	write_file(path,
	           "; comment\n"
	           "# another\n"
	           "R_p = 40 ; inline comment\n"
	           "\n"
	           "[sheet]\n"
	           "h = 0.1\n"
	           "[ring]\n"
	           "contact_law = hooke\n"
	           "  q0 = auto\n"
	           "steps: 12\n");
	params_ok(&p, &prov);
	assert_int_equal(dc_params_load_ini(&p, &prov, path, err), DC_OK);
	assert_true(p.R_p == 40 && p.h == 0.1 && p.q0 == 0);
	assert_int_equal(p.contact_law, DC_CONTACT_HOOKE);
	assert_int_equal(p.steps, 12);
	snprintf(where, sizeof where, "from %s line 3", path);
	dc_params_source(&prov, dc_params_index("R_p"), src, sizeof src);
	assert_string_equal(src, where);
	snprintf(where, sizeof where, "from %s line 6", path);
	dc_params_source(&prov, dc_params_index("h"), src, sizeof src);
	assert_string_equal(src, where);
	snprintf(where, sizeof where, "from %s line 10", path);
	dc_params_source(&prov, dc_params_index("steps"), src, sizeof src);
	assert_string_equal(src, where);
	dc_params_source(&prov, dc_params_index("R_r"), src, sizeof src);
	assert_string_equal(src, "default");
}

/* load must fail with code and a message containing each of the needles
 * (with PATH replaced by the file's path), leaving p and prov untouched. */
static void expect_ini_error(const char *name, const char *text, int code,
                             const char *needle1, const char *needle2)
{
	char path[512], err[DC_ERRLEN], want[1024];
	struct dc_params p, p0;
	struct dc_params_prov prov, prov0;
	scratch_path(path, sizeof path, name);
	if (text)
		write_file(path, text);
	params_ok(&p, &prov);
	assert_int_equal(dc_params_set(&p, &prov, "h", "0.2", "the command line", err), DC_OK);
	p0 = p;
	prov0 = prov;
	assert_int_equal(dc_params_load_ini(&p, &prov, path, err), code);
	const char *needles[2] = { needle1, needle2 };
	for (int k = 0; k < 2; k++) {
		if (!needles[k])
			continue;
		const char *at = strstr(needles[k], "PATH");
		if (at)
			snprintf(want, sizeof want, "%.*s%s%s", (int)(at - needles[k]), needles[k], path,
			         at + 4);
		else
			snprintf(want, sizeof want, "%s", needles[k]);
		assert_contains(err, want);
	}
	assert_memory_equal(&p, &p0, sizeof p);
	assert_memory_equal(&prov, &prov0, sizeof prov);
}

static void test_ini_errors(void **state)
{
	(void)state;
	char longline[400];
	expect_ini_error("missing.ini", NULL, DC_EIO, "cannot read case file 'PATH'",
	                 "No such file");
	expect_ini_error("noeq.ini", "R_p = 6\nR_r 4\n", DC_EINVAL,
	                 "PATH line 2: expected 'KEY = VALUE' or '[section]', got 'R_r 4'", NULL);
	expect_ini_error("sect.ini", "[sheet\nR_p = 6\n", DC_EINVAL, "PATH line 1", "'[sheet'");
	expect_ini_error("value.ini", "R_p = 6\n\nh = -2\n", DC_EINVAL,
	                 "h = -2 must be > 0 (from PATH line 3)", NULL);
	expect_ini_error("key.ini", "[a]\nRc = 2\n", DC_EINVAL,
	                 "unknown parameter 'Rc' (from PATH line 2); did you mean 'R_c'?", NULL);
	expect_ini_error("twice.ini", "[a]\nR_p = 6\n[b]\nR_p = 6\n", DC_EINVAL,
	                 "R_p is set twice (PATH lines 2 and 4)", NULL);
	expect_ini_error("hash.ini", "h = 0.05 # mm\n", DC_EINVAL,
	                 "h = '0.05 # mm' is not a number (from PATH line 1)", NULL);
	expect_ini_error("noname.ini", "= 5\n", DC_EINVAL,
	                 "no parameter name before '=' (from PATH line 1)", NULL);
	/* the first bad line is reported, whatever kind of error it is */
	expect_ini_error("first.ini", "R_p = 6\nbroken\nh = -1\n", DC_EINVAL, "PATH line 2", NULL);
	expect_ini_error("first2.ini", "h = -1\nbroken\n", DC_EINVAL, "from PATH line 1", NULL);
	memset(longline, 'x', sizeof longline);
	memcpy(longline, "h = 1", 5);
	longline[sizeof longline - 2] = '\n';
	longline[sizeof longline - 1] = '\0';
	expect_ini_error("long.ini", longline, DC_EINVAL, "PATH line 1 is longer than", NULL);
	expect_ini_error("nul.ini", "", DC_OK, NULL, NULL); /* empty file: nothing set */
	/* the size limit, DC_INI_FILE_MAX = 1 MiB, read in growing pieces: a file
	 * of comments that is the limit is read (nothing set), one byte more is
	 * refused */
	enum { MAX = 1 << 20 };
	char *big = malloc(MAX + 2);
	assert_non_null(big);
	for (int i = 0; i < MAX; i += 64) {
		memset(big + i, 'c', 64);
		big[i] = ';';
		big[i + 63] = '\n';
	}
	big[MAX] = '\0';
	expect_ini_error("max.ini", big, DC_OK, NULL, NULL);
	big[MAX] = '\n';
	big[MAX + 1] = '\0';
	expect_ini_error("over.ini", big, DC_EINVAL, "case file 'PATH' is larger than 1048576 bytes",
	                 NULL);
	free(big);
}

/* ---- resolve --------------------------------------------------------------- */

static void test_resolve_auto(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	char err[DC_ERRLEN];

	params_ok(&p, &prov);
	assert_int_equal(dc_params_set(&p, &prov, "contact_law", "hooke", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "h", "0.05", "x", err), DC_OK);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	assert_true(p.q0 == 0.5);
	assert_true(p.contact_radius == 0.25);
	assert_true(p.contact_k == 4.0 / 3.0 * 3600 * 0.5); /* Hooke: (4/3) E reach */
	assert_true(p.max_step == 0.5);
	assert_true(p.cone_touch == 0.05 / 4);
	/* resolving again changes nothing */
	struct dc_params again = p;
	assert_int_equal(dc_params_resolve(&again, &prov, err), DC_OK);
	assert_memory_equal(&again, &p, sizeof p);

	/* explicit values are kept */
	params_ok(&p, &prov);
	assert_int_equal(dc_params_set(&p, &prov, "q0", "0.6", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "contact_radius", "0.4", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "contact_k", "77", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "max_step", "0.1", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "md_mass", "1e-5", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "md_dt", "1e-5", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "md_damping", "2", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "pull_speed", "0.1", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "hold_at_eps", "0.5", "x", err), DC_OK);
	assert_int_equal(dc_params_set(&p, &prov, "cone_touch", "0.01", "x", err), DC_OK);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	assert_true(p.q0 == 0.6 && p.contact_radius == 0.4 && p.contact_k == 77 &&
	            p.max_step == 0.1);
	for (int i = 0; i < dc_params_count(); i++)
		assert_int_equal(prov.derived[i], 0);

	/* prov NULL */
	dc_params_defaults(&p);
	assert_int_equal(dc_params_resolve(&p, NULL, err), DC_OK);
	assert_true(p.q0 == 0.75);
}

/* resolve must fail with exactly msg, leaving p and prov untouched. */
static void expect_resolve_error(struct dc_params *p, struct dc_params_prov *prov,
                                 const char *msg)
{
	struct dc_params p0 = *p;
	struct dc_params_prov *prov0 = malloc(sizeof *prov0);
	char err[DC_ERRLEN];
	assert_non_null(prov0);
	*prov0 = *prov;
	assert_int_equal(dc_params_resolve(p, prov, err), DC_EINVAL);
	assert_string_equal(err, msg);
	assert_memory_equal(p, &p0, sizeof p0);
	assert_memory_equal(prov, prov0, sizeof *prov0);
	free(prov0);
}

static void set(struct dc_params *p, struct dc_params_prov *prov, const char *key,
                const char *value, const char *where)
{
	char err[DC_ERRLEN];
	if (dc_params_set(p, prov, key, value, where, err) != DC_OK)
		fail_msg("%s", err);
}

static void test_resolve_rules(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	const char *cl = "the command line";

	/* the STYLE example: both values from one file */
	params_ok(&p, &prov);
	set(&p, &prov, "R_r", "15", "case.ini line 3");
	set(&p, &prov, "R_c", "16", "case.ini line 4");
	expect_resolve_error(&p, &prov, "R_c = 16 must be smaller than R_r = 15 "
	                                "(R_c from case.ini line 4, R_r from case.ini line 3)");
	params_ok(&p, &prov);
	set(&p, &prov, "R_c", "16", "case.ini line 4");
	expect_resolve_error(&p, &prov, "R_c = 16 must be smaller than R_r = 15 "
	                                "(R_c from case.ini line 4, R_r default)");
	params_ok(&p, &prov);
	set(&p, &prov, "R_r", "30", cl);
	expect_resolve_error(&p, &prov, "R_r = 30 must be smaller than R_p = 30 "
	                                "(R_r from the command line, R_p default)");
	params_ok(&p, &prov);
	set(&p, &prov, "R_r", "6", cl);
	set(&p, &prov, "R_c", "4", cl);
	expect_resolve_error(&p, &prov,
	                     "q0 = 0.75 is too coarse for R_r - R_c = 6 - 4 = 2: at least 3 "
	                     "lattice spacings must fit between clamp and ring, so q0 <= 0.666667 "
	                     "(q0 auto: 10 h, R_r and R_c from the command line)");
	params_ok(&p, &prov);
	set(&p, &prov, "R_p", "15.5", cl);
	expect_resolve_error(&p, &prov,
	                     "R_p = 15.5 must exceed R_r = 15 by at least one lattice spacing "
	                     "q0 = 0.75, so that the sheet reaches under the ring all round "
	                     "(R_p from the command line, R_r default, q0 auto: 10 h)");
	params_ok(&p, &prov);
	set(&p, &prov, "offset", "4", "c.ini line 1");
	expect_resolve_error(&p, &prov,
	                     "R_c + offset = 11 + 4 = 15 must be smaller than R_r = 15, or the "
	                     "clamp cannot pass through the ring "
	                     "(R_c and R_r default, offset from c.ini line 1)");
	params_ok(&p, &prov);
	set(&p, &prov, "ring_lip", "0", cl);
	expect_resolve_error(&p, &prov,
	                     "ring_lip + contact_radius = 0 + 0.375 = 0.375 must exceed "
	                     "q0/sqrt(3) = 0.433013 (q0 = 0.75), the circumradius of a lattice "
	                     "triangle, or the ring can slip between particles "
	                     "(ring_lip from the command line, contact_radius auto: q0/2, "
	                     "q0 auto: 10 h)");
	params_ok(&p, &prov);
	set(&p, &prov, "ring_lip", "3.7", cl);
	expect_resolve_error(&p, &prov,
	                     "ring_lip + contact_radius = 3.7 + 0.375 = 4.075 must be smaller than "
	                     "R_r - R_c = 15 - 11 = 4 (ring_lip from the command line, "
	                     "contact_radius auto: q0/2, R_r and R_c default)");
	/* a struct filled by hand is checked too */
	params_ok(&p, &prov);
	p.steps = 0;
	expect_resolve_error(&p, &prov, "steps = 0 must be an integer >= 1 (default)");
	params_ok(&p, &prov);
	p.eps_max = -1;
	expect_resolve_error(&p, &prov, "eps_max = -1 must be > 0 (default)");
	params_ok(&p, &prov);
	p.h = NAN;
	expect_resolve_error(&p, &prov, "h = nan must be > 0 (default)");
	params_ok(&p, &prov);
	p.solver = 7;
	expect_resolve_error(&p, &prov, "solver = 7 must be newton or fire (default)");
	/* all from one source */
	params_ok(&p, &prov);
	set(&p, &prov, "R_r", "4", cl);
	set(&p, &prov, "R_c", "5", cl);
	expect_resolve_error(&p, &prov,
	                     "R_c = 5 must be smaller than R_r = 4 (from the command line)");
}

/* The damped protocol's keys are derived for it alone; a derived value that
 * breaks its rule names what it was derived from and where that came from. */
static void test_resolve_damped_only(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	char err[DC_ERRLEN];
	const char *cl = "the command line";
	const char *damped[] = { "md_mass", "md_dt", "md_damping", "pull_speed", "hold_at_eps" };

	/* bend_factor = 0 (a membrane) is valid for the quasi-static protocol:
	 * md_damping (from the bending rate) is not derived for it */
	params_ok(&p, &prov);
	set(&p, &prov, "bend_factor", "0", cl);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	for (size_t k = 0; k < sizeof damped / sizeof damped[0]; k++) {
		int i = dc_params_index(damped[k]);
		assert_true(dc_params_unresolved(&p, i));
		assert_int_equal(prov.derived[i], 0);
		char v[64];
		dc_params_format_value(&p, i, v, sizeof v);
		assert_string_equal(v, "auto");
	}
	assert_false(dc_params_unresolved(&p, dc_params_index("q0")));
	/* ... so hold_at_eps is not checked against eps_max either */
	set(&p, &prov, "hold_at_eps", "0.5", cl);
	set(&p, &prov, "eps_max", "0.2", cl);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);

	/* the damped protocol derives them, and refuses the 0 of bend_factor = 0
	 * naming md_damping, bend_factor and their sources */
	params_ok(&p, &prov);
	set(&p, &prov, "bend_factor", "0", cl);
	set(&p, &prov, "protocol", "damped", cl);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_EINVAL);
	assert_contains(err, "md_damping = 0 (auto, from ");
	assert_contains(err, "from bend_factor = 0, E = 3600, h = 0.075");
	assert_contains(err, "must be > 0: set md_damping");
	assert_contains(err, "bend_factor from the command line");
	/* with md_damping and pull_speed set it runs */
	set(&p, &prov, "md_damping", "10", cl);
	set(&p, &prov, "pull_speed", "0.01", cl);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	assert_true(p.md_mass > 0 && p.md_dt > 0 && p.hold_at_eps == p.eps_max);
	assert_int_equal(prov.derived[dc_params_index("md_dt")], 1);

	/* an overflow in a derived value names the value that was set */
	params_ok(&p, &prov);
	set(&p, &prov, "protocol", "damped", cl);
	set(&p, &prov, "md_mass", "1e-320", "c.ini line 3");
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_EINVAL);
	assert_contains(err, "md_dt = 0 (auto, from E = 3600, ");
	assert_contains(err, "md_mass = 9.99988867182683e-321)");
	assert_contains(err, "md_mass from c.ini line 3");
	/* a derived value out of its key's range likewise */
	params_ok(&p, &prov);
	set(&p, &prov, "E", "1e-30", cl);
	expect_resolve_error(&p, &prov,
	                     "contact_k = 8.333333333333333e-31 (auto, from E = 1e-30, ring_lip = 0.25, "
	                     "contact_radius = 0.375, contact_law = hooke) must be in [1e-30, 1e30]: "
	                     "set contact_k, or change what it is derived from (E from the command "
	                     "line, ring_lip and contact_law default, contact_radius auto: q0/2)");

	/* dc_params_resolve_damped derives them for a quasi-static case (a
	 * LAMMPS deck holds both protocols), as the damped protocol would */
	struct dc_params q;
	params_ok(&p, &prov);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	assert_true(p.md_mass == 0);
	assert_int_equal(dc_params_resolve_damped(&p, &prov, err), DC_OK);
	params_ok(&q, NULL);
	q.protocol = DC_PROTOCOL_DAMPED;
	assert_int_equal(dc_params_resolve(&q, NULL, err), DC_OK);
	assert_true(p.md_mass == q.md_mass && p.md_dt == q.md_dt &&
	            p.md_damping == q.md_damping && p.pull_speed == q.pull_speed &&
	            p.hold_at_eps == q.hold_at_eps);
	/* on error p and prov are untouched */
	params_ok(&p, &prov);
	set(&p, &prov, "bend_factor", "0", cl);
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	q = p;
	assert_int_equal(dc_params_resolve_damped(&p, &prov, err), DC_EINVAL);
	assert_memory_equal(&p, &q, sizeof p);
	assert_contains(err, "md_damping = 0");
}

/* The sheet's size is refused before the lattice is built, with sources. */
/* Each auto value is declared once, for a key whose default is "auto", and
 * reads only the keys it names (its errors name those and their sources):
 * changing any other key leaves the value as it was, bit for bit. */
static void test_derivations_read_what_they_name(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	char err[DC_ERRLEN];
	params_ok(&p, &prov);
	p.protocol = DC_PROTOCOL_DAMPED;
	assert_int_equal(dc_params_resolve(&p, &prov, err), DC_OK);
	for (int k = 0; k < dc_derivation_count(); k++) {
		const struct dc_derivation *d = dc_derivation_get(k);
		assert_ptr_equal(dc_derivation_of(d->row), d);
		assert_string_equal(dc_params_info(d->row)->default_text, "auto");
		assert_true(d->n_reads >= 1 && d->n_reads <= DC_DERIVE_READS_MAX);
		const double v = d->value(&p);
		for (int j = 0; j < dc_params_count(); j++) {
			int named = j == d->row;
			for (int r = 0; r < d->n_reads; r++)
				named |= d->reads[r] == j;
			if (named)
				continue;
			const struct dc_param_info *pi = dc_params_info(j);
			struct dc_params q = p;
			char *field = (char *)&q + pi->offset;
			if (pi->type == DC_PARAM_DOUBLE) {
				double x;
				memcpy(&x, field, sizeof x);
				x = x != 0 ? 1.25 * x : 1.0;
				memcpy(field, &x, sizeof x);
			} else if (pi->type == DC_PARAM_LONG) {
				long x;
				memcpy(&x, field, sizeof x);
				x++;
				memcpy(field, &x, sizeof x);
			} else {
				int x;
				memcpy(&x, field, sizeof x);
				x = pi->type == DC_PARAM_ENUM ? !x : x + 1;
				memcpy(field, &x, sizeof x);
			}
			const double w = d->value(&q);
			if (memcmp(&v, &w, sizeof v) != 0)
				fail_msg("%s's auto value changes with %s, which it does not name",
				         dc_params_info(d->row)->key, pi->key);
		}
	}
}

static void test_resolve_sheet_size(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	params_ok(&p, &prov);
	set(&p, &prov, "R_p", "1e30", "the command line");
	expect_resolve_error(&p, &prov,
	                     "R_p / q0 = 1e+30 / 0.75 = 1.33333e+30 must be at most 20000: the "
	                     "sheet would hold 6.45e+60 particles, more than the lattice's 1.5e9 "
	                     "(R_p from the command line, q0 auto: 10 h)");
}

/* ---- outputs ------------------------------------------------------------------ */

/* Parameters with values that are not short decimals. */
static void odd_params(struct dc_params *p, struct dc_params_prov *prov)
{
	char err[DC_ERRLEN];
	params_ok(p, prov);
	p->h = 0.1 + 0.2 - 0.25;       /* 0.05000000000000002 or so */
	p->E = 3600.0 / 7.0;
	p->offset_angle = 1.0 / 3.0;
	p->noise = 1e-300;
	p->fire_max_iter = 123456789012L;
	p->contact_law = DC_CONTACT_HOOKE;
	p->on_fail = DC_ON_FAIL_STOP;
	p->seed = -42;
	assert_int_equal(dc_params_resolve(p, prov, err), DC_OK);
}

static void test_format_value(void **state)
{
	(void)state;
	struct dc_params p;
	char buf[64];
	dc_params_defaults(&p);
	dc_params_format_value(&p, dc_params_index("h"), buf, sizeof buf);
	assert_string_equal(buf, "0.075");
	dc_params_format_value(&p, dc_params_index("ftol"), buf, sizeof buf);
	assert_string_equal(buf, "1e-08");
	dc_params_format_value(&p, dc_params_index("contact_law"), buf, sizeof buf);
	assert_string_equal(buf, "hooke");
	p.h = 0.1 + 0.2;
	dc_params_format_value(&p, dc_params_index("h"), buf, sizeof buf);
	assert_string_equal(buf, "0.30000000000000004");
	assert_true(strtod(buf, NULL) == p.h);
}

static void test_ini_round_trip(void **state)
{
	(void)state;
	struct dc_params p, q;
	struct dc_params_prov prov, qprov;
	char path[512], err[DC_ERRLEN];
	odd_params(&p, &prov);
	set(&p, &prov, "R_p", "31", "case.ini line 2");
	scratch_path(path, sizeof path, "written.ini");
	assert_int_equal(dc_params_write_ini(path, &p, &prov, err), DC_OK);
	char *text = slurp(path);
	assert_non_null(text);
	assert_contains(text, "; mm, from case.ini line 2");
	/* auto values as auto, their values in the comment */
	assert_contains(text, "\nq0              = auto                   ; mm, auto = 0.5000000000000004: 10 h\n");
	assert_contains(text, "\nmd_mass         = auto                   ; g, default; derived for protocol = damped alone\n");
	for (char *l = text; *l; ) {     /* every line fits inih's 200 bytes */
		char *nl = strchr(l, '\n');
		assert_non_null(nl);
		assert_true(nl - l < 198);
		l = nl + 1;
	}
	free(text);
	params_ok(&q, &qprov);
	assert_int_equal(dc_params_load_ini(&q, &qprov, path, err), DC_OK);
	assert_true(q.q0 == 0.0 && q.h == p.h);  /* auto, derived anew */
	assert_int_equal(dc_params_resolve(&q, &qprov, err), DC_OK);
	assert_memory_equal(&q, &p, sizeof p);
	for (int i = 0; i < dc_params_count(); i++)
		assert_int_equal(qprov.derived[i], prov.derived[i]);
	/* the fingerprint is of the resolved values: the same for a case file
	 * with the resolved values written out (as dcone 0.1.0 wrote them) */
	char a[DC_PARAMS_FINGERPRINT_LEN], b[DC_PARAMS_FINGERPRINT_LEN];
	struct dc_params_prov *none = calloc(1, sizeof *none);
	assert_non_null(none);
	assert_int_equal(dc_params_write_ini(path, &p, none, err), DC_OK);
	free(none);
	text = slurp(path);
	assert_non_null(text);
	assert_contains(text, "\nq0              = 0.5000000000000004 ");
	free(text);
	struct dc_params r;
	params_ok(&r, NULL);
	assert_int_equal(dc_params_load_ini(&r, NULL, path, err), DC_OK);
	assert_int_equal(dc_params_resolve(&r, NULL, err), DC_OK);
	assert_int_equal(dc_params_fingerprint(&p, a, sizeof a), DC_OK);
	assert_int_equal(dc_params_fingerprint(&r, b, sizeof b), DC_OK);
	assert_string_equal(a, b);
	for (int i = 0; i < dc_params_count(); i++)
		assert_int_equal(dc_params_differs(&p, &q, i), 0);
	q.h = nextafter(q.h, 1.0);
	assert_int_equal(dc_params_differs(&p, &q, dc_params_index("h")), 1);
	assert_int_equal(dc_params_differs(&p, &q, dc_params_index("R_p")), 0);
}

/* a value's text equals its default's, as text or as a number ("0.0001"
 * and "1e-4") */
static int same_text_or_number(const char *val, const char *def)
{
	if (strcmp(val, def) == 0)
		return 1;
	char *ev, *ed;
	const double v = strtod(val, &ev), d = strtod(def, &ed);
	return ev != val && *ev == '\0' && ed != def && *ed == '\0' && v == d;
}

static void test_fingerprint(void **state)
{
	(void)state;
	struct dc_params p, q;
	struct dc_params_prov prov;
	char a[DC_PARAMS_FINGERPRINT_LEN], b[DC_PARAMS_FINGERPRINT_LEN], small[64];
	odd_params(&p, &prov);
	assert_int_equal(dc_params_fingerprint(&p, a, sizeof a), DC_OK);
	/* every key but the outputs that follow from the snapshots (vtk), and
	 * the keys added later (dc_params_late) where they have their default */
	for (int i = 0; i < dc_params_count(); i++) {
		char kv[80], val[64];
		snprintf(kv, sizeof kv, "\n%s=", dc_params_info(i)->key);
		dc_params_format_value(&p, i, val, sizeof val);
		int expect = dc_params_fingerprinted(i) &&
		             !(dc_params_late(i) && same_text_or_number(val, dc_params_info(i)->default_text));
		if (expect != (strstr(a, kv) != NULL || strncmp(a, kv + 1, strlen(kv + 1)) == 0))
			fail_msg("key '%s' is %sin the fingerprint", dc_params_info(i)->key,
			         expect ? "not " : "");
	}
	/* at the defaults no late key is written, whatever the text of its
	 * default ("1e-4" is printed "0.0001"): a run checkpointed before the
	 * key existed keeps its fingerprint */
	struct dc_params d;
	char fd[DC_PARAMS_FINGERPRINT_LEN];
	dc_params_defaults(&d);
	assert_int_equal(dc_params_fingerprint(&d, fd, sizeof fd), DC_OK);
	for (int i = 0; i < dc_params_count(); i++) {
		char kv[80];
		snprintf(kv, sizeof kv, "\n%s=", dc_params_info(i)->key);
		if (dc_params_late(i) && strstr(fd, kv))
			fail_msg("late key '%s' at its default is in the fingerprint",
			         dc_params_info(i)->key);
	}
	/* a run made before `support` existed (the clamp) keeps its fingerprint */
	assert_int_equal(dc_params_late(dc_params_index("support")), 1);
	assert_int_equal(dc_params_late(dc_params_index("R_c")), 0);
	assert_null(strstr(a, "support="));
	assert_int_equal(dc_params_fingerprinted(dc_params_index("vtk")), 0);
	assert_int_equal(dc_params_fingerprinted(dc_params_index("dump_every")), 1);
	assert_contains(a, "contact_law=hooke\n");
	assert_contains(a, "fire_max_iter=123456789012\n");
	assert_int_equal(dc_params_fingerprint(&p, small, sizeof small), DC_EINVAL);
	/* one ulp anywhere changes it */
	for (int i = 0; i < dc_params_count(); i++) {
		const struct dc_param_info *pi = dc_params_info(i);
		if (pi->type != DC_PARAM_DOUBLE)
			continue;
		q = p;
		double v;
		memcpy(&v, (char *)&q + pi->offset, sizeof v);
		v = nextafter(v, INFINITY);
		memcpy((char *)&q + pi->offset, &v, sizeof v);
		assert_int_equal(dc_params_fingerprint(&q, b, sizeof b), DC_OK);
		if (strcmp(a, b) == 0)
			fail_msg("the fingerprint does not see one ulp of %s", pi->key);
	}
	q = p;
	assert_int_equal(dc_params_fingerprint(&q, b, sizeof b), DC_OK);
	assert_string_equal(a, b);
}

static void test_json(void **state)
{
	(void)state;
	struct dc_params p;
	struct dc_params_prov prov;
	struct dc_sheet s;
	char path[512], err[DC_ERRLEN];
	odd_params(&p, &prov);
	memset(&s, 0, sizeof s);
	s.n = 517;
	s.bonds.n = 1470;
	s.trip.n = 1389;
	s.n_clamped = 61;
	scratch_path(path, sizeof path, "params.json");
	assert_int_equal(dc_params_write_json(path, &p, &s, s.n_clamped, NULL, err), DC_OK);
	char *text = slurp(path);
	assert_non_null(text);
	cJSON *j = cJSON_Parse(text);
	assert_non_null(j);
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(j, "version")->valuestring,
	                    dc_version());
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "n_particles")->valueint, 517);
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "n_bonds")->valueint, 1470);
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "n_triplets")->valueint, 1389);
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "n_clamped")->valueint, 61);
	for (int i = 0; i < dc_params_count(); i++) {
		const struct dc_param_info *pi = dc_params_info(i);
		cJSON *item = cJSON_GetObjectItemCaseSensitive(j, pi->key);
		if (!item)
			fail_msg("params.json has no '%s'", pi->key);
		if (dc_params_unresolved(&p, i)) {   /* a damped-only key */
			assert_true(cJSON_IsNull(item));
		} else if (pi->type == DC_PARAM_ENUM) {
			char name[64];
			assert_true(cJSON_IsString(item));
			dc_params_format_value(&p, i, name, sizeof name);
			assert_string_equal(item->valuestring, name);
		} else {
			assert_true(cJSON_IsNumber(item));
			double v;
			if (pi->type == DC_PARAM_DOUBLE) {
				memcpy(&v, (const char *)&p + pi->offset, sizeof v);
				if (item->valuedouble != v)
					fail_msg("params.json: %s = %.17g, expected %.17g", pi->key,
					         item->valuedouble, v);
			}
		}
	}
	assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "seed")->valueint, -42);
	assert_true(cJSON_GetObjectItemCaseSensitive(j, "fire_max_iter")->valuedouble ==
	            123456789012.0);
	assert_string_equal(cJSON_GetObjectItemCaseSensitive(j, "on_fail")->valuestring, "stop");
	assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(j, "md_mass")));
	cJSON_Delete(j);
	free(text);
	/* an unwritable place is an error with the path, not a crash */
	assert_int_equal(dc_params_write_json("/nonexistent-dir/params.json", &p, &s, s.n_clamped,
	                                      NULL, err), DC_EIO);
	assert_contains(err, "/nonexistent-dir/params.json");
}

static void test_rule_text(void **state)
{
	(void)state;
	char buf[128];
	dc_params_rule_text(dc_params_info(dc_params_index("contact_law")), buf, sizeof buf);
	assert_string_equal(buf, "hooke or hertz");
	dc_params_rule_text(dc_params_info(dc_params_index("q0")), buf, sizeof buf);
	assert_string_equal(buf, "in [1e-30, 1e30] or auto");
	dc_params_rule_text(dc_params_info(dc_params_index("R_c")), buf, sizeof buf);
	assert_string_equal(buf, "0 or in [1e-30, 1e30]");
	dc_params_rule_text(dc_params_info(dc_params_index("md_mass")), buf, sizeof buf);
	assert_string_equal(buf, "> 0 or auto");
	dc_params_rule_text(dc_params_info(dc_params_index("newton_reuse")), buf, sizeof buf);
	assert_string_equal(buf, "in [0, 1)");
	dc_params_rule_text(dc_params_info(dc_params_index("steps")), buf, sizeof buf);
	assert_string_equal(buf, "an integer >= 1");
	dc_params_rule_text(dc_params_info(dc_params_index("offset_angle")), buf, sizeof buf);
	assert_string_equal(buf, "in [0, 360)");
}

static int setup(void **state)
{
	(void)state;
	snprintf(scratch, sizeof scratch, "%s/dcone-test-params-XXXXXX",
	         getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
	return mkdtemp(scratch) ? 0 : -1;
}

static int teardown(void **state)
{
	(void)state;
	char cmd[512];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", scratch);
	return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table_covers_struct),
		cmocka_unit_test(test_help_and_docs_list_every_key),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_set_values),
		cmocka_unit_test(test_set_errors),
		cmocka_unit_test(test_load_ini),
		cmocka_unit_test(test_ini_errors),
		cmocka_unit_test(test_resolve_auto),
		cmocka_unit_test(test_resolve_rules),
		cmocka_unit_test(test_resolve_damped_only),
		cmocka_unit_test(test_derivations_read_what_they_name),
		cmocka_unit_test(test_resolve_sheet_size),
		cmocka_unit_test(test_format_value),
		cmocka_unit_test(test_ini_round_trip),
		cmocka_unit_test(test_fingerprint),
		cmocka_unit_test(test_json),
		cmocka_unit_test(test_rule_text),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
