/*
 * grain.h - the BATES propellant grain: a cylinder of outer diameter D
 * (its outside inhibited: it burns in its core and on its uninhibited
 * ends), core d0, length L0, e of its two ends burning. Its burning area
 * after a regression x, its volume and web, the regression at which a
 * burnt volume has gone, the largest Kn (Sutton & Biblarz, Rocket
 * Propulsion Elements, ch. 12-13, grain geometry; R. Nakka, "Solid
 * Rocket Motor Theory - Grain Design" and "Kn", nakka-rocketry.net).
 * docs/custom-motors.md states the relations.
 *
 * Used by the simulator (daq/sim_stand.c), the chamber and burn-rate
 * analyses (analysis/chamber.c, analysis/burnrate.c), the rig's [motor]
 * section and the commands' --grain. Pure functions: nothing prints.
 */
#ifndef AD_GRAIN_H
#define AD_GRAIN_H

#include <stddef.h>

/* Grains in a motor: a limit for parsing, far beyond any BATES motor. */
#define GRAIN_MAX_COUNT 64

/* inhibited = none|one|both: how many of a grain's two ends do not burn. */
enum grain_inhibited { GRAIN_INHIBITED_NONE = 0, GRAIN_INHIBITED_ONE, GRAIN_INHIBITED_BOTH };

struct grain_bates {
	double od_m;		/* outer diameter D (inhibited), m */
	double core_m;		/* initial core diameter d0, m */
	double length_m;	/* initial length L0 of one grain, m */
	int count;		/* identical grains, burning alike */
	enum grain_inhibited inhibited;
};

/* The text form's grammar, for messages: "bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none|one|both]". */
#define GRAIN_SPEC_FORM "bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none|one|both]"

/*
 * Parses "bates:44,18,72,2" or "bates:44,18,72,2,inhibited=one" (sizes
 * in mm, COUNT an integer 1..GRAIN_MAX_COUNT) into g (metres). Returns 0,
 * or -1 with what is wrong in why (why_size bytes; without the value's
 * context): sizes positive and finite, the core smaller than the outer
 * diameter.
 */
int grain_parse(const char *spec, struct grain_bates *g, char *why, size_t why_size);
/* The text form of g (the one grain_parse reads back), into buf. */
const char *grain_format(const struct grain_bates *g, char *buf, size_t size);
/* "none", "one", "both". */
const char *grain_inhibited_name(enum grain_inhibited i);

/* Ends of a grain that burn: 2, 1 or 0. */
int grain_burning_ends(const struct grain_bates *g);
/* Web thickness w = (D - d0) / 2, m. */
double grain_web_m(const struct grain_bates *g);
/*
 * Regression at which the grains are burnt out: the web, or L0 / e when
 * the burning ends meet first, m.
 */
double grain_burnout_m(const struct grain_bates *g);
/* Propellant volume of all grains before burning, count (pi/4)(D^2 - d0^2) L0, m^3. */
double grain_volume_m3(const struct grain_bates *g);
/*
 * Burning area of all grains after a regression x (m):
 * count (pi d L + e (pi/4)(D^2 - d^2)) with d = d0 + 2x, L = L0 - e x;
 * 0 from grain_burnout_m on (and for x < 0, the area at 0).
 */
double grain_burn_area_m2(const struct grain_bates *g, double x_m);
/* Propellant volume burnt after a regression x (0 .. grain_volume_m3), m^3. */
double grain_burnt_volume_m3(const struct grain_bates *g, double x_m);
/*
 * The regression at which volume v_m3 has burnt (the inverse of
 * grain_burnt_volume_m3 on 0 .. grain_burnout_m; the burnout regression
 * for v at or above the whole volume, 0 for v <= 0).
 */
double grain_regression_of_volume(const struct grain_bates *g, double v_m3);
/*
 * The largest burning area over the burn (closed form: the area is a
 * quadratic in x with its maximum at x = (L0 - e d0) / (3 e)), m^2;
 * *x_m (may be NULL) where it is.
 */
double grain_peak_area_m2(const struct grain_bates *g, double *x_m);

#endif
