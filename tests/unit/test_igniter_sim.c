/*
 * test_igniter_sim.c - the safety sequence on the simulated stand through
 * the real device interface (no test io): the sim's continuity circuit
 * (docs/sim.md: 5 V, 3.3 kOhm pull-up, 1 kOhm limiter + 1 Ohm igniter,
 * 1 MOhm ADC) gives the readings the sequence judges, and the sim's
 * igniter output lights the motor igniter_delay_s after the rising edge,
 * so the stream itself shows that the output went high, once, at the
 * firing pulse, and never without it.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "daq/device.h"
#include "daq/igniter.h"
#include "tests/test.h"

#define RATE_HZ 2000.0
/* Continuity readings of the sim's circuit (closed form above). */
#define GOOD_V (5.0 * (1001.0 * 1e6 / (1001.0 + 1e6)) / (3300.0 + 1001.0 * 1e6 / (1001.0 + 1e6)))
#define OPEN_V (5.0 * 1e6 / (3300.0 + 1e6))
/* One LSB of the sim's 16-bit +-10 V ADC. */
#define LSB_V (20.0 / 65535.0)

struct seen {
	int fired_reports, safe_reports, refused, aborted;
	double continuity_v;
	char last[512];
};

static void on_status(const struct igniter_status *st, void *user)
{
	struct seen *s = user;
	if (st->state == IGNITER_FIRING)
		s->fired_reports++;
	if (st->event == IGNITER_EV_STATE && st->state == IGNITER_SAFE)
		s->safe_reports++;
	if (st->event == IGNITER_EV_REFUSED)
		s->refused++;
	if (st->event == IGNITER_EV_ABORTED)
		s->aborted++;
	snprintf(s->last, sizeof(s->last), "%s", st->message);
	s->continuity_v = st->continuity_v;
}

static struct daq_device *open_sim(const char *igniter)
{
	char uri[1024];
	struct ad_error err = TEST_ERROR;
	struct daq_device *dev = NULL;
	snprintf(uri, sizeof(uri), "sim:stand?motor=%s&speed=max&seed=5&igniter=%s",
		 test_fixture("motors/AeroTech_F32T.eng"), igniter);
	int rc = daq_open(uri, &dev, &err);
	CHECK_MSG(rc == 0, "daq_open: %s", err.msg);
	return dev;
}

static struct igniter_config config(void)
{
	struct igniter_config c;
	memset(&c, 0, sizeof(c));
	c.rig_name = "sim stand";
	c.output.subdevice = 1;
	c.output.channel = 0;
	c.continuity_present = 1;
	c.continuity.subdevice = 0;
	c.continuity.channel = 2;
	c.continuity_min_v = 0.5;
	c.continuity_max_v = 3.0;
	c.arm_timeout_s = 20;
	c.countdown_s = 1;
	c.pulse_s = 0.5;
	return c;
}

/*
 * Streams the load cell for duration_s of stream time, stepping the
 * igniter with stream time (arm at 0.1 s, confirm at 0.2 s when arm is
 * set); returns the first stream time at which the cell reads above
 * 0.05 V (about 5 N), or -1.
 */
static double run(struct daq_device *dev, struct igniter *ig, int arm, double duration_s,
		  double *fired_at_s)
{
	struct daq_channel_req ch = { "thrust", 0, 0, 0, DAQ_AREF_DIFF };
	struct daq_stream_config cfg = { RATE_HZ, 1, &ch, 0, 0 };
	struct daq_channel_info info;
	struct ad_error err = TEST_ERROR;
	uint32_t buf[256];
	uint64_t scan = 0;
	double lit = -1;
	int armed = 0, confirmed = 0;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), 0);
	CHECK_INT(daq_channel_info(dev, 0, &info), 0);
	CHECK_INT(daq_stream_start(dev, &err), 0);
	while ((double)scan / RATE_HZ < duration_s) {
		long n = daq_stream_read(dev, buf, 40, 1000, &err);	/* 20 ms chunks */
		if (n <= 0)
			break;
		for (long i = 0; i < n; i++) {
			double v = daq_raw_to_range(&info.conv, buf[i]);
			if (lit < 0 && v > 0.05)
				lit = (double)(scan + (uint64_t)i) / RATE_HZ;
		}
		scan += (uint64_t)n;
		double t = (double)scan / RATE_HZ;
		if (arm && !armed && t >= 0.1) {
			CHECK_INT(igniter_arm(ig, t, &err), 0);
			armed = 1;
		}
		if (arm && armed && !confirmed && t >= 0.2) {
			int rc = igniter_confirm(ig, "sim stand", NULL, t, &err);
			CHECK_MSG(rc == 0, "confirm: %s", err.msg);
			confirmed = 1;
		}
		if (armed)
			igniter_step(ig, t, &err);
	}
	daq_stream_stop(dev);
	if (fired_at_s)
		igniter_fired(ig, fired_at_s);
	return lit;
}

TEST(good_igniter_fires_once_at_the_pulse)
{
	struct daq_device *dev = open_sim("good");
	struct igniter_config c = config();
	struct seen s = { 0 };
	struct igniter *ig = NULL;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_new(dev, &c, NULL, on_status, &s, &ig, &err), 0);
	double fired_at = -1;
	double lit = run(dev, ig, 1, 4.0, &fired_at);
	CHECK_INT(s.fired_reports, 1);
	CHECK_INT(s.safe_reports, 1);
	CHECK_INT(igniter_state(ig), IGNITER_SAFE);
	/* Fired 1 s (countdown) after the confirmation at 0.2 s, to the 20 ms chunk. */
	CHECK_NEAR(fired_at, 1.2, 0.021);
	/*
	 * The motor lit igniter_delay_s = 0.3 s after the rising edge
	 * (docs/sim.md), and the F32T curve then reaches the 0.05 V threshold
	 * (0.05 * 98.0665 = 4.903 N) between its points (0.204 s, 3.571 N)
	 * and (0.208 s, 7.969 N): at 0.204 + 0.004 * 1.332 / 4.398 = 0.2052 s.
	 * Tolerance: the stand's 120 Hz response and one scan (0.5 ms).
	 */
	CHECK(lit > 0);
	CHECK_NEAR(lit - fired_at, 0.3 + 0.2052, 0.004);
	igniter_free(ig);
	daq_close(dev);
}

TEST(continuity_reading_is_the_sim_circuit)
{
	struct daq_device *dev = open_sim("good");
	struct daq_channel_req ch = { "igniter", 0, 2, 0, DAQ_AREF_GROUND };
	struct ad_error err = TEST_ERROR;
	double v = 0;
	CHECK_INT(daq_read_single(dev, &ch, &v, &err), 0);
	CHECK_NEAR(v, GOOD_V, LSB_V);
	daq_close(dev);
}

TEST(without_arming_the_motor_never_lights)
{
	struct daq_device *dev = open_sim("good");
	struct igniter_config c = config();
	struct seen s = { 0 };
	struct igniter *ig = NULL;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_new(dev, &c, NULL, on_status, &s, &ig, &err), 0);
	CHECK(run(dev, ig, 0, 4.0, NULL) < 0);	/* no output_set(1): no thrust */
	CHECK_INT(s.fired_reports, 0);
	igniter_free(ig);
	daq_close(dev);
}

static void refused_with(const char *which, const char *want_text, double want_v)
{
	struct daq_device *dev = open_sim(which);
	struct igniter_config c = config();
	struct seen s = { 0 };
	struct igniter *ig = NULL;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_new(dev, &c, NULL, on_status, &s, &ig, &err), 0);
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "sim stand", NULL, 1.0, &err), AD_ERR_SAFETY);
	CHECK_MSG(strstr(err.msg, want_text) != NULL, "%s: %s", which, err.msg);
	/* the reading judged is the circuit's, to one LSB of the ADC, and is in the message */
	CHECK_NEAR(s.continuity_v, want_v, LSB_V);
	char v[32];
	snprintf(v, sizeof(v), "continuity %.3f V", s.continuity_v);
	CHECK_MSG(strstr(err.msg, v) != NULL, "%s: want %s in: %s", which, v, err.msg);
	CHECK_INT(s.refused, 1);
	/* and the stream after the refusal shows no ignition */
	CHECK(run(dev, ig, 0, 2.0, NULL) < 0);
	igniter_free(ig);
	daq_close(dev);
}

TEST(open_igniter_refuses_with_the_sim_reading)
{
	refused_with("open", "open igniter", OPEN_V);
}

TEST(shorted_igniter_refuses_with_the_sim_reading)
{
	refused_with("short", "shorted firing line", 0.0);
}

TEST(abort_in_the_countdown_never_lights)
{
	struct daq_device *dev = open_sim("good");
	struct igniter_config c = config();
	struct seen s = { 0 };
	struct igniter *ig = NULL;
	struct ad_error err = TEST_ERROR;
	c.countdown_s = 3;
	CHECK_INT(igniter_new(dev, &c, NULL, on_status, &s, &ig, &err), 0);
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "sim stand", NULL, 0.0, &err), 0);
	CHECK_INT(igniter_step(ig, 1.0, &err), 0);
	igniter_abort(ig, "key pressed");
	CHECK_INT(s.aborted, 1);
	CHECK(run(dev, ig, 0, 5.0, NULL) < 0);
	CHECK_INT(s.fired_reports, 0);
	igniter_free(ig);
	daq_close(dev);
}
