/*
 * chamber.h - one static firing's chamber-pressure figures: the pressure
 * trace's tare, its action time (10 % of the peak rise), peak and average
 * pressure, the pressure impulse, and with the throat, the propellant mass
 * and the thrust's total impulse the characteristic velocity c*, the
 * thrust coefficient C_F and the delivered Isp; with a BATES grain the
 * initial and peak Kn. Every definition and its source: docs/custom-motors.md
 * (Sutton & Biblarz ch. 3 and 12; Nakka's chamber-pressure pages).
 *
 * Pressure is absolute in every relation (reference: the quasi-steady
 * chamber, c* = P_c A_t / mdot): a gauge transducer reads P - P_ambient,
 * an absolute one P. Nothing here prints or exits.
 */
#ifndef AN_CHAMBER_H
#define AN_CHAMBER_H

#include <stddef.h>

#include "common/err.h"
#include "common/grain.h"

/*
 * The action time runs from the first rise through this fraction of the
 * peak pressure rise to the last fall through it (Sutton & Biblarz ch. 12:
 * the action time between the 10 % points of the maximum pressure).
 */
#define CHAMBER_ACTION_FRACTION 0.10
/* The pre-ignition (tare) window ends this long before the action start ... */
#define CHAMBER_TARE_GUARD_S 0.05
/* ... and needs this many samples; fewer: no tare. */
#define CHAMBER_TARE_MIN_SAMPLES 8

enum chamber_reference { CHAMBER_GAUGE = 0, CHAMBER_ABSOLUTE };

/* Where the ambient pressure came from. */
enum chamber_ambient_source {
	CHAMBER_AMBIENT_GIVEN = 0,	/* the options (rig, --ambient-pa) */
	CHAMBER_AMBIENT_RECORD,		/* an absolute transducer's pre-ignition level */
	CHAMBER_AMBIENT_STANDARD,	/* neither: the standard atmosphere, with a warning */
};

struct chamber_options {
	enum chamber_reference reference;
	double ambient_pa;	/* > 0: the site's; 0: unknown */
	double throat_m;	/* throat diameter; 0: unknown */
	double prop_mass_kg;	/* 0: unknown */
	int has_grain;
	struct grain_bates grain;
};

void chamber_options_default(struct chamber_options *o);

struct chamber_result {
	size_t samples;
	enum chamber_reference reference;
	double ambient_pa;
	enum chamber_ambient_source ambient_source;
	double tare_pa;			/* pre-ignition level subtracted from the reading */
	size_t tare_samples;		/* 0: no pre-ignition window, no tare */
	double noise_rms_pa;		/* of the tare window; NAN without one */
	double peak_pressure_pa;	/* absolute */
	double peak_time_s;
	double action_start_s, action_end_s, action_time_s;
	double average_pressure_pa;	/* absolute, mean over the action time */
	/* the pressure impulse's region: the rise's last and the fall's first return to ambient */
	double region_start_s, region_end_s;
	double pressure_impulse_pa_s;	/* integral of the absolute pressure over the region */
	/*
	 * Its standard uncertainty: the tare window's noise integrated over the
	 * region (sigma dt sqrt(N)), the tare's own (sigma / sqrt(N_tare), taken
	 * off all along the region) and the ends' resolution: the burn starts and
	 * ends somewhere inside a sample period, so each end adds the pressure's
	 * step across it times dt / sqrt(12) (GUM 4.3.7, a rectangular
	 * distribution). On a quasi-steady trace (an abrupt rise and fall) the
	 * ends dominate: 0.04 % of a 1 s burn at 1 kHz.
	 */
	double pressure_impulse_u_pa_s;
	double throat_area_m2;		/* NAN when unknown, and so below */
	double cstar_mps;		/* A_t int P dt / m_p */
	double thrust_coefficient;	/* int F dt / (A_t int P dt) */
	double isp_s;			/* int F dt / (m_p g0) = C_F c* / g0 */
	double kn_initial, kn_peak;	/* A_b / A_t at zero regression and at its largest */
	int cut_off;			/* the record starts or ends above the action threshold */
};

/*
 * Analyses the pressure p_pa[i] (Pa, as the transducer reads it: gauge or
 * absolute per o->reference) at times t_s[i] (strictly increasing, n >= 3),
 * with the thrust's total impulse total_impulse_ns (NAN: unknown: no C_F,
 * no Isp). p_abs_out (n values, may be NULL) receives the absolute
 * pressure after the tare. A missing ambient is warned about (ad_warn).
 * Errors: AD_ERR_RANGE (n < 3), AD_ERR_FORMAT (non-finite or not
 * increasing), AD_ERR_NUMERIC "no pressure rise found: ..." naming the peak
 * seen.
 */
int chamber_analyse(const double *t_s, const double *p_pa, size_t n, double total_impulse_ns,
		    const struct chamber_options *o, struct chamber_result *r, double *p_abs_out,
		    struct ad_error *err);

/* Throat area of a throat diameter, m^2. */
double chamber_throat_area_m2(double throat_m);

/* "gauge" or "absolute" -> *ref; -1 for another word. */
int chamber_reference_parse(const char *word, enum chamber_reference *ref);
const char *chamber_reference_name(enum chamber_reference ref);
const char *chamber_ambient_source_name(enum chamber_ambient_source s);

#endif
