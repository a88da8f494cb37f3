#include "common/log.h"

#include <stdarg.h>
#include <stdio.h>

void ad_log_msg(struct ad_log *log, enum ad_log_level level, const char *fmt, ...)
{
	char msg[2048];
	va_list ap;

	if (!log)
		return;
	if (level == AD_LOG_WARN)
		log->warnings++;
	if (!log->fn)
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	log->fn(level, msg, log->user);
}
