/* Fuzz target: a run's cones.csv (read back on --resume) through
 * dc_cones_csv_read (src/io/observables.c). */
#include "input.h"

#include <stdlib.h>

#include "io/observables.h"

static void read_cones(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_cone_row *rows;
	int nrows;
	if (dc_cones_csv_read(path, -1, &rows, &nrows, err) == DC_OK)
		free(rows);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_cones);
}
