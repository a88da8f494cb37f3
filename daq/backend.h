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
	/* rest: the URI after "scheme:"; *priv receives the backend state */
	int (*open)(const char *rest, void **priv, struct ad_error *err);
	void (*close)(void *priv);
	const char *(*board_name)(void *priv);
	int (*configure)(void *priv, const struct daq_stream_config *cfg,
			 double *actual_rate_hz, struct daq_channel_info *infos,
			 struct ad_error *err);
	int (*start)(void *priv, struct ad_error *err);
	long (*read)(void *priv, uint32_t *buf, size_t max_scans, int timeout_ms,
		     struct ad_error *err);
	int (*stop)(void *priv);
	/* optional (NULL: AD_ERR_UNSUPPORTED) */
	int (*fire)(void *priv, uint64_t *scan, struct ad_error *err);
	int (*output_configure)(void *priv, const struct daq_output_req *req,
				struct ad_error *err);
	int (*output_set)(void *priv, int on, struct ad_error *err);
	int (*read_single)(void *priv, const struct daq_channel_req *ch,
			   double *value, struct ad_error *err);
	int (*sim_set_load_kg)(void *priv, double kg, struct ad_error *err);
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

#endif
