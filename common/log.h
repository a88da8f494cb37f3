/*
 * log.h - the library's only way to say something (STYLE.md §4: libraries
 * never print). Commands install a handler; the default writes
 * "aerodaq: warning: ..." to stderr for WARN and ERR and drops the rest
 * unless the verbosity was raised with ad_log_set_level().
 */
#ifndef AD_LOG_H
#define AD_LOG_H

enum ad_log_level { AD_LOG_ERR = 0, AD_LOG_WARN, AD_LOG_INFO, AD_LOG_DBG };

typedef void (*ad_log_fn)(enum ad_log_level level, const char *msg, void *user);

void ad_log_set_handler(ad_log_fn fn, void *user);
void ad_log_set_level(enum ad_log_level max_level);
void ad_log(enum ad_log_level level, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* Number of warnings logged so far (tests check that a warning was given). */
unsigned ad_log_warning_count(void);

#define ad_err(...) ad_log(AD_LOG_ERR, __VA_ARGS__)
#define ad_warn(...) ad_log(AD_LOG_WARN, __VA_ARGS__)
#define ad_info(...) ad_log(AD_LOG_INFO, __VA_ARGS__)
#define ad_dbg(...) ad_log(AD_LOG_DBG, __VA_ARGS__)

#endif
