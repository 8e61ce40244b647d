/* Fuzz target: an expression of `dcone fit --x/--y` (and of the built-in
 * relations) through dc_expr_parse (src/fit/expr.c), evaluated once.
 * The names it knows stand for columns of a table, as in src/sweep/fits.c. */
#include "input.h"

#include <stdlib.h>
#include <string.h>

#include "dcone/fit.h"

static const char *const names[] = { "F_c", "h", "E", "R_r", "R_c", "R_p", "eps", "nu" };
enum { NNAMES = sizeof names / sizeof names[0] };

static int lookup(void *ctx, const char *name)
{
	(void)ctx;
	for (int i = 0; i < NNAMES; i++)
		if (strcmp(names[i], name) == 0)
			return i;
	return -1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char *text = fuzz_string(data, size);
	if (!text)
		return 0;
	char err[DC_ERRLEN];
	struct dc_expr *e;
	if (dc_expr_parse(&e, text, lookup, NULL, err) == DC_OK) {
		const double vars[NNAMES] = { 1.5, 0.1, 2.1e5, 30, 10, 60, 0.25, 1.0 / 3 };
		(void)dc_expr_eval(e, vars);
		dc_expr_free(e);
	}
	free(text);
	return 0;
}
