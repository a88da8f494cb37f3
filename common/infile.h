/*
 * infile.h - reading a whole input file, safely: with read(), never by
 * mapping it (a mapped file that another program truncates raises SIGBUS
 * on the next page touched), within a bound on the size for pipes and
 * devices (/dev/zero and a FIFO never end), and with clear errors that
 * name the file: "the file shrank while it was read", "more than N bytes
 * from a pipe or device", "binary data (NUL byte)".
 *
 *   struct ad_infile in;
 *   if (ad_infile_read(&in, path, 0, AD_INFILE_TEXT, &err) == 0) {
 *           ... in.data[0 .. in.len), NUL-terminated ...
 *           ad_infile_free(&in);
 *   }
 */
#ifndef AD_INFILE_H
#define AD_INFILE_H

#include <stddef.h>

#include "common/err.h"

/* The bound for a pipe or a device when the caller gives none (0). */
#define AD_INFILE_STREAM_MAX ((size_t)1 << 30)

enum ad_infile_flags {
	/* A NUL byte anywhere is an error "PATH:LINE: binary data (NUL byte)". */
	AD_INFILE_TEXT = 1u << 0,
	/*
	 * A NUL byte from a pipe or a device is that error at once (a regular
	 * file's NULs are left to the caller: a NUL tail is what a power loss
	 * leaves).
	 */
	AD_INFILE_STREAM_TEXT = 1u << 1,
};

struct ad_infile {
	char *data;		/* len bytes and a terminating NUL */
	size_t len;
	/* private */
	size_t map_bytes;	/* the buffer is an anonymous mapping of this size; 0: malloc'd */
};

/*
 * Reads path whole. max_bytes bounds the size (0: a regular file any
 * size, a pipe or device AD_INFILE_STREAM_MAX); a larger input is
 * AD_ERR_FORMAT "... larger than N bytes" (regular) or "more than N bytes
 * from a pipe or device". A regular file that shrinks while it is read is
 * AD_ERR_IO "... shrank while it was read"; one that grows is read to
 * the size it had when opened. A missing file is AD_ERR_NOTFOUND, a
 * directory AD_ERR_IO.
 */
int ad_infile_read(struct ad_infile *f, const char *path, size_t max_bytes, unsigned flags,
		   struct ad_error *err);
void ad_infile_free(struct ad_infile *f);

#endif
