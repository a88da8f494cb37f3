/*
 * util.h - small helpers every module uses: strict number parsing, unit
 * conversion factors, string copies, monotonic time.
 */
#ifndef AD_UTIL_H
#define AD_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "common/err.h"

/* Standard gravity (CGPM 1901; also the value of seed 000, eq 1). */
#define AD_G0 9.80665
#define AD_LBF_N 4.4482216152605	/* 1 lbf = 0.45359237 kg * g0 (exact) */
#define AD_KGF_N AD_G0
#define AD_GF_N (AD_G0 / 1000.0)
#define AD_FT_M 0.3048			/* international foot (exact) */
#define AD_PI 3.14159265358979323846
/* Degrees in a radian (an angle in rad times this is in deg). */
#define AD_DEG_PER_RAD (180.0 / AD_PI)

#define AD_ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/*
 * Parses the whole of s as a finite double (leading/trailing blanks
 * allowed, nothing else). Returns 0 or AD_ERR_FORMAT.
 */
int ad_parse_double(const char *s, double *out);
/* Same for a base-10 integer that fits in long. */
int ad_parse_long(const char *s, long *out);

/* Case-insensitive lookup of a force unit: N, kN, lbf, kgf, gf -> newtons per unit. */
int ad_force_unit_factor(const char *unit, double *n_per_unit);
/* Time units s, ms, us -> seconds per unit. */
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
