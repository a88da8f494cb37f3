/*
 * backend.h - private: the ops table every backend fills (libiio's
 * iio_backend_ops habit) and the one static list of backends in
 * daq/device.c. Only backends and device.c include this.
 */
#ifndef DAQ_BACKEND_H
#define DAQ_BACKEND_H

#include "daq/device.h"

struct daq_backend_ops {
	const char *scheme;	/* URI prefix without ':' ("sim") */
	/* enum daq_cap bits every device of this backend has (daq_uri_caps) */
	unsigned caps;
	/* optional: the bits of this open device beyond caps (a sim model's) */
	unsigned (*device_caps)(void *priv);
	/* rest: the URI after "scheme:"; *priv receives the backend state */
	int (*open)(const char *rest, void **priv, struct ad_error *err);
	void (*close)(void *priv);
	const char *(*board_name)(void *priv);
	/*
	 * Adds the backend's description to root (daq_describe's keys; "uri"
	 * and "backend" are there already). Every backend has it.
	 */
	int (*describe)(void *priv, cJSON *root, struct ad_error *err);
	int (*configure)(void *priv, const struct daq_stream_config *cfg,
			 double *actual_rate_hz, struct daq_channel_info *infos,
			 struct ad_error *err);
	int (*start)(void *priv, struct ad_error *err);
	long (*read)(void *priv, uint32_t *buf, size_t max_scans, int timeout_ms,
		     struct ad_error *err);
	int (*stop)(void *priv);
	/*
	 * The capabilities' operations: called only when the device has the
	 * bit (daq/device.c checks), so each must be set where a bit may be.
	 */
	int (*fire)(void *priv, uint64_t *scan, struct ad_error *err);	/* SIM_FIRE */
	int (*output_configure)(void *priv, const struct daq_output_req *req,
				struct ad_error *err);			/* OUTPUT */
	int (*output_set)(void *priv, int on, struct ad_error *err);	/* OUTPUT */
	int (*read_single)(void *priv, const struct daq_channel_req *ch,
			   double *value, struct ad_error *err);	/* READ_SINGLE */
	int (*sim_set_load_kg)(void *priv, double kg, struct ad_error *err);	/* SIM_LOAD */
};

extern const struct daq_backend_ops daq_sim_ops;
extern const struct daq_backend_ops daq_replay_ops;
extern const struct daq_backend_ops daq_comedi_ops;

/*
 * URI query options "key=value&key=value" for backends: parses rest after
 * '?' into a small list; daq_uri_opt() looks one up, and
 * daq_uri_check_known() rejects a key not in the allowed list with an error
 * naming it.
 */
struct daq_uri_opts {
	size_t n;
	char keys[32][32];
	char values[32][256];
};
int daq_uri_parse(const char *query, struct daq_uri_opts *o, struct ad_error *err);
const char *daq_uri_opt(const struct daq_uri_opts *o, const char *key);
int daq_uri_check_known(const struct daq_uri_opts *o, const char *const *allowed,
			const char *scheme, struct ad_error *err);
/*
 * Splits a backend's rest "PATH?QUERY" at the first '?': the path,
 * percent-decoded, into path (size bytes); *query points at the text after
 * '?' (or at "" when there is none), ready for daq_uri_parse().
 */
int daq_uri_split(const char *rest, char *path, size_t size, const char **query,
		  struct ad_error *err);

/*
 * The description of one channel of fixed facts for describe ops:
 * { "channel", "name", "maxdata", "range_min", "range_max", "unit",
 * "conversion" } (name NULL: none). NULL when out of memory.
 */
cJSON *daq_describe_channel(int channel, const char *name,
			    const struct daq_channel_info *info);
/* A subdevice entry { "index", "type", "n_channels" } added to root's "subdevices". */
cJSON *daq_describe_subdevice(cJSON *root, int index, const char *type, int n_channels);
/* A range entry { "index", "min", "max", "unit" } added to subdevice's "ranges". */
void daq_describe_range(cJSON *subdevice, int index, double min, double max, const char *unit);

/*
 * Sleeps s seconds. Returns 0, or AD_ERR_INTERRUPTED when a signal ended
 * the sleep early (the caller decides: wait the rest, or return so that
 * its own caller sees a stop request at once).
 */
int daq_sleep_s(double s);

#endif
