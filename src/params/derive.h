/* Inside the parameter layer: the rows of the table by name, and the one
 * declaration of each "auto" value (what it means, the keys it reads, the
 * function that derives it, when).  params.c applies them
 * (dc_params_resolve); src/params/derive.c declares them. */
#ifndef DCONE_PARAMS_DERIVE_H
#define DCONE_PARAMS_DERIVE_H

#include "dcone/params.h"

/* DC_ROW_<key>: the row of key in the table, its place in
 * dcone/params_list.h (so a misspelt key does not compile). */
enum dc_param_row {
#define X(kind, key, unit, dflt, rule, names, description) DC_ROW_##key,
#include "dcone/params_list.h"
#undef X
	DC_ROW_COUNT
};
_Static_assert((int)DC_ROW_COUNT <= (int)DC_PARAMS_MAX, "raise DC_PARAMS_MAX");

/* When dc_params_resolve derives a value: the rules between keys read some
 * auto values, which must be derived before them. */
enum dc_derive_stage {
	DC_DERIVE_SIZES,   /* before the rules between sizes (R_c < R_r < R_p, q0) */
	DC_DERIVE_REACH,   /* before the rules on the contact reach */
	DC_DERIVE_LAST,    /* after every rule between keys */
	DC_DERIVE_DAMPED   /* for protocol = damped alone (dc_params_resolve_damped):
	                      for another protocol the key stays unresolved */
};

enum { DC_DERIVE_READS_MAX = 8 };

/* The auto value of one key. */
struct dc_derivation {
	int row;               /* the key it fills, DC_ROW_<key> */
	const char *text;      /* what auto means, as shown: "auto: 10 h" */
	int reads[DC_DERIVE_READS_MAX];  /* the keys value() reads (an error names
	                                    them, their values and sources) */
	int n_reads;
	enum dc_derive_stage stage;
	/* the value, from p with every key it reads resolved */
	double (*value)(const struct dc_params *p);
	/* NULL: always derived; else derived only where it returns 1, and the
	   key keeps 0 (its rule must allow 0) elsewhere */
	int (*applies)(const struct dc_params *p);
};

/* The derivations, in the order dc_params_resolve applies them within a
 * stage. */
int dc_derivation_count(void);
const struct dc_derivation *dc_derivation_get(int k);
/* The derivation of row, or NULL if its key has no auto value. */
const struct dc_derivation *dc_derivation_of(int row);

#endif /* DCONE_PARAMS_DERIVE_H */
