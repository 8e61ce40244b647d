/* Fuzz target: a run's steps.csv (read back on --resume and by `dcone
 * analyze`) through dc_steps_csv_read (src/io/steps_csv.c), with its other
 * columns kept. */
#include "input.h"

#include <stdlib.h>

#include "io/steps_csv.h"

static void read_steps(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_step *rows;
	struct dc_steps_extra ex;
	int nrows;
	if (dc_steps_csv_read(path, -1, &rows, &nrows, &ex, err) == DC_OK) {
		free(rows);
		dc_steps_extra_free(&ex);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_steps);
}
