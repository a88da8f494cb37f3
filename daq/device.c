/*
 * device.c - the one device API, dispatching by URI scheme over a static
 * list of backend ops tables (libiio's backend list habit). The state
 * every backend shares (URI, configured rate, channel facts, whether an
 * output line was configured) lives here, so that the safety rule "every
 * exit path drives the igniter low" is enforced once, in daq_close.
 */
#include "daq/backend.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/log.h"
#include "common/util.h"

/*
 * Every backend adds exactly one line here. The stand engineer adds
 * &daq_sim_ops (daq/sim.c), the comedi engineer &daq_comedi_ops
 * (daq/comedi.c).
 */
static const struct daq_backend_ops *const backends[] = {
	&daq_replay_ops,
	&daq_sim_ops,
	&daq_comedi_ops,
};

/* More channels per scan than any board we know streams (and than rigs allow). */
#define DAQ_MAX_SCAN_CHANNELS 64

struct daq_device {
	char *uri;
	const struct daq_backend_ops *ops;
	void *priv;
	double rate_hz;
	size_t n_channels;
	struct daq_channel_info *infos;
	int configured;
	int running;
	int output_configured;
	unsigned caps;		/* enum daq_cap: the backend's and this device's */
	struct ad_log *log;	/* the opener's sink (daq_open's err), for what close says */
};

/*
 * The refusal of a call the device has no capability for, naming the
 * board and the backend ("replay of sim stand (replay backend) ...").
 */
static int unsupported(const struct daq_device *dev, const char *what,
		       struct ad_error *err)
{
	return ad_error_set(err, AD_ERR_UNSUPPORTED,
			    "%s: %s (%s backend) does not support %s", dev->uri,
			    daq_board_name(dev), dev->ops->scheme, what);
}

/* The backend whose scheme starts uri ("sim:..."), or NULL. */
static const struct daq_backend_ops *find_backend(const char *uri, const char **rest)
{
	const char *colon = uri ? strchr(uri, ':') : NULL;
	size_t scheme_len = colon ? (size_t)(colon - uri) : 0;

	for (size_t i = 0; colon && i < AD_ARRAY_SIZE(backends); i++)
		if (strlen(backends[i]->scheme) == scheme_len &&
		    strncmp(backends[i]->scheme, uri, scheme_len) == 0) {
			*rest = colon + 1;
			return backends[i];
		}
	return NULL;
}

unsigned daq_uri_caps(const char *uri)
{
	const char *rest;
	const struct daq_backend_ops *ops = find_backend(uri, &rest);

	return ops ? ops->caps : 0;
}

int daq_open(const char *uri, struct daq_device **out, struct ad_error *err)
{
	const struct daq_backend_ops *ops;
	struct daq_device *dev;
	const char *rest = NULL;
	int rc;

	*out = NULL;
	if (!uri || !*uri)
		return ad_error_set(err, AD_ERR_ARG, "empty device URI");
	ops = find_backend(uri, &rest);
	if (!ops) {
		char known[256] = "";
		size_t len = 0;
		for (size_t i = 0; i < AD_ARRAY_SIZE(backends); i++)
			len += (size_t)snprintf(known + len, sizeof(known) - len,
						"%s%s:", i ? ", " : "",
						backends[i]->scheme);
		return ad_error_set(err, AD_ERR_ARG,
				    "device URI '%s': unknown scheme (known: %s)", uri,
				    known);
	}

	dev = calloc(1, sizeof(*dev));
	if (!dev || !(dev->uri = ad_strdup(uri))) {
		free(dev);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	dev->ops = ops;
	dev->log = ad_error_log(err);
	rc = ops->open(rest, &dev->priv, err);
	if (rc) {
		free(dev->uri);
		free(dev);
		return rc;
	}
	dev->caps = ops->caps | (ops->device_caps ? ops->device_caps(dev->priv) : 0);
	*out = dev;
	return 0;
}

void daq_close(struct daq_device *dev)
{
	if (!dev)
		return;
	/* Safety first: the igniter line goes low before anything else. */
	if (dev->output_configured && dev->ops->output_set) {
		struct ad_error e = AD_ERROR_INIT(dev->log);
		if (dev->ops->output_set(dev->priv, 0, &e))
			ad_err(&e, "%s: could not drive the output low on close: %s",
			       dev->uri, e.msg);
	}
	if (dev->running)
		dev->ops->stop(dev->priv);
	dev->ops->close(dev->priv);
	free(dev->infos);
	free(dev->uri);
	free(dev);
}

const char *daq_uri(const struct daq_device *dev)
{
	return dev->uri;
}

const char *daq_backend(const struct daq_device *dev)
{
	return dev->ops->scheme;
}

const char *daq_board_name(const struct daq_device *dev)
{
	const char *b = dev->ops->board_name ? dev->ops->board_name(dev->priv) : NULL;
	return b ? b : dev->ops->scheme;
}

unsigned daq_caps(const struct daq_device *dev)
{
	return dev->caps;
}

int daq_describe(struct daq_device *dev, cJSON **out, struct ad_error *err)
{
	cJSON *root = cJSON_CreateObject();
	int rc;

	*out = NULL;
	if (!root || !cJSON_AddStringToObject(root, "uri", dev->uri) ||
	    !cJSON_AddStringToObject(root, "backend", dev->ops->scheme)) {
		cJSON_Delete(root);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	rc = dev->ops->describe(dev->priv, root, err);
	if (rc == 0 && !cJSON_GetObjectItemCaseSensitive(root, "board") &&
	    !cJSON_AddStringToObject(root, "board", daq_board_name(dev)))
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if (rc) {
		cJSON_Delete(root);
		return rc;
	}
	*out = root;
	return 0;
}

cJSON *daq_describe_channel(int channel, const char *name,
			    const struct daq_channel_info *info)
{
	cJSON *o = cJSON_CreateObject();

	if (!o)
		return NULL;
	cJSON_AddNumberToObject(o, "channel", channel);
	if (name)
		cJSON_AddStringToObject(o, "name", name);
	cJSON_AddNumberToObject(o, "maxdata", info->maxdata);
	cJSON_AddNumberToObject(o, "range_min", info->range_min);
	cJSON_AddNumberToObject(o, "range_max", info->range_max);
	cJSON_AddStringToObject(o, "unit", info->range_unit);
	cJSON_AddStringToObject(o, "conversion", info->conv_source);
	return o;
}

cJSON *daq_describe_subdevice(cJSON *root, int index, const char *type, int n_channels)
{
	cJSON *subs = cJSON_GetObjectItemCaseSensitive(root, "subdevices");
	cJSON *o;

	if (!subs && !(subs = cJSON_AddArrayToObject(root, "subdevices")))
		return NULL;
	if (!(o = cJSON_CreateObject()))
		return NULL;
	cJSON_AddNumberToObject(o, "index", index);
	cJSON_AddStringToObject(o, "type", type);
	cJSON_AddNumberToObject(o, "n_channels", n_channels);
	cJSON_AddItemToArray(subs, o);
	return o;
}

void daq_describe_range(cJSON *subdevice, int index, double min, double max, const char *unit)
{
	cJSON *rs = cJSON_GetObjectItemCaseSensitive(subdevice, "ranges");
	cJSON *o;

	if (!rs && !(rs = cJSON_AddArrayToObject(subdevice, "ranges")))
		return;
	if (!(o = cJSON_CreateObject()))
		return;
	cJSON_AddNumberToObject(o, "index", index);
	cJSON_AddNumberToObject(o, "min", min);
	cJSON_AddNumberToObject(o, "max", max);
	cJSON_AddStringToObject(o, "unit", unit);
	cJSON_AddItemToArray(rs, o);
}

int daq_stream_configure(struct daq_device *dev, const struct daq_stream_config *cfg,
			 struct ad_error *err)
{
	struct daq_channel_info *infos;
	double rate = 0;
	int rc;

	if (dev->running)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: cannot configure a running stream", dev->uri);
	if (!cfg || !isfinite(cfg->rate_hz) || cfg->rate_hz <= 0)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: rate_hz must be a positive number, got %g",
				    dev->uri, cfg ? cfg->rate_hz : 0.0);
	if (cfg->n_channels == 0 || !cfg->channels)
		return ad_error_set(err, AD_ERR_ARG, "%s: no channels to acquire",
				    dev->uri);
	if (cfg->n_channels > DAQ_MAX_SCAN_CHANNELS)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %zu channels in one scan (at most %d)",
				    dev->uri, cfg->n_channels, DAQ_MAX_SCAN_CHANNELS);
	for (size_t i = 0; i < cfg->n_channels; i++)
		if (cfg->channels[i].channel < 0)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: channel '%s': channel number %d is negative",
					    dev->uri,
					    cfg->channels[i].name ? cfg->channels[i].name : "?",
					    cfg->channels[i].channel);
	infos = calloc(cfg->n_channels, sizeof(*infos));
	if (!infos)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	rc = dev->ops->configure(dev->priv, cfg, &rate, infos, err);
	if (rc) {
		free(infos);
		return rc;
	}
	free(dev->infos);
	dev->infos = infos;
	dev->n_channels = cfg->n_channels;
	dev->rate_hz = rate > 0 ? rate : cfg->rate_hz;
	dev->configured = 1;
	return 0;
}

double daq_rate_hz(const struct daq_device *dev)
{
	return dev->rate_hz;
}

size_t daq_n_channels(const struct daq_device *dev)
{
	return dev->n_channels;
}

int daq_channel_info(const struct daq_device *dev, size_t idx,
		     struct daq_channel_info *info)
{
	if (!dev->configured || idx >= dev->n_channels)
		return AD_ERR_ARG;
	*info = dev->infos[idx];
	return 0;
}

int daq_stream_start(struct daq_device *dev, struct ad_error *err)
{
	int rc;

	if (!dev->configured)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: stream started before it was configured",
				    dev->uri);
	if (dev->running)
		return ad_error_set(err, AD_ERR_ARG, "%s: stream already running",
				    dev->uri);
	rc = dev->ops->start(dev->priv, err);
	if (rc == 0)
		dev->running = 1;
	return rc;
}

long daq_stream_read(struct daq_device *dev, uint32_t *buf, size_t max_scans,
		     int timeout_ms, struct ad_error *err)
{
	if (!dev->running)
		return ad_error_set(err, AD_ERR_ARG, "%s: stream is not running",
				    dev->uri);
	if (max_scans == 0)
		return ad_error_set(err, AD_ERR_ARG, "%s: read of 0 scans", dev->uri);
	return dev->ops->read(dev->priv, buf, max_scans, timeout_ms, err);
}

int daq_stream_stop(struct daq_device *dev)
{
	if (!dev->running)
		return 0;
	dev->running = 0;
	return dev->ops->stop(dev->priv);
}

int daq_fire(struct daq_device *dev, uint64_t *scan, struct ad_error *err)
{
	if (!daq_can(dev, DAQ_CAP_SIM_FIRE))
		return unsupported(dev, "the simulated fire command", err);
	return dev->ops->fire(dev->priv, scan, err);
}

int daq_output_configure(struct daq_device *dev, const struct daq_output_req *req,
			 struct ad_error *err)
{
	int rc;

	if (!daq_can(dev, DAQ_CAP_OUTPUT))
		return unsupported(dev, "an igniter output", err);
	rc = dev->ops->output_configure(dev->priv, req, err);
	if (rc)
		return rc;
	dev->output_configured = 1;
	/* A freshly configured line starts low, whatever it was before. */
	return dev->ops->output_set(dev->priv, 0, err);
}

int daq_output_set(struct daq_device *dev, int on, struct ad_error *err)
{
	if (!daq_can(dev, DAQ_CAP_OUTPUT))
		return unsupported(dev, "an igniter output", err);
	if (!dev->output_configured)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: output set before it was configured", dev->uri);
	return dev->ops->output_set(dev->priv, on ? 1 : 0, err);
}

int daq_read_single(struct daq_device *dev, const struct daq_channel_req *ch,
		    double *value, struct ad_error *err)
{
	if (!daq_can(dev, DAQ_CAP_READ_SINGLE))
		return unsupported(dev, "single readings", err);
	return dev->ops->read_single(dev->priv, ch, value, err);
}

int daq_sim_set_load_kg(struct daq_device *dev, double kg, struct ad_error *err)
{
	if (!daq_can(dev, DAQ_CAP_SIM_LOAD))
		return unsupported(dev, "a simulated load", err);
	if (!isfinite(kg))
		return ad_error_set(err, AD_ERR_RANGE, "%s: load %g kg is not a number",
				    dev->uri, kg);
	return dev->ops->sim_set_load_kg(dev->priv, kg, err);
}

int daq_sleep_s(double s)
{
	struct timespec ts;

	if (!(s > 0))
		return 0;
	ts.tv_sec = (time_t)s;
	ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
	if (nanosleep(&ts, NULL) != 0 && errno == EINTR)
		return AD_ERR_INTERRUPTED;
	return 0;
}
