/* The model a minimizer sees: the sheet's energy terms, an optional ring,
 * an optional external force, and the set of constrained particles.
 *   E(x) = E_stretch + E_bend + E_contact - f_ext . x
 */
#ifndef DCONE_MODEL_H
#define DCONE_MODEL_H

#include "terms/forces.h"
#include "linalg/hessian.h"
#include "dcone/sheet.h"

struct dc_energy {
	double stretch;   /* [mJ] */
	double bend;      /* [mJ] */
	double contact;   /* [mJ] */
	double external;  /* -f_ext . x [mJ] */
	double total;
	int n_contact;
	double max_pen;   /* largest ring penetration [mm] */
};

struct dc_model {
	const struct dc_sheet *sheet;
	const struct dc_ring *ring;     /* NULL: no ring */
	const double *f_ext;            /* NULL or 3n external forces [N] */
	const unsigned char *fixed;     /* n: constrained particles */
	int nthreads;                   /* 0: OpenMP default */
	/* Forces on more than one thread: each thread but the first adds its
	 * share of the terms into its own 3n array of fbuf, summed into f at
	 * the end (dc_model_threads_init allocates them; NULL: one thread). */
	double *fbuf;
	int nbuf;                       /* number of 3n arrays in fbuf */
};

/* Allocates the per-thread force arrays for m->nthreads threads (0: as many
 * as OpenMP would use); none for one thread or without OpenMP.  Forces on
 * T threads are reproducible for the same T and equal to the one-thread
 * forces to round-off (another order of summation). */
int dc_model_threads_init(struct dc_model *m, char *err);
void dc_model_threads_free(struct dc_model *m);
/* The number of threads dc_model_eval uses for forces (1 below
 * DC_PAR_MIN_EVAL terms or without per-thread arrays). */
int dc_model_eval_threads(const struct dc_model *m);

/* Energy, and forces f = -dE/dx into f (zeroed first, all particles,
 * including constrained ones, so reactions can be read off).  f may be NULL
 * for energy only. */
int dc_model_eval(const struct dc_model *m, const double *x, double *f,
                  struct dc_energy *e);

/* Assembles the Hessian over the free dofs of H (built for m->fixed). */
int dc_model_hessian(const struct dc_model *m, const double *x, struct dc_hess *H);

/* Largest |f_i| over free particles [N]; NaN if any force is not finite. */
double dc_model_residual(const struct dc_model *m, const double *f);

/* Largest distance |a_i - b_i| over free particles [mm] (a, b: 3n). */
double dc_model_max_distance(const struct dc_model *m, const double *a, const double *b);

#endif /* DCONE_MODEL_H */
