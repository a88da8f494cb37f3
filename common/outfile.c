/*
 * outfile.c - safe outputs (common/outfile.h): temporary file beside the
 * target, fsync, rename without replacing unless forced, no symlink
 * followed, never the input.
 */
#include "common/outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "common/util.h"

/* Attempts at a fresh temporary name before giving up (each is O_EXCL). */
#define OUT_TMP_TRIES 100

static const struct ad_out_opts no_opts;

static int same_file(const char *a, const char *b)
{
	struct stat sa, sb;
	return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
	       sa.st_ino == sb.st_ino;
}

int ad_out_check(const char *path, const struct ad_out_opts *opts, struct ad_error *err)
{
	const struct ad_out_opts *o = opts ? opts : &no_opts;
	struct stat st;

	if (!path || !path[0])
		return ad_error_set(err, AD_ERR_ARG, "no output file name");
	for (size_t i = 0; i < o->n_inputs; i++)
		if (o->inputs[i] && same_file(path, o->inputs[i]))
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: is the input %s (the same file): choose another output name",
					    path, o->inputs[i]);
	if (lstat(path, &st) != 0) {
		if (errno != ENOENT)
			return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
		if (o->flags & AD_OUT_UPDATE)
			return ad_error_set(err, AD_ERR_NOTFOUND, "%s: does not exist", path);
		return 0;
	}
	if (S_ISLNK(st.st_mode)) {
		if (o->flags & (AD_OUT_UPDATE | AD_OUT_FORCE))
			return 0;
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: is a symbolic link: not written through (--force replaces the link itself)",
				    path);
	}
	if (S_ISDIR(st.st_mode))
		return ad_error_set(err, AD_ERR_ARG, "%s: is a directory", path);
	if (!S_ISREG(st.st_mode))
		return ad_error_set(err, AD_ERR_ARG, "%s: exists and is not a regular file: not replaced",
				    path);
	if (!(o->flags & (AD_OUT_FORCE | AD_OUT_UPDATE)))
		return ad_error_set(err, AD_ERR_ARG, "%s: exists: not replaced (--force replaces it)",
				    path);
	return 0;
}

/* The file path stands for: itself, or for AD_OUT_UPDATE the file its symlinks lead to. */
static char *resolve_target(const char *path, unsigned flags, struct ad_error *err)
{
	struct stat st;
	char *r;

	if (!(flags & AD_OUT_UPDATE) || lstat(path, &st) != 0 || !S_ISLNK(st.st_mode)) {
		if (!(r = ad_strdup(path)))
			ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		return r;
	}
	if (!(r = realpath(path, NULL))) {
		ad_error_set(err, AD_ERR_IO, "%s: cannot follow the link: %s", path, strerror(errno));
		return NULL;
	}
	if (stat(r, &st) != 0 || !S_ISREG(st.st_mode)) {
		ad_error_set(err, AD_ERR_ARG, "%s: the link leads to %s, which is not a regular file",
			     path, r);
		free(r);
		return NULL;
	}
	return r;
}

static unsigned long long random_bits(void)
{
	unsigned long long v = 0;
	struct timespec ts;

	if (getrandom(&v, sizeof(v), GRND_NONBLOCK) == (ssize_t)sizeof(v))
		return v;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (unsigned long long)ts.tv_nsec ^ ((unsigned long long)getpid() << 32);
}

/* Creates "DIR/.BASE.XXXXXXXX.tmp" beside target, O_EXCL | O_NOFOLLOW. */
static int create_tmp(struct ad_out *o, struct ad_error *err)
{
	char *d1 = ad_strdup(o->target), *d2 = ad_strdup(o->target);
	int fd = -1, e = 0;

	if (!d1 || !d2) {
		free(d1);
		free(d2);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	const char *dir = dirname(d1), *base = basename(d2);
	size_t n = strlen(dir) + strlen(base) + 32;
	o->tmp = malloc(n);
	for (int i = 0; o->tmp && i < OUT_TMP_TRIES && fd < 0; i++) {
		snprintf(o->tmp, n, "%s/.%s.%08llx.tmp", dir, base, random_bits() & 0xffffffffull);
		fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
		e = errno;
		if (fd < 0 && e != EEXIST)
			break;
	}
	free(d1);
	free(d2);
	if (!o->tmp)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if (fd < 0) {
		free(o->tmp);
		o->tmp = NULL;
		return ad_error_set(err, AD_ERR_IO,
				    "%s: cannot create a temporary file beside it: %s", o->target,
				    strerror(e));
	}
	if (!(o->fp = fdopen(fd, "w"))) {
		e = errno;
		close(fd);
		unlink(o->tmp);
		return ad_error_set(err, AD_ERR_IO, "%s: %s", o->tmp, strerror(e));
	}
	return 0;
}

static void out_free(struct ad_out *o)
{
	free(o->target);
	free(o->tmp);
	o->target = o->tmp = NULL;
	o->fp = NULL;
}

int ad_out_open(struct ad_out *o, const char *path, const struct ad_out_opts *opts,
		struct ad_error *err)
{
	const struct ad_out_opts *op = opts ? opts : &no_opts;
	struct stat st;
	int rc;

	memset(o, 0, sizeof(*o));
	if ((rc = ad_out_check(path, op, err)))
		return rc;
	o->flags = op->flags;
	if (!(o->target = resolve_target(path, op->flags, err)))
		return err ? err->code : AD_ERR_IO;
	if ((op->flags & AD_OUT_UPDATE) && stat(o->target, &st) == 0) {
		o->keep_mode = 1;
		o->mode = st.st_mode & 07777;
	}
	if ((rc = create_tmp(o, err))) {
		out_free(o);
		return rc;
	}
	return 0;
}

int ad_out_flush(struct ad_out *o, struct ad_error *err)
{
	if (!o->fp || fflush(o->fp) != 0 || ferror(o->fp))
		return ad_error_set(err, AD_ERR_IO, "%s: write failed: %s", o->target ? o->target : "?",
				    strerror(errno));
	return 0;
}

const char *ad_out_tmp_path(const struct ad_out *o)
{
	return o->tmp;
}

void ad_out_abort(struct ad_out *o)
{
	if (o->fp)
		fclose(o->fp);
	if (o->tmp)
		unlink(o->tmp);
	out_free(o);
}

void ad_out_sync_dir(const char *path)
{
	char *d = ad_strdup(path);
	int fd;

	if (!d)
		return;
	fd = open(dirname(d), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd >= 0) {
		fsync(fd);
		close(fd);
	}
	free(d);
}

/* tmp -> target without replacing an existing target; 0 or errno. */
static int rename_noreplace(const char *tmp, const char *target)
{
	if (renameat2(AT_FDCWD, tmp, AT_FDCWD, target, RENAME_NOREPLACE) == 0)
		return 0;
	if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
		return errno;
	/* a file system without RENAME_NOREPLACE: link() refuses an existing name too */
	if (link(tmp, target) != 0)
		return errno;
	unlink(tmp);
	return 0;
}

int ad_out_commit(struct ad_out *o, struct ad_error *err)
{
	int rc = 0, e;

	if (!o->fp)
		return ad_error_set(err, AD_ERR_ARG, "output not open");
	if (fflush(o->fp) != 0 || ferror(o->fp) || fsync(fileno(o->fp)) != 0 ||
	    (o->keep_mode && fchmod(fileno(o->fp), (mode_t)o->mode) != 0))
		rc = ad_error_set(err, AD_ERR_IO, "%s: write failed: %s", o->target, strerror(errno));
	if (fclose(o->fp) != 0 && !rc)
		rc = ad_error_set(err, AD_ERR_IO, "%s: write failed: %s", o->target, strerror(errno));
	o->fp = NULL;
	if (!rc) {
		if (o->flags & (AD_OUT_FORCE | AD_OUT_UPDATE))
			e = rename(o->tmp, o->target) == 0 ? 0 : errno;
		else
			e = rename_noreplace(o->tmp, o->target);
		if (e == EEXIST)
			rc = ad_error_set(err, AD_ERR_ARG,
					  "%s: exists (created while this was written): not replaced",
					  o->target);
		else if (e)
			rc = ad_error_set(err, AD_ERR_IO, "%s: cannot rename the temporary file onto it: %s",
					  o->target, strerror(e));
	}
	if (rc)
		unlink(o->tmp);
	else
		ad_out_sync_dir(o->target);
	out_free(o);
	return rc;
}
