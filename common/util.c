#include "common/util.h"

#include <ctype.h>
#include <stdio.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

int ad_parse_double(const char *s, double *out)
{
	char *end;
	double v;

	if (!s)
		return AD_ERR_FORMAT;
	while (isspace((unsigned char)*s))
		s++;
	if (!*s)
		return AD_ERR_FORMAT;
	errno = 0;
	v = strtod(s, &end);
	if (end == s || errno == ERANGE || !isfinite(v))
		return AD_ERR_FORMAT;
	while (isspace((unsigned char)*end))
		end++;
	if (*end)
		return AD_ERR_FORMAT;
	*out = v;
	return 0;
}

int ad_parse_long(const char *s, long *out)
{
	char *end;
	long v;

	if (!s)
		return AD_ERR_FORMAT;
	while (isspace((unsigned char)*s))
		s++;
	if (!*s)
		return AD_ERR_FORMAT;
	errno = 0;
	v = strtol(s, &end, 10);
	if (end == s || errno == ERANGE)
		return AD_ERR_FORMAT;
	while (isspace((unsigned char)*end))
		end++;
	if (*end)
		return AD_ERR_FORMAT;
	*out = v;
	return 0;
}

int ad_force_unit_factor(const char *unit, double *n_per_unit)
{
	const struct ad_unit *u = ad_unit_find(unit, AD_Q_FORCE);

	if (!u)
		return AD_ERR_ARG;
	*n_per_unit = u->factor;
	return 0;
}

int ad_time_unit_factor(const char *unit, double *s_per_unit)
{
	const struct ad_unit *u = ad_unit_find(unit, AD_Q_TIME);

	if (!u)
		return AD_ERR_ARG;
	*s_per_unit = u->factor;
	return 0;
}

size_t ad_strlcpy(char *dst, const char *src, size_t size)
{
	size_t len = strlen(src);

	if (size) {
		size_t n = len < size - 1 ? len : size - 1;
		memcpy(dst, src, n);
		dst[n] = '\0';
	}
	return len;
}

char *ad_strtrim(char *s)
{
	char *end;

	while (isspace((unsigned char)*s))
		s++;
	end = s + strlen(s);
	while (end > s && isspace((unsigned char)end[-1]))
		*--end = '\0';
	return s;
}

char *ad_strdup(const char *s)
{
	size_t n = strlen(s) + 1;
	char *p = malloc(n);

	if (p)
		memcpy(p, s, n);
	return p;
}

double ad_now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

void ad_utc_iso8601(char *buf, size_t size)
{
	struct timespec ts;
	struct tm tm;
	char base[32];

	clock_gettime(CLOCK_REALTIME, &ts);
	gmtime_r(&ts.tv_sec, &tm);
	strftime(base, sizeof(base), "%Y-%m-%dT%H:%M:%S", &tm);
	snprintf(buf, size, "%s.%03ldZ", base, ts.tv_nsec / 1000000L);
}
