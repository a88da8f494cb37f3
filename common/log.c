#include "common/log.h"

#include <stdarg.h>
#include <stdio.h>

static ad_log_fn log_fn;
static void *log_user;
static enum ad_log_level log_level = AD_LOG_WARN;
static unsigned log_warnings;

void ad_log_set_handler(ad_log_fn fn, void *user)
{
	log_fn = fn;
	log_user = user;
}

void ad_log_set_level(enum ad_log_level max_level)
{
	log_level = max_level;
}

unsigned ad_log_warning_count(void)
{
	return log_warnings;
}

void ad_log(enum ad_log_level level, const char *fmt, ...)
{
	char msg[2048];
	va_list ap;

	if (level == AD_LOG_WARN)
		log_warnings++;
	/* The library never prints: without a handler (the program's front
	 * end installs one) a message is only counted. */
	if (!log_fn)
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	log_fn(level, msg, log_user);
}
