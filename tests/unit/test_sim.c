/*
 * test_sim.c - the sim backend and the simulated stand, driven through
 * daq_sim_ops directly (no device layer), with exact answers: static
 * load -> volts and raw count, the quantisation step, clipping, the
 * stand's step response (overshoot, ringing frequency), determinism by
 * seed, the igniter delay and circuit, the hum phasor, the Gaussian
 * generator, the vertical stand's weight, pacing and overrun.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>
#include <time.h>

#include "common/util.h"
#include "daq/backend.h"
#include "daq/device.h"
#include "daq/sim.h"

/* The default stand: 2 mV/V, 10 V excitation, 50 kgf cell, gain 250. */
#define DEF_V_PER_N (2e-3 * 10.0 / 490.3325 * 250.0)

struct simdev {
	void *priv;
	double rate;
	struct daq_channel_info info[4];
	size_t n_chan;
};

static int sim_up(struct simdev *s, const char *rest, double rate, const int *chans,
		  size_t n_chan, uint64_t n_scans)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req req[4];
	struct daq_stream_config cfg = { 0 };
	int rc;

	memset(s, 0, sizeof(*s));
	rc = daq_sim_ops.open(rest, &s->priv, &err);
	if (rc) {
		printf("  open %s: %s\n", rest, err.msg);
		return rc;
	}
	for (size_t i = 0; i < n_chan; i++) {
		req[i] = (struct daq_channel_req){ "ch", 0, chans[i], 0, DAQ_AREF_GROUND };
	}
	cfg.rate_hz = rate;
	cfg.n_channels = n_chan;
	cfg.channels = req;
	cfg.n_scans = n_scans;
	rc = daq_sim_ops.configure(s->priv, &cfg, &s->rate, s->info, &err);
	if (!rc)
		rc = daq_sim_ops.start(s->priv, &err);
	if (rc)
		printf("  configure: %s\n", err.msg);
	s->n_chan = n_chan;
	return rc;
}

static void sim_down(struct simdev *s)
{
	if (s->priv) {
		daq_sim_ops.stop(s->priv);
		daq_sim_ops.close(s->priv);
	}
	s->priv = NULL;
}

/* Reads exactly n scans (speed=max) into buf. */
static long sim_get(struct simdev *s, uint32_t *buf, size_t n)
{
	struct ad_error err = TEST_ERROR;
	size_t got = 0;

	while (got < n) {
		long r = daq_sim_ops.read(s->priv, buf + got * s->n_chan, n - got, 1000, &err);
		if (r <= 0)
			return got ? (long)got : r;
		got += (size_t)r;
	}
	return (long)got;
}

static double volts(const struct simdev *s, size_t ch, uint32_t raw)
{
	return daq_raw_to_range(&s->info[ch].conv, raw);
}

TEST(static_load_exact_volts_and_raw)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[1000];

	/* 10 kg on the 50 kgf cell: 98.0665 N -> exactly 1.0 V at the ADC */
	CHECK_INT(sim_up(&s, "stand?load_kg=10&bits=24&range_v=10&speed=max", 1000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 1000), 1000);
	double lsb = 20.0 / 16777215.0;
	uint32_t want = (uint32_t)floor(11.0 / lsb + 0.5);
	for (int i = 0; i < 1000; i++)
		if (buf[i] != want) {
			CHECK_INT(buf[i], want);
			break;
		}
	CHECK_NEAR(volts(&s, 0, buf[999]), 10 * AD_G0 * DEF_V_PER_N, lsb / 2);
	CHECK_NEAR(10 * AD_G0 * DEF_V_PER_N, 1.0, 1e-12);
	CHECK_INT(s.info[0].maxdata, 16777215);
	CHECK_INT(sim_priv_ctx(s.priv)->adc.clipped, 0);
	sim_down(&s);
}

TEST(quantisation_step_and_rounding)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[10];
	struct ad_error err = TEST_ERROR;
	/* 8 bits over +-1 V: one LSB is 2/255 V */
	double lsb = 2.0 / 255.0;

	CHECK_INT(sim_up(&s, "stand?bits=8&range_v=1&speed=max", 100, &ch0, 1, 0), 0);
	CHECK_NEAR(s.info[0].conv.coef[1], lsb, 1e-15);
	CHECK_NEAR(s.info[0].conv.coef[0], -1.0, 0);
	/* volts v = kg * g0 * V_PER_N; place loads 0.3 and 0.7 LSB above step 140 */
	double base = -1.0 + 140 * lsb;
	double kg_lo = (base + 0.3 * lsb) / (AD_G0 * DEF_V_PER_N);
	double kg_hi = (base + 0.7 * lsb) / (AD_G0 * DEF_V_PER_N);
	CHECK_INT(daq_sim_ops.sim_set_load_kg(s.priv, kg_lo, &err), 0);
	sim_down(&s);
	char uri[128];
	snprintf(uri, sizeof(uri), "stand?bits=8&range_v=1&speed=max&load_kg=%.17g", kg_lo);
	CHECK_INT(sim_up(&s, uri, 100, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 10), 10);
	CHECK_INT(buf[9], 140);
	sim_down(&s);
	snprintf(uri, sizeof(uri), "stand?bits=8&range_v=1&speed=max&load_kg=%.17g", kg_hi);
	CHECK_INT(sim_up(&s, uri, 100, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 10), 10);
	CHECK_INT(buf[9], 141);
	CHECK_NEAR(volts(&s, 0, 141) - volts(&s, 0, 140), lsb, 1e-15);
	sim_down(&s);
}

TEST(clipping_flagged_and_counted)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[500];

	/* 12 kg -> 1.2 V on a +-1 V ADC: every sample clips high */
	CHECK_INT(sim_up(&s, "stand?bits=12&range_v=1&speed=max&load_kg=12", 1000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 500), 500);
	CHECK_INT(buf[0], 4095);
	CHECK_INT(buf[499], 4095);
	CHECK_INT(sim_priv_ctx(s.priv)->adc.clipped, 500);
	sim_down(&s);
	CHECK_INT(sim_up(&s, "stand?bits=12&range_v=1&speed=max&load_kg=-12", 1000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 200), 200);
	CHECK_INT(buf[0], 0);
	CHECK_INT(sim_priv_ctx(s.priv)->adc.clipped, 200);
	sim_down(&s);
	/* inside the range: nothing clipped */
	CHECK_INT(sim_up(&s, "stand?bits=12&range_v=1&speed=max&load_kg=9", 1000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 200), 200);
	CHECK_INT(sim_priv_ctx(s.priv)->adc.clipped, 0);
	sim_down(&s);
}

/*
 * A load step of 20 kg on a stand with fn = 50 Hz, zeta = 0.1: overshoot
 * exp(-pi zeta / sqrt(1 - zeta^2)) and ringing at fn sqrt(1 - zeta^2),
 * measured from the samples (upward zero crossings of x - final).
 */
TEST(step_response_overshoot_and_ringing_frequency)
{
	struct simdev s;
	int ch0 = 0;
	const double rate = 20000, fn = 50, zeta = 0.1;
	size_t n = 20000;
	uint32_t *buf = malloc(n * sizeof(*buf));
	double *f = malloc(n * sizeof(*f));
	struct ad_error err = TEST_ERROR;

	CHECK_INT(sim_up(&s, "stand?fn_hz=50&zeta=0.1&bits=24&range_v=10&speed=max", rate, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 100), 100);
	CHECK_INT(daq_sim_ops.sim_set_load_kg(s.priv, 20.0, &err), 0);
	CHECK_INT(sim_get(&s, buf, n), (long)n);
	double final = 20.0 * AD_G0;
	double peak = 0;
	size_t ipk = 0;
	for (size_t i = 0; i < n; i++) {
		f[i] = volts(&s, 0, buf[i]) / DEF_V_PER_N;
		if (f[i] > peak) {
			peak = f[i];
			ipk = i;
		}
	}
	/* parabolic refinement of the sampled peak */
	double a = f[ipk - 1], b = f[ipk], c = f[ipk + 1];
	double pk = b + 0.125 * (a - c) * (a - c) / (2 * b - a - c);
	double want_os = exp(-AD_PI * zeta / sqrt(1 - zeta * zeta));
	CHECK_REL((pk - final) / final, want_os, 2e-4);
	/* upward crossings of f - final, linearly interpolated */
	double first = -1, last = -1;
	int crossings = 0;
	for (size_t i = 1; i < n; i++) {
		double y0 = f[i - 1] - final, y1 = f[i] - final;
		if (fabs(y0) < 1e-5 * final || fabs(y1) < 1e-5 * final)
			continue;	/* near the end the ringing is below the LSBs */
		if (y0 < 0 && y1 >= 0) {
			double tc = (i - 1 + y0 / (y0 - y1)) / rate;
			if (first < 0)
				first = tc;
			last = tc;
			crossings++;
		}
	}
	CHECK(crossings > 10);
	double fd = (crossings - 1) / (last - first);
	CHECK_REL(fd, fn * sqrt(1 - zeta * zeta), 1e-4);
	/* and it settles to the static load exactly (static gain 1) */
	CHECK_NEAR(f[n - 1], final, 2 * (20.0 / 16777215.0) / DEF_V_PER_N);
	sim_down(&s);
	free(buf);
	free(f);
}

TEST(determinism_by_seed)
{
	struct simdev s;
	int ch[2] = { 0, 1 };
	uint32_t a[2000], b[2000], c[2000];
	const char *u1 = "stand?noise_v=0.01&hum_v=0.002&seed=42&speed=max";

	CHECK_INT(sim_up(&s, u1, 5000, ch, 2, 0), 0);
	CHECK_INT(sim_get(&s, a, 1000), 1000);
	sim_down(&s);
	CHECK_INT(sim_up(&s, u1, 5000, ch, 2, 0), 0);
	CHECK_INT(sim_get(&s, b, 1000), 1000);
	sim_down(&s);
	CHECK_INT(sim_up(&s, "stand?noise_v=0.01&hum_v=0.002&seed=43&speed=max", 5000, ch, 2, 0), 0);
	CHECK_INT(sim_get(&s, c, 1000), 1000);
	sim_down(&s);
	CHECK(memcmp(a, b, sizeof(a)) == 0);
	CHECK(memcmp(a, c, sizeof(a)) != 0);
}

TEST(gaussian_moments_and_tail)
{
	struct sim_rng r;
	double sum = 0, sum2 = 0, sum4 = 0;
	long beyond3 = 0;
	const long n = 2000000;

	sim_rng_seed(&r, 7);
	for (long i = 0; i < n; i++) {
		double x = sim_gauss(&r);
		sum += x;
		sum2 += x * x;
		sum4 += x * x * x * x;
		if (fabs(x) > 3)
			beyond3++;
	}
	double mean = sum / n, var = sum2 / n - mean * mean;
	/* standard errors: mean 1/sqrt(n) = 7e-4, var sqrt(2/n) = 1e-3 */
	CHECK_NEAR(mean, 0, 3e-3);
	CHECK_NEAR(var, 1, 5e-3);
	CHECK_NEAR(sum4 / n, 3, 0.03);	/* kurtosis of a normal */
	/* P(|x| > 3) = 0.0026998 */
	CHECK_NEAR((double)beyond3 / n, 0.0026998, 0.0002);
}

/*
 * The constant tables of daq/sim_ziggurat.c are Marsaglia & Tsang's
 * recurrence, evaluated again here entry by entry; and, independently of
 * it, every layer of the ziggurat has the same area v: the rectangles
 * x_{i+1} (f(x_i) - f(x_{i+1})), and the base r f(r) plus the normal tail
 * beyond r, sqrt(pi/2) erfc(r / sqrt 2) (the paper's r and v, §2).
 */
TEST(ziggurat_tables_follow_the_recurrence)
{
	const double m = 2147483648.0;	/* 2^31 */
	double dn = SIM_ZIG_R, tn = dn, q = SIM_ZIG_V / exp(-0.5 * dn * dn);
	int bad = 0;

	CHECK_INT(sim_zig_k[0], (uint32_t)((dn / q) * m));
	CHECK_INT(sim_zig_k[1], 0);
	CHECK(sim_zig_w[0] == q / m);
	CHECK(sim_zig_w[SIM_ZIG_LAYERS - 1] == dn / m);
	CHECK(sim_zig_f[0] == 1.0);
	CHECK(sim_zig_f[SIM_ZIG_LAYERS - 1] == exp(-0.5 * dn * dn));
	for (int i = SIM_ZIG_LAYERS - 2; i >= 1 && bad < 3; i--) {
		dn = sqrt(-2.0 * log(SIM_ZIG_V / dn + exp(-0.5 * dn * dn)));
		if (sim_zig_k[i + 1] != (uint32_t)((dn / tn) * m) || sim_zig_f[i] != exp(-0.5 * dn * dn) ||
		    sim_zig_w[i] != dn / m) {
			CHECK_MSG(0, "layer %d differs from the recurrence", i);
			bad++;
		}
		tn = dn;
	}
	double r = SIM_ZIG_R;
	CHECK_REL(r * exp(-0.5 * r * r) + sqrt(AD_PI / 2) * erfc(r / sqrt(2.0)), SIM_ZIG_V, 1e-9);
	/* the top layer (i = 0) takes what the 13 digits of r and v leave: 1.2e-9 off */
	for (int i = 0; i + 1 < SIM_ZIG_LAYERS; i++)
		CHECK_REL(sim_zig_w[i + 1] * m * (sim_zig_f[i] - sim_zig_f[i + 1]), SIM_ZIG_V,
			  i == 0 ? 2e-9 : 1e-9);
}

/* sim:stand names its channels and its igniter line in its description (docs/sim.md). */
TEST(stand_describes_its_channels)
{
	static const char *const names[] = { "load cell", "chamber pressure",
					     "igniter continuity", "case temperature" };
	struct ad_error err = TEST_ERROR;
	struct daq_device *dev = NULL;
	cJSON *d = NULL, *c;
	size_t n = 0;

	CHECK_INT(daq_open("sim:stand?bits=12&range_v=5", &dev, &err), 0);
	if (!dev)
		return;
	CHECK_INT(daq_describe(dev, &d, &err), 0);
	daq_close(dev);
	if (!d)
		return;
	CHECK_STR(cJSON_GetObjectItem(d, "board")->valuestring, "sim stand");
	cJSON_ArrayForEach(c, cJSON_GetObjectItem(d, "channels")) {
		CHECK(n < 4 && strcmp(cJSON_GetObjectItem(c, "name")->valuestring, names[n]) == 0);
		CHECK_INT(cJSON_GetObjectItem(c, "maxdata")->valueint, 4095);
		CHECK_NEAR(cJSON_GetObjectItem(c, "range_min")->valuedouble, -5, 0);
		n++;
	}
	CHECK_INT(n, 4);
	cJSON *subs = cJSON_GetObjectItem(d, "subdevices");
	CHECK_INT(cJSON_GetArraySize(subs), 2);
	CHECK_STR(cJSON_GetObjectItem(cJSON_GetArrayItem(subs, 1), "type")->valuestring, "do");
	CHECK_INT(cJSON_GetObjectItem(cJSON_GetArrayItem(subs, 1), "index")->valueint,
		  SIM_OUTPUT_SUBDEVICE);
	cJSON_Delete(d);
}

TEST(noise_standard_deviation)
{
	struct simdev s;
	int ch0 = 0;
	size_t n = 200000;
	uint32_t *buf = malloc(n * sizeof(*buf));
	double sum = 0, sum2 = 0;

	CHECK_INT(sim_up(&s, "stand?noise_v=0.01&hum_v=0&bits=20&range_v=1&speed=max", 10000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, n), (long)n);
	for (size_t i = 0; i < n; i++) {
		double v = volts(&s, 0, buf[i]);
		sum += v;
		sum2 += v * v;
	}
	double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
	CHECK_REL(sd, 0.01, 0.01);
	CHECK_NEAR(mean, 0, 1e-4);
	sim_down(&s);
	free(buf);
}

TEST(hum_phasor_stays_on_the_sine)
{
	struct simdev s;
	int ch0 = 0;
	size_t n = 1000000;
	uint32_t *buf = malloc(n * sizeof(*buf));

	CHECK_INT(sim_up(&s, "stand?hum_hz=60&hum_v=0.5&bits=24&range_v=1&speed=max", 7000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, n), (long)n);
	double lsb = 2.0 / 16777215.0, worst = 0;
	for (size_t k = 0; k < n; k += 997) {
		double want = 0.5 * sin(2 * AD_PI * 60.0 * (double)k / s.rate);
		double d = fabs(volts(&s, 0, buf[k]) - want);
		if (d > worst)
			worst = d;
	}
	CHECK(worst <= 0.5 * lsb + 1e-9);
	sim_down(&s);
	free(buf);
}

/* First scan at which the pressure channel leaves zero: the ignition. */
static long first_thrust_scan(struct simdev *s, uint32_t *buf, size_t n)
{
	uint32_t zero = buf[1];
	for (size_t i = 0; i < n; i++)
		if (buf[i * s->n_chan + 1] != zero)
			return (long)i;
	(void)s;
	return -1;
}

TEST(igniter_delay_after_fire_command)
{
	struct simdev s;
	int ch[2] = { 0, 1 };
	uint32_t *buf = malloc(2 * 2000 * sizeof(*buf));
	struct ad_error err = TEST_ERROR;
	uint64_t scan = 0;
	char uri[512];

	snprintf(uri, sizeof(uri), "stand?motor=%s&igniter_delay_s=0.2505&bits=16&speed=max",
		 test_fixture("motors/AeroTech_G80T.eng"));
	CHECK_INT(sim_up(&s, uri, 1000, ch, 2, 0), 0);
	CHECK_INT(sim_get(&s, buf, 100), 100);
	CHECK_INT(daq_sim_ops.fire(s.priv, &scan, &err), 0);
	CHECK_INT(scan, 100);
	/* a second command is refused: the motor lights once */
	CHECK(daq_sim_ops.fire(s.priv, &scan, &err) < 0);
	CHECK_INT(sim_get(&s, buf, 1000), 1000);
	/* ignition at 0.1 + 0.2505 = 0.3505 s: first thrust at scan 351, i.e. 251 after */
	uint32_t zero_p = buf[1];
	long first = -1;
	for (long i = 0; i < 1000; i++)
		if (buf[2 * i + 1] != zero_p) {
			first = i;
			break;
		}
	CHECK_INT(first + 100, 351);
	sim_down(&s);
	free(buf);
}

TEST(igniter_output_lights_the_motor_once_and_only_when_good)
{
	static const char *const states[] = { "good", "open", "short" };
	int ch[3] = { 0, 1, 2 };
	uint32_t *buf = malloc(3 * 1500 * sizeof(*buf));
	struct daq_output_req out = { -1, 0, 0, 0, 0 };
	struct daq_channel_req cont = { "continuity", 0, 2, 0, DAQ_AREF_GROUND };
	/* the documented divider: 5 V, 3.3 k pull-up, 1 k + 1 ohm, 1 M ADC */
	double rg = 1001.0 * 1e6 / (1001.0 + 1e6);
	const double want_v[3] = { 5.0 * rg / (3300 + rg), 5.0 * 1e6 / (3300 + 1e6), 0.0 };

	for (int k = 0; k < 3; k++) {
		struct simdev s;
		struct ad_error err = TEST_ERROR;
		char uri[512];
		double v;
		snprintf(uri, sizeof(uri), "stand?motor=%s&igniter=%s&igniter_delay_s=0.0505&speed=max",
			 test_fixture("motors/AeroTech_G80T.eng"), states[k]);
		CHECK_INT(sim_up(&s, uri, 1000, ch, 3, 0), 0);
		CHECK_INT(daq_sim_ops.read_single(s.priv, &cont, &v, &err), 0);
		CHECK_NEAR(v, want_v[k], 20.0 / 65535);
		CHECK_INT(daq_sim_ops.output_configure(s.priv, &out, &err), 0);
		CHECK_INT(sim_get(&s, buf, 200), 200);
		CHECK_INT(daq_sim_ops.output_set(s.priv, 1, &err), 0);
		CHECK_INT(sim_get(&s, buf + 200 * 3, 100), 100);
		CHECK_INT(daq_sim_ops.output_set(s.priv, 0, &err), 0);
		CHECK_INT(daq_sim_ops.output_set(s.priv, 1, &err), 0);	/* no second ignition */
		CHECK_INT(sim_get(&s, buf + 300 * 3, 1200), 1200);
		long first = first_thrust_scan(&s, buf, 1500);
		if (k == 0) {
			/* 0.2 s + 0.0505 s: thrust from scan 251 */
			CHECK_INT(first, 251);
			/* the igniter burnt: continuity now reads open */
			CHECK_INT(daq_sim_ops.read_single(s.priv, &cont, &v, &err), 0);
			CHECK_NEAR(v, want_v[1], 20.0 / 65535);
		} else {
			CHECK_INT(first, -1);
		}
		sim_down(&s);
	}
	free(buf);
}

TEST(fire_at_s_lights_without_a_command)
{
	struct simdev s;
	int ch[2] = { 0, 1 };
	uint32_t *buf = malloc(2 * 1000 * sizeof(*buf));
	char uri[512];

	snprintf(uri, sizeof(uri), "stand?motor=%s&fire_at_s=0.4&igniter_delay_s=0.0005&speed=max",
		 test_fixture("motors/AeroTech_G80T.eng"));
	CHECK_INT(sim_up(&s, uri, 1000, ch, 2, 0), 0);
	CHECK_INT(sim_get(&s, buf, 1000), 1000);
	CHECK_INT(first_thrust_scan(&s, buf, 1000), 401);
	sim_down(&s);
	free(buf);
}

/*
 * With no noise the load channel integrates to the motor's own impulse
 * (the ringing carries no net impulse), and on a vertical stand the zero
 * drops by m_prop g0 from before ignition to after burnout.
 */
TEST(impulse_and_vertical_weight)
{
	struct simdev s;
	int ch0 = 0;
	const double rate = 5000;
	size_t n = (size_t)(4.0 * rate);
	uint32_t *buf = malloc(n * sizeof(*buf));
	char uri[512];
	/* G80T: trapezoid impulse of the file's points, masses from its header */
	const double prop = 0.0625, total = 0.1279;

	snprintf(uri, sizeof(uri), "stand?motor=%s&fire_at_s=0.5&igniter_delay_s=0&bits=24&speed=max",
		 test_fixture("motors/AeroTech_G80T.eng"));
	CHECK_INT(sim_up(&s, uri, rate, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, n), (long)n);
	double imp = 0;
	for (size_t i = 0; i < n; i++)
		imp += volts(&s, 0, buf[i]) / DEF_V_PER_N / rate;
	/* the curve's own trapezoid impulse */
	FILE *f = fopen(test_fixture("motors/AeroTech_G80T.eng"), "r");
	char line[256];
	double tp = 0, fp = 0, want = 0;
	int header = 0;
	while (f && fgets(line, sizeof(line), f)) {
		double t, fv;
		if (line[0] == ';')
			continue;
		if (!header) {
			header = 1;
			continue;
		}
		if (sscanf(line, "%lf %lf", &t, &fv) == 2) {
			want += 0.5 * (fp + fv) * (t - tp);
			tp = t;
			fp = fv;
		}
	}
	if (f)
		fclose(f);
	CHECK_REL(imp, want, 1e-3);
	sim_down(&s);

	snprintf(uri, sizeof(uri), "stand?motor=%s&fire_at_s=0.5&igniter_delay_s=0&vertical=1&bits=24&speed=max",
		 test_fixture("motors/AeroTech_G80T.eng"));
	CHECK_INT(sim_up(&s, uri, rate, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, n), (long)n);
	CHECK_NEAR(volts(&s, 0, buf[10]) / DEF_V_PER_N, total * AD_G0, 1e-3);
	CHECK_NEAR(volts(&s, 0, buf[n - 1]) / DEF_V_PER_N, (total - prop) * AD_G0, 1e-3);
	sim_down(&s);
	free(buf);
}

TEST(drift_is_linear_in_time)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[10001];

	CHECK_INT(sim_up(&s, "stand?drift_v_per_s=0.001&zero_v=0.25&bits=24&range_v=1&speed=max", 1000, &ch0, 1, 0), 0);
	CHECK_INT(sim_get(&s, buf, 10001), 10001);
	CHECK_NEAR(volts(&s, 0, buf[0]), 0.25, 1e-7);
	CHECK_NEAR(volts(&s, 0, buf[10000]), 0.26, 1e-7);
	sim_down(&s);
}

TEST(counted_acquisition_and_adjusted_rate)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[100];
	struct ad_error err = TEST_ERROR;

	CHECK_INT(sim_up(&s, "stand?speed=max", 3000, &ch0, 1, 50), 0);
	CHECK_NEAR(s.rate, 1e9 / 333333.0, 1e-9);
	CHECK_INT(daq_sim_ops.read(s.priv, buf, 100, 0, &err), 50);
	CHECK_INT(daq_sim_ops.read(s.priv, buf, 100, 0, &err), 0);
	sim_down(&s);
}

TEST(overrun_at_s_keeps_what_came_before)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[4096];
	struct ad_error err = TEST_ERROR;
	long total = 0, r;

	CHECK_INT(sim_up(&s, "stand?speed=max&overrun_at_s=1.5", 1000, &ch0, 1, 0), 0);
	while ((r = daq_sim_ops.read(s.priv, buf, 700, 0, &err)) > 0)
		total += r;
	CHECK_INT(r, AD_ERR_OVERRUN);
	CHECK_INT(total, 1500);
	CHECK(strstr(err.msg, "overrun") != NULL);
	sim_down(&s);
}

TEST(realtime_pacing_and_buffer_overrun)
{
	struct simdev s;
	int ch0 = 0;
	uint32_t buf[4096];
	struct ad_error err = TEST_ERROR;
	long total = 0, r;
	double t0 = ad_now_s();

	CHECK_INT(sim_up(&s, "stand", 1000, &ch0, 1, 0), 0);
	while (total < 200 && (r = daq_sim_ops.read(s.priv, buf, 4096, 1000, &err)) > 0)
		total += r;
	double el = ad_now_s() - t0;
	CHECK(total >= 200);
	CHECK_MSG(el > 0.19 && el < 0.6, "200 scans at 1 kHz took %.3f s", el);
	sim_down(&s);

	/* a reader stalled longer than the 0.05 s buffer: overrun after the buffered data */
	CHECK_INT(sim_up(&s, "stand?buffer_s=0.05", 1000, &ch0, 1, 0), 0);
	struct timespec ts = { 0, 200000000 };
	nanosleep(&ts, NULL);
	total = 0;
	while ((r = daq_sim_ops.read(s.priv, buf, 4096, 100, &err)) > 0)
		total += r;
	CHECK_INT(r, AD_ERR_OVERRUN);
	CHECK_INT(total, 50);
	sim_down(&s);
}

TEST(bad_options_name_the_key)
{
	struct ad_error err = TEST_ERROR;
	void *priv = NULL;

	CHECK_INT(daq_sim_ops.open("stand?fn_hz=abc", &priv, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "fn_hz") && strstr(err.msg, "abc"));
	CHECK(daq_sim_ops.open("stand?wobble=1", &priv, &err) < 0);
	CHECK(strstr(err.msg, "wobble") != NULL);
	CHECK(daq_sim_ops.open("stand?hum_hz=55", &priv, &err) < 0);
	CHECK(strstr(err.msg, "hum_hz") != NULL);
	CHECK(daq_sim_ops.open("stand?igniter=broken", &priv, &err) < 0);
	CHECK(strstr(err.msg, "good|open|short") != NULL);
	CHECK(daq_sim_ops.open("rocket?seed=1", &priv, &err) < 0);
	CHECK(strstr(err.msg, "sim:stand") != NULL);
	CHECK(daq_sim_ops.open("stand?motor=/nonexistent.eng", &priv, &err) < 0);
	CHECK(strstr(err.msg, "/nonexistent.eng") != NULL);
	CHECK(daq_sim_ops.open("stand?vertical=1", &priv, &err) < 0);
	CHECK(strstr(err.msg, "motor") != NULL);
}

TEST(corrupt_eng_names_file_and_line)
{
	struct ad_error err = TEST_ERROR;
	void *priv = NULL;
	char uri[512];

	snprintf(uri, sizeof(uri), "stand?motor=%s", test_fixture("corrupt/sim/short_header.eng"));
	CHECK_INT(daq_sim_ops.open(uri, &priv, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "short_header.eng:3:") != NULL);
	snprintf(uri, sizeof(uri), "stand?motor=%s", test_fixture("corrupt/sim/time_backwards.eng"));
	CHECK_INT(daq_sim_ops.open(uri, &priv, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "time_backwards.eng:5:") != NULL);
}

/* A channel or range the device lacks is bad input in the rig (exit 2), as on comedi. */
TEST(bad_channel_and_range_refused)
{
	struct ad_error err = TEST_ERROR;
	void *priv = NULL;
	double rate;
	struct daq_channel_info info[1];
	struct daq_channel_req req = { "thrust", 0, 7, 0, DAQ_AREF_GROUND };
	struct daq_stream_config cfg = { 1000, 1, &req, 0, 0 };

	CHECK_INT(daq_sim_ops.open("stand?speed=max", &priv, &err), 0);
	CHECK_INT(daq_sim_ops.configure(priv, &cfg, &rate, info, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "thrust") && strstr(err.msg, "channel 7"));
	req.channel = 0;
	req.range = 2;
	CHECK_INT(daq_sim_ops.configure(priv, &cfg, &rate, info, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "range 2") != NULL);
	daq_sim_ops.close(priv);
}
