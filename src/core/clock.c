/* The library's one clock (dcone.h). */
#include <time.h>

#include "dcone/dcone.h"

double dc_now_seconds(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
