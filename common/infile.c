/*
 * infile.c - whole-file reads with read() into memory (common/infile.h).
 *
 * Large buffers are anonymous mappings populated in one go
 * (MAP_POPULATE) and advised onto transparent huge pages: filling a
 * freshly malloc'd 24 MB buffer page by page otherwise costs thousands of
 * page faults, which on a VM is as much time as parsing the numbers. The
 * copy read() makes is what the safety costs (docs/runfile.md,
 * "Performance").
 */
#include "common/infile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#define INFILE_CHUNK ((size_t)1 << 20)	/* one read() of a pipe or device */
#define INFILE_MAP_MIN ((size_t)4 << 20)	/* below this, malloc */
#define INFILE_HUGE_PAGE ((size_t)2 << 20)

static int buf_alloc(struct ad_infile *f, size_t bytes)
{
	if (bytes >= INFILE_MAP_MIN) {
		size_t n = (bytes + INFILE_HUGE_PAGE - 1) / INFILE_HUGE_PAGE * INFILE_HUGE_PAGE;
		void *p = mmap(NULL, n, PROT_READ | PROT_WRITE,
			       MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
		if (p != MAP_FAILED) {
			madvise(p, n, MADV_HUGEPAGE);	/* advice only */
			f->data = p;
			f->map_bytes = n;
			return 0;
		}
	}
	f->data = malloc(bytes ? bytes : 1);
	f->map_bytes = 0;
	return f->data ? 0 : AD_ERR_NOMEM;
}

/* Grows a stream's buffer to at least want bytes (copying what it holds). */
static int buf_grow(struct ad_infile *f, size_t *cap, size_t want)
{
	struct ad_infile g = { 0 };
	size_t n = *cap ? *cap : INFILE_CHUNK;

	while (n < want)
		n *= 2;
	if (buf_alloc(&g, n))
		return AD_ERR_NOMEM;
	if (f->data)
		memcpy(g.data, f->data, f->len);
	ad_infile_free(f);
	g.len = f->len;
	*f = g;
	*cap = n;
	return 0;
}

void ad_infile_free(struct ad_infile *f)
{
	if (!f || !f->data)
		return;
	if (f->map_bytes)
		munmap(f->data, f->map_bytes);
	else
		free(f->data);
	f->data = NULL;
	f->len = f->map_bytes = 0;
}

/* 1-based line of offset off in data. */
static size_t line_of(const char *data, size_t off)
{
	size_t line = 1;
	for (const char *p = data; (p = memchr(p, '\n', (size_t)(data + off - p))); p++)
		line++;
	return line;
}

static int nul_error(const struct ad_infile *f, const char *path, const char *nul,
		     struct ad_error *err)
{
	return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: binary data (NUL byte): not a text file",
			    path, line_of(f->data, (size_t)(nul - f->data)));
}

static int read_regular(struct ad_infile *f, int fd, const char *path, size_t size,
			unsigned flags, struct ad_error *err)
{
	const char *nul;

	if (buf_alloc(f, size + 1))
		return ad_error_set(err, AD_ERR_NOMEM, "%s: out of memory (%zu bytes)", path, size);
	while (f->len < size) {
		ssize_t k = read(fd, f->data + f->len, size - f->len);
		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0)
			return ad_error_set(err, AD_ERR_IO, "%s: read failed: %s", path,
					    strerror(errno));
		if (k == 0)
			return ad_error_set(err, AD_ERR_IO,
					    "%s: the file shrank while it was read (%zu of %zu bytes): is another program rewriting it?",
					    path, f->len, size);
		f->len += (size_t)k;
	}
	f->data[f->len] = '\0';
	if ((flags & AD_INFILE_TEXT) && (nul = memchr(f->data, '\0', f->len)))
		return nul_error(f, path, nul, err);
	return 0;
}

static int read_stream(struct ad_infile *f, int fd, const char *path, size_t max,
		       unsigned flags, struct ad_error *err)
{
	size_t cap = 0;

	for (;;) {
		const char *nul;
		ssize_t k;
		if (f->len + INFILE_CHUNK + 1 > cap && buf_grow(f, &cap, f->len + INFILE_CHUNK + 1))
			return ad_error_set(err, AD_ERR_NOMEM, "%s: out of memory", path);
		k = read(fd, f->data + f->len, INFILE_CHUNK);
		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0)
			return ad_error_set(err, AD_ERR_IO, "%s: read failed: %s", path,
					    strerror(errno));
		if (k == 0)
			break;
		if ((flags & (AD_INFILE_TEXT | AD_INFILE_STREAM_TEXT)) &&
		    (nul = memchr(f->data + f->len, '\0', (size_t)k)))
			return nul_error(f, path, nul, err);
		f->len += (size_t)k;
		if (f->len > max)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: more than %zu bytes from a pipe or device: not a file this reads",
					    path, max);
	}
	f->data[f->len] = '\0';
	return 0;
}

int ad_infile_read(struct ad_infile *f, const char *path, size_t max_bytes, unsigned flags,
		   struct ad_error *err)
{
	struct stat st;
	int fd, rc;

	memset(f, 0, sizeof(*f));
	fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return ad_error_set(err, errno == ENOENT ? AD_ERR_NOTFOUND : AD_ERR_IO,
				    "%s: cannot open: %s", path, strerror(errno));
	if (fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
		close(fd);
		return ad_error_set(err, AD_ERR_IO, "%s: not a file", path);
	}
	if (S_ISREG(st.st_mode)) {
		size_t size = (size_t)st.st_size;
		if (max_bytes && size > max_bytes)
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s: larger than %zu bytes", path,
					  max_bytes);
		else
			rc = read_regular(f, fd, path, size, flags, err);
	} else {
		rc = read_stream(f, fd, path, max_bytes ? max_bytes : AD_INFILE_STREAM_MAX, flags,
				 err);
	}
	close(fd);
	if (rc)
		ad_infile_free(f);
	return rc;
}
