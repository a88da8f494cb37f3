/*
 * calib.c - the least-squares calibration line and its points (calib.h).
 */
#include "analysis/calib.h"

#include <errno.h>
#include <gsl/gsl_fit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/infile.h"
#include "common/util.h"

/*
 * Ordinary least squares y = offset + slope x (gsl_fit_linear). The
 * covariance GSL returns is estimated from the residual scatter,
 * s^2 = sum r^2 / (n - 2), so u(slope) = s / sqrt(sum (x - xbar)^2)
 * (e.g. Taylor, An Introduction to Error Analysis, 2nd ed., eq. 8.17).
 */
/* A points file is a few lines; a larger input is not one. */
#define CALIB_POINTS_FILE_MAX ((size_t)1 << 20)

int calib_fit_line(const struct calib_point *p, size_t n, double unit_n, struct calib_fit *f,
		   struct ad_error *err)
{
	double x[CALIB_MAX_POINTS], y[CALIB_MAX_POINTS], c00, c01, c11, sumsq;
	int distinct = 0;

	if (n < 2)
		return ad_error_set(err, AD_ERR_ARG, "a calibration needs at least 2 points, got %zu", n);
	if (n > CALIB_MAX_POINTS)
		return ad_error_set(err, AD_ERR_ARG, "more than %d points", CALIB_MAX_POINTS);
	for (size_t i = 0; i < n; i++) {
		x[i] = p[i].volts;
		y[i] = p[i].mass_kg * AD_G0 / unit_n;
		distinct |= x[i] != x[0];
	}
	if (!distinct)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "every point reads the same %.9g V: the slope is undetermined (is the cell connected?)",
				    x[0]);
	gsl_fit_linear(x, 1, y, 1, n, &f->offset, &f->slope, &c00, &c01, &c11, &sumsq);
	if (n > 2) {
		f->u_slope = sqrt(c11);
		f->u_offset = sqrt(c00);
		f->s_resid = sqrt(sumsq / (double)(n - 2));
	} else {
		f->u_slope = f->u_offset = f->s_resid = 0.0;	/* two points: no scatter to judge */
	}
	for (size_t i = 0; i < n; i++)
		f->resid[i] = y[i] - (f->offset + f->slope * x[i]);
	return 0;
}

static int add_point(struct calib_point *p, size_t *n, double m, double v)
{
	if (*n == CALIB_MAX_POINTS)
		return -1;
	p[*n].mass_kg = m;
	p[*n].volts = v;
	p[*n].sd_v = NAN;
	(*n)++;
	return 0;
}

int calib_points_parse(const char *s, struct calib_point *p, size_t *n, struct ad_error *err)
{
	char *copy = ad_strdup(s), *save = NULL, *tok;
	int rc = 0;

	if (!copy)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	*n = 0;
	for (tok = strtok_r(copy, ",", &save); tok && !rc; tok = strtok_r(NULL, ",", &save)) {
		char *colon = strchr(tok, ':');
		double m, v;
		if (!colon) {
			rc = ad_error_set(err, AD_ERR_ARG, "expected MASS_KG:VOLTS, got '%s'",
					  ad_strtrim(tok));
			break;
		}
		*colon = 0;
		if (ad_parse_double(tok, &m) || ad_parse_double(colon + 1, &v)) {
			*colon = ':';
			rc = ad_error_set(err, AD_ERR_ARG,
					  "expected MASS_KG:VOLTS with two numbers, got '%s'",
					  ad_strtrim(tok));
		} else if (m < 0) {
			rc = ad_error_set(err, AD_ERR_RANGE, "mass %g kg is negative", m);
		} else if (add_point(p, n, m, v) != 0) {
			rc = ad_error_set(err, AD_ERR_ARG, "more than %d points", CALIB_MAX_POINTS);
		}
	}
	free(copy);
	return rc;
}

int calib_points_read(const char *path, struct calib_point *p, size_t *n, struct ad_error *err)
{
	struct ad_infile in;
	char *line;
	int lineno = 0, rc;

	/* bounded, text only: /dev/zero or an endless FIFO ends with an error (common/infile.h) */
	if ((rc = ad_infile_read(&in, path, CALIB_POINTS_FILE_MAX, AD_INFILE_TEXT, err)))
		return rc == AD_ERR_NOTFOUND ? ad_error_set(err, AD_ERR_IO, "%s: cannot open: %s", path,
							    strerror(ENOENT))
					     : rc;
	*n = 0;
	for (char *next = in.data; !rc && (line = next) && *line;) {
		char *hash, a[128], b[128], extra[8];
		double m, v;
		if ((next = strchr(line, '\n')))
			*next++ = '\0';
		lineno++;
		if ((hash = strchr(line, '#')))
			*hash = 0;
		for (char *c = line; *c; c++)
			if (*c == ':' || *c == ',' || *c == '\t')
				*c = ' ';
		if (!*ad_strtrim(line))
			continue;
		if (sscanf(line, "%127s %127s %7s", a, b, extra) != 2 || ad_parse_double(a, &m) ||
		    ad_parse_double(b, &v) || m < 0)
			rc = ad_error_set(err, AD_ERR_FORMAT,
					  "%s:%d: expected 'MASS_KG VOLTS' (mass >= 0), got '%.60s'",
					  path, lineno, ad_strtrim(line));
		else if (add_point(p, n, m, v) != 0)
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s:%d: more than %d points", path,
					  lineno, CALIB_MAX_POINTS);
	}
	ad_infile_free(&in);
	return rc;
}
