/*
 * runfile_int.h - what the run-file reader (runfile_read.c) and the key
 * table (runfile_meta.c) share; not for other modules.
 */
#ifndef FMT_RUNFILE_INT_H
#define FMT_RUNFILE_INT_H

#include <stddef.h>

#include "common/format/runfile.h"

/*
 * A metadata line of a run file, as read: checks it against the key
 * table and, for a channel key, stores the value into t->channels
 * (creating the channel). Returns 0, AD_ERR_NOMEM, or AD_ERR_FORMAT with
 * the reason in why (the caller adds file and line).
 */
int runfile_meta_take(struct ad_table *t, const char *key, const char *value, char *why,
		      size_t why_size);

/*
 * The rules that span keys of one channel (a unit of its quantity, as
 * many conversion coefficients as the order says, range_min < range_max),
 * checked once the metadata before the header has been read. 0, or
 * AD_ERR_FORMAT with the reason in why.
 */
int runfile_channels_check(const struct ad_table *t, char *why, size_t why_size);

void runfile_channels_free(struct ad_table *t);

#endif
