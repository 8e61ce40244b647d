/* Lookup by name in a registry (lookup.h). */
#include <stdio.h>
#include <string.h>

#include "core/lookup.h"
#include "dcone/dcone.h"

int dc_lookup(const char *kind, const char *name, int n, const char *(*name_of)(int i),
              char *err)
{
	char known[256] = "";
	for (int i = 0; i < n; i++) {
		if (strcmp(name_of(i), name) == 0)
			return i;
		size_t len = strlen(known);
		snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", name_of(i));
	}
	snprintf(err, DC_ERRLEN, "%s '%.100s' is unknown: it is one of %s", kind, name, known);
	return -1;
}
