/* Fuzz target: a CSV table with RFC 4180 quoting (sweep.csv, and a point's
 * steps.csv as `dcone fit` reads them) through dc_csv_table_read
 * (src/io/table_csv.c), then a look-up of each column by name. */
#include "input.h"

#include "io/table_csv.h"

static void read_table(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_csv_table t;
	if (dc_csv_table_read(path, &t, err) != DC_OK)
		return;
	for (int c = 0; c < t.ncol; c++)
		dc_csv_table_column(&t, t.name[c]);
	dc_csv_table_free(&t);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_table);
}
