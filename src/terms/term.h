/* The energy-term interface.  A term is one source file src/terms/NAME.c
 * that defines one const struct dc_term_ops dc_term_NAME (a table of
 * function pointers, as CoMD's potentials and LAMMPS's styles); the list of
 * terms is DC_TERMS (dcone/terms.h) and the registry (terms/registry.c)
 * holds their tables in that order.  The model (model/model.h) binds every
 * registered term to its set-up (bind: the term's data, or NULL where the
 * set-up does not have it) and evaluates and assembles by walking the bound
 * list: nothing outside a term's file knows what the term computes.
 *
 * Every evaluation is over flat double[3n] arrays, pure (no globals, no
 * I/O, no allocation); forces are added (-dE/dx into f, never zeroed) and
 * Hessian blocks added into H.  A term's items (bonds, triplets,
 * particles, ...) are numbered 0 .. count - 1: on T threads thread id
 * evaluates the id-th contiguous share of each term's items into its own
 * force array (dc_model_eval), so the result depends on T only.
 *
 * A term that needs storage of its own (the self-contact's neighbour list)
 * has create and destroy hooks: its storage is made once per model
 * (dc_terms_create, which dc_model_terms_init calls) and given to bind in
 * src->state; prepare brings it up to date for the positions about to be
 * evaluated (the model calls it before each evaluation, on one thread);
 * the evaluations themselves read it only. */
#ifndef DCONE_TERMS_TERM_H
#define DCONE_TERMS_TERM_H

#include <stdio.h>

#include "terms/forces.h"
#include "linalg/hessian.h"
#include "dcone/sheet.h"
#include "dcone/terms.h"

/* What a term is built from: the set-up's sheet, its ring (NULL: no ring)
 * and the parameters it was made from (NULL: a model made of a sheet and a
 * ring alone, as the tests make).  A term that needs parameters of its own
 * reads them here (their keys in the parameter table, dcone/params.h) and
 * is off without them.  load: the support's load d [mm] where the model is
 * evaluated (the indenter's travel; the model's, set where the protocol
 * places the support), for a term whose data holds it (bind_store). */
struct dc_term_src {
	const struct dc_sheet *sheet;
	const struct dc_ring *ring;
	const struct dc_params *params;
	/* NULL, or DC_NTERMS: each term's storage by slot (NULL for a term
	 * without create); a term that needs storage is off without it */
	void *const *state;
	double load;
};

/* The bytes a bound term keeps of its own (bind_store). */
enum { DC_TERM_STORE = 64 };

/* Contact statistics of a term that has them (has_contact). */
struct dc_term_contact {
	int n_contact;         /* items in contact */
	double max_pen;        /* largest penetration [mm] */
};

/* What a term writes into the LAMMPS deck (src/lammps/lammps_export.c). */
enum dc_term_lammps_part {
	DC_TERM_LAMMPS_VARS,   /* its "variable NAME index VALUE" parameter lines */
	DC_TERM_LAMMPS_STYLE,  /* its styles and coefficients (system section) */
	DC_TERM_LAMMPS_FIX     /* its fixes, after the system section */
};

/* "variable NAME index VALUE   # comment" with aligned columns (the
 * deck's parameter lines). */
static inline void dc_term_lammps_var(FILE *f, const char *name, double v,
                                      const char *comment)
{
	char val[40];
	snprintf(val, sizeof val, "%.17g", v);
	fprintf(f, "variable %-13s index %-24s # %s\n", name, val, comment);
}

struct dc_term_ops {
	const char *name;      /* "stretch": its line of DC_TERMS (dcone/terms.h) */
	const char *legend;    /* "stretching": the energy figure's legend */
	const char *log_name;  /* "E_s": its energy in log.txt's step lines */
	const char *const *keys;  /* the parameter keys its data comes from
	                             (NULL-terminated) */
	/* Its data in the set-up (a pointer into src's sheet, ring or
	 * parameters, which outlive the model), or NULL: the term is not active
	 * there (the ring's contact without a ring). */
	const void *(*bind)(const struct dc_term_src *src);
	/* Optional (NULL: the data is bind's): where bind says the term is on,
	 * builds its data from src into store (DC_TERM_STORE bytes, the bound
	 * term's own, aligned for doubles) and returns it: data that holds the
	 * load (the indenter's travel), bound anew at each evaluation. */
	const void *(*bind_store)(const struct dc_term_src *src, void *store);
	/* The number of its items (n: the sheet's particles). */
	int (*count)(const void *data, int n);
	/* Energy of the items [lo, hi) and their forces added into f; c (if
	 * the term has_contact) gets those items' contact statistics. */
	double (*range)(const void *data, int lo, int hi, const double *restrict x,
	                double *restrict f, struct dc_term_contact *c);
	/* Energy of all items, no forces (c as range). */
	double (*energy)(const void *data, int n, const double *x, struct dc_term_contact *c);
	/* Adds its Hessian blocks of the free dofs into H, its parallel loops
	 * on nthreads threads. */
	void (*hessian)(const void *data, int n, const double *x, struct dc_hess *H,
	                int nthreads);
	/* Adds each particle's share of its energy into e[n]. */
	void (*per_particle)(const void *data, int n, const double *x, double *e);
	/* Snapshot columns (NULL: none): per-particle energy (e_NAME, from
	 * per_particle), and per-particle force magnitude (from particle_force,
	 * which sets |force of the term on particle i| into g[i]). */
	const char *snap_energy;
	const char *snap_force;
	void (*particle_force)(const void *data, int n, const double *x, double *g);
	int has_contact;       /* 1: range and energy fill the contact statistics */
	/* Optional projection of trial points (NULL: none).
	 * trial: xt = x + alpha p on the free particles (part[q], q < nfree, p by
	 * free index) has been set; moves the particles this term holds so that
	 * they follow its surface (ftol: the solver's force tolerance [N]).
	 * follow: xt is a predictor (x the last equilibrium); moves the free
	 * particles this term holds back to their state in x; returns how many
	 * it moved. */
	void (*trial)(const void *data, int nfree, const int *part, const double *x,
	              const double *p, double alpha, double ftol, double *xt);
	int (*follow)(const void *data, int n, const unsigned char *fixed, const double *x,
	              double *xt);
	/* Optional storage (NULL: none).  create: *state for src (where bind
	 * would have the term on; may leave it NULL: off), DC_OK or a code with
	 * err.  destroy: frees it.  prepare: brings it up to date for
	 * positions x (n particles; force: rebuilt from x whether or not it
	 * was still valid, so that what follows depends on x alone).  pairs:
	 * the pairs of particles its Hessian may couple at x beyond the bonds'
	 * and triplets' (prepared for x), each (ij[2t], ij[2t + 1]); in_contact
	 * 1: only those coupled at x itself, 0: every candidate of its storage.
	 * Returns their number and sets *ij (the storage's own array). */
	int (*create)(const struct dc_term_src *src, void **state, char *err);
	void (*destroy)(void *state);
	void (*prepare)(void *state, int n, const double *x, int force);
	int (*pairs)(void *state, const double *x, int in_contact, const int **ij);
	/* Optional (NULL: count DBL_EPSILON |energy|, the round-off of a sum of
	 * count items of one sign): a bound [mJ] on the round-off of its
	 * energy `energy` at x, from the magnitudes its items are computed
	 * from, which may far exceed the energy itself (the bending's
	 * kb (1 + cos theta), cos theta within a few DBL_EPSILON of -1). */
	double (*roundoff)(const void *data, int n, const double *x, double energy);
	/* The LAMMPS quantity that is its energy in the deck ("ebond"). */
	const char *lammps_energy;
	/* Writes its lines of each part of the LAMMPS deck (NULL: none; the
	 * deck's writer checks the stream). */
	void (*lammps)(const void *data, enum dc_term_lammps_part part, FILE *f);
	/* Optional (NULL: none): the fixed atoms the term adds to the LAMMPS
	 * data file (type 3: the ring's particles); returns their number and
	 * sets c to the position of atom j [mm] where 0 <= j < that number. */
	int (*lammps_atoms)(const void *data, int j, double c[3]);
	/* Optional (NULL: none): another implementation of the same slot (its
	 * name, columns, legend and log name), bound where this one's bind
	 * says off (the ring's particles beside its torus; dc_terms_bind). */
	const struct dc_term_ops *alt;
};

/* A term bound to a set-up: what the model's list holds. */
struct dc_term {
	const struct dc_term_ops *ops;
	const void *data;
	int slot;              /* its index in DC_TERMS (dc_energy.term[slot]) */
	double store[DC_TERM_STORE / sizeof(double)];  /* bind_store's data */
};

/* Each term's table, defined in its own file. */
#define DC_TERM_DECL_(name, title) extern const struct dc_term_ops dc_term_##name;
DC_TERMS(DC_TERM_DECL_)
#undef DC_TERM_DECL_

/* The alternatives of a slot (dc_term_ops.alt), not in DC_TERMS: the
 * ring's particles (terms/ring_particles.c), the contact slot's where
 * ring_model = particles. */
extern const struct dc_term_ops dc_term_ring_particles;

/* The registered terms, in DC_TERMS order (terms/registry.c). */
extern const struct dc_term_ops *const dc_term_registry[DC_NTERMS];

/* The registered term called name, or NULL. */
const struct dc_term_ops *dc_term_find(const char *name);

/* Binds every registered term to src: the active ones into t (up to
 * DC_NTERMS), in registry order; returns their number. */
int dc_terms_bind(const struct dc_term_src *src, struct dc_term *t);

/* Each registered term's storage for src (state[DC_NTERMS], by slot; NULL
 * for a term without create or off there).  On failure nothing is left
 * allocated. */
int dc_terms_create(const struct dc_term_src *src, void **state, char *err);
void dc_terms_destroy(void **state);
/* Every term's prepare (terms with storage) for positions x. */
void dc_terms_prepare(void *const *state, int n, const double *x, int force);

#endif /* DCONE_TERMS_TERM_H */
