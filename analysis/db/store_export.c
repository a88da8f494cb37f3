/*
 * store_export.c - `db export` (store_import.h): a stored curve written
 * by the writers of common/format/motor.h, then read back by the same
 * format's reader before it replaces anything, so that the database
 * never hands out a file the readers would refuse or read differently.
 */
#include "analysis/db/store_import_int.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/curve.h"
#include "common/outfile.h"
#include "common/util.h"

/* Mode of an exported file (before the umask of a plain fopen would apply). */
#define EXPORT_FILE_MODE 0644

/* Every "from" in err's message becomes "to" (the temporary file's name is nobody's business). */
static void rename_in_message(struct ad_error *err, const char *from, const char *to)
{
	char out[sizeof err->msg];
	size_t k = 0, lf = strlen(from);

	if (!err || !lf)
		return;
	for (const char *p = err->msg; *p && k + 1 < sizeof out;) {
		if (strncmp(p, from, lf) == 0) {
			k += ad_strlcpy(out + k, to, sizeof out - k);
			if (k >= sizeof out)
				k = sizeof out - 1;
			p += lf;
		} else {
			out[k++] = *p++;
		}
	}
	out[k] = '\0';
	memcpy(err->msg, out, k + 1);
}

/* The written file, read back: one motor, the same name, maker and points. */
static int read_back(const char *tmp, enum store_export_format format,
		     const struct motor_curve *c, struct ad_error *err)
{
	struct ad_error e2 = AD_ERROR_INIT(NULL);
	struct motor_curve back;
	size_t count = 0, expect = c->n - (c->n > 0 && c->t_s[0] == 0);
	int rc = format == STORE_EXPORT_ENG ? motor_read_eng(tmp, 0, &back, &count, &e2)
					    : motor_read_rse(tmp, 0, &back, &count, &e2);

	if (rc < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "the written file would not read back: %s",
				    e2.msg);
	if (count != 1 || strcmp(back.name, c->name) != 0 ||
	    strcmp(back.manufacturer, c->manufacturer) != 0 || back.n != expect)
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "the written file reads back as %zu motor(s), '%s' by '%s' with %zu "
				  "points, not '%s' by '%s' with %zu (a name holding ';' or a blank?)",
				  count, back.name, back.manufacturer, back.n, c->name,
				  c->manufacturer, expect);
	motor_curve_free(&back);
	return rc;
}

int store_export(struct store *st, int64_t motor_id, int64_t curve_id,
		 enum store_export_format format, const char *path, struct ad_error *err)
{
	struct motor_curve c;
	char tmp[PATH_MAX];
	int fd, rc;

	if (snprintf(tmp, sizeof tmp, "%s.tmp-XXXXXX", path) >= (int)sizeof tmp)
		return ad_error_set(err, AD_ERR_ARG, "%s: path too long", path);
	if ((rc = store_load_curve(st, motor_id, curve_id, &c, err)) < 0)
		return rc;
	if ((fd = mkstemp(tmp)) < 0) {
		motor_curve_free(&c);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot create a file beside it: %s", path,
				    strerror(errno));
	}
	if (fchmod(fd, EXPORT_FILE_MODE) != 0 || close(fd) != 0)
		rc = ad_error_set(err, AD_ERR_IO, "%s: %s", tmp, strerror(errno));
	if (rc == 0) {
		/* the temporary file is ours (mkstemp made it): the writer replaces it */
		struct ad_out_opts oo = { .flags = AD_OUT_FORCE };
		rc = format == STORE_EXPORT_ENG ? motor_write_eng_opts(tmp, &c, &oo, err)
						: curve_write_rse_opts(tmp, &c, &oo, err);
	}
	if (rc == 0)
		rc = read_back(tmp, format, &c, err);
	if (rc == 0 && rename(tmp, path) != 0)
		rc = ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	if (rc < 0) {
		unlink(tmp);
		rename_in_message(err, tmp, path);
	}
	motor_curve_free(&c);
	return rc;
}
