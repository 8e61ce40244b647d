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
 * Measured on the default sheet, threads = 1, the other core busy: 4 threads
 * in the process, 45 % of the samples in libgomp and the kernel's futex and
 * scheduler paths, the run twice as long as with one thread.  And with
 * threads = 2 on the idle 2-core machine (ε 0 -> 0.05, 63 factorizations):
 * factorizations 43.6 s against 3.3 s on one thread (13.1 s with
 * OMP_WAIT_POLICY=PASSIVE): 4 threads on 2 cores, whatever the wait policy.
 * So CHOLMOD always runs on the calling thread: dc_par_serial_begin makes
 * every region opened until dc_par_serial_end run on the calling thread
 * alone (max-active-levels 0: no region is active; and one thread asked
 * for, which OpenBLAS, called by CHOLMOD, reads: with max-active-levels 0
 * alone, threads = 2 did not finish those 63 factorizations in minutes) and
 * returns what dc_par_serial_end restores.  The kernels outside these
 * brackets use the threads.
 *
 * Two CHOLMOD calls at once, one per thread (src/linalg/split.c, the pairs
 * of src/linalg/chol.c), go between dc_par_pair_begin and dc_par_pair_end:
 * max-active-levels 1 makes their two-thread region the only active one,
 * so the regions CHOLMOD and OpenBLAS open inside it run on their thread
 * alone (OpenBLAS also runs serially when omp_in_parallel()), whatever
 * OMP_MAX_ACTIVE_LEVELS says. */

/* A function whose loops must stay scalar (GCC's optimize attribute; other
 * compilers decide for themselves). */
#if defined(__GNUC__) && !defined(__clang__)
#define DC_NO_VECTORIZE __attribute__((noinline, optimize("no-tree-vectorize")))
#else
#define DC_NO_VECTORIZE
#endif

#ifdef _OPENMP
#include <omp.h>
/* The threads of a parallel region asked for nthreads (<= 0: OpenMP's
 * default), for its num_threads clause. */
static inline int dc_par_threads(int nthreads)
{
	return nthreads > 0 ? nthreads : omp_get_max_threads();
}
struct dc_par_saved {
	int levels, threads;
};
static inline struct dc_par_saved dc_par_serial_begin(void)
{
	struct dc_par_saved old = { omp_get_max_active_levels(), omp_get_max_threads() };
	omp_set_max_active_levels(0);
	omp_set_num_threads(1);
	return old;
}
static inline void dc_par_serial_end(struct dc_par_saved old)
{
	omp_set_max_active_levels(old.levels);
	omp_set_num_threads(old.threads);
}
static inline struct dc_par_saved dc_par_pair_begin(void)
{
	struct dc_par_saved old = { omp_get_max_active_levels(), omp_get_max_threads() };
	omp_set_max_active_levels(1);
	return old;
}
static inline void dc_par_pair_end(struct dc_par_saved old)
{
	omp_set_max_active_levels(old.levels);
}
#else
static inline int dc_par_threads(int nthreads)
{
	(void)nthreads;
	return 1;
}
struct dc_par_saved {
	int unused;
};
static inline struct dc_par_saved dc_par_serial_begin(void)
{
	return (struct dc_par_saved){ 0 };
}
static inline void dc_par_serial_end(struct dc_par_saved old)
{
	(void)old;
}
static inline struct dc_par_saved dc_par_pair_begin(void)
{
	return (struct dc_par_saved){ 0 };
}
static inline void dc_par_pair_end(struct dc_par_saved old)
{
	(void)old;
}
#endif

#endif /* DCONE_PARALLEL_H */
