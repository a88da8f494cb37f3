/*
 * sim_balance.c - the simulated wind-tunnel yaw/damping balance behind
 * `sim:balance?...` (model interface: daq/sim.h; user documentation:
 * docs/balance.md, "The simulated balance").
 *
 * Physics (Mandell's equation of motion, docs/stability.md): a model pivoted at
 * its CG in a tunnel of airspeed V and density rho = p / (R T),
 *
 *   I theta'' = -(C1 + k_s) theta - (C2 + c_p) theta' - M_f sgn(theta') + tau(t)
 *
 * with C1 = K1 (1/2 rho V^2) and C2 = K2 (1/2 rho V) (speed-independent
 * K1 in m^3 and K2 in m^4), an optional torsion spring k_s, viscous pivot
 * friction c_p and Coulomb pivot friction M_f (which holds the model still
 * when the net moment on a model at rest is smaller than M_f), and
 * turbulence as a random torque tau (process noise): white with one-sided
 * spectral density turbulence_nm_rthz^2, held over each sample period.
 * Integrated by classical RK4 at a sub-step of the sample period short
 * enough that w_n h <= 0.01 (RK4 phase error per cycle ~ (w_n h)^4 / 120).
 *
 * The operator: rest for rest_s, then `releases` times: a smooth ramp
 * (ramp_s) to +-release_deg (alternating sign if alternate=1), a hold
 * (hold_s), the release at zero rate, a free decay (decay_s). Then free.
 *
 * Channels: 0 angle (potentiometer/encoder: true angle + angle_offset_deg
 * + Gaussian angle_noise_deg, quantised to angle_resolution_deg if set,
 * angle_v_per_deg volts per degree), 1 pitot differential pressure
 * (1/2 rho V^2 + pitot_noise_pa, pitot_v_per_pa), 2 temperature
 * (temperature_c + temp_noise_c, temp_v_per_c). Then the shared front end
 * (noise_v, hum) and ADC of sim.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "daq/sim.h"

/* Specific gas constant of dry air, J/(kg K) (ISO 2533 / ICAO 1993). */
#define R_AIR 287.05287
#define KELVIN AD_ZERO_C_K	/* common/units.h */
/* RK4 sub-step bound: w_n h <= this. */
#define RK4_WH_MAX 0.01

enum bal_chan { CH_ANGLE = 0, CH_PITOT, CH_TEMP, CH_COUNT };

static const char *const balance_channel_names[CH_COUNT] = {
	"angle", "pitot differential pressure", "temperature",
};

static const char *const balance_keys[] = {
	"inertia_kgm2", "k1_m3", "k2_m4", "airspeed_mps", "pressure_pa", "temperature_c",
	"release_deg", "releases", "rest_s", "ramp_s", "hold_s", "decay_s", "alternate",
	"friction_nms", "coulomb_nm", "spring_nm_per_rad", "turbulence_nm_rthz",
	"angle_noise_deg", "angle_offset_deg", "angle_resolution_deg", "angle_v_per_deg",
	"pitot_noise_pa", "pitot_v_per_pa", "temp_noise_c", "temp_v_per_c", NULL,
};

enum phase { PH_REST = 0, PH_RAMP, PH_HOLD, PH_FREE };

struct balance {
	struct sim_ctx *ctx;
	/* options */
	double I, k1, k2, V, p_pa, T_c;
	double release_rad, rest_s, ramp_s, hold_s, decay_s;
	long releases;
	int alternate;
	double c_p, m_f, k_s, turb;
	double a_noise_deg, a_offset_deg, a_res_deg, a_v_per_deg;
	double p_noise, p_v_per_pa, t_noise, t_v_per_c;
	/* derived */
	double rho, q, C1, C2;
	double stiff, damp;	/* (C1 + k_s)/I and (C2 + c_p)/I */
	double mf_over_i;
	unsigned sub;		/* RK4 sub-steps per sample */
	double h;		/* sub-step */
	double turb_sd;		/* torque standard deviation per sample, N m */
	/* state */
	uint64_t k;		/* next scan */
	double th, om;		/* angle (rad), rate (rad/s) */
	int stuck;		/* Coulomb friction holds the model */
	enum phase ph;
	double ph_t;		/* time in the current phase */
	long done;		/* releases made */
	double ramp_from, ramp_to;
};

static void balance_free(void *state)
{
	free(state);
}

static int balance_open(struct sim_ctx *ctx, const struct daq_uri_opts *o, void **state,
			struct ad_error *err)
{
	struct balance *b = calloc(1, sizeof(*b));
	double rel_deg, alt;
	int rc;

	if (!b)
		return ad_error_set(err, AD_ERR_NOMEM, "sim:balance: out of memory");
	b->ctx = ctx;
	/*
	 * Defaults: Mandell's DTV-1 (reference): C1 = 0.14625 N m/rad (0.65 V^2 dyn cm) and
	 * C2 = 1.575e-3 N m s/rad at 15 m/s, rho 1.225 -> K1 = C1/(q) and
	 * K2 = C2/(rho V / 2); I_L = 9.1e-4 kg m^2.
	 */
	if ((rc = sim_opt_double(o, "balance", "inertia_kgm2", 9.1e-4, 1e-8, 1e3, &b->I, err)) ||
	    (rc = sim_opt_double(o, "balance", "k1_m3", 1.06122e-3, -1.0, 1.0, &b->k1, err)) ||
	    (rc = sim_opt_double(o, "balance", "k2_m4", 1.7143e-4, -1.0, 1.0, &b->k2, err)) ||
	    (rc = sim_opt_double(o, "balance", "airspeed_mps", 15.0, 0.0, 300.0, &b->V, err)) ||
	    (rc = sim_opt_double(o, "balance", "pressure_pa", 101325.0, 1e3, 2e5, &b->p_pa, err)) ||
	    (rc = sim_opt_double(o, "balance", "temperature_c", 15.0, -60.0, 60.0, &b->T_c, err)) ||
	    (rc = sim_opt_double(o, "balance", "release_deg", 10.0, -45.0, 45.0, &rel_deg, err)) ||
	    (rc = sim_opt_long(o, "balance", "releases", 3, 0, 1000, &b->releases, err)) ||
	    (rc = sim_opt_double(o, "balance", "rest_s", 1.0, 0.0, 1e4, &b->rest_s, err)) ||
	    (rc = sim_opt_double(o, "balance", "ramp_s", 0.5, 0.01, 100.0, &b->ramp_s, err)) ||
	    (rc = sim_opt_double(o, "balance", "hold_s", 1.5, 0.0, 1e3, &b->hold_s, err)) ||
	    (rc = sim_opt_double(o, "balance", "decay_s", 8.0, 0.1, 1e4, &b->decay_s, err)) ||
	    (rc = sim_opt_double(o, "balance", "alternate", 1, 0, 1, &alt, err)) ||
	    (rc = sim_opt_double(o, "balance", "friction_nms", 0.0, 0.0, 1e3, &b->c_p, err)) ||
	    (rc = sim_opt_double(o, "balance", "coulomb_nm", 0.0, 0.0, 1e3, &b->m_f, err)) ||
	    (rc = sim_opt_double(o, "balance", "spring_nm_per_rad", 0.0, 0.0, 1e4, &b->k_s, err)) ||
	    (rc = sim_opt_double(o, "balance", "turbulence_nm_rthz", 0.0, 0.0, 1e3, &b->turb, err)) ||
	    (rc = sim_opt_double(o, "balance", "angle_noise_deg", 0.01, 0.0, 10.0, &b->a_noise_deg, err)) ||
	    (rc = sim_opt_double(o, "balance", "angle_offset_deg", 0.0, -45.0, 45.0, &b->a_offset_deg, err)) ||
	    (rc = sim_opt_double(o, "balance", "angle_resolution_deg", 0.0, 0.0, 10.0, &b->a_res_deg, err)) ||
	    (rc = sim_opt_double(o, "balance", "angle_v_per_deg", 0.2, 1e-4, 100.0, &b->a_v_per_deg, err)) ||
	    (rc = sim_opt_double(o, "balance", "pitot_noise_pa", 0.5, 0.0, 1e4, &b->p_noise, err)) ||
	    (rc = sim_opt_double(o, "balance", "pitot_v_per_pa", 0.005, 1e-7, 1.0, &b->p_v_per_pa, err)) ||
	    (rc = sim_opt_double(o, "balance", "temp_noise_c", 0.05, 0.0, 10.0, &b->t_noise, err)) ||
	    (rc = sim_opt_double(o, "balance", "temp_v_per_c", 0.1, 1e-4, 10.0, &b->t_v_per_c, err)))
		goto fail;
	if (alt != 0.0 && alt != 1.0) {
		rc = ad_error_set(err, AD_ERR_ARG,
				  "sim:balance: option 'alternate': expected 0 or 1, got '%s'",
				  daq_uri_opt(o, "alternate"));
		goto fail;
	}
	b->alternate = alt == 1.0;
	b->release_rad = rel_deg * AD_PI / 180.0;
	b->rho = b->p_pa / (R_AIR * (b->T_c + KELVIN));
	b->q = 0.5 * b->rho * b->V * b->V;
	b->C1 = b->k1 * b->q;
	b->C2 = b->k2 * 0.5 * b->rho * b->V;
	b->stiff = (b->C1 + b->k_s) / b->I;
	b->damp = (b->C2 + b->c_p) / b->I;
	b->mf_over_i = b->m_f / b->I;
	*state = b;
	return 0;
fail:
	balance_free(b);
	return rc;
}

static int balance_configure(void *state, struct ad_error *err)
{
	struct balance *b = state;
	struct sim_ctx *c = b->ctx;
	double wn = sqrt(fabs(b->stiff)) + b->damp;

	(void)err;
	b->sub = (unsigned)ceil(wn * c->dt_s / RK4_WH_MAX);
	if (b->sub < 1)
		b->sub = 1;
	b->h = c->dt_s / b->sub;
	/* white torque of one-sided density S^2 held over dt: variance S^2 / (2 dt) */
	b->turb_sd = b->turb / sqrt(2.0 * c->dt_s);
	b->k = 0;
	b->th = b->om = 0.0;
	b->stuck = 0;
	b->ph = PH_REST;
	b->ph_t = 0.0;
	b->done = 0;
	return 0;
}

/* Angular acceleration in the free phase. */
static inline double accel(const struct balance *b, double th, double om, double tau, int dir)
{
	return -b->stiff * th - b->damp * om - b->mf_over_i * dir + tau / b->I;
}

/*
 * One sample period of free motion with torque tau: RK4 sub-steps with
 * the Coulomb direction frozen over each sub-step (the sign of the rate at
 * its start, or of the net moment when at rest); a rate that changes sign
 * inside a sub-step with a net moment below M_f leaves the model stuck.
 */
static void free_step(struct balance *b, double tau)
{
	const double h = b->h;
	double th = b->th, om = b->om;

	for (unsigned s = 0; s < b->sub; s++) {
		double net = -b->stiff * th * b->I + tau;	/* moment on a model at rest */
		int dir;

		if (b->stuck) {
			if (fabs(net) <= b->m_f)
				continue;
			b->stuck = 0;
		}
		dir = om > 0 ? 1 : om < 0 ? -1 : (net > 0 ? -1 : 1);
		if (b->m_f == 0)
			dir = 0;
		double k1t = om, k1o = accel(b, th, om, tau, dir);
		double k2t = om + 0.5 * h * k1o, k2o = accel(b, th + 0.5 * h * k1t, k2t, tau, dir);
		double k3t = om + 0.5 * h * k2o, k3o = accel(b, th + 0.5 * h * k2t, k3t, tau, dir);
		double k4t = om + h * k3o, k4o = accel(b, th + h * k3t, k4t, tau, dir);
		double nth = th + h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t);
		double nom = om + h / 6.0 * (k1o + 2 * k2o + 2 * k3o + k4o);
		if (b->m_f > 0 && dir != 0 && nom * dir < 0) {
			/* the rate reversed: stick if the spring moment cannot beat M_f */
			if (fabs(-b->stiff * nth * b->I + tau) <= b->m_f) {
				nom = 0;
				b->stuck = 1;
			}
		}
		th = nth;
		om = nom;
	}
	b->th = th;
	b->om = om;
}

/* Advances the operator's schedule and the model by one sample period. */
static void balance_step(struct balance *b)
{
	struct sim_ctx *c = b->ctx;
	const double dt = c->dt_s;
	double tau = b->turb_sd > 0 ? b->turb_sd * sim_gauss(&c->rng) : 0.0;

	b->ph_t += dt;
	switch (b->ph) {
	case PH_REST:
	case PH_FREE:
		free_step(b, tau);
		if (b->done < b->releases &&
		    b->ph_t >= (b->ph == PH_REST ? b->rest_s : b->decay_s)) {
			double sgn = b->alternate && (b->done & 1) ? -1.0 : 1.0;
			b->ph = PH_RAMP;
			b->ph_t = 0;
			b->ramp_from = b->th;
			b->ramp_to = sgn * b->release_rad;
		}
		break;
	case PH_RAMP: {
		double u = b->ph_t / b->ramp_s;
		if (u >= 1.0) {
			u = 1.0;
			b->ph = PH_HOLD;
			b->ph_t = 0;
		}
		b->th = b->ramp_from + (b->ramp_to - b->ramp_from) * 0.5 * (1.0 - cos(AD_PI * u));
		b->om = 0.0;
		break;
	}
	case PH_HOLD:
		b->th = b->ramp_to;
		b->om = 0.0;
		if (b->ph_t >= b->hold_s) {
			/* released at rest: the free motion starts from here */
			b->ph = PH_FREE;
			b->ph_t = 0;
			b->stuck = 0;
			b->done++;
		}
		break;
	}
}

static double angle_volts(struct balance *b)
{
	struct sim_ctx *c = b->ctx;
	double deg = b->th * 180.0 / AD_PI + b->a_offset_deg;

	if (b->a_noise_deg > 0)
		deg += b->a_noise_deg * sim_gauss(&c->rng);
	if (b->a_res_deg > 0)
		deg = b->a_res_deg * floor(deg / b->a_res_deg + 0.5);
	return deg * b->a_v_per_deg;
}

static double channel_volts(struct balance *b, unsigned ch)
{
	struct sim_ctx *c = b->ctx;

	switch (ch) {
	case CH_ANGLE:
		return angle_volts(b);
	case CH_PITOT:
		return (b->q + (b->p_noise > 0 ? b->p_noise * sim_gauss(&c->rng) : 0)) * b->p_v_per_pa;
	default:
		return (b->T_c + (b->t_noise > 0 ? b->t_noise * sim_gauss(&c->rng) : 0)) * b->t_v_per_c;
	}
}

static void balance_generate(void *state, size_t n_scans, const unsigned *chan, size_t n_chan,
			     uint32_t *raw)
{
	struct balance *b = state;
	struct sim_ctx *c = b->ctx;

	for (size_t s = 0; s < n_scans; s++) {
		double hum = sim_phasor_step(&c->hum);
		uint32_t *row = raw + s * n_chan;
		/* scan k reads the state at t = k dt, then the model advances */
		for (size_t j = 0; j < n_chan; j++)
			row[j] = sim_adc_raw(&c->adc, channel_volts(b, chan[j]) + sim_front_v(c, hum));
		balance_step(b);
		b->k++;
	}
}

static int balance_read_single(void *state, unsigned chan, double *volts, struct ad_error *err)
{
	struct balance *b = state;
	struct sim_ctx *c = b->ctx;

	(void)err;
	*volts = sim_adc_volts(&c->adc, sim_adc_raw(&c->adc, channel_volts(b, chan) +
								     c->noise_v * sim_gauss(&c->rng)));
	return 0;
}

/* The balance has no igniter, no load cell and no motor: single readings only. */
static unsigned balance_caps(const void *state)
{
	(void)state;
	return DAQ_CAP_READ_SINGLE;
}

const struct sim_model sim_balance_model = {
	.name = "balance",
	.board = "sim balance",
	.keys = balance_keys,
	.n_channels = CH_COUNT,
	.channel_names = balance_channel_names,
	.caps = balance_caps,
	.open = balance_open,
	.configure = balance_configure,
	.generate = balance_generate,
	.read_single = balance_read_single,
	.free = balance_free,
};
