/* The model a minimizer sees: the energy terms of DC_TERMS (dcone/terms.h)
 * bound to a set-up (the sheet and an optional ring: a term the set-up does
 * not have is left out), an optional external force, and the set of
 * constrained particles.
 *   E(x) = sum over the terms of E_term + E_gauge - f_ext . x
 * (today E_stretch + E_bend + E_contact; E_gauge: the gauge of the
 * support's rigid modes, support/gauge.h, where it has any).
 */
#ifndef DCONE_MODEL_H
#define DCONE_MODEL_H

#include "terms/forces.h"
#include "terms/term.h"
#include "linalg/hessian.h"
#include "dcone/sheet.h"
#include "dcone/terms.h"

struct dc_energy {
	/* each term's energy [mJ], by DC_TERMS slot (0 for a term the model
	 * does not have): term[DC_TERM_bend] is bend */
	union {
		double term[DC_NTERMS];
		struct {
#define DC_ENERGY_FIELD_(name, title) double name;
			DC_TERMS(DC_ENERGY_FIELD_)
#undef DC_ENERGY_FIELD_
		};
	};
	double external;  /* -f_ext . x [mJ] */
	double gauge;     /* E_gauge [mJ] (support/gauge.h) */
	double total;
	/* from the terms that have contact statistics, all together: */
	int n_contact;    /* particles in contact */
	double max_pen;   /* largest penetration [mm] */
	/* and each one's, by DC_TERMS slot (zero for the others) */
	struct dc_term_contact touch[DC_NTERMS];
};

struct dc_params;
struct dc_gauge;

struct dc_model {
	const struct dc_sheet *sheet;
	const struct dc_ring *ring;     /* NULL: no ring */
	const struct dc_params *params; /* NULL: terms that need parameters
	                                   beyond the sheet and ring are off */
	const double *f_ext;            /* NULL or 3n external forces [N] */
	const struct dc_gauge *gauge;   /* NULL or the gauge of the support's
	                                   rigid modes (support/gauge.h) */
	double load;                    /* the support's load d [mm] (the
	                                   indenter's travel), set where the
	                                   protocol places the support */
	const unsigned char *fixed;     /* n: constrained particles */
	int nthreads;                   /* 0: OpenMP default */
	/* Forces on more than one thread: each thread but the first adds its
	 * share of the terms into its own 3n array of fbuf, summed into f at
	 * the end (dc_model_threads_init allocates them; NULL: one thread). */
	double *fbuf;
	int nbuf;                       /* number of 3n arrays in fbuf */
	/* Each term's storage, by DC_TERMS slot (terms/term.h: the
	 * self-contact's neighbour list), made by dc_model_terms_init (all
	 * NULL: terms that need storage are off).  A copy of the model shares
	 * them; one evaluation at a time. */
	void *state[DC_NTERMS];
};

/* The storage of the terms that have it, for m's sheet, ring and
 * parameters; dc_model_terms_free frees it. */
int dc_model_terms_init(struct dc_model *m, char *err);
void dc_model_terms_free(struct dc_model *m);

/* The Hessian's pattern for m at x: 1 if H's pattern (built for m->fixed)
 * holds every pair the terms couple at x (the self-contact's pairs in
 * contact), else 0.  dc_model_pattern_pairs: the pairs to build a pattern
 * for x with (every candidate of the terms' storage, rebuilt from x when
 * force), beyond the bonds' and triplets' (dc_hess_build_pairs): their
 * number, and *ij (the model's to free()) or NULL for none; -1 out of
 * memory. */
int dc_model_pattern_holds(const struct dc_model *m, const double *x, const struct dc_hess *H);
int dc_model_pattern_pairs(const struct dc_model *m, const double *x, int force, int **ij);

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

/* The threads m's parallel regions use (m->nthreads, or OpenMP's default
 * for 0; 1 without OpenMP). */
int dc_model_threads(const struct dc_model *m);

/* Trial points: xt = x + alpha p on the free particles of H (p by free
 * index) has been set; each term's projection (the ring's lip) then moves
 * the particles it holds (ftol: the solver's force tolerance [N]). */
void dc_model_trial(const struct dc_model *m, const struct dc_hess *H, const double *x,
                    const double *p, double alpha, double ftol, double *xt);
/* A predictor xt from the equilibrium x: each term puts back the free
 * particles it holds in x (the ring: their penetration).  Returns the
 * number of particles moved. */
int dc_model_follow(const struct dc_model *m, const double *x, double *xt);

/* Assembles the Hessian over the free dofs of H (built for m->fixed). */
int dc_model_hessian(const struct dc_model *m, const double *x, struct dc_hess *H);

/* A bound [mJ] on the round-off of e->total, the energy dc_model_eval gave
 * at x: each term's (its roundoff, terms/term.h), the external work's
 * (3n DBL_EPSILON sum |f_ext,i x_i|) and the gauge's.  Two energies closer
 * than the sum of their bounds cannot be told apart. */
double dc_model_roundoff(const struct dc_model *m, const double *x, const struct dc_energy *e);

/* Largest |f_i| over free particles [N]; NaN if any force is not finite. */
double dc_model_residual(const struct dc_model *m, const double *f);

/* Largest distance |a_i - b_i| over free particles [mm] (a, b: 3n). */
double dc_model_max_distance(const struct dc_model *m, const double *a, const double *b);

#endif /* DCONE_MODEL_H */
