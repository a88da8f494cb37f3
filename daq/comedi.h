/*
 * comedi.h - what the comedi backend offers beyond the device interface:
 * a description of a board for `aerodaq devices` (so a user can write a
 * rig file) and a bare read loop used as the benchmark ceiling.
 *
 * The backend itself is daq_comedi_ops (daq/backend.h), chosen by the
 * URI "comedi:/dev/comediN[?buffer_kb=N]"; an open device describes its
 * board the same way through daq_describe. Only daq/comedi.c includes
 * comedilib.h.
 */
#ifndef DAQ_COMEDI_H
#define DAQ_COMEDI_H

#include <stdint.h>

#include <cJSON.h>

#include "common/err.h"

/*
 * Describes the board behind path ("/dev/comedi0", optionally with the
 * URI query "?buffer_kb=..", which is ignored here) as a JSON object:
 *
 *   { "path", "board", "driver", "version",
 *     "subdevices": [ { "index", "type" ("ai","ao","dio",...), "flags": [..],
 *        "n_channels", "maxdata", "maxdata_per_channel" (bool),
 *        "ranges": [ {"index","min","max","unit"} ],   (channel 0's)
 *        "ranges_per_channel" (bool),
 *        "aref": ["ground","common","diff","other"],
 *        "sample_bytes" (2 sampl_t, 4 lsampl_t),
 *        "streaming": { "read" (SDF_CMD_READ), "write" (SDF_CMD_WRITE),
 *            "min_scan_period_ns_1ch", "max_rate_hz_1ch",
 *            "min_scan_period_ns_all", "max_rate_hz_all",
 *            "buffer_bytes", "max_buffer_bytes" } (only if it streams) } ] }
 *
 * The streaming limits come from comedi_get_cmd_generic_timed with a
 * 1 ns request, adjusted by comedi_command_test (the driver raises it to
 * its fastest). Caller owns *out (cJSON_Delete).
 */
int daq_comedi_describe(const char *path, cJSON **out, struct ad_error *err);

/*
 * The benchmark ceiling: streams n_channels channels (0..n-1, range 0) of
 * the board's streaming AI subdevice at rate_hz for n_scans scans with a
 * bare read() loop (no conversion, no file), returning the scans actually
 * received and whether the kernel buffer overran. The kernel buffer holds
 * 1 s of data. uri is "comedi:/dev/comediN"; any other is AD_ERR_ARG.
 */
int daq_comedi_bare_read(const char *uri, unsigned n_channels, double rate_hz,
			 uint64_t n_scans, uint64_t *scans_read, int *overrun,
			 double *actual_rate_hz, struct ad_error *err);

#endif
