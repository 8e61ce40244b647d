/* The model's energy terms, one line each:  X(NAME, TITLE)  is the term
 * defined in its own file as dc_term_NAME (src/terms/term.h), in this
 * order everywhere: dc_energy's field NAME, struct dc_step's E_NAME and
 * steps.csv's column E_NAME (TITLE: its description), the log, the energy
 * figure.  Adding a line adds a column to steps.csv (and so changes the
 * checkpoint's row signature: older checkpoints are refused, with a message
 * that names the columns). */
#ifndef DCONE_TERMS_H
#define DCONE_TERMS_H

#define DC_TERMS(X) \
	X(stretch, "stretching energy") \
	X(bend, "bending energy") \
	X(contact, "ring contact energy") \
	X(self, "self-contact energy") \
	X(indenter, "indenter contact energy")

enum {
#define DC_TERM_SLOT_(name, title) DC_TERM_##name,
	DC_TERMS(DC_TERM_SLOT_)
#undef DC_TERM_SLOT_
	DC_NTERMS
};

#endif /* DCONE_TERMS_H */
