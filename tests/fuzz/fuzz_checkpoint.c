/* Fuzz target: a checkpoint (checkpoint.bin, read on --resume) through
 * dc_checkpoint_read (src/io/checkpoint.c).
 *
 * The reader refuses a file whose length or checksum does not match its
 * header before it looks at the payload, so random bytes would rarely get
 * further.  The first input byte therefore chooses: odd, the rest is the
 * file as it is; even, the rest gets its header's payload length and its
 * trailing FNV-1a checksum made right first (the format of src/io/checkpoint.h),
 * so the fuzzer works on the payload. */
#include "input.h"

#include <stdlib.h>
#include <string.h>

#include "io/checkpoint.h"

enum { HEADER_BYTES = 24, TRAILER_BYTES = 8 };

static void seal(uint8_t *b, size_t len)
{
	if (len < HEADER_BYTES + TRAILER_BYTES)
		return;
	uint64_t payload = len - HEADER_BYTES - TRAILER_BYTES;
	memcpy(b + 16, &payload, 8);
	uint64_t h = 0xcbf29ce484222325ull;
	for (size_t i = 0; i < len - TRAILER_BYTES; i++) {
		h ^= b[i];
		h *= 0x100000001b3ull;
	}
	memcpy(b + len - TRAILER_BYTES, &h, 8);
}

static void read_checkpoint(const char *path)
{
	char err[DC_ERRLEN];
	struct dc_checkpoint ck;
	if (dc_checkpoint_read(path, -1, -1, NULL, &ck, err) == DC_OK)
		dc_checkpoint_free(&ck);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	size_t len = size - 1;
	uint8_t *b = malloc(len ? len : 1);
	if (!b)
		return 0;
	memcpy(b, data + 1, len);
	if (!(data[0] & 1))
		seal(b, len);
	fuzz_on_file(b, len, read_checkpoint);
	free(b);
	return 0;
}
