/*
 * wiring.c - rig wiring to device requests, and the channel metadata a
 * recording carries so that it can be replayed and analysed without the rig.
 */
#include "daq/wiring.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/format/runfile.h"
#include "common/util.h"

_Static_assert(RIG_MAX_POLY == RUNFILE_CAL_MAX, "a rig's calibration fits the run file's");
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

/*
 * The run file's description of a recorded channel (common/format/runfile.h)
 * from what the rig says about it and what the device reported.
 */
static void channel_description(struct runfile_channel *d, const struct rig_channel *rc,
				const struct daq_channel_info *info, const char *column,
				const char *raw_column)
{
	memset(d, 0, sizeof(*d));
	ad_strlcpy(d->name, rc->name, sizeof(d->name));
	ad_strlcpy(d->quantity, rc->quantity, sizeof(d->quantity));
	ad_strlcpy(d->unit, rc->unit, sizeof(d->unit));
	d->have = RUNFILE_HAVE_QUANTITY | RUNFILE_HAVE_UNIT | RUNFILE_HAVE_WIRING |
		  RUNFILE_HAVE_CALIBRATION | RUNFILE_HAVE_CAL_UNCERTAINTY;
	if (column) {
		ad_strlcpy(d->column, column, sizeof(d->column));
		d->have |= RUNFILE_HAVE_COLUMN;
	}
	if (raw_column) {
		ad_strlcpy(d->raw_column, raw_column, sizeof(d->raw_column));
		d->have |= RUNFILE_HAVE_RAW_COLUMN;
	}
	d->subdevice = rc->subdevice;
	d->channel = rc->channel;
	d->range = rc->range;
	ad_strlcpy(d->aref, rig_aref_name(rc->aref), sizeof(d->aref));
	if (info) {
		unsigned order = info->conv.order < RUNFILE_CONV_MAX ? info->conv.order
								     : RUNFILE_CONV_MAX - 1;
		d->have |= RUNFILE_HAVE_DEVICE;
		d->maxdata = info->maxdata;
		d->range_min = info->range_min;
		d->range_max = info->range_max;
		ad_strlcpy(d->range_unit, info->range_unit, sizeof(d->range_unit));
		d->conversion_order = order;
		d->conversion_origin = info->conv.origin;
		d->n_conversion_coef = order + 1;
		memcpy(d->conversion_coef, info->conv.coef, (order + 1) * sizeof(double));
		ad_strlcpy(d->conv_source, info->conv_source[0] ? info->conv_source : "linear",
			   sizeof(d->conv_source));
	}
	d->n_calibration = (rc->cal_order < RIG_MAX_POLY ? rc->cal_order : RIG_MAX_POLY - 1) + 1;
	memcpy(d->calibration, rc->cal_poly, d->n_calibration * sizeof(double));
	if (rc->cal_date[0]) {
		ad_strlcpy(d->cal_date, rc->cal_date, sizeof(d->cal_date));
		d->have |= RUNFILE_HAVE_CAL_DATE;
	}
	d->cal_uncertainty = rc->cal_uncertainty;
	/* what the analysis takes it for (docs/custom-motors.md) */
	if (rc->role != RIG_ROLE_NONE) {
		ad_strlcpy(d->role, rig_role_name(rc->role), sizeof(d->role));
		d->have |= RUNFILE_HAVE_ROLE;
	}
	if (strcmp(rc->quantity, "pressure") == 0) {
		ad_strlcpy(d->pressure_reference,
			   rig_pressure_reference_name(rc->pressure_reference),
			   sizeof(d->pressure_reference));
		d->have |= RUNFILE_HAVE_PRESSURE_REFERENCE;
	}
}

int daq_meta_channel(struct runfile_writer *w, const struct rig_channel *rc,
		     const struct daq_channel_info *info, const char *column,
		     const char *raw_column)
{
	struct runfile_channel d;

	channel_description(&d, rc, info, column, raw_column);
	return runfile_write_channel(w, &d, NULL);
}
