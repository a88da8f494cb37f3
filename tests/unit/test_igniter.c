/*
 * test_igniter.c - the safety sequence (daq/igniter.c) driven by a
 * recording io: every output call, continuity reading and status report
 * goes into one ordered log, so each test can assert what happened and in
 * which order (output low BEFORE the abort is reported). Times are fed by
 * the test, so timeouts and pulse lengths are exact.
 */
#include <math.h>
#include <string.h>

#include "daq/igniter.h"
#include "tests/test.h"

enum rec_kind { REC_CONFIG, REC_SET, REC_READ, REC_STATUS };

struct rec {
	enum rec_kind kind;
	int value;			/* SET: on; STATUS: event */
	enum igniter_state state;	/* STATUS */
	char msg[400];
};

struct fake {
	struct rec log[200];
	int n;
	double continuity_v;
	int read_fails, set_on_fails;
	int output_on;
	/* abort from inside the callback when this state is reported */
	int abort_in_state;
	struct igniter *ig;
};

static void add(struct fake *f, enum rec_kind k, int value, enum igniter_state st,
		const char *msg)
{
	if (f->n >= (int)(sizeof(f->log) / sizeof(f->log[0])))
		return;
	struct rec *r = &f->log[f->n++];
	r->kind = k;
	r->value = value;
	r->state = st;
	snprintf(r->msg, sizeof(r->msg), "%s", msg ? msg : "");
}

static int f_config(void *user, const struct daq_output_req *req, struct ad_error *err)
{
	(void)req;
	(void)err;
	add(user, REC_CONFIG, 0, 0, NULL);
	return 0;
}

static int f_set(void *user, int on, struct ad_error *err)
{
	struct fake *f = user;
	add(f, REC_SET, on, 0, NULL);
	if (on && f->set_on_fails)
		return ad_error_set(err, AD_ERR_DEVICE, "fake: write failed");
	f->output_on = on;
	return 0;
}

static int f_read(void *user, const struct daq_channel_req *ch, double *v,
		  struct ad_error *err)
{
	struct fake *f = user;
	add(f, REC_READ, ch->channel, 0, NULL);
	if (f->read_fails)
		return ad_error_set(err, AD_ERR_DEVICE, "fake: device lost (ENODEV)");
	*v = f->continuity_v;
	return 0;
}

static void f_status(const struct igniter_status *st, void *user)
{
	struct fake *f = user;
	add(f, REC_STATUS, st->event, st->state, st->message);
	if (f->abort_in_state >= 0 && st->event == IGNITER_EV_STATE &&
	    (int)st->state == f->abort_in_state) {
		f->abort_in_state = -1;
		igniter_abort(f->ig, "key pressed");
	}
}

/* Sim stand sense circuit (docs/hardware.md): good ~1.16 V, open ~4.98 V, short 0 V. */
#define GOOD_V 1.163
#define OPEN_V 4.984
#define SHORT_V 0.0

static struct igniter_config config(void)
{
	struct igniter_config c;
	memset(&c, 0, sizeof(c));
	c.rig_name = "test stand";
	c.output.subdevice = 1;
	c.output.channel = 0;
	c.continuity_present = 1;
	c.continuity.subdevice = 0;
	c.continuity.channel = 2;
	c.continuity_min_v = 0.5;
	c.continuity_max_v = 3.0;
	c.arm_timeout_s = 20;
	c.countdown_s = 5;
	c.pulse_s = 1;
	return c;
}

static struct igniter *make(struct fake *f, const struct igniter_config *c)
{
	struct igniter_io io = { f_config, f_set, f_read, f };
	struct ad_error err = TEST_ERROR;
	struct igniter *ig = NULL;
	memset(f, 0, sizeof(*f));
	f->continuity_v = GOOD_V;
	f->abort_in_state = -1;
	int rc = igniter_new(NULL, c, &io, f_status, f, &ig, &err);
	CHECK_MSG(rc == 0, "igniter_new: %s", err.msg);
	f->ig = ig;
	return ig;
}

static int count(const struct fake *f, enum rec_kind k, int value)
{
	int n = 0;
	for (int i = 0; i < f->n; i++)
		if (f->log[i].kind == k && f->log[i].value == value)
			n++;
	return n;
}

/* Index of the first status with this event, or -1. */
static int find_event(const struct fake *f, int ev)
{
	for (int i = 0; i < f->n; i++)
		if (f->log[i].kind == REC_STATUS && f->log[i].value == ev)
			return i;
	return -1;
}

/*
 * The safety property: the last output call before status index i is
 * "off", and no "on" comes after it.
 */
static int low_before(const struct fake *f, int i)
{
	int last = -1;
	for (int k = 0; k < i; k++)
		if (f->log[k].kind == REC_SET)
			last = f->log[k].value;
	for (int k = i; k < f->n; k++)
		if (f->log[k].kind == REC_SET && f->log[k].value == 1)
			return 0;
	return last == 0;
}

static void arm_and_confirm(struct fake *f, struct igniter *ig, double t_confirm)
{
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_state(ig), IGNITER_ARMED);
	int rc = igniter_confirm(ig, "  test stand \n", NULL, t_confirm, &err);
	CHECK_MSG(rc == 0, "confirm: %s", err.msg);
	(void)f;
}

TEST(full_sequence_fires_for_exactly_the_pulse)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	arm_and_confirm(&f, ig, 2.0);
	CHECK_INT(igniter_state(ig), IGNITER_COUNTDOWN);
	CHECK_INT(count(&f, REC_READ, 2), 1);	/* continuity read once, channel 2 */
	int ticks = 0;
	double t;
	for (t = 2.1; t < 7.0 - 1e-9; t += 0.1) {
		CHECK_INT(igniter_step(ig, t, &err), 0);
		CHECK(!igniter_output_on(ig));
	}
	for (int i = 0; i < f.n; i++)
		if (f.log[i].kind == REC_STATUS && f.log[i].value == IGNITER_EV_TICK)
			ticks++;
	CHECK_INT(ticks, 4);	/* 4, 3, 2, 1 after the initial "COUNTDOWN 5 s" */
	CHECK_INT(count(&f, REC_SET, 1), 0);
	CHECK_INT(igniter_step(ig, 7.0, &err), 0);	/* countdown over: fire */
	CHECK_INT(igniter_state(ig), IGNITER_FIRING);
	CHECK(igniter_output_on(ig));
	double fired_at = -1;
	CHECK(igniter_fired(ig, &fired_at));
	CHECK_NEAR(fired_at, 7.0, 1e-12);
	CHECK_INT(igniter_step(ig, 7.999, &err), 0);
	CHECK(igniter_output_on(ig));
	CHECK_INT(igniter_step(ig, 8.0, &err), 1);	/* pulse of exactly 1 s */
	CHECK(!igniter_output_on(ig));
	CHECK_INT(igniter_state(ig), IGNITER_SAFE);
	CHECK_INT(count(&f, REC_SET, 1), 1);
	/* The FIRING report precedes the rising edge. */
	int fire_st = -1, on_at = -1;
	for (int i = 0; i < f.n; i++) {
		if (fire_st < 0 && f.log[i].kind == REC_STATUS && f.log[i].state == IGNITER_FIRING)
			fire_st = i;
		if (on_at < 0 && f.log[i].kind == REC_SET && f.log[i].value == 1)
			on_at = i;
	}
	CHECK(fire_st >= 0 && on_at > fire_st);
	CHECK_INT(f.log[f.n - 1].kind, REC_STATUS);
	CHECK(strstr(f.log[f.n - 1].msg, "SAFE") != NULL);
	CHECK_INT(f.log[f.n - 2].kind, REC_SET);
	CHECK_INT(f.log[f.n - 2].value, 0);
	igniter_free(ig);
}

TEST(nothing_touched_before_arming)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	CHECK_INT(igniter_state(ig), IGNITER_DISARMED);
	igniter_free(ig);
	CHECK_INT(f.n, 0);	/* no configure, no set, no read */
}

TEST(wrong_name_refuses)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand 2", NULL, 1.0, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "test stand 2") != NULL);
	int i = find_event(&f, IGNITER_EV_REFUSED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK_INT(count(&f, REC_READ, 2), 0);	/* no continuity check */
	CHECK_INT(igniter_state(ig), IGNITER_SAFE);
	CHECK(igniter_step(ig, 2.0, &err) < 0);	/* stays ended */
	igniter_free(ig);
}

TEST(arming_times_out)
{
	struct fake f;
	struct igniter_config c = config();
	c.arm_timeout_s = 20;
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_arm(ig, 100.0, &err), 0);
	CHECK_INT(igniter_step(ig, 119.99, &err), 0);
	CHECK_INT(igniter_state(ig), IGNITER_ARMED);
	CHECK_INT(igniter_step(ig, 120.0, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "timed out") != NULL);
	int i = find_event(&f, IGNITER_EV_ABORTED);
	CHECK(i >= 0 && low_before(&f, i));
	/* A confirmation after the timeout is too late. */
	CHECK(igniter_confirm(ig, "test stand", NULL, 121.0, &err) < 0);
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(late_confirmation_times_out)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand", NULL, 20.5, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "timed out") != NULL);
	CHECK_INT(count(&f, REC_READ, 2), 0);
	igniter_free(ig);
}

TEST(open_igniter_refuses_with_reading)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.continuity_v = OPEN_V;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand", NULL, 1.0, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "4.984 V") != NULL);
	CHECK(strstr(err.msg, "open igniter") != NULL);
	int i = find_event(&f, IGNITER_EV_REFUSED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(shorted_igniter_refuses_with_reading)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.continuity_v = SHORT_V;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand", NULL, 1.0, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "0.000 V") != NULL);
	CHECK(strstr(err.msg, "shorted") != NULL);
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(streamed_continuity_value_is_used)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	double v = OPEN_V;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand", &v, 1.0, &err), AD_ERR_SAFETY);
	CHECK_INT(count(&f, REC_READ, 2), 0);	/* no single reading taken */
	igniter_free(ig);
}

TEST(abort_while_armed)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	igniter_abort(ig, "key pressed");
	int i = find_event(&f, IGNITER_EV_ABORTED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK(strstr(f.log[i].msg, "while armed") != NULL);
	CHECK(igniter_confirm(ig, "test stand", NULL, 1.0, &err) < 0);
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(abort_during_continuity_check)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.abort_in_state = IGNITER_CONTINUITY;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK(igniter_confirm(ig, "test stand", NULL, 1.0, &err) < 0);
	CHECK(igniter_state(ig) == IGNITER_SAFE);
	int i = find_event(&f, IGNITER_EV_ABORTED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK(strstr(f.log[i].msg, "while continuity") != NULL);
	for (double t = 1.0; t < 10; t += 0.5)
		CHECK(igniter_step(ig, t, &err) < 0);
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(abort_during_countdown)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_step(ig, 4.0, &err), 0);
	igniter_abort(ig, "Ctrl-C");
	int i = find_event(&f, IGNITER_EV_ABORTED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK(strstr(f.log[i].msg, "while countdown: Ctrl-C") != NULL);
	CHECK(igniter_step(ig, 6.5, &err) < 0);	/* past the planned firing time */
	CHECK_INT(count(&f, REC_SET, 1), 0);
	CHECK(!igniter_fired(ig, NULL));
	igniter_free(ig);
}

TEST(abort_at_the_firing_report_never_raises)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.abort_in_state = IGNITER_FIRING;
	arm_and_confirm(&f, ig, 1.0);
	CHECK(igniter_step(ig, 6.0, &err) < 0);
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(signal_during_pulse_drives_low_first)
{
	struct fake f;
	struct igniter_config c = config();
	c.pulse_s = 3.0;
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_step(ig, 6.0, &err), 0);
	CHECK(igniter_output_on(ig));
	igniter_abort(ig, "signal SIGTERM");
	CHECK(!igniter_output_on(ig));
	CHECK(!f.output_on);
	int i = find_event(&f, IGNITER_EV_ABORTED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK(strstr(f.log[i].msg, "while firing: signal SIGTERM") != NULL);
	CHECK(igniter_step(ig, 7.0, &err) < 0);
	CHECK_INT(count(&f, REC_SET, 1), 1);
	igniter_free(ig);
}

TEST(lost_device_during_pulse_drives_low_first)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = { 0 }, cause = { 0 };
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_step(ig, 6.0, &err), 0);
	CHECK(igniter_output_on(ig));
	ad_error_set(&cause, AD_ERR_DEVICE, "/dev/comedi0: device lost: No such device");
	igniter_fail(ig, &cause);
	CHECK(!f.output_on);
	int i = find_event(&f, IGNITER_EV_FAILED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK(strstr(f.log[i].msg, "device lost") != NULL);
	CHECK_INT(igniter_step(ig, 6.5, &err), AD_ERR_DEVICE);
	igniter_free(ig);
}

TEST(continuity_read_error_fails_safe)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.read_fails = 1;
	CHECK_INT(igniter_arm(ig, 0.0, &err), 0);
	CHECK_INT(igniter_confirm(ig, "test stand", NULL, 1.0, &err), AD_ERR_DEVICE);
	CHECK(strstr(err.msg, "continuity check failed") != NULL);
	int i = find_event(&f, IGNITER_EV_FAILED);
	CHECK(i >= 0 && low_before(&f, i));
	CHECK_INT(count(&f, REC_SET, 1), 0);
	igniter_free(ig);
}

TEST(failed_rising_edge_drives_low)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	f.set_on_fails = 1;
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_step(ig, 6.0, &err), AD_ERR_DEVICE);
	CHECK(strstr(err.msg, "firing failed") != NULL);
	int i = find_event(&f, IGNITER_EV_FAILED);
	CHECK(i >= 0 && low_before(&f, i));
	igniter_free(ig);
}

TEST(free_mid_pulse_drives_low)
{
	struct fake f;
	struct igniter_config c = config();
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_step(ig, 6.0, &err), 0);
	CHECK(f.output_on);
	igniter_free(ig);
	CHECK(!f.output_on);
	CHECK_INT(f.log[f.n - 1].kind, REC_SET);
	CHECK_INT(f.log[f.n - 1].value, 0);
}

TEST(zero_countdown_fires_at_confirmation)
{
	struct fake f;
	struct igniter_config c = config();
	c.countdown_s = 0;
	struct igniter *ig = make(&f, &c);
	struct ad_error err = TEST_ERROR;
	arm_and_confirm(&f, ig, 1.0);
	CHECK_INT(igniter_state(ig), IGNITER_FIRING);
	CHECK_INT(igniter_step(ig, 2.0, &err), 1);
	igniter_free(ig);
}

TEST(config_is_validated_naming_the_key)
{
	struct igniter_io io = { f_config, f_set, f_read, NULL };
	struct ad_error err = TEST_ERROR;
	struct igniter *ig = NULL;
	struct igniter_config c = config();
	c.pulse_s = 3.5;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "[igniter] pulse_s = 3.5") != NULL);
	c = config();
	c.pulse_s = IGNITER_PULSE_CAP_S;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), 0);
	igniter_free(ig);
	c = config();
	c.pulse_s = 0;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_RANGE);
	c = config();
	c.continuity_present = 0;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_SAFETY);
	CHECK(strstr(err.msg, "continuity_channel") != NULL);
	c = config();
	c.continuity_min_v = 3;
	c.continuity_max_v = 1;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_RANGE);
	c = config();
	c.arm_timeout_s = 0;
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "arm_timeout_s") != NULL);
	c = config();
	c.rig_name = "";
	CHECK_INT(igniter_new(NULL, &c, &io, NULL, NULL, &ig, &err), AD_ERR_ARG);
}
