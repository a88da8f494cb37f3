/*
 * wiring.c - rig wiring to device requests, and the channel metadata a
 * recording carries so that it can be replayed and analysed without the rig.
 */
#include "daq/wiring.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/format/runfile.h"

_Static_assert((int)RIG_AREF_GROUND == (int)DAQ_AREF_GROUND &&
		       (int)RIG_AREF_COMMON == (int)DAQ_AREF_COMMON &&
		       (int)RIG_AREF_DIFF == (int)DAQ_AREF_DIFF &&
		       (int)RIG_AREF_OTHER == (int)DAQ_AREF_OTHER,
	       "rig and device reference orders agree");

struct daq_channel_req daq_req_of_channel(const struct rig_channel *ch)
{
	return (struct daq_channel_req){ ch->name, ch->subdevice, ch->channel, ch->range,
					 (enum daq_aref)ch->aref };
}

struct daq_channel_req daq_req_of_address(const struct rig_address *a, const char *name)
{
	return (struct daq_channel_req){ name, a->subdevice, a->channel, a->range,
					 (enum daq_aref)a->aref };
}

struct daq_output_req daq_req_of_output(const struct rig_output *o)
{
	return (struct daq_output_req){ o->subdevice, o->channel, o->analog, o->on_value,
					o->range };
}

/* The shortest %g text that reads back as exactly x (15, 16 or 17 digits). */
static const char *exact_text(double x, char *buf, size_t size)
{
	for (int digits = 15; digits <= 17; digits++) {
		snprintf(buf, size, "%.*g", digits, x);
		if (strtod(buf, NULL) == x)
			break;
	}
	return buf;
}

/* "c0 c1 ..." with round-trip precision. */
static void poly_text(const double *c, unsigned order, char *buf, size_t size)
{
	size_t len = 0;
	char num[32];
	buf[0] = '\0';
	for (unsigned i = 0; i <= order && len < size; i++)
		len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? " " : "",
					exact_text(c[i], num, sizeof(num)));
}

int daq_meta_channel(struct runfile_writer *w, const struct rig_channel *rc,
			 const struct daq_channel_info *info, const char *column,
			 const char *raw_column)
{
	char key[128], poly[512], num[32];
	const char *n = rc->name;
	int rc2 = 0;

#define META(k, ...)                                                        \
	do {                                                                \
		snprintf(key, sizeof(key), "channel.%s.%s", n, k);           \
		if (!rc2)                                                   \
			rc2 = runfile_meta(w, key, __VA_ARGS__);            \
	} while (0)

	if (!n[0] || strpbrk(n, ": \t.#"))
		return AD_ERR_ARG;
	META("quantity", "%s", rc->quantity);
	META("unit", "%s", rc->unit);
	if (column)
		META("column", "%s", column);
	if (raw_column)
		META("raw_column", "%s", raw_column);
	META("subdevice", "%d", rc->subdevice);
	META("channel", "%d", rc->channel);
	META("range", "%d", rc->range);
	META("aref", "%s", rig_aref_name(rc->aref));
	if (info) {
		META("maxdata", "%u", (unsigned)info->maxdata);
		META("range_min", "%s", exact_text(info->range_min, num, sizeof(num)));
		META("range_max", "%s", exact_text(info->range_max, num, sizeof(num)));
		META("range_unit", "%s", info->range_unit);
		META("conversion_order", "%u", info->conv.order);
		META("conversion_origin", "%s", exact_text(info->conv.origin, num, sizeof(num)));
		poly_text(info->conv.coef, info->conv.order < 4 ? info->conv.order : 3,
			  poly, sizeof(poly));
		META("conversion_coef", "%s", poly);
		META("conv_source", "%s", info->conv_source[0] ? info->conv_source : "linear");
	}
	poly_text(rc->cal_poly, rc->cal_order < RIG_MAX_POLY ? rc->cal_order : RIG_MAX_POLY - 1,
		  poly, sizeof(poly));
	META("calibration", "%s", poly);
	if (rc->cal_date[0])
		META("cal_date", "%s", rc->cal_date);
	META("cal_uncertainty", "%s", exact_text(rc->cal_uncertainty, num, sizeof(num)));
	if (rc->role != RIG_ROLE_NONE)
		META("role", "%s", rig_role_name(rc->role));
	if (strcmp(rc->quantity, "pressure") == 0)
		META("pressure_reference", "%s", rig_pressure_reference_name(rc->pressure_reference));
#undef META
	return rc2;
}
