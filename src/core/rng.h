/* The one pseudo-random generator of the library: Marsaglia's xorshift64
 * (shifts 13, 7, 17) on a caller-held state, so that a run's noise and the
 * solver's random directions are reproducible and no state is global. */
#ifndef DCONE_CORE_RNG_H
#define DCONE_CORE_RNG_H

#include <stdint.h>

/* Advances *s and returns a double uniform in [0, 1) (53 bits). */
static inline double dc_rng_uniform(unsigned long *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 7;
	*s ^= *s << 17;
	return (double)(*s >> 11) / 9007199254740992.0;
}

#endif /* DCONE_CORE_RNG_H */
