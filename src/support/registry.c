/* The supports a run can name: one line each. */
#include <stdio.h>
#include <string.h>

#include "core/lookup.h"
#include "support/support.h"

/* Every support, by the name of its ops table dc_support_NAME (src/support/NAME.c);
 * the parameter `support` names it (its names: src/params/params.c). */
#define DC_SUPPORTS(X) \
	X(clamp) \
	X(pin) \
	X(indent)

#define DECLARE(name) extern const struct dc_support_ops dc_support_##name;
#define LIST(name) &dc_support_##name,
DC_SUPPORTS(DECLARE)
static const struct dc_support_ops *const supports[] = { DC_SUPPORTS(LIST) };
enum { NSUPPORT = sizeof supports / sizeof supports[0] };

static const char *name_of(int i) { return supports[i]->name; }

const struct dc_support_ops *dc_support_find(const char *name, char *err)
{
	int i = dc_lookup("support", name, NSUPPORT, name_of, err);
	return i < 0 ? NULL : supports[i];
}

int dc_support_init(struct dc_support *s, const char *name, const struct dc_sheet *sheet,
                    const double off[2], const struct dc_params *p, char *err)
{
	memset(s, 0, sizeof *s);
	const struct dc_support_ops *ops = dc_support_find(name, err);
	if (!ops)
		return DC_EINVAL;
	s->ops = ops;
	s->sheet = sheet;
	s->off[0] = off[0];
	s->off[1] = off[1];
	int rc = ops->init(s, p, err);
	if (rc != DC_OK) {
		s->ops = NULL;
		return rc;
	}
	for (int i = 0; i < sheet->n; i++)
		s->n_fixed += s->fixed[i] != 0;
	return DC_OK;
}

int dc_support_init_of(struct dc_support *s, const struct dc_params *p, const struct dc_sheet *sheet,
                       const double off[2], char *err)
{
	char name[64];   /* the value's name (an out-of-range value: its number) */
	dc_params_format_value(p, dc_params_index("support"), name, sizeof name);
	return dc_support_init(s, name, sheet, off, p, err);
}

void dc_support_free(struct dc_support *s)
{
	if (s->ops && s->ops->release)
		s->ops->release(s);
	memset(s, 0, sizeof *s);
}
