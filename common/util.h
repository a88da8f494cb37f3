/*
 * util.h - small helpers every module uses: strict number parsing, unit
 * factors by name (from the table of common/units.h), string copies,
 * monotonic time.
 */
#ifndef AD_UTIL_H
#define AD_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "common/err.h"

/* g0, AD_PI and the exact unit factors (AD_LBF_N, AD_FT_M ...) live with the unit table. */
#include "common/units.h"

#define AD_ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/*
 * Parses the whole of s as a finite double (leading/trailing blanks
 * allowed, nothing else). Returns 0 or AD_ERR_FORMAT.
 */
int ad_parse_double(const char *s, double *out);
/* Same for a base-10 integer that fits in long. */
int ad_parse_long(const char *s, long *out);

/* Newtons per unit of a force unit of common/units.h (N, kN, lbf, kgf, gf ...); AD_ERR_ARG if none. */
int ad_force_unit_factor(const char *unit, double *n_per_unit);
/* Seconds per unit of a time unit (s, ms, us, "millis" ...); AD_ERR_ARG if none. */
int ad_time_unit_factor(const char *unit, double *s_per_unit);

/* strlcpy semantics: always terminates, returns strlen(src). */
size_t ad_strlcpy(char *dst, const char *src, size_t size);
/* Trims leading and trailing whitespace in place; returns s. */
char *ad_strtrim(char *s);
/* malloc'd copy or NULL. */
char *ad_strdup(const char *s);

/* Monotonic clock in seconds. */
double ad_now_s(void);
/* Current UTC time as ISO 8601 "2026-12-12T05:30:00.123Z" into buf. */
void ad_utc_iso8601(char *buf, size_t size);

#endif
