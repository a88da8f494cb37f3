/*
 * sim_stand.c - the simulated static-test stand behind `sim:stand?...`
 * (model interface: daq/sim.h; user documentation: docs/sim.md).
 *
 * Physics, per scan k at t = k / rate:
 *   F(t)   thrust of a real motor curve (.eng, linear between its points,
 *          (0,0) implied), starting at the ignition time;
 *   W(t)   on a vertical stand (vertical=1) the motor's weight on the
 *          cell, (m_total - m_prop * I(t)/I_total) g0: the propellant
 *          burns off in proportion to the impulse delivered so far;
 *   u(t) = F + W + static load (daq_sim_set_load_kg, load_kg=);
 *   x(t)   the force the cell feels: the stand is a second-order system
 *          x'' + 2 zeta wn x' + wn^2 x = wn^2 u, integrated exactly for
 *          an input linear between samples (below); static gain 1;
 *   volts  x * sens_mv_per_v * 1e-3 * excitation_v / capacity_n * gain
 *          + zero_v + drift_v_per_s * t + noise + hum, then the ADC.
 * Sign convention: positive force compresses the cell, the direction
 * thrust pushes; on a vertical stand the motor stands nozzle up on the
 * cell, so its weight adds to the thrust and the zero after burnout is
 * m_prop g0 below the zero before ignition.
 *
 * Channels: 0 load cell, 1 chamber pressure (pc_per_n Pa per N of
 * thrust, transducer pc_v_per_pa), 2 igniter continuity sense, 3 motor
 * case temperature (thermocouple amplifier, 5 mV/degC).
 *
 * A motor from its propellant instead of a curve (a, n, rho, cstar, grain,
 * throat_mm and exit_mm with gamma, or cf; daq/sim_ballistics.h): the
 * thrust and the absolute chamber pressure come from the quasi-steady
 * chamber, and channel 1 is a transducer reading that pressure, gauge
 * (P - amb_pa) or absolute (pref), with its own noise (pc_noise_pa) and
 * zero (pc_zero_v).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/format/motor.h"
#include "common/nozzle.h"
#include "common/util.h"
#include "daq/sim.h"
#include "daq/sim_ballistics.h"

enum stand_chan { CH_LOAD = 0, CH_PRESSURE, CH_CONTINUITY, CH_CASE_TEMP, CH_COUNT };

static const char *const stand_channel_names[CH_COUNT] = {
	"load cell", "chamber pressure", "igniter continuity", "case temperature",
};

static const char *const stand_keys[] = {
	"motor", "fn_hz", "zeta", "sens_mv_per_v", "excitation_v", "capacity_n",
	"gain", "zero_v", "drift_v_per_s", "vertical", "igniter_delay_s",
	"fire_at_s", "igniter", "pc_per_n", "pc_v_per_pa", "ambient_c",
	"case_rise_c", "load_kg",
	/* a motor from its propellant (sim_ballistics.h) */
	"a", "n", "rho", "cstar", "gamma", "grain", "throat_mm", "exit_mm", "cf", "amb_pa",
	"pref", "pc_noise_pa", "pc_zero_v", NULL,
};

/*
 * The continuity sense circuit (docs/sim.md): a 5.00 V supply through a
 * 3.3 kOhm pull-up to the sense node; from the node to ground the
 * igniter (1.0 Ohm bridgewire) in series with a 1.0 kOhm current
 * limiter at the firing clips; the ADC input is 1 MOhm to ground.
 * Open igniter: only the ADC input loads the node. Shorted: the firing
 * line is shorted at the stand, the node reads 0 V.
 */
#define CONT_SUPPLY_V 5.0
#define CONT_PULLUP_OHM 3300.0
#define CONT_LIMIT_OHM 1000.0
#define CONT_IGNITER_OHM 1.0
#define CONT_ADC_OHM 1.0e6

/* AD8495-class K-type thermocouple amplifier: 5 mV per degC. */
#define CASE_TC_V_PER_C 0.005

/*
 * Without pc_per_n the chamber pressure at peak thrust is 5 MPa (725 psi),
 * typical of an APCP motor: Pc = F / (Cf At) with At chosen for it.
 */
#define PC_DEFAULT_PEAK_PA 5.0e6

/* Default pressure transducer: 0-5 V over 0-1000 psi (6.894757 MPa). */
#define PC_DEFAULT_V_PER_PA (5.0 / 6.894757e6)

enum igniter_state { IGN_GOOD = 0, IGN_OPEN, IGN_SHORT };

struct stand {
	struct sim_ctx *ctx;
	/* motor curve with the (0,0) point explicit: T[0] = 0, F[0] = 0 */
	int has_motor;
	char motor_path[256];
	char motor_name[64];
	size_t n_pts;
	double *T, *F, *slope, *icum;
	double *P, *pslope;		/* a propellant's motor: absolute pressure, Pa */
	int ballistic;
	struct sim_ballistics bal;
	int pref_absolute;		/* the transducer reads absolute pressure */
	double pc_noise_pa, pc_zero_v;
	double i_total_ns, inv_i_total;
	double prop_mass_kg, total_mass_kg;
	/* options */
	double fn_hz, zeta, sens_mv_per_v, excitation_v, capacity_n, gain;
	double zero_v, drift_v_per_s, igniter_delay_s, fire_at_s;
	double pc_per_n, pc_v_per_pa, ambient_c, case_rise_c;
	int vertical, igniter;
	/* derived at configure */
	double v_per_n;			/* cell output at the ADC per newton */
	double phi00, phi01, phi10, phi11;	/* state transition over one period */
	double g0, g1;			/* response to a unit input change */
	/* state */
	uint64_t k;			/* next scan */
	double e, v;			/* x - u and x' of the stand */
	double u_prev;
	double load_n;			/* static load on the cell */
	double t_ign_s;			/* ignition time; INFINITY: not lit */
	size_t seg;			/* current curve segment */
	int out_configured, out_on;
	double last_f, last_frac, last_x, last_p;
};

/* ---- motor curve ----------------------------------------------------- */

/*
 * The motor curve through common/format/motor.c's reader (every rule of
 * the RASP format is checked there, errors name file:line),
 * copied with the implied (0, 0) point made explicit.
 */
static int stand_read_eng(struct stand *st, const char *path, struct ad_error *err)
{
	struct motor_curve m;
	int rc;

	motor_curve_init(&m);
	rc = motor_read_eng(path, 0, &m, NULL, err);
	if (rc) {
		if (rc == AD_ERR_IO || rc == AD_ERR_NOTFOUND)
			ad_error_prefix(err, "sim:stand: option 'motor'");
		goto out;
	}
	st->n_pts = m.n + 1;
	st->T = malloc(st->n_pts * sizeof(double));
	st->F = malloc(st->n_pts * sizeof(double));
	if (!st->T || !st->F) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
		goto out;
	}
	st->T[0] = 0.0;
	st->F[0] = 0.0;
	for (size_t i = 0; i < m.n; i++) {
		st->T[i + 1] = m.t_s[i];
		st->F[i + 1] = m.f_n[i];
	}
	st->prop_mass_kg = m.prop_mass_kg;
	st->total_mass_kg = m.total_mass_kg;
	ad_strlcpy(st->motor_name, m.name, sizeof(st->motor_name));
out:
	motor_curve_free(&m);
	return rc;
}

/* Segment slopes and the impulse delivered up to each point (trapezoids). */
static int stand_prepare_curve(struct stand *st, struct ad_error *err)
{
	size_t n = st->n_pts;

	st->slope = calloc(n, sizeof(double));
	st->icum = calloc(n, sizeof(double));
	if (!st->slope || !st->icum)
		return ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
	for (size_t i = 0; i + 1 < n; i++) {
		double dt = st->T[i + 1] - st->T[i];
		st->slope[i] = (st->F[i + 1] - st->F[i]) / dt;
		st->icum[i + 1] = st->icum[i] + 0.5 * (st->F[i] + st->F[i + 1]) * dt;
	}
	st->i_total_ns = st->icum[n - 1];
	if (!(st->i_total_ns > 0))
		return ad_error_set(err, AD_ERR_FORMAT, "%s: the thrust curve has no impulse",
				    st->motor_path);
	st->inv_i_total = 1.0 / st->i_total_ns;
	if (st->P) {
		if (!(st->pslope = calloc(n, sizeof(double))))
			return ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
		for (size_t i = 0; i + 1 < n; i++)
			st->pslope[i] = (st->P[i + 1] - st->P[i]) / (st->T[i + 1] - st->T[i]);
	}
	return 0;
}

/* ---- a motor from its propellant ------------------------------------- */

/* Keys that ask for it: any of them turns the mode on and needs the rest. */
static const char *const ballistic_keys[] = { "a", "n", "rho", "cstar", "grain", "throat_mm",
					      "exit_mm", "cf", "gamma", NULL };

static int stand_wants_ballistics(const struct daq_uri_opts *o)
{
	for (size_t i = 0; ballistic_keys[i]; i++)
		if (daq_uri_opt(o, ballistic_keys[i]))
			return 1;
	return 0;
}

/* The propellant, grain and nozzle from the options; the curve from them. */
static int stand_open_ballistics(struct stand *st, const struct daq_uri_opts *o,
				 struct ad_error *err)
{
	static const char *const required[] = { "a", "n", "rho", "cstar", "grain", "throat_mm", NULL };
	struct sim_ballistics *b = &st->bal;
	const char *spec = daq_uri_opt(o, "grain");
	double throat_mm, exit_mm, burn_s;
	char why[200];
	int rc;

	for (size_t i = 0; required[i]; i++)
		if (!daq_uri_opt(o, required[i]))
			return ad_error_set(err, AD_ERR_ARG,
					    "sim:stand: a motor from its propellant needs option '%s' "
					    "(a, n, rho, cstar, grain, throat_mm; exit_mm with gamma, or cf)",
					    required[i]);
	if (daq_uri_opt(o, "motor"))
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:stand: option 'motor' (a curve) and a propellant exclude each other");
	if ((rc = sim_opt_double(o, "stand", "a", 0, 1e-8, 2.0, &b->a, err)) ||
	    (rc = sim_opt_double(o, "stand", "n", 0, -0.99, 0.99, &b->n, err)) ||
	    (rc = sim_opt_double(o, "stand", "rho", 0, 1.0, 2e4, &b->density_kg_m3, err)) ||
	    (rc = sim_opt_double(o, "stand", "cstar", 0, 100.0, 5000.0, &b->cstar_mps, err)) ||
	    (rc = sim_opt_double(o, "stand", "gamma", 0, 1.0001, 2.0, &b->gamma, err)) ||
	    (rc = sim_opt_double(o, "stand", "throat_mm", 0, 0.1, 500.0, &throat_mm, err)) ||
	    (rc = sim_opt_double(o, "stand", "exit_mm", 0, 0.1, 2000.0, &exit_mm, err)) ||
	    (rc = sim_opt_double(o, "stand", "cf", 0, 0.1, 3.0, &b->cf, err)) ||
	    (rc = sim_opt_double(o, "stand", "amb_pa", NOZZLE_STD_ATMOSPHERE_PA, 0.0, 2e5, &b->ambient_pa, err)))
		return rc;
	if (grain_parse(spec, &b->grain, why, sizeof(why)) != 0)
		return ad_error_set(err, AD_ERR_ARG, "sim:stand: option 'grain': %s, got '%s'", why, spec);
	b->throat_m = throat_mm / 1000.0;
	b->exit_m = exit_mm / 1000.0;
	if (!(b->cf > 0) == !(b->exit_m > 0 && b->gamma > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:stand: the thrust needs either cf (a thrust coefficient) or exit_mm "
				    "with gamma (Sutton eq. 3-30), not both and not neither");
	if (b->exit_m > 0 && b->exit_m < b->throat_m)
		return ad_error_set(err, AD_ERR_ARG, "sim:stand: exit_mm %g is smaller than throat_mm %g",
				    exit_mm, throat_mm);
	if ((rc = sim_ballistics_curve(b, &st->T, &st->F, &st->P, &st->n_pts, &burn_s, err)) < 0)
		return rc;
	st->prop_mass_kg = st->total_mass_kg = b->density_kg_m3 * grain_volume_m3(&b->grain);
	snprintf(st->motor_name, sizeof(st->motor_name), "propellant motor");
	st->ballistic = 1;
	return 0;
}

/* ---- the stand's exact discretisation -------------------------------- */

/* 3x3 matrix exponential by scaling and squaring with a Taylor series. */
static void expm3(const double a[3][3], double out[3][3])
{
	double norm = 0, m[3][3], term[3][3], sum[3][3], tmp[3][3];
	int s = 0;

	for (int i = 0; i < 3; i++) {
		double r = 0;
		for (int j = 0; j < 3; j++)
			r += fabs(a[i][j]);
		if (r > norm)
			norm = r;
	}
	while (norm > 0.25) {
		norm *= 0.5;
		s++;
	}
	double scale = ldexp(1.0, -s);
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			m[i][j] = a[i][j] * scale;
			term[i][j] = sum[i][j] = (i == j);
		}
	for (int n = 1; n <= 18; n++) {
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				double acc = 0;
				for (int k = 0; k < 3; k++)
					acc += term[i][k] * m[k][j];
				tmp[i][j] = acc / n;
			}
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				term[i][j] = tmp[i][j];
				sum[i][j] += term[i][j];
			}
	}
	while (s-- > 0) {
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				double acc = 0;
				for (int k = 0; k < 3; k++)
					acc += sum[i][k] * sum[k][j];
				tmp[i][j] = acc;
			}
		memcpy(sum, tmp, sizeof(sum));
	}
	memcpy(out, sum, sizeof(sum));
}

/*
 * In the coordinates e = x - u, v = x' the stand obeys
 *   e' = v - u',  v' = -wn^2 e - 2 zeta wn v,
 * so a constant load keeps e = 0 exactly (static gain exactly 1: a
 * constant force reads exactly) and an input linear between samples
 * enters as a constant u' = du / h over each period. The exact step is
 * z(k+1) = Phi z(k) + Gamma du / h with [Phi Gamma; 0 1] =
 * exp([A b; 0 0] h), b = (-1, 0) (zero-order hold on u', i.e. the
 * first-order hold on u: Franklin, Powell & Workman, Digital Control of
 * Dynamic Systems, 3rd ed., sec. 6.3).
 */
static void stand_discretise(struct stand *st)
{
	double wn = 2.0 * AD_PI * st->fn_hz, h = st->ctx->dt_s;
	double a[3][3] = {
		{ 0.0, h, -h },
		{ -wn * wn * h, -2.0 * st->zeta * wn * h, 0.0 },
		{ 0.0, 0.0, 0.0 },
	};
	double e[3][3];

	expm3(a, e);
	st->phi00 = e[0][0];
	st->phi01 = e[0][1];
	st->phi10 = e[1][0];
	st->phi11 = e[1][1];
	/* e[.][2] = Gamma; the input u' = du / h, so du enters as Gamma / h */
	st->g0 = e[0][2] / h;
	st->g1 = e[1][2] / h;
}

static double continuity_v(const struct stand *st, int consumed)
{
	double node_load;	/* resistance from the sense node to ground */

	if (consumed || st->igniter == IGN_OPEN)
		node_load = CONT_ADC_OHM;
	else if (st->igniter == IGN_SHORT)
		return 0.0;
	else {
		double r = CONT_IGNITER_OHM + CONT_LIMIT_OHM;
		node_load = r * CONT_ADC_OHM / (r + CONT_ADC_OHM);
	}
	return CONT_SUPPLY_V * node_load / (CONT_PULLUP_OHM + node_load);
}

/* ---- model ops ------------------------------------------------------- */

static void stand_free(void *state)
{
	struct stand *st = state;

	if (!st)
		return;
	free(st->T);
	free(st->F);
	free(st->slope);
	free(st->icum);
	free(st->P);
	free(st->pslope);
	free(st);
}

static int stand_open(struct sim_ctx *ctx, const struct daq_uri_opts *o, void **state,
		      struct ad_error *err)
{
	static const char *const ign_words[] = { "good", "open", "short", NULL };
	static const char *const pref_words[] = { "gauge", "absolute", NULL };
	struct stand *st = calloc(1, sizeof(*st));
	const char *motor = daq_uri_opt(o, "motor");
	double vert, load_kg;
	int rc;

	if (!st)
		return ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
	st->ctx = ctx;
	if ((rc = sim_opt_double(o, "stand", "fn_hz", 120.0, 0.1, 1e5, &st->fn_hz, err)) ||
	    (rc = sim_opt_double(o, "stand", "zeta", 0.05, 1e-4, 10.0, &st->zeta, err)) ||
	    (rc = sim_opt_double(o, "stand", "sens_mv_per_v", 2.0, 0.01, 100.0, &st->sens_mv_per_v, err)) ||
	    (rc = sim_opt_double(o, "stand", "excitation_v", 10.0, 0.1, 50.0, &st->excitation_v, err)) ||
	    (rc = sim_opt_double(o, "stand", "capacity_n", 490.3325, 1e-3, 1e8, &st->capacity_n, err)) ||
	    (rc = sim_opt_double(o, "stand", "gain", 250.0, 1e-3, 1e6, &st->gain, err)) ||
	    (rc = sim_opt_double(o, "stand", "zero_v", 0.0, -1e3, 1e3, &st->zero_v, err)) ||
	    (rc = sim_opt_double(o, "stand", "drift_v_per_s", 0.0, -10.0, 10.0, &st->drift_v_per_s, err)) ||
	    (rc = sim_opt_double(o, "stand", "vertical", 0, 0, 1, &vert, err)) ||
	    (rc = sim_opt_double(o, "stand", "igniter_delay_s", 0.3, 0.0, 60.0, &st->igniter_delay_s, err)) ||
	    (rc = sim_opt_double(o, "stand", "fire_at_s", -1.0, 0.0, 1e6, &st->fire_at_s, err)) ||
	    (rc = sim_opt_choice(o, "stand", "igniter", ign_words, IGN_GOOD, &st->igniter, err)) ||
	    (rc = sim_opt_double(o, "stand", "pc_per_n", 5.0e4, 0.0, 1e9, &st->pc_per_n, err)) ||
	    (rc = sim_opt_double(o, "stand", "pc_v_per_pa", PC_DEFAULT_V_PER_PA, 0.0, 1.0, &st->pc_v_per_pa, err)) ||
	    (rc = sim_opt_double(o, "stand", "ambient_c", 20.0, -60.0, 60.0, &st->ambient_c, err)) ||
	    (rc = sim_opt_double(o, "stand", "case_rise_c", 80.0, 0.0, 1000.0, &st->case_rise_c, err)) ||
	    (rc = sim_opt_double(o, "stand", "load_kg", 0.0, -1e6, 1e6, &load_kg, err)) ||
	    (rc = sim_opt_choice(o, "stand", "pref", pref_words, 0, &st->pref_absolute, err)) ||
	    (rc = sim_opt_double(o, "stand", "pc_noise_pa", 0.0, 0.0, 1e8, &st->pc_noise_pa, err)) ||
	    (rc = sim_opt_double(o, "stand", "pc_zero_v", 0.0, -10.0, 10.0, &st->pc_zero_v, err)))
		goto fail;
	if (vert != 0.0 && vert != 1.0) {
		rc = ad_error_set(err, AD_ERR_ARG, "sim:stand: option 'vertical': expected 0 or 1, got '%s'",
				  daq_uri_opt(o, "vertical"));
		goto fail;
	}
	st->vertical = vert == 1.0;
	if (!daq_uri_opt(o, "fire_at_s"))
		st->fire_at_s = -1.0;
	st->load_n = load_kg * AD_G0;
	if (stand_wants_ballistics(o)) {
		if ((rc = stand_open_ballistics(st, o, err)) || (rc = stand_prepare_curve(st, err)))
			goto fail;
		st->has_motor = 1;
	} else if (motor) {
		ad_strlcpy(st->motor_path, motor, sizeof(st->motor_path));
		rc = stand_read_eng(st, motor, err);
		if (!rc)
			rc = stand_prepare_curve(st, err);
		if (rc)
			goto fail;
		st->has_motor = 1;
		if (!daq_uri_opt(o, "pc_per_n")) {
			double fmax = 0;
			for (size_t i = 0; i < st->n_pts; i++)
				if (st->F[i] > fmax)
					fmax = st->F[i];
			st->pc_per_n = PC_DEFAULT_PEAK_PA / fmax;
		}
	} else if (st->vertical || st->fire_at_s >= 0) {
		rc = ad_error_set(err, AD_ERR_ARG,
				  "sim:stand: option '%s' needs a motor (option motor=PATH.eng or a propellant)",
				  st->vertical ? "vertical" : "fire_at_s");
		goto fail;
	}
	st->v_per_n = st->sens_mv_per_v * 1e-3 * st->excitation_v / st->capacity_n * st->gain;
	st->t_ign_s = INFINITY;
	st->last_x = st->load_n + (st->vertical ? st->total_mass_kg * AD_G0 : 0.0);
	*state = st;
	return 0;
fail:
	stand_free(st);
	return rc;
}

/* The motor's weight on a vertical stand at burned fraction frac. */
static inline double stand_weight_n(const struct stand *st, double frac)
{
	return st->vertical ? (st->total_mass_kg - st->prop_mass_kg * frac) * AD_G0 : 0.0;
}

static int stand_configure(void *state, struct ad_error *err)
{
	struct stand *st = state;

	(void)err;
	stand_discretise(st);
	st->k = 0;
	st->e = st->v = 0.0;
	st->seg = 0;
	st->t_ign_s = st->fire_at_s >= 0 ? st->fire_at_s + st->igniter_delay_s : INFINITY;
	st->out_on = 0;
	st->u_prev = st->load_n + stand_weight_n(st, 0.0);
	st->last_f = 0.0;
	st->last_frac = 0.0;
	st->last_x = st->u_prev;
	st->last_p = st->ballistic ? st->bal.ambient_pa : 0.0;
	return 0;
}

/*
 * Thrust and burned-impulse fraction at motor time tm (>= 0), walking the
 * segment index forward (times only increase within a stream).
 */
static inline void stand_thrust(struct stand *st, double tm, double *f, double *frac, double *p)
{
	size_t last = st->n_pts - 1;

	while (st->seg < last && tm >= st->T[st->seg + 1])
		st->seg++;
	if (st->seg >= last) {
		*f = 0.0;
		*frac = 1.0;
		if (st->P)
			*p = st->P[last];
		return;
	}
	double d = tm - st->T[st->seg];
	double fs = st->F[st->seg], sl = st->slope[st->seg];
	*f = fs + sl * d;
	*frac = (st->icum[st->seg] + (fs + 0.5 * sl * d) * d) * st->inv_i_total;
	if (st->P)
		*p = st->P[st->seg] + st->pslope[st->seg] * d;
}

/*
 * The pressure transducer's volts: a propellant's motor's chamber
 * pressure, gauge or absolute; a curve's thrust times pc_per_n. Its zero
 * offset, and its own noise when asked for (one draw, so the other
 * channels' noise is the same with and without it).
 */
static inline double stand_pressure_v(struct stand *st, double f, double p)
{
	double pa = st->ballistic ? p - (st->pref_absolute ? 0.0 : st->bal.ambient_pa)
				  : f * st->pc_per_n;

	if (st->pc_noise_pa > 0)
		pa += st->pc_noise_pa * sim_gauss(&st->ctx->rng);
	return pa * st->pc_v_per_pa + st->pc_zero_v;
}

static void stand_generate(void *state, size_t n_scans, const unsigned *chan, size_t n_chan,
			   uint32_t *raw)
{
	struct stand *st = state;
	struct sim_ctx *c = st->ctx;
	struct sim_adc *adc = &c->adc;
	const double dt = c->dt_s, vpn = st->v_per_n;
	const double p00 = st->phi00, p01 = st->phi01, p10 = st->phi10, p11 = st->phi11;
	const double g0 = st->g0, g1 = st->g1;
	double e = st->e, v = st->v, u_prev = st->u_prev;
	double f = st->last_f, frac = st->last_frac, x = st->last_x, p = st->last_p;
	uint64_t k = st->k;
	const double cont_good = continuity_v(st, 0), cont_spent = continuity_v(st, 1);

	for (size_t s = 0; s < n_scans; s++, k++) {
		double t = (double)k * dt;
		if (t >= st->t_ign_s) {
			stand_thrust(st, t - st->t_ign_s, &f, &frac, &p);
		}
		double u = f + stand_weight_n(st, frac) + st->load_n;
		double du = u - u_prev, en;
		u_prev = u;
		en = p00 * e + p01 * v + g0 * du;
		v = p10 * e + p11 * v + g1 * du;
		e = en;
		x = u + e;
		double hum = sim_phasor_step(&c->hum);
		uint32_t *row = raw + s * n_chan;
		for (size_t j = 0; j < n_chan; j++) {
			double volts;
			switch (chan[j]) {
			case CH_LOAD:
				volts = x * vpn + st->zero_v + st->drift_v_per_s * t;
				break;
			case CH_PRESSURE:
				volts = stand_pressure_v(st, f, p);
				break;
			case CH_CONTINUITY:
				volts = t >= st->t_ign_s ? cont_spent : cont_good;
				break;
			default:
				volts = (st->ambient_c + st->case_rise_c * frac) * CASE_TC_V_PER_C;
				break;
			}
			row[j] = sim_adc_raw(adc, volts + sim_front_v(c, hum));
		}
	}
	st->k = k;
	st->e = e;
	st->v = v;
	st->u_prev = u_prev;
	st->last_f = f;
	st->last_frac = frac;
	st->last_x = x;
	st->last_p = p;
}

static int stand_read_single(void *state, unsigned chan, double *volts, struct ad_error *err)
{
	struct stand *st = state;
	struct sim_ctx *c = st->ctx;
	double t = (double)st->k * c->dt_s, v;

	(void)err;
	switch (chan) {
	case CH_LOAD:
		v = (st->last_x + (st->load_n + stand_weight_n(st, st->last_frac) + st->last_f - st->u_prev)) *
			    st->v_per_n + st->zero_v + st->drift_v_per_s * t;
		break;
	case CH_PRESSURE:
		v = stand_pressure_v(st, st->last_f, st->last_p);
		break;
	case CH_CONTINUITY:
		v = continuity_v(st, t >= st->t_ign_s && st->k > 0);
		break;
	default:
		v = (st->ambient_c + st->case_rise_c * st->last_frac) * CASE_TC_V_PER_C;
		break;
	}
	*volts = sim_adc_volts(&c->adc, sim_adc_raw(&c->adc, v + c->noise_v * sim_gauss(&c->rng)));
	return 0;
}

/* Schedules ignition igniter_delay_s after the command at scan. */
static void stand_ignite_after(struct stand *st, uint64_t scan)
{
	st->t_ign_s = (double)scan * st->ctx->dt_s + st->igniter_delay_s;
	st->seg = 0;
}

static int stand_fire(void *state, uint64_t scan, struct ad_error *err)
{
	struct stand *st = state;

	if (!st->has_motor)
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:stand: the fire command needs a motor (option motor=PATH.eng)");
	if (st->t_ign_s != INFINITY)
		return ad_error_set(err, AD_ERR_ARG, "sim:stand: the motor has already been fired");
	stand_ignite_after(st, scan);
	return 0;
}

static int stand_output_configure(void *state, const struct daq_output_req *req,
				  struct ad_error *err)
{
	struct stand *st = state;

	if (req->channel != 0 || (req->subdevice != -1 && req->subdevice != SIM_OUTPUT_SUBDEVICE))
		return ad_error_set(err, AD_ERR_DEVICE,
				    "sim:stand: the igniter output is subdevice %d (or -1) channel 0, got subdevice %d channel %d",
				    SIM_OUTPUT_SUBDEVICE, req->subdevice, req->channel);
	st->out_configured = 1;
	st->out_on = 0;
	return 0;
}

/*
 * Igniter output: a rising edge with a good igniter lights the motor
 * igniter_delay_s later, once; an open or shorted igniter carries no
 * firing current through the bridgewire and never lights it.
 */
static int stand_output_set(void *state, int on, uint64_t scan, struct ad_error *err)
{
	struct stand *st = state;

	if (!st->out_configured)
		return ad_error_set(err, AD_ERR_ARG, "sim:stand: output set before output configure");
	if (on && !st->out_on && st->igniter == IGN_GOOD && st->has_motor &&
	    st->t_ign_s == INFINITY)
		stand_ignite_after(st, scan);
	st->out_on = on != 0;
	return 0;
}

static int stand_set_load_kg(void *state, double kg, struct ad_error *err)
{
	struct stand *st = state;

	if (!isfinite(kg) || fabs(kg) > 1e6)
		return ad_error_set(err, AD_ERR_RANGE, "sim:stand: load %g kg out of range", kg);
	st->load_n = kg * AD_G0;
	return 0;
}

/* A stand takes a load and has the igniter line; it fires only with a motor. */
static unsigned stand_caps(const void *state)
{
	const struct stand *st = state;

	return DAQ_CAP_SIM_LOAD | DAQ_CAP_OUTPUT | DAQ_CAP_READ_SINGLE |
	       (st->has_motor ? DAQ_CAP_SIM_FIRE : 0u);
}

const struct sim_model sim_stand_model = {
	.name = "stand",
	.board = "sim stand",
	.keys = stand_keys,
	.n_channels = CH_COUNT,
	.channel_names = stand_channel_names,
	.n_outputs = 1,
	.caps = stand_caps,
	.open = stand_open,
	.configure = stand_configure,
	.generate = stand_generate,
	.read_single = stand_read_single,
	.fire = stand_fire,
	.output_configure = stand_output_configure,
	.output_set = stand_output_set,
	.set_load_kg = stand_set_load_kg,
	.free = stand_free,
};
