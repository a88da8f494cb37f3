/*
 * err.h - error codes and the error-detail object shared by every module.
 *
 * Convention (STYLE.md §3): functions return 0 or a negative code from
 * enum ad_errcode; the human detail (file:line, value, what was expected)
 * goes into a caller-owned struct ad_error, never into a hidden global.
 */
#ifndef AD_ERR_H
#define AD_ERR_H

#include <stddef.h>

enum ad_errcode {
	AD_OK = 0,
	AD_ERR_ARG = -1,	/* bad argument or option value (usage) */
	AD_ERR_NOMEM = -2,
	AD_ERR_IO = -3,		/* read/write/open failed (errno in detail) */
	AD_ERR_FORMAT = -4,	/* malformed input file */
	AD_ERR_RANGE = -5,	/* value out of its allowed range */
	AD_ERR_DEVICE = -6,	/* device missing, permission, unsupported */
	AD_ERR_OVERRUN = -7,	/* acquisition buffer overrun: data lost */
	AD_ERR_AGAIN = -8,	/* no data yet; try again (not a failure) */
	AD_ERR_INTERRUPTED = -9,/* stopped by a signal or the user */
	AD_ERR_UNSUPPORTED = -10,/* the backend cannot do this */
	AD_ERR_DB = -11,	/* database error */
	AD_ERR_NOTFOUND = -12,	/* no such record / column / channel */
	AD_ERR_AMBIGUOUS = -13,	/* a name matches several records */
	AD_ERR_NUMERIC = -14,	/* the computation has no valid answer */
	AD_ERR_SAFETY = -15,	/* igniter safety sequence refused or aborted */
	AD_ERR_EXTERNAL = -16,	/* an external program (gnuplot) failed */
};

struct ad_log;

/*
 * Detail of the last failure, and where the operation's warnings go
 * (common/log.h). Caller owns it; functions fill code and msg on error and
 * never change log. Initialise it with AD_ERROR_INIT(log) (log may be NULL:
 * warnings are then dropped).
 */
struct ad_error {
	int code;
	char msg[1024];
	struct ad_log *log;
};

#define AD_ERROR_INIT(sink) { .code = 0, .msg = "", .log = (sink) }

/* The log sink of err (NULL for a NULL err). */
static inline struct ad_log *ad_error_log(const struct ad_error *err)
{
	return err ? err->log : NULL;
}

/* Human name of a code ("malformed input"...). Never NULL. */
const char *ad_strerror(int code);

/*
 * Records code and a printf-style message into err (may be NULL) and
 * returns code, so that `return ad_error_set(err, AD_ERR_FORMAT, ...)`
 * reads naturally. An existing message is overwritten.
 */
int ad_error_set(struct ad_error *err, int code, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Prepends "prefix: " to the current message (for adding context). */
void ad_error_prefix(struct ad_error *err, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

void ad_error_clear(struct ad_error *err);

/*
 * Exit status a command should use for a failure code (STYLE.md §4):
 * 2 for bad input or usage (ARG, FORMAT, RANGE, NOTFOUND, AMBIGUOUS,
 * NUMERIC), 1 for everything else.
 */
int ad_exit_status(int code);

#endif
