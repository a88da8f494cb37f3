/*
 * wiring.h - the rig file's wiring (common/format/rig.h) as device
 * requests (daq/device.h): the one place where a rig channel, the
 * igniter's continuity sense and its output become what a backend opens.
 */
#ifndef DAQ_WIRING_H
#define DAQ_WIRING_H

#include "common/format/rig.h"
#include "daq/device.h"

/* The request for a rig channel; req.name points into ch (ch must outlive it). */
struct daq_channel_req daq_req_of_channel(const struct rig_channel *ch);
/* The request for an analog input at a, named name in messages (a static string). */
struct daq_channel_req daq_req_of_address(const struct rig_address *a, const char *name);
struct daq_output_req daq_req_of_output(const struct rig_output *o);

/*
 * Writes the run-file metadata of one recorded channel (docs/runfile.md,
 * "Channel metadata"): the rig channel's wiring and calibration and the
 * device's conversion facts. column / raw_column are the physical and raw
 * column names (raw_column NULL if none). Call once per channel, in scan
 * order, before runfile_begin_data. Returns 0 or AD_ERR_ARG.
 */
struct runfile_writer;
int daq_meta_channel(struct runfile_writer *w, const struct rig_channel *rc,
		     const struct daq_channel_info *info, const char *column,
		     const char *raw_column);

#endif
