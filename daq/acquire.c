/*
 * acquire.c - the acquisition loop (daq/acquire.h): device -> pre-trigger
 * ring buffer -> trigger -> run file, with the automatic stop rules.
 *
 * Shape of the loop (friendly to the igniter sequence, which runs in the
 * hook between reads):
 *
 *   open, configure, start
 *   loop:  stop requests?  -> stop / cancel
 *          read a chunk     (AD_ERR_AGAIN: nothing yet; 0: device ended)
 *          before the trigger: ring buffer, threshold check
 *          after it: convert, write rows, burnout / duration checks
 *          hook(scan)        may trigger or stop
 *          fire command      (trigger = command, sim, ring buffer full)
 *          status callback   (at most every status_interval_s)
 *   finish the run file (complete, or incomplete with the reason)
 */
#include "daq/acquire.h"
#include "daq/wiring.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/log.h"
#include "common/util.h"
#include "common/format/runfile.h"

void acq_column_name(const struct rig_channel *ch, char *buf, size_t size)
{
	char unit[32];
	size_t i;

	for (i = 0; ch->unit[i] && i + 1 < sizeof(unit); i++) {
		unsigned char c = (unsigned char)ch->unit[i];
		unit[i] = (c >= 'A' && c <= 'Z') ? (char)(c + 32) :
			  ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) ? (char)c : '_';
	}
	unit[i] = 0;
	if (unit[0])
		snprintf(buf, size, "%s_%s", ch->name, unit);
	else
		snprintf(buf, size, "%s", ch->name);
}

/* A read waits at most this long, so stop requests and the hook run meanwhile. */
#define ACQ_READ_TIMEOUT_MS 200
/* Default of acq_options.status_interval_s. */
#define ACQ_STATUS_INTERVAL_S 0.1

/* Raw count -> physical value of one channel, in the cheapest exact way. */
enum conv_mode { CONV_LINEAR, CONV_TABLE, CONV_FULL };

struct chan_conv {
	enum conv_mode mode;
	double a, b;		/* LINEAR: a + b raw */
	double *table;		/* TABLE: maxdata + 1 entries */
	const struct daq_conversion *conv;
	const struct rig_channel *rc;
	uint32_t maxdata;
};

static inline double conv_phys(const struct chan_conv *c, uint32_t raw)
{
	switch (c->mode) {
	case CONV_LINEAR:
		return c->a + c->b * (double)raw;
	case CONV_TABLE:
		return c->table[raw <= c->maxdata ? raw : c->maxdata];
	default:
		return rig_channel_to_physical(c->rc, daq_raw_to_range(c->conv, raw));
	}
}

struct acq {
	const struct acq_options *o;
	const struct rig *rig;
	struct acq_result *res;
	const char *uri;
	struct daq_device *dev;
	size_t nch;
	struct daq_channel_req req[RIG_MAX_CHANNELS];
	struct daq_channel_info info[RIG_MAX_CHANNELS];
	struct chan_conv cv[RIG_MAX_CHANNELS];
	char colname[RIG_MAX_CHANNELS][72];
	char rawname[RIG_MAX_CHANNELS][48];
	double rate, dt;
	int trig_ch;
	double threshold;
	/* ring buffer of raw scans before the trigger */
	uint32_t *ring;
	size_t ring_cap, ring_head, ring_count;
	uint64_t ring_first;	/* scan index of the oldest scan in the ring */
	/* output */
	struct runfile_writer *w;
	int header_done;
	double *rows;
	uint32_t *buf;
	size_t chunk;
	/* state */
	uint64_t scan;		/* scans read so far = next scan index */
	uint64_t max_scans;	/* duration limit in scans from the start */
	int triggered;
	uint64_t trig_scan;
	double peak;
	uint64_t peak_scan;
	int lit;
	uint64_t below_since;
	int below;
	uint64_t tail_scans;
	uint64_t user_stop_scan;	/* first stop request: end of its tail; 0 none */
	double force_now;
	int stop;		/* 0 running, else enum acq_stop + 1 */
	uint64_t stop_scan;
	char start_utc[40];
	/* the latest scan in range units, for the hook (acq_iter.volts_now) */
	double volts_now[RIG_MAX_CHANNELS];
	int have_volts;
	/* a failure the run file records: the code acq_run returns and the reason */
	int rc_run;
	const char *detail;
	char detail_buf[300];
};

static int setup_conversions(struct acq *a, struct ad_error *err)
{
	for (size_t c = 0; c < a->nch; c++) {
		struct chan_conv *cv = &a->cv[c];
		const struct rig_channel *rc = &a->rig->channels[c];
		const struct daq_conversion *dc = &a->info[c].conv;
		cv->conv = dc;
		cv->rc = rc;
		cv->maxdata = a->info[c].maxdata;
		if (dc->order <= 1 && rc->cal_order <= 1) {
			/* both linear: compose into one multiply-add */
			double c0 = dc->coef[0] - (dc->order ? dc->coef[1] * dc->origin : 0.0);
			double c1 = dc->order ? dc->coef[1] : 0.0;
			double k0 = rc->cal_poly[0], k1 = rc->cal_order ? rc->cal_poly[1] : 0.0;
			cv->mode = CONV_LINEAR;
			cv->a = k0 + k1 * c0;
			cv->b = k1 * c1;
		} else if (cv->maxdata <= 65535) {
			cv->mode = CONV_TABLE;
			cv->table = malloc(((size_t)cv->maxdata + 1) * sizeof(double));
			if (!cv->table)
				return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			for (uint32_t r = 0; r <= cv->maxdata; r++)
				cv->table[r] = rig_channel_to_physical(rc, daq_raw_to_range(dc, r));
		} else {
			cv->mode = CONV_FULL;
		}
	}
	return 0;
}

/* One LSB of channel c in its physical unit, for the number of decimals. */
static double phys_lsb(const struct acq *a, size_t c)
{
	double mid = 0.5 * a->cv[c].maxdata;
	uint32_t r = (uint32_t)mid;
	double d = fabs(conv_phys(&a->cv[c], r + 1) - conv_phys(&a->cv[c], r));
	return d > 0 ? d : 1.0;
}

static const char *trigger_name(enum rig_trigger t)
{
	return t == RIG_TRIGGER_COMMAND ? "command" : t == RIG_TRIGGER_THRESHOLD ? "threshold" : "none";
}

/*
 * Metadata and column header, written when the trigger happens (the
 * trigger facts are metadata) or at the stop when it never came.
 */
static int write_header(struct acq *a, struct ad_error *err)
{
	const struct rig *r = a->rig;
	struct runfile_column cols[1 + 2 * RIG_MAX_CHANNELS];
	char utc[40];
	int rc = 0;

	ad_utc_iso8601(utc, sizeof(utc));
#define M(k, ...) do { if (!rc) rc = runfile_meta(a->w, k, __VA_ARGS__); } while (0)
	M("rig_name", "%s", r->name);
	M("rig_file", "%s", r->path);
	M("device", "%s", a->uri);
	M("backend", "%s", daq_backend(a->dev));
	M("board", "%s", daq_board_name(a->dev));
	M("start_utc", "%s", a->start_utc);
	M("rate_hz", "%.17g", a->rate);
	M("requested_rate_hz", "%.17g", r->rate_hz);
	M("pretrigger_s", "%.17g", r->pretrigger_s);
	M("pretrigger_scans", "%zu", a->triggered ? a->ring_count : (size_t)0);
	M("trigger", "%s", trigger_name(r->trigger));
	M("trigger_channel", "%s", a->rig->channels[a->trig_ch].name);
	M("trigger_threshold", "%.17g", a->threshold);
	if (a->triggered) {
		M("trigger_scan", "%llu", (unsigned long long)a->trig_scan);
		M("trigger_time_s", "0");
		M("trigger_utc", "%s", utc);
	} else {
		M("trigger_scan", "none");
	}
	M("tail_s", "%.17g", r->tail_s);
	M("vertical", "%d", r->vertical ? 1 : 0);
	if (r->ambient_pa > 0)
		M("ambient_pa", "%.17g", r->ambient_pa);
	if (r->motor.present && r->motor.throat_mm > 0)
		M("motor.throat_mm", "%.17g", r->motor.throat_mm);
	if (r->motor.present && r->motor.exit_mm > 0)
		M("motor.exit_mm", "%.17g", r->motor.exit_mm);
	if (r->motor.present && r->motor.grain[0])
		M("motor.grain", "%s", r->motor.grain);
	if (r->motor.present && r->motor.prop_mass_kg > 0)
		M("motor.prop_mass_kg", "%.17g", r->motor.prop_mass_kg);
	if (a->o->note && a->o->note[0])
		M("notes", "%s", a->o->note);
#undef M
	for (size_t c = 0; c < a->nch && !rc; c++)
		rc = daq_meta_channel(a->w, &r->channels[c], &a->info[c], a->colname[c],
					  a->rawname[c]);
	if (rc)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: cannot write the run-file metadata (a rig name or note with a line break?)",
				    a->o->out_path);
	cols[0].name = "time_s";
	cols[0].decimals = runfile_decimals_for(a->dt);
	for (size_t c = 0; c < a->nch; c++) {
		cols[1 + 2 * c].name = a->colname[c];
		cols[1 + 2 * c].decimals = runfile_decimals_for(phys_lsb(a, c));
		cols[2 + 2 * c].name = a->rawname[c];
		cols[2 + 2 * c].decimals = -1;
	}
	rc = runfile_begin_data(a->w, 1 + 2 * a->nch, cols, err);
	if (!rc)
		a->header_done = 1;
	return rc;
}

static void set_stop(struct acq *a, enum acq_stop s, uint64_t at_scan)
{
	if (!a->stop) {
		a->stop = (int)s + 1;
		a->stop_scan = at_scan;
	}
}

/*
 * Converts and writes n scans starting at stream index first (all at or
 * after the trigger, or pre-trigger rows from the ring when post = 0),
 * tracking the peak and the burnout rule on post-trigger scans; a stop
 * condition truncates the block after the scan that met it.
 */
static int write_scans(struct acq *a, const uint32_t *raw, size_t n, uint64_t first, int post,
		       struct ad_error *err)
{
	const size_t nch = a->nch, ncol = 1 + 2 * nch;
	const double tb = (double)a->trig_scan;
	size_t done = 0;

	while (done < n) {
		size_t m = n - done < a->chunk ? n - done : a->chunk;
		double *row = a->rows;
		size_t s;
		for (s = 0; s < m; s++, row += ncol) {
			const uint32_t *sc = raw + (done + s) * nch;
			uint64_t k = first + done + s;
			row[0] = ((double)k - tb) * a->dt;
			for (size_t c = 0; c < nch; c++) {
				uint32_t rv = sc[c];
				row[1 + 2 * c] = conv_phys(&a->cv[c], rv);
				row[2 + 2 * c] = (double)rv;
				if (rv == 0 || rv == a->cv[c].maxdata)
					a->res->clipped++;
			}
			double f = row[1 + 2 * a->trig_ch];
			a->force_now = f;
			if (!post)
				continue;
			if (f > a->peak) {
				a->peak = f;
				a->peak_scan = k;
			}
			if (a->threshold > 0) {
				double level = ACQ_BURNOUT_FRACTION * a->peak;
				if (level < a->threshold)
					level = a->threshold;
				if (f >= level) {
					a->lit = 1;
					a->below = 0;
				} else if (a->lit) {
					if (!a->below) {
						a->below = 1;
						a->below_since = k;
					}
					if (k - a->below_since + 1 >= a->tail_scans) {
						set_stop(a, ACQ_STOP_BURNOUT, k + 1);
						s++;
						row += ncol;
						break;
					}
				}
			}
			if (k + 1 >= a->max_scans) {
				set_stop(a, ACQ_STOP_DURATION, k + 1);
				s++;
				row += ncol;
				break;
			}
			if (a->user_stop_scan && k + 1 >= a->user_stop_scan) {
				set_stop(a, ACQ_STOP_USER, k + 1);
				s++;
				row += ncol;
				break;
			}
		}
		int rc = runfile_write_rows(a->w, a->rows, s, err);
		if (rc)
			return rc;
		if (a->res->rows_written == 0)
			a->res->first_time_s = a->rows[0];
		a->res->rows_written += s;
		a->res->last_time_s = a->rows[(s - 1) * ncol];
		done += s;
		if (a->stop)
			break;
	}
	return 0;
}

static void ring_push(struct acq *a, const uint32_t *scan, uint64_t k)
{
	if (a->ring_cap == 0)
		return;
	memcpy(a->ring + a->ring_head * a->nch, scan, a->nch * sizeof(uint32_t));
	a->ring_head = (a->ring_head + 1) % a->ring_cap;
	if (a->ring_count < a->ring_cap)
		a->ring_count++;
	a->ring_first = k + 1 - a->ring_count;
}

/* Writes the ring (oldest first) as the pre-trigger rows. */
static int ring_flush(struct acq *a, struct ad_error *err)
{
	size_t start, n1;
	int rc;

	if (a->ring_count == 0)
		return 0;
	start = (a->ring_head + a->ring_cap - a->ring_count) % a->ring_cap;
	n1 = a->ring_cap - start < a->ring_count ? a->ring_cap - start : a->ring_count;
	rc = write_scans(a, a->ring + start * a->nch, n1, a->ring_first, 0, err);
	if (!rc && n1 < a->ring_count)
		rc = write_scans(a, a->ring, a->ring_count - n1, a->ring_first + n1, 0, err);
	return rc;
}

static int do_trigger(struct acq *a, uint64_t at, struct ad_error *err)
{
	int rc;

	a->triggered = 1;
	a->trig_scan = at;
	a->res->triggered = 1;
	a->res->trigger_scan = at;
	rc = write_header(a, err);
	if (!rc)
		rc = ring_flush(a, err);
	return rc;
}

/* Handles a chunk of n scans read at stream index a->scan. */
static int process_chunk(struct acq *a, const uint32_t *raw, size_t n, struct ad_error *err)
{
	size_t s = 0;
	int rc;

	if (!a->triggered) {
		int thr = a->rig->trigger == RIG_TRIGGER_THRESHOLD;
		for (; s < n; s++) {
			const uint32_t *sc = raw + s * a->nch;
			uint64_t k = a->scan + s;
			double f = conv_phys(&a->cv[a->trig_ch], sc[a->trig_ch]);
			a->force_now = f;
			if (thr && f >= a->threshold) {
				rc = do_trigger(a, k, err);
				if (rc)
					return rc;
				break;
			}
			ring_push(a, sc, k);
			if (k + 1 >= a->max_scans) {
				set_stop(a, ACQ_STOP_DURATION, k + 1);
				s = n;
				break;
			}
		}
	}
	if (a->triggered && s < n && !a->stop) {
		rc = write_scans(a, raw + s * a->nch, n - s, a->scan + s, 1, err);
		if (rc)
			return rc;
	}
	return 0;
}

static void report(struct acq *a, uint64_t written)
{
	struct acq_status st;

	if (!a->o->status)
		return;
	st.elapsed_s = (double)a->scan * a->dt;
	st.triggered = a->triggered;
	st.time_s = a->triggered ? ((double)a->scan - (double)a->trig_scan) * a->dt : NAN;
	st.force_now = a->force_now;
	st.peak = a->triggered ? a->peak : NAN;
	st.unit = a->rig->channels[a->trig_ch].unit;
	st.samples = a->scan;
	st.written = written;
	st.dropped = 0;
	st.stopping = a->user_stop_scan != 0;
	a->o->status(&st, a->o->status_user);
}

/* Device, channels, trigger channel and rules; errors name the rig key. */
static int setup(struct acq *a, struct ad_error *err)
{
	const struct rig *r = a->rig;
	struct daq_stream_config cfg = { 0 };
	const char *key = a->o->device ? "--device" : "[rig] device";
	int rc;

	if (r->n_channels == 0)
		return ad_error_set(err, AD_ERR_ARG, "%s: no [channel NAME] section", r->path);
	a->nch = r->n_channels;
	rc = daq_open(a->uri, &a->dev, err);
	if (rc) {
		ad_error_prefix(err, "%s: %s = %s", r->path, key, a->uri);
		return rc;
	}
	for (size_t c = 0; c < a->nch; c++) {
		const struct rig_channel *ch = &r->channels[c];
		a->req[c] = daq_req_of_channel(ch);
		acq_column_name(ch, a->colname[c], sizeof(a->colname[c]));
		snprintf(a->rawname[c], sizeof(a->rawname[c]), "%s_raw", ch->name);
	}
	a->trig_ch = 0;
	if (r->trigger_channel[0]) {
		a->trig_ch = rig_find_channel(r, r->trigger_channel);
		if (a->trig_ch < 0)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: [rig] trigger_channel = %s: no [channel %s] section",
					    r->path, r->trigger_channel, r->trigger_channel);
	} else {
		int f = rig_find_quantity(r, "force");
		a->trig_ch = f >= 0 ? f : 0;
	}
	a->threshold = r->trigger_threshold;
	if (r->trigger == RIG_TRIGGER_THRESHOLD && !(a->threshold > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: [rig] trigger = threshold needs trigger_threshold > 0 (in %s)",
				    r->path, r->channels[a->trig_ch].unit);
	if (r->trigger == RIG_TRIGGER_COMMAND && !a->o->hook_triggers &&
	    !daq_can(a->dev, DAQ_CAP_SIM_FIRE))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: [rig] trigger = command: only a simulated stand with a motor has a fire command (device %s is '%s'); set trigger = threshold (motor lit by another system) or use the igniter sequence",
				    r->path, a->uri, daq_board_name(a->dev));

	cfg.rate_hz = r->rate_hz;
	cfg.n_channels = a->nch;
	cfg.channels = a->req;
	/*
	 * trigger = none with no hook: a counted acquisition, so the device
	 * itself stops after the duration (comedi stop_src = TRIG_COUNT);
	 * the duration rule below stops at the same scan.
	 */
	if (r->trigger == RIG_TRIGGER_NONE && !a->o->hook) {
		double d = a->o->duration_s > 0 ? a->o->duration_s : r->max_duration_s;
		cfg.n_scans = (uint64_t)ceil(d * r->rate_hz);
	}
	rc = daq_stream_configure(a->dev, &cfg, err);
	if (rc) {
		ad_error_prefix(err, "%s", r->path);
		return rc;
	}
	a->rate = daq_rate_hz(a->dev);
	a->dt = 1.0 / a->rate;
	for (size_t c = 0; c < a->nch; c++)
		if ((rc = daq_channel_info(a->dev, c, &a->info[c])) != 0)
			return ad_error_set(err, rc, "%s: channel '%s': no channel information",
					    r->path, r->channels[c].name);
	rc = setup_conversions(a, err);
	if (rc)
		return rc;

	double dur = a->o->duration_s > 0 ? a->o->duration_s : r->max_duration_s;
	a->max_scans = (uint64_t)ceil(dur * a->rate);
	if (a->max_scans < 1)
		a->max_scans = 1;
	a->tail_scans = (uint64_t)ceil(r->tail_s * a->rate);
	a->ring_cap = r->trigger == RIG_TRIGGER_NONE ? 0 : (size_t)llround(r->pretrigger_s * a->rate);
	double cs = a->rate * 0.05;
	a->chunk = cs < 4096 ? 4096 : cs > 65536 ? 65536 : (size_t)cs;
	a->buf = malloc(a->chunk * a->nch * sizeof(uint32_t));
	a->rows = malloc(a->chunk * (1 + 2 * a->nch) * sizeof(double));
	if (a->ring_cap)
		a->ring = malloc(a->ring_cap * a->nch * sizeof(uint32_t));
	if (!a->buf || !a->rows || (a->ring_cap && !a->ring))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory (pre-trigger buffer of %zu scans)",
				    a->ring_cap);
	a->res->rate_hz = a->rate;
	ad_strlcpy(a->res->trigger_unit, r->channels[a->trig_ch].unit, sizeof(a->res->trigger_unit));
	return 0;
}

static void finish_reason(struct acq *a, enum acq_stop s, const char *detail)
{
	struct acq_result *res = a->res;
	double t = a->triggered ? ((double)a->stop_scan - (double)a->trig_scan) * a->dt
				: (double)a->stop_scan * a->dt;
	size_t l;

	switch (s) {
	case ACQ_STOP_BURNOUT:
		snprintf(res->reason, sizeof(res->reason),
			 "burnout: below max(%g %s, 5 %% of peak) for %g s, stopped at t=%.3f s",
			 a->threshold, a->rig->channels[a->trig_ch].unit, a->rig->tail_s, t);
		break;
	case ACQ_STOP_DURATION:
		snprintf(res->reason, sizeof(res->reason), "maximum duration %.6g s reached",
			 (double)a->max_scans * a->dt);
		break;
	case ACQ_STOP_USER:
		snprintf(res->reason, sizeof(res->reason), "stopped by the user at t=%.3f s", t);
		break;
	case ACQ_STOP_CANCEL:
		snprintf(res->reason, sizeof(res->reason), "cancelled");
		break;
	case ACQ_STOP_END:
		snprintf(res->reason, sizeof(res->reason), "end of data from the device");
		break;
	case ACQ_STOP_HOOK:
		ad_strlcpy(res->reason, detail ? detail : "stopped", sizeof(res->reason));
		break;
	case ACQ_STOP_ERROR:
		ad_strlcpy(res->reason, detail ? detail : "error", sizeof(res->reason));
		break;
	}
	if (!a->triggered && s != ACQ_STOP_ERROR && s != ACQ_STOP_CANCEL &&
	    a->rig->trigger != RIG_TRIGGER_NONE) {
		l = strlen(res->reason);
		snprintf(res->reason + l, sizeof(res->reason) - l, "; the trigger never came");
	}
	if (res->clipped) {
		l = strlen(res->reason);
		snprintf(res->reason + l, sizeof(res->reason) - l, "; %llu samples clipped",
			 (unsigned long long)res->clipped);
	}
}

/*
 * Ends the loop on a failure that the run file records (finished as
 * incomplete with this reason); acq_run then returns rc.
 */
static void fail_run(struct acq *a, int rc, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void fail_run(struct acq *a, int rc, const char *fmt, ...)
{
	va_list ap;

	a->rc_run = rc;
	va_start(ap, fmt);
	vsnprintf(a->detail_buf, sizeof(a->detail_buf), fmt, ap);
	va_end(ap);
	a->detail = a->detail_buf;
	set_stop(a, ACQ_STOP_ERROR, a->scan);
}

/*
 * The caller's stop requests (acquire.h): the first stops cleanly after
 * the tail (the post-burn window), at once before the trigger; the
 * second cancels.
 */
static void check_stop_requests(struct acq *a)
{
	int req = a->o->stop_requests ? (int)*a->o->stop_requests : 0;

	if (req >= 2) {
		set_stop(a, ACQ_STOP_CANCEL, a->scan);
	} else if (req == 1 && !a->user_stop_scan) {
		if (a->triggered && a->tail_scans > 0)
			a->user_stop_scan = a->scan + a->tail_scans;
		else
			set_stop(a, ACQ_STOP_USER, a->scan);
	}
}

/* trigger = command without the igniter sequence: the simulated launch controller fires. */
static int fires_by_command(const struct acq *a)
{
	return !a->triggered && a->rig->trigger == RIG_TRIGGER_COMMAND && !a->o->hook_triggers;
}

/*
 * The loop's steps return < 0 to abort (the file is kept as incomplete
 * if its header was written), 1 to leave the loop at once (a->stop is
 * set), 0 to go on.
 */

/* The fire command, exactly when the pre-trigger ring is full. */
static int fire_when_ring_full(struct acq *a, struct ad_error *err)
{
	struct ad_error rerr = AD_ERROR_INIT(ad_error_log(err));
	uint64_t at = a->scan;
	int rc;

	if (!fires_by_command(a) || a->ring_count < a->ring_cap)
		return 0;
	rc = daq_fire(a->dev, &at, &rerr);
	if (rc) {
		fail_run(a, rc, "fire command failed: %.250s", rerr.msg);
		return 1;
	}
	return do_trigger(a, at, err);
}

/* One chunk from the device into the ring or the run file. */
static int read_chunk(struct acq *a, struct ad_error *err)
{
	struct ad_error rerr = AD_ERROR_INIT(ad_error_log(err));
	size_t want = a->chunk;
	long n;
	int rc;

	if (fires_by_command(a) && a->ring_cap - a->ring_count < want)
		want = a->ring_cap - a->ring_count;	/* fire exactly when the ring is full */
	n = daq_stream_read(a->dev, a->buf, want, ACQ_READ_TIMEOUT_MS, &rerr);
	if (n == 0) {
		set_stop(a, ACQ_STOP_END, a->scan);
		return 1;
	}
	if (n == AD_ERR_AGAIN)
		return 0;
	if (n < 0) {
		double t = a->triggered ? ((double)a->scan - (double)a->trig_scan) * a->dt
					: (double)a->scan * a->dt;
		if (n == AD_ERR_OVERRUN) {
			/* the backend's plain account of the loss, then the short reason */
			ad_warn(err, "%s", rerr.msg);
			fail_run(a, (int)n, "overrun at t=%.3f s", t);
		} else {
			fail_run(a, (int)n, "device error at t=%.3f s: %.200s", t, rerr.msg);
		}
		return 1;
	}
	const uint32_t *last = a->buf + (size_t)(n - 1) * a->nch;
	for (size_t c = 0; c < a->nch; c++)
		a->volts_now[c] = daq_raw_to_range(&a->info[c].conv, last[c]);
	a->have_volts = 1;
	rc = process_chunk(a, a->buf, (size_t)n, err);
	if (rc)
		return rc;
	a->scan += (uint64_t)n;
	a->res->scans_read = a->scan;
	return 0;
}

/* The per-iteration hook (the igniter sequence): may trigger or stop. */
static int run_hook(struct acq *a, struct ad_error *err)
{
	struct ad_error rerr = AD_ERROR_INIT(ad_error_log(err));
	struct acq_iter it = { a->dev, a->scan, (double)a->scan * a->dt, a->triggered,
			       a->force_now, 0, 0, a->have_volts ? a->volts_now : NULL, a->nch };
	int rc;

	if (!a->o->hook)
		return 0;
	rc = a->o->hook(&it, a->o->hook_user, &rerr);
	if (rc) {
		fail_run(a, rc, "%.290s", rerr.msg);
		return 1;
	}
	if (it.trigger && !a->triggered) {
		rc = do_trigger(a, a->scan, err);
		if (rc)
			return rc;
	}
	if (it.stop)
		set_stop(a, ACQ_STOP_HOOK, a->scan);
	return 0;
}

/* Reads until a stop rule, a request, the hook or a failure ends the run. */
static int run_loop(struct acq *a, struct ad_error *err)
{
	double interval = a->o->status_interval_s > 0 ? a->o->status_interval_s
						       : ACQ_STATUS_INTERVAL_S;
	double next_status = ad_now_s();
	int rc;

	for (;;) {
		check_stop_requests(a);
		if (a->stop)
			return 0;
		if ((rc = fire_when_ring_full(a, err)) != 0 || (rc = read_chunk(a, err)) != 0 ||
		    (rc = run_hook(a, err)) != 0)
			return rc < 0 ? rc : 0;
		double now = ad_now_s();
		if (now >= next_status) {
			report(a, a->res->rows_written);
			next_status = now + interval;
		}
	}
}

/* Device, run file, stream; trigger = none triggers at scan 0. */
static int begin(struct acq *a, struct ad_error *err)
{
	int rc = setup(a, err);

	if (rc)
		return rc;
	rc = runfile_create(a->o->out_path, a->o->overwrite, &a->w, err);
	if (rc)
		return rc;
	ad_utc_iso8601(a->start_utc, sizeof(a->start_utc));
	rc = daq_stream_start(a->dev, err);
	if (rc) {
		ad_error_prefix(err, "%s", a->rig->path);
		return rc;
	}
	if (a->rig->trigger == RIG_TRIGGER_NONE)
		return do_trigger(a, 0, err);
	return 0;
}

/* After a failure mid-run: keep what was written, marked incomplete with the reason. */
static void abort_file(struct acq *a, struct ad_error *err)
{
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));

	if (!a->w)
		return;
	if (a->header_done) {
		runfile_finish(a->w, 0, err->msg, &e2);
		a->res->finished = 1;
	} else {
		runfile_abort(a->w);
	}
	a->w = NULL;
}

/* The loop ended: the header if the trigger never came, the result, the trailer. */
static int finish(struct acq *a, struct ad_error *err)
{
	struct acq_result *res = a->res;
	enum acq_stop why;
	int rc;

	daq_stream_stop(a->dev);
	why = (enum acq_stop)(a->stop - 1);
	if (!a->header_done) {
		/* never triggered: keep what the ring holds, times from the start */
		a->trig_scan = 0;
		rc = write_header(a, err);
		if (!rc)
			rc = ring_flush(a, err);
		if (rc) {
			abort_file(a, err);
			return rc;
		}
	}
	res->stop = why;
	res->complete = why != ACQ_STOP_CANCEL && why != ACQ_STOP_ERROR;
	res->peak = a->triggered ? a->peak : NAN;
	res->peak_time_s = a->triggered ? ((double)a->peak_scan - (double)a->trig_scan) * a->dt : NAN;
	finish_reason(a, why, a->detail);
	if (res->clipped)
		ad_warn(err, "%s: %llu samples at the ends of the ADC range (clipped)", a->o->out_path,
			(unsigned long long)res->clipped);
	report(a, res->rows_written);
	rc = runfile_finish(a->w, res->complete, res->complete && !res->clipped &&
				  why == ACQ_STOP_END ? NULL : res->reason, err);
	a->w = NULL;
	res->finished = rc == 0;
	if (!rc && a->rc_run) {
		rc = a->rc_run;
		ad_error_set(err, a->rc_run, "%s (data up to it kept in %s, marked incomplete)",
			     res->reason, a->o->out_path);
	}
	return rc;
}

int acq_run(const struct acq_options *o, struct acq_result *res, struct ad_error *err)
{
	struct acq a;
	int rc;

	memset(&a, 0, sizeof(a));
	memset(res, 0, sizeof(*res));
	a.o = o;
	a.rig = o->rig;
	a.res = res;
	a.uri = o->device ? o->device : o->rig->device;
	a.peak = -INFINITY;

	rc = begin(&a, err);
	if (!rc) {
		rc = run_loop(&a, err);
		if (rc)
			abort_file(&a, err);
		else
			rc = finish(&a, err);
	}
	if (a.w) {
		runfile_abort(a.w);
		unlink(o->out_path);	/* nothing recorded: no empty run file */
	}
	if (a.dev)
		daq_close(a.dev);
	for (size_t c = 0; c < RIG_MAX_CHANNELS; c++)
		free(a.cv[c].table);
	free(a.ring);
	free(a.buf);
	free(a.rows);
	return rc;
}
