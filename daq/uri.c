/*
 * uri.c - the query part of device URIs ("key=value&key=value"), shared by
 * every backend so that all of them spell options, percent-escapes and
 * their errors the same way (libiio's one-context-per-URI habit).
 */
#include "daq/backend.h"

#include <stdio.h>
#include <string.h>

#include "common/util.h"

static int hex_value(char c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	if (c >= 'A' && c <= 'F')
		return c - 'A' + 10;
	return -1;
}

/*
 * Copies the n bytes at s into dst (size bytes), decoding %XX escapes.
 * '+' is kept as it is: URIs here carry file paths, where '+' is common
 * and form-encoding's "+ means space" would corrupt them.
 */
static int percent_decode(const char *s, size_t n, char *dst, size_t size,
			  const char *what, struct ad_error *err)
{
	size_t o = 0;

	for (size_t i = 0; i < n; i++) {
		char c = s[i];
		if (c == '%') {
			int hi = i + 1 < n ? hex_value(s[i + 1]) : -1;
			int lo = i + 2 < n ? hex_value(s[i + 2]) : -1;
			if (hi < 0 || lo < 0)
				return ad_error_set(err, AD_ERR_ARG,
						    "%s '%.*s': bad percent escape (expected %%XX with two hex digits)",
						    what, (int)n, s);
			c = (char)(hi * 16 + lo);
			if (c == '\0')
				return ad_error_set(err, AD_ERR_ARG,
						    "%s '%.*s': %%00 is not allowed", what,
						    (int)n, s);
			i += 2;
		}
		if (o + 1 >= size)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s '%.*s' is too long (at most %zu characters)",
					    what, (int)n, s, size - 1);
		dst[o++] = c;
	}
	dst[o] = '\0';
	return 0;
}

int daq_uri_parse(const char *query, struct daq_uri_opts *o, struct ad_error *err)
{
	const char *p = query;

	memset(o, 0, sizeof(*o));
	if (!p || !*p)
		return 0;
	while (*p) {
		const char *amp = strchr(p, '&');
		size_t len = amp ? (size_t)(amp - p) : strlen(p);
		const char *eq = memchr(p, '=', len);
		int rc;

		if (len == 0) {	/* "a=1&&b=2" or a trailing '&' */
			p += amp ? 1 : 0;
			if (!amp)
				break;
			continue;
		}
		if (!eq || eq == p)
			return ad_error_set(err, AD_ERR_ARG,
					    "device option '%.*s': expected key=value",
					    (int)len, p);
		if (o->n == AD_ARRAY_SIZE(o->keys))
			return ad_error_set(err, AD_ERR_ARG,
					    "too many device options (at most %zu)",
					    AD_ARRAY_SIZE(o->keys));
		rc = percent_decode(p, (size_t)(eq - p), o->keys[o->n],
				    sizeof(o->keys[0]), "device option name", err);
		if (rc)
			return rc;
		rc = percent_decode(eq + 1, len - (size_t)(eq + 1 - p),
				    o->values[o->n], sizeof(o->values[0]),
				    "device option value", err);
		if (rc)
			return rc;
		for (size_t i = 0; i < o->n; i++)
			if (strcmp(o->keys[i], o->keys[o->n]) == 0)
				return ad_error_set(err, AD_ERR_ARG,
						    "device option '%s' given twice",
						    o->keys[i]);
		o->n++;
		if (!amp)
			break;
		p = amp + 1;
	}
	return 0;
}

const char *daq_uri_opt(const struct daq_uri_opts *o, const char *key)
{
	for (size_t i = 0; i < o->n; i++)
		if (strcmp(o->keys[i], key) == 0)
			return o->values[i];
	return NULL;
}

int daq_uri_check_known(const struct daq_uri_opts *o, const char *const *allowed,
			const char *scheme, struct ad_error *err)
{
	for (size_t i = 0; i < o->n; i++) {
		size_t k;
		for (k = 0; allowed && allowed[k]; k++)
			if (strcmp(o->keys[i], allowed[k]) == 0)
				break;
		if (allowed && allowed[k])
			continue;

		char known[512] = "";
		size_t len = 0;
		for (k = 0; allowed && allowed[k]; k++) {
			int w = snprintf(known + len, sizeof(known) - len, "%s%s",
					 k ? ", " : "", allowed[k]);
			if (w < 0 || (size_t)w >= sizeof(known) - len)
				break;
			len += (size_t)w;
		}
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: unknown device option '%s' (known: %s)",
				    scheme, o->keys[i], len ? known : "none");
	}
	return 0;
}

int daq_uri_split(const char *rest, char *path, size_t size, const char **query,
		  struct ad_error *err)
{
	const char *q = strchr(rest, '?');
	size_t n = q ? (size_t)(q - rest) : strlen(rest);

	*query = q ? q + 1 : "";
	return percent_decode(rest, n, path, size, "device path", err);
}
