#include "common/err.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static size_t ad_min_size(size_t a, size_t b)
{
	return a < b ? a : b;
}

static const struct {
	int code;
	const char *text;
} err_names[] = {
	{ AD_OK, "success" },
	{ AD_ERR_ARG, "invalid argument" },
	{ AD_ERR_NOMEM, "out of memory" },
	{ AD_ERR_IO, "input/output error" },
	{ AD_ERR_FORMAT, "malformed input" },
	{ AD_ERR_RANGE, "value out of range" },
	{ AD_ERR_DEVICE, "device error" },
	{ AD_ERR_OVERRUN, "acquisition buffer overrun" },
	{ AD_ERR_AGAIN, "no data yet" },
	{ AD_ERR_INTERRUPTED, "interrupted" },
	{ AD_ERR_UNSUPPORTED, "not supported" },
	{ AD_ERR_DB, "database error" },
	{ AD_ERR_NOTFOUND, "not found" },
	{ AD_ERR_AMBIGUOUS, "ambiguous name" },
	{ AD_ERR_NUMERIC, "no valid numerical result" },
	{ AD_ERR_SAFETY, "safety interlock" },
	{ AD_ERR_EXTERNAL, "external program failed" },
};

const char *ad_strerror(int code)
{
	for (size_t i = 0; i < sizeof(err_names) / sizeof(err_names[0]); i++)
		if (err_names[i].code == code)
			return err_names[i].text;
	return "unknown error";
}

int ad_error_set(struct ad_error *err, int code, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		err->code = code;
		va_start(ap, fmt);
		vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
		va_end(ap);
	}
	return code;
}

void ad_error_prefix(struct ad_error *err, const char *fmt, ...)
{
	char prefix[512], old[sizeof(err->msg)];
	va_list ap;

	if (!err)
		return;
	va_start(ap, fmt);
	vsnprintf(prefix, sizeof(prefix), fmt, ap);
	va_end(ap);
	memcpy(old, err->msg, sizeof(old));
	/* Truncation is acceptable for a message; build it piecewise. */
	size_t n = ad_min_size(strlen(prefix), sizeof(err->msg) - 1);
	memcpy(err->msg, prefix, n);
	size_t rest = sizeof(err->msg) - 1 - n;
	const char *sep = ": ";
	size_t m = ad_min_size(2, rest);
	memcpy(err->msg + n, sep, m);
	n += m;
	rest -= m;
	m = ad_min_size(strlen(old), rest);
	memcpy(err->msg + n, old, m);
	err->msg[n + m] = '\0';
}

void ad_error_clear(struct ad_error *err)
{
	if (err) {
		err->code = AD_OK;
		err->msg[0] = '\0';
	}
}

int ad_exit_status(int code)
{
	switch (code) {
	case AD_OK:
		return 0;
	case AD_ERR_ARG:
	case AD_ERR_FORMAT:
	case AD_ERR_RANGE:
	case AD_ERR_NOTFOUND:
	case AD_ERR_AMBIGUOUS:
	case AD_ERR_NUMERIC:
		return 2;
	default:
		return 1;
	}
}
