/* Threading policy, in one place.
 *
 * Forces (dc_model_eval): on T > 1 threads each thread takes a contiguous
 * share of the bonds, of the triplets and of the particles into its own
 * force array, and the arrays are summed at the end: one parallel region and
 * one barrier per evaluation, whatever the number of colours.  Below
 * DC_PAR_MIN_EVAL terms the evaluation stays on one thread.
 *
 * Hessians (the *_hessian kernels): a loop over the terms of one colour (no
 * two terms of a colour share a particle, so the scatter of Hessian blocks
 * has no races) runs in parallel only when it has at least DC_PAR_MIN
 * terms: below that the fork/join and barrier of an OpenMP region cost more
 * than the loop (measured: ~1,500 bonds per colour on the default
 * 5,800-particle sheet run faster on one thread, and far faster when the
 * other core is busy). */
#ifndef DCONE_PARALLEL_H
#define DCONE_PARALLEL_H

enum {
	DC_PAR_MIN = 4096,
	DC_PAR_MIN_EVAL = 2048,
	DC_MAX_THREADS = 64   /* forces use at most this many threads */
};

/* CHOLMOD 3 (SuiteSparse 5.12, as Debian ships it) opens the OpenMP regions
 * of its supernodal factorization with num_threads(CHOLMOD_OMP_NUM_THREADS),
 * a constant fixed when it was built (4), so neither omp_set_num_threads
 * nor OMP_NUM_THREADS limits them; it opens up to three per supernode.
 * Measured on the default sheet with threads = 1 on the 2-core machine with
 * the other core busy: 4 threads in the process, 45 % of the samples in
 * libgomp and the kernel's futex and scheduler paths, the run twice as long
 * as with one thread.  With one thread asked for, dc_par_serial_begin makes
 * every region opened until dc_par_serial_end run on the calling thread
 * alone (max-active-levels 0: no region is active) and returns what
 * dc_par_serial_end restores; with more threads it changes nothing (CHOLMOD
 * then uses its 4). */
/* A function whose loops must stay scalar (GCC's optimize attribute; other
 * compilers decide for themselves). */
#if defined(__GNUC__) && !defined(__clang__)
#define DC_NO_VECTORIZE __attribute__((noinline, optimize("no-tree-vectorize")))
#else
#define DC_NO_VECTORIZE
#endif

#ifdef _OPENMP
#include <omp.h>
static inline int dc_par_serial_begin(int nthreads)
{
	int old = omp_get_max_active_levels();
	if (nthreads == 1)
		omp_set_max_active_levels(0);
	return old;
}
static inline void dc_par_serial_end(int old)
{
	omp_set_max_active_levels(old);
}
#else
static inline int dc_par_serial_begin(int nthreads)
{
	(void)nthreads;
	return 0;
}
static inline void dc_par_serial_end(int old)
{
	(void)old;
}
#endif

#endif /* DCONE_PARALLEL_H */
