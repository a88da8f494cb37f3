/*
 * calib.h - a load-cell calibration from known masses (what `aerodaq
 * calibrate` fits; docs/static-fire.md, "2. Calibrate the load cell"): the force m g0 of
 * each mass against the channel's reading in volts, a straight line by
 * ordinary least squares, with the slope's standard uncertainty and the
 * residuals. Also the two ways of giving the points without measuring
 * them: a list "kg:V,kg:V" and a file of "kg V" lines.
 */
#ifndef AN_CALIB_H
#define AN_CALIB_H

#include <stddef.h>

#include "common/err.h"

#define CALIB_MAX_POINTS 256

struct calib_point {
	double mass_kg;
	double volts;
	double sd_v;		/* scatter of the samples averaged (NAN: not measured) */
};

struct calib_fit {
	double slope, offset;	/* unit per V, unit */
	double u_slope, u_offset;	/* standard uncertainties (0 with 2 points) */
	double s_resid;		/* residual standard deviation, unit */
	double resid[CALIB_MAX_POINTS];	/* force - fitted force, unit */
};

/*
 * force = offset + slope * volts through the n points, force in the unit
 * of which unit_n newtons make one (N: 1, kgf: g0, lbf: ...).
 * AD_ERR_ARG for fewer than 2 points, AD_ERR_NUMERIC when every point
 * reads the same voltage (no slope).
 */
int calib_fit_line(const struct calib_point *p, size_t n, double unit_n, struct calib_fit *f,
		   struct ad_error *err);

/* "0:0.0012, 1:0.2134": mass in kg, reading in V (AD_ERR_ARG, AD_ERR_RANGE). */
int calib_points_parse(const char *list, struct calib_point *p, size_t *n, struct ad_error *err);

/*
 * One "kg V" (or "kg:V", "kg,V") per line, '#' starts a comment; errors
 * name path:line (AD_ERR_IO, AD_ERR_FORMAT).
 */
int calib_points_read(const char *path, struct calib_point *p, size_t *n, struct ad_error *err);

#endif
