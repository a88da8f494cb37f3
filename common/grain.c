/*
 * grain.c - BATES grain geometry (common/grain.h; the relations in
 * docs/custom-motors.md, after Sutton & Biblarz ch. 12 and Nakka's grain
 * pages).
 */
#include "common/grain.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/util.h"

static const char *const inhibited_names[] = { "none", "one", "both" };

const char *grain_inhibited_name(enum grain_inhibited i)
{
	return (unsigned)i < AD_ARRAY_SIZE(inhibited_names) ? inhibited_names[i] : "none";
}

/* A size in mm: a finite number > 0 and below 10 m. */
static int parse_mm(const char *s, double *m)
{
	double v;

	if (ad_parse_double(s, &v) != 0 || !(v > 0 && v < 1e4))
		return -1;
	*m = v / 1000.0;	/* 18 / 1000 is the double nearest 0.018; 18 * 1e-3 is not */
	return 0;
}

int grain_parse(const char *spec, struct grain_bates *g, char *why, size_t why_size)
{
	char buf[160], *f[6], *save = NULL, *tok;
	size_t nf = 0;
	long count;

	memset(g, 0, sizeof(*g));
	if (strlen(spec) >= sizeof(buf) || strncasecmp(spec, "bates:", 6) != 0) {
		snprintf(why, why_size, "expected %s", GRAIN_SPEC_FORM);
		return -1;
	}
	ad_strlcpy(buf, spec + 6, sizeof(buf));
	for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		if (nf == AD_ARRAY_SIZE(f)) {
			snprintf(why, why_size, "too many fields: expected %s", GRAIN_SPEC_FORM);
			return -1;
		}
		f[nf++] = ad_strtrim(tok);
	}
	if (nf != 4 && nf != 5) {
		snprintf(why, why_size, "expected %s", GRAIN_SPEC_FORM);
		return -1;
	}
	if (parse_mm(f[0], &g->od_m) || parse_mm(f[1], &g->core_m) || parse_mm(f[2], &g->length_m)) {
		snprintf(why, why_size, "sizes must be numbers of mm > 0: expected %s", GRAIN_SPEC_FORM);
		return -1;
	}
	if (ad_parse_long(f[3], &count) != 0 || count < 1 || count > GRAIN_MAX_COUNT) {
		snprintf(why, why_size, "COUNT '%s' must be an integer 1 .. %d", f[3], GRAIN_MAX_COUNT);
		return -1;
	}
	g->count = (int)count;
	g->inhibited = GRAIN_INHIBITED_NONE;
	if (nf == 5) {
		const char *v = strncasecmp(f[4], "inhibited=", 10) == 0 ? f[4] + 10 : NULL;
		size_t i;
		for (i = 0; v && i < AD_ARRAY_SIZE(inhibited_names); i++)
			if (strcasecmp(v, inhibited_names[i]) == 0)
				break;
		if (!v || i == AD_ARRAY_SIZE(inhibited_names)) {
			snprintf(why, why_size, "'%s': expected inhibited=none, inhibited=one or inhibited=both",
				 f[4]);
			return -1;
		}
		g->inhibited = (enum grain_inhibited)i;
	}
	if (!(g->core_m < g->od_m)) {
		snprintf(why, why_size, "the core (%g mm) must be smaller than the outer diameter (%g mm)",
			 g->core_m * 1e3, g->od_m * 1e3);
		return -1;
	}
	return 0;
}

const char *grain_format(const struct grain_bates *g, char *buf, size_t size)
{
	snprintf(buf, size, "bates:%.10g,%.10g,%.10g,%d%s%s", g->od_m * 1e3, g->core_m * 1e3,
		 g->length_m * 1e3, g->count, g->inhibited ? ",inhibited=" : "",
		 g->inhibited ? grain_inhibited_name(g->inhibited) : "");
	return buf;
}

int grain_burning_ends(const struct grain_bates *g)
{
	return 2 - (int)g->inhibited;
}

double grain_web_m(const struct grain_bates *g)
{
	return 0.5 * (g->od_m - g->core_m);
}

double grain_burnout_m(const struct grain_bates *g)
{
	int e = grain_burning_ends(g);
	double w = grain_web_m(g);

	return e > 0 && g->length_m / e < w ? g->length_m / e : w;
}

/* One grain's propellant volume at regression x (0 <= x <= burnout). */
static double one_volume(const struct grain_bates *g, double x)
{
	double d = g->core_m + 2.0 * x, len = g->length_m - grain_burning_ends(g) * x;

	if (d >= g->od_m || len <= 0)
		return 0.0;
	return 0.25 * AD_PI * (g->od_m * g->od_m - d * d) * len;
}

double grain_volume_m3(const struct grain_bates *g)
{
	return g->count * one_volume(g, 0.0);
}

double grain_burn_area_m2(const struct grain_bates *g, double x_m)
{
	int e = grain_burning_ends(g);
	double x = x_m > 0 ? x_m : 0.0, d, len;

	if (x >= grain_burnout_m(g))
		return 0.0;
	d = g->core_m + 2.0 * x;
	len = g->length_m - e * x;
	return g->count * (AD_PI * d * len + e * 0.25 * AD_PI * (g->od_m * g->od_m - d * d));
}

double grain_burnt_volume_m3(const struct grain_bates *g, double x_m)
{
	double xb = grain_burnout_m(g);

	if (x_m <= 0)
		return 0.0;
	if (x_m >= xb)
		return grain_volume_m3(g);
	return g->count * (one_volume(g, 0.0) - one_volume(g, x_m));
}

/*
 * Newton on V_b(x) - v (its derivative is the burning area, positive
 * before burnout) inside a bracket that bisection keeps: converges to a
 * few ulps in under ten steps from a linear start.
 */
double grain_regression_of_volume(const struct grain_bates *g, double v_m3)
{
	double lo = 0.0, hi = grain_burnout_m(g), vt = grain_volume_m3(g), x;

	if (!(v_m3 > 0))
		return 0.0;
	if (v_m3 >= vt)
		return hi;
	x = hi * v_m3 / vt;
	for (int it = 0; it < 100; it++) {
		double f = grain_burnt_volume_m3(g, x) - v_m3, a = grain_burn_area_m2(g, x), nx;
		if (f > 0)
			hi = x;
		else
			lo = x;
		nx = a > 0 ? x - f / a : 0.5 * (lo + hi);
		if (!(nx > lo && nx < hi))
			nx = 0.5 * (lo + hi);
		if (fabs(nx - x) <= 1e-15 * hi || hi - lo <= 1e-15 * hi)
			return nx;
		x = nx;
	}
	return x;
}

double grain_peak_area_m2(const struct grain_bates *g, double *x_m)
{
	int e = grain_burning_ends(g);
	double xb = grain_burnout_m(g), best_x = 0.0, best = grain_burn_area_m2(g, 0.0);
	/* the area at burnout approached from below (the last burning instant) */
	double cands[2] = { e > 0 ? (g->length_m - e * g->core_m) / (3.0 * e) : xb, xb };

	for (int i = 0; i < 2; i++) {
		double x = cands[i], a;
		if (!(x > 0))
			continue;
		if (x >= xb)
			x = xb * (1.0 - 1e-12);
		a = grain_burn_area_m2(g, x);
		if (a > best) {
			best = a;
			best_x = x;
		}
	}
	if (x_m)
		*x_m = best_x;
	return best;
}
