/*
 * log.h - the library's only way to say something (STYLE.md §4: libraries
 * never print). There is no process-wide log: a sink belongs to whoever
 * runs an operation (a command, a test) and travels with the operation's
 * error object (struct ad_error's log, common/err.h), so two acquisitions
 * or two tests never share one. A message to a NULL sink, or to a sink
 * without a function, is only counted.
 *
 *   struct ad_log log = { my_handler, my_data, 0 };
 *   struct ad_error err = AD_ERROR_INIT(&log);
 *   table_read(path, NULL, &t, &err);	// its warnings reach my_handler
 */
#ifndef AD_LOG_H
#define AD_LOG_H

enum ad_log_level { AD_LOG_ERR = 0, AD_LOG_WARN, AD_LOG_INFO, AD_LOG_DBG };

typedef void (*ad_log_fn)(enum ad_log_level level, const char *msg, void *user);

struct ad_log {
	ad_log_fn fn;		/* NULL: count only */
	void *user;
	unsigned warnings;	/* AD_LOG_WARN messages seen (tests check them) */
};

void ad_log_msg(struct ad_log *log, enum ad_log_level level, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* The sink of an operation: its error object's (err may be NULL). */
#define ad_err(e, ...) ad_log_msg(ad_error_log(e), AD_LOG_ERR, __VA_ARGS__)
#define ad_warn(e, ...) ad_log_msg(ad_error_log(e), AD_LOG_WARN, __VA_ARGS__)
#define ad_info(e, ...) ad_log_msg(ad_error_log(e), AD_LOG_INFO, __VA_ARGS__)
#define ad_dbg(e, ...) ad_log_msg(ad_error_log(e), AD_LOG_DBG, __VA_ARGS__)

#endif
