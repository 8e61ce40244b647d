/* The registry of energy terms: the tables of DC_TERMS (dcone/terms.h), in
 * its order. */
#include <string.h>

#include "dcone/dcone.h"

#include "terms/term.h"

#define TERM_ENTRY(name, title) &dc_term_##name,
const struct dc_term_ops *const dc_term_registry[DC_NTERMS] = { DC_TERMS(TERM_ENTRY) };
#undef TERM_ENTRY

const struct dc_term_ops *dc_term_find(const char *name)
{
	for (int k = 0; k < DC_NTERMS; k++)
		if (name && strcmp(dc_term_registry[k]->name, name) == 0)
			return dc_term_registry[k];
	return NULL;
}

int dc_terms_bind(const struct dc_term_src *src, struct dc_term *t)
{
	int nt = 0;
	for (int k = 0; k < DC_NTERMS; k++) {
		const struct dc_term_ops *o = dc_term_registry[k];
		const void *data = o->bind(src);
		while (!data && o->alt) {
			o = o->alt;
			data = o->bind(src);
		}
		if (!data)
			continue;
		t[nt] = (struct dc_term){ o, data, k, { 0 } };
		if (o->bind_store)
			t[nt].data = o->bind_store(src, t[nt].store);
		nt++;
	}
	return nt;
}

int dc_terms_create(const struct dc_term_src *src, void **state, char *err)
{
	for (int k = 0; k < DC_NTERMS; k++)
		state[k] = NULL;
	for (int k = 0; k < DC_NTERMS; k++) {
		const struct dc_term_ops *o = dc_term_registry[k];
		if (!o->create)
			continue;
		const int rc = o->create(src, &state[k], err);
		if (rc != DC_OK) {
			dc_terms_destroy(state);
			return rc;
		}
	}
	return DC_OK;
}

void dc_terms_destroy(void **state)
{
	for (int k = 0; k < DC_NTERMS; k++) {
		if (state[k])
			dc_term_registry[k]->destroy(state[k]);
		state[k] = NULL;
	}
}

void dc_terms_prepare(void *const *state, int n, const double *x, int force)
{
	for (int k = 0; state && k < DC_NTERMS; k++)
		if (state[k])
			dc_term_registry[k]->prepare(state[k], n, x, force);
}
