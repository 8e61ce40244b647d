/* Fuzz target: a LAMMPS text dump (a run's snapshots, `dcone analyze`'s
 * input, LAMMPS's own dumps) through dc_dump_read (src/io/dump.c), every
 * frame. */
#include "input.h"

#include "io/dump.h"

static void read_dump(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_dump_frame *fr;
	int nfr;
	if (dc_dump_read(path, &fr, &nfr, err) == DC_OK)
		dc_dump_frames_free(fr, nfr);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_on_file(data, size, read_dump);
}
