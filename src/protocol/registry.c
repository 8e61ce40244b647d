/* The protocols a run can name: one line each. */
#include <stdio.h>
#include <string.h>

#include "core/lookup.h"
#include "dcone/params.h"
#include "protocol/protocol.h"

/* Every protocol, by the name of its ops table dc_protocol_NAME
 * (src/protocol/NAME.c); the parameter `protocol` names it. */
#define DC_PROTOCOLS(X) \
	X(quasistatic)  \
	X(damped)       \
	X(continuation)

#define DECLARE(name) extern const struct dc_protocol_ops dc_protocol_##name;
#define LIST(name) &dc_protocol_##name,
DC_PROTOCOLS(DECLARE)
static const struct dc_protocol_ops *const protocols[] = { DC_PROTOCOLS(LIST) };
enum { NPROTOCOL = sizeof protocols / sizeof protocols[0] };

static const char *name_of(int i) { return protocols[i]->name; }

const struct dc_protocol_ops *dc_protocol_find(const char *name, char *err)
{
	int i = dc_lookup("protocol", name, NPROTOCOL, name_of, err);
	return i < 0 ? NULL : protocols[i];
}

const struct dc_protocol_ops *dc_protocol_of(const struct dc_params *p, char *err)
{
	char name[64];   /* the value's name (an out-of-range value: its number) */
	dc_params_format_value(p, dc_params_index("protocol"), name, sizeof name);
	return dc_protocol_find(name, err);
}
