/* Lookup by name in a registry (supports, protocols): one message for a
 * name that is not there. */
#ifndef DCONE_CORE_LOOKUP_H
#define DCONE_CORE_LOOKUP_H

/* Index i < n with name_of(i) equal to name, or -1 with err (DC_ERRLEN)
 * "KIND 'NAME' is unknown: it is one of A, B". */
int dc_lookup(const char *kind, const char *name, int n, const char *(*name_of)(int i),
              char *err);

#endif /* DCONE_CORE_LOOKUP_H */
