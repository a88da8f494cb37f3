/*
 * device.h - one acquisition API over every backend (libiio habit):
 * the backend is chosen only by the URI prefix.
 *
 *   sim:stand?motor=fixtures/motors/AeroTech_F32.eng&seed=1&speed=max
 *   sim:balance?airspeed_mps=15&seed=2
 *   replay:runs/fire-001.csv?speed=max
 *   comedi:/dev/comedi0
 *
 * The interface carries what Comedi gives: raw integer counts per
 * channel with maxdata, a range and the device's own conversion to range
 * units (volts), a fixed scan rate, multi-channel scans interleaved
 * scan-major. The rig's calibration (common/format/rig.h) then takes range units
 * to the physical quantity.
 *
 * Lifecycle (comedilib's demo/cmd.c order, see docs/device.md):
 *   daq_open -> daq_stream_configure (rate may be adjusted) ->
 *   daq_stream_start -> daq_stream_read ... -> daq_stream_stop -> daq_close
 */
#ifndef DAQ_DEVICE_H
#define DAQ_DEVICE_H

#include <stddef.h>
#include <stdint.h>

#include <cJSON.h>

#include "common/err.h"

struct daq_device;	/* opaque; defined by daq/device.c */

enum daq_aref {
	DAQ_AREF_GROUND = 0,	/* comedi AREF_GROUND */
	DAQ_AREF_COMMON,	/* AREF_COMMON */
	DAQ_AREF_DIFF,		/* AREF_DIFF */
	DAQ_AREF_OTHER,		/* AREF_OTHER */
};

/* One channel of the scan the caller asks for. */
struct daq_channel_req {
	const char *name;	/* rig channel name, for messages ("thrust") */
	int subdevice;		/* -1: the backend's streaming AI subdevice */
	int channel;
	int range;		/* range index */
	enum daq_aref aref;
};

/*
 * The device's conversion of raw counts to range units for one channel:
 * value = sum_{i<=order} coef[i] * (raw - origin)^i  (comedi_polynomial_t).
 * A plain linear range has order 1, origin 0, coef = {min, (max-min)/maxdata}.
 */
struct daq_conversion {
	unsigned order;
	double coef[4];
	double origin;
};

/* What the device reports for a configured channel. */
struct daq_channel_info {
	uint32_t maxdata;		/* raw counts run 0..maxdata */
	double range_min, range_max;	/* in range_unit */
	char range_unit[8];		/* "V", "mA", "" (none) */
	struct daq_conversion conv;	/* raw -> range units */
	char conv_source[16];		/* "linear", "softcal", "hardcal" */
};

struct daq_stream_config {
	double rate_hz;		/* requested scan rate */
	size_t n_channels;
	const struct daq_channel_req *channels;
	uint64_t n_scans;	/* 0: continuous until daq_stream_stop */
	size_t buffer_bytes;	/* 0: backend default (>= 1 s of data) */
};

/* Output line the igniter relay hangs on (docs/hardware.md, the firing line). */
struct daq_output_req {
	int subdevice;		/* -1: the backend's first DIO (or AO) subdevice */
	int channel;
	int analog;		/* 0: digital line, 1: analog output */
	double on_value;	/* AO volts when on (analog only) */
	int range;		/* AO range index (analog only) */
};

/*
 * What a device can do beyond streaming (libiio describes a context by
 * its attributes; here a backend says it with these bits, so that no
 * caller needs to know which backend it talks to). Each names the calls
 * it guards: on a device without it they return AD_ERR_UNSUPPORTED.
 */
enum daq_cap {
	DAQ_CAP_SIM_FIRE = 1u << 0,	/* daq_fire: a simulated launch controller lights a motor */
	DAQ_CAP_SIM_LOAD = 1u << 1,	/* daq_sim_set_load_kg: a simulated static load */
	DAQ_CAP_OUTPUT = 1u << 2,	/* daq_output_*: an output line for the igniter relay */
	DAQ_CAP_READ_SINGLE = 1u << 3,	/* daq_read_single: software-timed single readings */
	/*
	 * A simulator: no output of it energises anything physical, so a
	 * command may skip a confirmation that protects people (fire --yes).
	 */
	DAQ_CAP_SIMULATED = 1u << 4,
};

/*
 * Opens the device named by uri. Errors (unknown scheme, bad option,
 * missing file or device node, permission) are described in err.
 */
int daq_open(const char *uri, struct daq_device **out, struct ad_error *err);
/* Stops a running stream, drives any configured output low, frees. NULL ok. */
void daq_close(struct daq_device *dev);

const char *daq_uri(const struct daq_device *dev);
/* The backend's name for messages and run-file metadata ("sim", "replay", "comedi"). */
const char *daq_backend(const struct daq_device *dev);
/* Board/driver description for run-file metadata ("comedi_test", "sim stand"). */
const char *daq_board_name(const struct daq_device *dev);

/* The enum daq_cap bits this open device has. */
unsigned daq_caps(const struct daq_device *dev);
static inline int daq_can(const struct daq_device *dev, enum daq_cap cap)
{
	return (daq_caps(dev) & (unsigned)cap) != 0;
}
/*
 * The bits every device a URI can name has, known from its scheme
 * without opening anything (a command refuses an option before it
 * touches hardware); 0 for an unknown scheme. An open device may have
 * more (daq_caps: a sim:stand with a motor can fire it).
 */
unsigned daq_uri_caps(const char *uri);

/*
 * The device describing itself for `aerodaq devices` (as libiio's
 * iio_context_get_xml): a JSON object, caller frees with cJSON_Delete.
 * Every backend gives "uri", "backend", "board" and "subdevices", each
 * { "index", "type" ("ai", "ao", "dio", "do", ...), "n_channels", and for
 * inputs and outputs "maxdata" and "ranges": [ {"index","min","max","unit"} ] };
 * a backend with fixed channels adds "channels": [ {"channel", "name",
 * "maxdata", "range_min", "range_max", "unit", "conversion"} ], the
 * comedi backend the driver and the streaming limits (daq/comedi.h).
 */
int daq_describe(struct daq_device *dev, cJSON **out, struct ad_error *err);

/*
 * Sets up a streaming acquisition. The backend may adjust the rate
 * (comedi_command_test); read the adjusted one with daq_rate_hz().
 * Channel/range/subdevice errors name the channel (req->name).
 */
int daq_stream_configure(struct daq_device *dev,
			 const struct daq_stream_config *cfg,
			 struct ad_error *err);
double daq_rate_hz(const struct daq_device *dev);
size_t daq_n_channels(const struct daq_device *dev);
/* Conversion facts of configured channel idx (0-based, scan order). */
int daq_channel_info(const struct daq_device *dev, size_t idx,
		     struct daq_channel_info *info);

int daq_stream_start(struct daq_device *dev, struct ad_error *err);
/*
 * Reads up to max_scans whole scans of raw counts into buf
 * (n_channels values per scan, scan-major), waiting at most timeout_ms
 * (-1 forever). Returns the number of scans (> 0); 0 when a counted
 * acquisition or a replayed file has ended; AD_ERR_AGAIN if nothing came
 * within the timeout; AD_ERR_OVERRUN when the device lost data (every
 * scan before the loss has been returned by earlier calls); other
 * negative codes on failure.
 */
long daq_stream_read(struct daq_device *dev, uint32_t *buf, size_t max_scans,
		     int timeout_ms, struct ad_error *err);
/* Stops the stream (comedi_cancel). Safe to call twice. */
int daq_stream_stop(struct daq_device *dev);

/*
 * The simulated launch controller's fire command (DAQ_CAP_SIM_FIRE): the
 * motor ignites after the sim's igniter delay. The scan index at which
 * the command took effect is returned in *scan. This is not the igniter
 * output: see daq_output_*.
 */
int daq_fire(struct daq_device *dev, uint64_t *scan, struct ad_error *err);

/*
 * Igniter output (DAQ_CAP_OUTPUT): configure once, then set on/off.
 * daq_close drives it low.
 */
int daq_output_configure(struct daq_device *dev, const struct daq_output_req *req,
			 struct ad_error *err);
int daq_output_set(struct daq_device *dev, int on, struct ad_error *err);

/*
 * One software-timed reading of a channel in range units
 * (DAQ_CAP_READ_SINGLE: continuity sense, calibration window outside a
 * stream).
 */
int daq_read_single(struct daq_device *dev, const struct daq_channel_req *ch,
		    double *value, struct ad_error *err);

/*
 * Simulation control (DAQ_CAP_SIM_LOAD): the static load in kg a user
 * places on the simulated load cell (calibrate). A load that is not a
 * finite number is AD_ERR_RANGE.
 */
int daq_sim_set_load_kg(struct daq_device *dev, double kg, struct ad_error *err);

/* Raw counts -> range units with the channel's device conversion. */
static inline double daq_raw_to_range(const struct daq_conversion *c, uint32_t raw)
{
	double x = (double)raw - c->origin, v = 0.0;
	for (unsigned i = c->order + 1; i-- > 0;)
		v = v * x + c->coef[i];
	return v;
}

#endif
