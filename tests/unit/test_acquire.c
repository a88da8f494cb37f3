/*
 * test_acquire.c - the acquisition loop on the simulated stand at
 * speed=max: row counts from the stop rules, the pre-trigger ring buffer
 * and its negative times, the three triggers, the burnout + tail stop,
 * the calibration applied per row, overrun, stop requests and
 * cancellation, the hook, and the setup errors that name the rig key.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include "common/log.h"
#include "common/util.h"
#include "daq/acquire.h"
#include "common/format/rig.h"
#include "common/format/runfile.h"

static char rig_path[512], run_path[512];

/* Writes a rig file with the given [rig] lines and one force channel. */
static void write_rig(const char *rig_lines, const char *device)
{
	static int count;
	FILE *f;

	snprintf(rig_path, sizeof(rig_path), "%s/t%d.rig", test_tmpdir(), count);
	snprintf(run_path, sizeof(run_path), "%s/run%d.csv", test_tmpdir(), count++);
	f = fopen(rig_path, "w");
	fprintf(f, "[rig]\nname = test stand\ndevice = %s\n%s\n"
		   "[channel thrust]\nquantity = force\nunit = N\nchannel = 0\n"
		   "cal_slope = 98.0665\ncal_offset = 0.5\n", device, rig_lines);
	fclose(f);
}

static int run(struct rig *r, struct acq_options *o, struct acq_result *res, struct ad_error *err)
{
	int rc = rig_load(rig_path, r, err);
	if (rc)
		return rc;
	o->rig = r;
	o->out_path = run_path;
	o->overwrite = 1;
	return acq_run(o, res, err);
}

static struct ad_table *read_run(void)
{
	struct ad_table *t = NULL;
	struct ad_error e = TEST_ERROR;
	if (table_read(run_path, NULL, &t, &e) != 0) {
		printf("  table_read: %s\n", e.msg);
		return NULL;
	}
	return t;
}

static char motor_uri[600];
static const char *sim_motor(const char *extra)
{
	snprintf(motor_uri, sizeof(motor_uri), "sim:stand?motor=%s&speed=max%s",
		 test_fixture("motors/AeroTech_G80T.eng"), extra);
	return motor_uri;
}

TEST(trigger_none_records_from_start_until_max_duration)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 1000\ntrigger = none\nmax_duration_s = 2.5", "sim:stand?speed=max&load_kg=1");
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.stop, ACQ_STOP_DURATION);
	CHECK_INT(res.rows_written, 2500);
	struct ad_table *t = read_run();
	CHECK(t != NULL);
	if (!t)
		return;
	CHECK_INT(t->n_rows, 2500);
	CHECK(t->complete);
	CHECK_STR(t->col_names[0], "time_s");
	CHECK_STR(t->col_names[1], "thrust_n");
	CHECK_STR(t->col_names[2], "thrust_raw");
	CHECK_NEAR(t->cols[0][0], 0.0, 0);
	CHECK_NEAR(t->cols[0][2499], 2.499, 1e-9);
	CHECK_STR(table_meta(t, "trigger"), "none");
	CHECK_STR(table_meta(t, "rate_hz"), "1000");
	CHECK_STR(table_meta(t, "backend"), "sim");
	CHECK_STR(table_meta(t, "board"), "sim stand");
	CHECK_STR(table_meta(t, "rig_name"), "test stand");
	/* calibration applied per row: 0.5 + 98.0665 * (-10 + raw * 20/65535) */
	for (size_t i = 0; i < t->n_rows; i += 97) {
		double v = -10.0 + t->cols[2][i] * 20.0 / 65535.0;
		CHECK_NEAR(t->cols[1][i], 0.5 + 98.0665 * v, 0.0005);
	}
	/* 1 kg on the cell, no noise: 9.80665 N + 0.5 within an LSB (0.03 N) */
	CHECK_NEAR(t->cols[1][100], 0.5 + AD_G0, 0.03);
	table_free(t);
}

TEST(command_trigger_keeps_pretrigger_and_stops_after_burnout_plus_tail)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 2000\npretrigger_s = 0.5\ntrigger = command\ntrigger_threshold = 5\n"
		  "tail_s = 0.4\nmax_duration_s = 30",
		  sim_motor("&igniter_delay_s=0.25"));
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.stop, ACQ_STOP_BURNOUT);
	CHECK(res.complete);
	struct ad_table *t = read_run();
	if (!t)
		return;
	/* exactly 0.5 s = 1000 rows before t = 0 */
	CHECK_NEAR(t->cols[0][0], -0.5, 1e-9);
	CHECK_NEAR(t->cols[0][1000], 0.0, 1e-9);
	CHECK_STR(table_meta(t, "pretrigger_scans"), "1000");
	CHECK_STR(table_meta(t, "trigger"), "command");
	/* ignition 0.25 s after the command: below 5 N before, lit soon after */
	size_t first_lit = 0, last_lit = 0;
	double level = 0, peak = 0;
	for (size_t i = 0; i < t->n_rows; i++)
		if (t->cols[1][i] > peak)
			peak = t->cols[1][i];
	level = 0.05 * peak > 5 ? 0.05 * peak : 5;
	for (size_t i = 0; i < t->n_rows; i++)
		if (t->cols[1][i] >= level) {
			if (!first_lit)
				first_lit = i;
			last_lit = i;
		}
	CHECK(t->cols[0][first_lit] > 0.25 && t->cols[0][first_lit] < 0.26);
	/* the run ends tail_s (800 scans) after the last scan at or above the level */
	CHECK_INT(t->n_rows - 1 - last_lit, 800);
	CHECK_NEAR(res.peak, peak, 1e-3);
	table_free(t);
}

TEST(threshold_trigger_fires_on_the_first_scan_above)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 2000\npretrigger_s = 0.2\ntrigger = threshold\ntrigger_threshold = 20\n"
		  "tail_s = 0.2\nmax_duration_s = 30",
		  sim_motor("&fire_at_s=1.0&igniter_delay_s=0"));
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.stop, ACQ_STOP_BURNOUT);
	struct ad_table *t = read_run();
	if (!t)
		return;
	CHECK_NEAR(t->cols[0][0], -0.2, 1e-9);
	CHECK_NEAR(t->cols[0][400], 0.0, 1e-9);
	CHECK(t->cols[1][400] >= 20.0);
	CHECK(t->cols[1][399] < 20.0);
	/* the G80 crosses 20 N on its first ramp (0 -> 89 N in 13 ms) just after 1.0 s */
	CHECK_INT(res.trigger_scan, strtol(table_meta(t, "trigger_scan"), NULL, 10));
	CHECK(res.trigger_scan > 2000 && res.trigger_scan < 2010);
	table_free(t);
}

TEST(threshold_never_reached_keeps_the_ring)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 1000\npretrigger_s = 0.3\ntrigger = threshold\ntrigger_threshold = 20\n"
		  "max_duration_s = 1", "sim:stand?speed=max");
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.triggered, 0);
	CHECK_INT(res.rows_written, 300);
	struct ad_table *t = read_run();
	if (!t)
		return;
	CHECK_STR(table_meta(t, "trigger_scan"), "none");
	CHECK_NEAR(t->cols[0][0], 0.7, 1e-9);	/* the last 0.3 s of the 1 s */
	table_free(t);
}

TEST(overrun_keeps_the_data_and_marks_the_file)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 1000\ntrigger = none\nmax_duration_s = 10",
		  "sim:stand?speed=max&overrun_at_s=1.234");
	CHECK_INT(run(&r, &o, &res, &err), AD_ERR_OVERRUN);
	CHECK(res.finished);
	CHECK(!res.complete);
	CHECK(strstr(err.msg, "overrun at t=1.234 s") != NULL);
	struct ad_table *t = read_run();
	if (!t)
		return;
	CHECK_INT(t->n_rows, 1234);
	CHECK(!t->complete);
	const char *reason = table_meta(t, "reason");
	CHECK(reason && strstr(reason, "overrun at t=1.234 s"));
	table_free(t);
}

struct hook_state {
	uint64_t stop_at, cancel_at, trigger_at;
	int calls;
	volatile sig_atomic_t requests;	/* the run's stop requests (acq_options) */
};

static int test_hook(struct acq_iter *it, void *user, struct ad_error *err)
{
	struct hook_state *h = user;
	(void)err;
	h->calls++;
	if (h->stop_at && it->scan >= h->stop_at && h->requests == 0)
		acq_request_stop(&h->requests);
	if (h->cancel_at && it->scan >= h->cancel_at && h->requests == 0) {
		acq_request_stop(&h->requests);	/* two Ctrl-C before the loop looks again */
		acq_request_stop(&h->requests);
	}
	if (h->trigger_at && it->scan >= h->trigger_at)
		it->trigger = 1;
	return 0;
}

TEST(first_stop_request_keeps_data_second_cancels)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;
	struct hook_state h = { 0 };

	write_rig("rate_hz = 100000\ntrigger = none\ntail_s = 0.5\nmax_duration_s = 100", "sim:stand?speed=max");
	h.stop_at = 200000;
	o.hook = test_hook;
	o.hook_user = &h;
	o.stop_requests = &h.requests;
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.stop, ACQ_STOP_USER);
	CHECK(res.complete);
	/* the first request records the 0.5 s tail (50000 scans) after it, exactly */
	CHECK(res.rows_written >= 250000 && res.rows_written < 260000);
	CHECK_INT((res.rows_written - 50000) % 5000, 0);	/* requested after a whole chunk (50 ms) */
	struct ad_table *t = read_run();
	if (t) {
		CHECK(t->complete);
		CHECK_INT(t->n_rows, res.rows_written);
		table_free(t);
	}

	memset(&h, 0, sizeof(h));
	h.cancel_at = 100000;
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.stop, ACQ_STOP_CANCEL);
	CHECK(!res.complete);
	CHECK(res.rows_written >= 100000);
	t = read_run();
	if (t) {
		CHECK(!t->complete);
		CHECK_STR(table_meta(t, "reason"), "cancelled");
		table_free(t);
	}
}

TEST(hook_triggers_for_the_igniter_sequence)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;
	struct hook_state h = { 0 };

	write_rig("rate_hz = 1000\npretrigger_s = 1\ntrigger = command\nmax_duration_s = 20",
		  "sim:stand?speed=max");
	h.trigger_at = 5000;
	o.hook = test_hook;
	o.hook_user = &h;
	o.hook_triggers = 1;
	o.duration_s = 9;
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK(res.triggered);
	CHECK(res.trigger_scan >= 5000);
	CHECK_INT(res.stop, ACQ_STOP_DURATION);
	/* --duration 9 s from the start: 9000 scans, of which 1000 before the trigger kept */
	CHECK_INT(res.rows_written, 1000 + 9000 - res.trigger_scan);
	CHECK(h.calls > 1);
}

TEST(setup_errors_name_the_rig_key)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	write_rig("rate_hz = 1000\ntrigger = none", "sim:rocket?x=1");
	CHECK(run(&r, &o, &res, &err) < 0);
	CHECK(strstr(err.msg, "[rig] device") && strstr(err.msg, "sim:rocket"));
	CHECK(!res.finished);
	CHECK(access(run_path, F_OK) != 0);	/* no empty run file left behind */

	/* a replayed run has no fire command */
	write_rig("rate_hz = 1000\ntrigger = none\npretrigger_s = 0\nmax_duration_s = 0.5", "sim:stand?speed=max");
	CHECK_INT(run(&r, &o, &res, &err), 0);
	char replay[700];
	snprintf(replay, sizeof(replay), "replay:%s?speed=max", run_path);
	write_rig("rate_hz = 1000\ntrigger = command", replay);
	CHECK(run(&r, &o, &res, &err) < 0);
	CHECK(strstr(err.msg, "trigger = command") != NULL);

	write_rig("rate_hz = 1000\ntrigger = threshold\ntrigger_threshold = 0", "sim:stand?speed=max");
	CHECK(run(&r, &o, &res, &err) < 0);
	CHECK(strstr(err.msg, "trigger_threshold") != NULL);
}

TEST(column_names_carry_the_unit)
{
	struct rig_channel ch = { 0 };
	char buf[64];

	ad_strlcpy(ch.name, "case", sizeof(ch.name));
	ad_strlcpy(ch.unit, "degC", sizeof(ch.unit));
	acq_column_name(&ch, buf, sizeof(buf));
	CHECK_STR(buf, "case_degc");
	ad_strlcpy(ch.unit, "N", sizeof(ch.unit));
	acq_column_name(&ch, buf, sizeof(buf));
	CHECK_STR(buf, "case_n");
	ad_strlcpy(ch.unit, "", sizeof(ch.unit));
	acq_column_name(&ch, buf, sizeof(buf));
	CHECK_STR(buf, "case");
}

TEST(clipped_samples_are_counted_and_reported)
{
	struct rig r;
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = TEST_ERROR;

	/* 120 kg on the 50 kgf cell: 12 V on a +-10 V ADC, every sample clips */
	write_rig("rate_hz = 1000\ntrigger = none\npretrigger_s = 0\nmax_duration_s = 0.5",
		  "sim:stand?speed=max&load_kg=120");
	unsigned w0 = test_log()->warnings;
	CHECK_INT(run(&r, &o, &res, &err), 0);
	CHECK_INT(res.clipped, 500);
	CHECK(res.complete);
	CHECK(strstr(res.reason, "500 samples clipped") != NULL);
	CHECK(test_log()->warnings > w0);
	struct ad_table *t = read_run();
	if (!t)
		return;
	CHECK_INT(t->cols[2][0], 65535);
	const char *reason = table_meta(t, "reason");
	CHECK(reason && strstr(reason, "500 samples clipped"));
	table_free(t);
}
