/* Named columns (struct dc_column), shared by steps.csv and snapshots. */
#include "io/column.h"

int dc_column_name_ok(const char *name)
{
	if (!name || !*name)
		return 0;
	for (const char *s = name; *s; s++)
		if (*s == ',' || *s == '"' || *s == '\'' || (unsigned char)*s <= ' ' ||
		    *s == 0x7f)
			return 0;
	return 1;
}
