/*
 * runfile.c - the run-file writer (docs/runfile.md is the normative
 * format). The reader is daq/runfile_read.c.
 *
 * The writer is on the acquisition's hot path (goal: >= 10 M samples/s,
 * sim -> run file, on two cores), so numbers are formatted by hand in
 * fixed notation with integer arithmetic into one large buffer, and the
 * buffer goes out with one write() per fill. Buffers are only ever
 * written out at row boundaries, and fsync'd at least once a second, so
 * a SIGKILL leaves whole rows plus at most one partial last line, which
 * the reader drops with a warning.
 */
#include "common/format/runfile.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/outfile.h"
#include "common/util.h"

/* Output buffer: large enough that write() calls are rare (~250 per GB). */
#define RUNFILE_BUF_BYTES (4u << 20)
/* Sync at least this often while rows keep coming (issue: "once a second"). */
#define RUNFILE_SYNC_INTERVAL_S 1.0
/* Rows between clock checks inside one write_rows call (cheap at any rate). */
#define RUNFILE_CLOCK_CHECK_ROWS 4096
/*
 * Above this magnitude (or when |x| * 10^decimals reaches 2^52, where the
 * scaled double can no longer hold half units) the value goes through
 * snprintf("%.*f") instead of the integer fast path.
 */
#define RUNFILE_FAST_LIMIT 1e15
/* Longest field snprintf can make: sign, 309 digits, point, decimals. */
#define RUNFILE_MAX_DECIMALS 17
#define RUNFILE_MAX_FIELD (1 + 309 + 1 + RUNFILE_MAX_DECIMALS + 1)

struct runfile_writer {
	int fd;
	char *path;
	char *buf;
	size_t len;
	uint64_t offset;	/* file offset of buf[0] */
	size_t n_cols;
	char **col_names;
	int *decimals;
	double *scale;		/* 10^decimals */
	size_t row_bytes_max;	/* worst-case bytes one row may take */
	int data_begun;
	int failed;		/* a write failed: further writes refused */
	uint64_t rows;
	double last_sync_s;
	unsigned rows_since_clock;
};

static const double pow10_tab[] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17,
};

static const char digit_pairs[201] =
	"00010203040506070809101112131415161718192021222324252627282930313233343536373839"
	"40414243444546474849505152535455565758596061626364656667686970717273747576777879"
	"8081828384858687888990919293949596979899";

/* Writes the decimal digits of v ending just before end; returns the start. */
static inline char *u64_digits_rev(char *end, uint64_t v)
{
	while (v >= 100) {
		unsigned q = (unsigned)(v % 100);
		v /= 100;
		end -= 2;
		memcpy(end, digit_pairs + 2 * q, 2);
	}
	if (v >= 10) {
		end -= 2;
		memcpy(end, digit_pairs + 2 * v, 2);
	} else {
		*--end = (char)('0' + v);
	}
	return end;
}

/*
 * Formats x rounded to dec decimals (dec < 0: an integer) at p in fixed
 * notation; returns the end. x must be finite. |x| < 1e15 takes the
 * integer path: round(|x| * 10^dec) to a 64-bit integer, print its
 * digits, insert the point. Larger values go through snprintf, which is
 * exact but slow (and never happens for real ADC data).
 */
static char *format_fixed(char *p, double x, int dec, double scale)
{
	char tmp[32];
	char *e = tmp + sizeof(tmp), *s;
	double ax = fabs(x), scaled;
	uint64_t n;
	size_t len;
	int d = dec < 0 ? 0 : dec;

	scaled = ax * scale;
	if (!(ax < RUNFILE_FAST_LIMIT) || !(scaled < 4.5e15)) {
		int w = snprintf(p, RUNFILE_MAX_FIELD, "%.*f", d, x);
		return p + (w > 0 ? w : 0);
	}
	n = (uint64_t)(scaled + 0.5);
	if (n == 0) {	/* no "-0.000": a value that rounds to zero is zero */
		*p++ = '0';
		if (d) {
			*p++ = '.';
			memset(p, '0', (size_t)d);
			p += d;
		}
		return p;
	}
	if (x < 0)
		*p++ = '-';
	s = u64_digits_rev(e, n);
	len = (size_t)(e - s);
	if (d == 0) {
		memcpy(p, s, len);
		return p + len;
	}
	if (len <= (size_t)d) {
		*p++ = '0';
		*p++ = '.';
		memset(p, '0', (size_t)d - len);
		p += (size_t)d - len;
		memcpy(p, s, len);
		return p + len;
	}
	memcpy(p, s, len - (size_t)d);
	p += len - (size_t)d;
	*p++ = '.';
	memcpy(p, s + len - (size_t)d, (size_t)d);
	return p + d;
}

int runfile_decimals_for(double lsb)
{
	int d;

	if (!isfinite(lsb) || lsb <= 0)
		return 6;
	/*
	 * The smallest d with 10^-d <= lsb / 10: one guard digit, so that the
	 * +-0.5e-d rounding of the written value stays below a twentieth of an
	 * LSB and the raw count is always recoverable from the value.
	 */
	for (d = 1; d < RUNFILE_MAX_DECIMALS; d++)
		if (pow10_tab[d] * lsb >= 10.0 * (1 - 1e-9))
			break;
	return d;
}

static int write_all(struct runfile_writer *w, const char *p, size_t n,
		     struct ad_error *err)
{
	while (n) {
		ssize_t k = write(w->fd, p, n);
		if (k < 0) {
			if (errno == EINTR)
				continue;
			w->failed = 1;
			return ad_error_set(err, AD_ERR_IO, "%s: write failed: %s",
					    w->path, strerror(errno));
		}
		p += k;
		n -= (size_t)k;
	}
	return 0;
}

/*
 * Writes the buffer out and starts (without waiting for) its writeback, so
 * that the once-a-second fsync finds little left to do and does not stall
 * the acquisition loop for long (Linux sync_file_range; elsewhere a no-op).
 */
static int flush_buf(struct runfile_writer *w, struct ad_error *err)
{
	int rc = write_all(w, w->buf, w->len, err);
#ifdef SYNC_FILE_RANGE_WRITE
	if (rc == 0 && w->len)
		sync_file_range(w->fd, (off64_t)w->offset, (off64_t)w->len,
				SYNC_FILE_RANGE_WRITE);
#endif
	w->offset += w->len;
	w->len = 0;
	return rc;
}

static int buf_append(struct runfile_writer *w, const char *s, size_t n,
		      struct ad_error *err)
{
	if (w->len + n > RUNFILE_BUF_BYTES) {
		int rc = flush_buf(w, err);
		if (rc)
			return rc;
		if (n > RUNFILE_BUF_BYTES) {
			w->offset += n;
			return write_all(w, s, n, err);
		}
	}
	memcpy(w->buf + w->len, s, n);
	w->len += n;
	return 0;
}

static void writer_free(struct runfile_writer *w)
{
	if (w->col_names)
		for (size_t c = 0; c < w->n_cols; c++)
			free(w->col_names[c]);
	free(w->col_names);
	free(w->decimals);
	free(w->scale);
	free(w->buf);
	free(w->path);
	free(w);
}

int runfile_create(const char *path, int overwrite, struct runfile_writer **out,
		   struct ad_error *err)
{
	struct runfile_writer *w;
	static const char first[] = "# aerodaq-run: 1\n";

	*out = NULL;
	w = calloc(1, sizeof(*w));
	if (!w || !(w->buf = malloc(RUNFILE_BUF_BYTES)) || !(w->path = ad_strdup(path))) {
		if (w)
			free(w->buf);
		free(w);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	/*
	 * The final name is created directly, not a temporary file renamed at
	 * the end: the rows go to disk as they come (the crash-safety
	 * guarantee above), and a SIGKILL or a power loss must leave them
	 * under the name the user gave. So the safety of common/outfile.h is
	 * kept by the open itself: O_EXCL never opens an existing file (no
	 * truncation of an earlier run), O_NOFOLLOW never writes through a
	 * symlink planted at the name. Overwriting (fire --force) removes the
	 * old entry -- a file, or the link itself -- and then creates it anew.
	 */
	if (overwrite) {
		/* only a file or a link is replaced (not a directory or a device) */
		struct ad_out_opts oo = { .flags = AD_OUT_FORCE };
		int rc = ad_out_check(path, &oo, err);
		if (rc) {
			writer_free(w);
			return rc;
		}
	}
	if (overwrite && unlink(path) != 0 && errno != ENOENT) {
		int e = errno;
		writer_free(w);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot replace: %s", path, strerror(e));
	}
	w->fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
	if (w->fd < 0) {
		int e = errno;
		writer_free(w);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot create: %s%s", path, strerror(e),
				    e == EEXIST ? " (choose another name or overwrite)" : "");
	}
	memcpy(w->buf, first, sizeof(first) - 1);
	w->len = sizeof(first) - 1;
	w->last_sync_s = ad_now_s();
	*out = w;
	return 0;
}

int runfile_meta(struct runfile_writer *w, const char *key, const char *fmt, ...)
{
	char value[4096], line[4200], why[256], *tv;
	va_list ap;
	int n;

	if (w->data_begun || w->failed)
		return AD_ERR_ARG;
	if (!key[0] || strlen(key) > 200 || strpbrk(key, ": \t\r\n#"))
		return AD_ERR_ARG;
	va_start(ap, fmt);
	n = vsnprintf(value, sizeof(value), fmt, ap);
	va_end(ap);
	if (n < 0 || (size_t)n >= sizeof(value) || strpbrk(value, "\r\n"))
		return AD_ERR_ARG;
	/* what the reader would refuse is not written (runfile_meta.c's key table) */
	tv = ad_strtrim(value);	/* the reader trims too */
	if (runfile_meta_check(key, tv, why, sizeof(why)))
		return AD_ERR_ARG;
	n = snprintf(line, sizeof(line), "# %s: %s\n", key, tv);
	return buf_append(w, line, (size_t)n, NULL);
}

int runfile_begin_data(struct runfile_writer *w, size_t n_cols,
		       const struct runfile_column *cols, struct ad_error *err)
{
	int rc;

	if (w->data_begun)
		return ad_error_set(err, AD_ERR_ARG, "%s: header already written",
				    w->path);
	if (n_cols == 0)
		return ad_error_set(err, AD_ERR_ARG, "%s: no columns", w->path);
	w->col_names = calloc(n_cols, sizeof(char *));
	w->decimals = calloc(n_cols, sizeof(int));
	w->scale = calloc(n_cols, sizeof(double));
	if (!w->col_names || !w->decimals || !w->scale)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	w->n_cols = n_cols;
	for (size_t c = 0; c < n_cols; c++) {
		const char *name = cols[c].name;
		if (!name || !name[0] || strpbrk(name, ",\t\r\n\"# ") ||
		    strlen(name) > 200)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: column %zu: bad name '%s' (no commas, blanks, quotes or '#')",
					    w->path, c + 1, name ? name : "");
		if (cols[c].decimals > RUNFILE_MAX_DECIMALS || cols[c].decimals < -1)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: column '%s': %d decimals (expected -1..%d)",
					    w->path, name, cols[c].decimals,
					    RUNFILE_MAX_DECIMALS);
		for (size_t d = 0; d < c; d++)
			if (strcmp(w->col_names[d], name) == 0)
				return ad_error_set(err, AD_ERR_ARG, "%s: column '%s' given twice",
						    w->path, name);
		if (!(w->col_names[c] = ad_strdup(name)))
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		w->decimals[c] = cols[c].decimals;
		w->scale[c] = cols[c].decimals < 0 ? 1.0 : pow10_tab[cols[c].decimals];
		if ((rc = buf_append(w, c ? "," : "", c ? 1 : 0, err)) ||
		    (rc = buf_append(w, name, strlen(name), err)))
			return rc;
	}
	if ((rc = buf_append(w, "\n", 1, err)))
		return rc;
	w->row_bytes_max = n_cols * (RUNFILE_MAX_FIELD + 1) + 1;
	w->data_begun = 1;
	/* Metadata and header are on disk before the first row... */
	if ((rc = runfile_sync(w, err)))
		return rc;
	/* ...and so is the file's directory entry (a power loss keeps the file). */
	ad_out_sync_dir(w->path);
	return 0;
}

int runfile_write_rows(struct runfile_writer *w, const double *values,
		       size_t n_rows, struct ad_error *err)
{
	const size_t nc = w->n_cols;
	const int *dec = w->decimals;
	const double *scale = w->scale;
	int rc;

	if (!w->data_begun || w->failed)
		return ad_error_set(err, AD_ERR_ARG, "%s: %s", w->path,
				    w->failed ? "an earlier write failed"
					      : "rows before the header");
	/*
	 * Refuse the whole call before writing any of it, so that a bad value
	 * leaves the file and the writer as they were.
	 */
	for (size_t i = 0; i < n_rows * nc; i++)
		if (!isfinite(values[i]))
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: row %llu, column '%s': value %g is not finite",
					    w->path, (unsigned long long)(w->rows + i / nc + 1),
					    w->col_names[i % nc], values[i]);
	for (size_t r = 0; r < n_rows; r++) {
		const double *row = values + r * nc;
		char *p;

		if (RUNFILE_BUF_BYTES - w->len < w->row_bytes_max &&
		    (rc = flush_buf(w, err)))
			return rc;
		p = w->buf + w->len;
		for (size_t c = 0; c < nc; c++) {
			p = format_fixed(p, row[c], dec[c], scale[c]);
			*p++ = c + 1 < nc ? ',' : '\n';
		}
		w->len = (size_t)(p - w->buf);
		w->rows++;
		if (++w->rows_since_clock >= RUNFILE_CLOCK_CHECK_ROWS) {
			w->rows_since_clock = 0;
			if (ad_now_s() - w->last_sync_s >= RUNFILE_SYNC_INTERVAL_S &&
			    (rc = runfile_sync(w, err)))
				return rc;
		}
	}
	/* Once per call too, so that a slow stream is synced as often. */
	if (ad_now_s() - w->last_sync_s >= RUNFILE_SYNC_INTERVAL_S)
		return runfile_sync(w, err);
	return 0;
}

int runfile_sync(struct runfile_writer *w, struct ad_error *err)
{
	int rc;

	if (w->failed)
		return ad_error_set(err, AD_ERR_IO, "%s: an earlier write failed",
				    w->path);
	if ((rc = flush_buf(w, err)))
		return rc;
	if (fsync(w->fd) != 0 && errno != EINVAL && errno != EROFS) {
		w->failed = 1;
		return ad_error_set(err, AD_ERR_IO, "%s: fsync failed: %s", w->path,
				    strerror(errno));
	}
	w->last_sync_s = ad_now_s();
	w->rows_since_clock = 0;
	return 0;
}

int runfile_finish(struct runfile_writer *w, int complete, const char *reason,
		   struct ad_error *err)
{
	char line[1024];
	int rc = 0, n;

	if (!w->data_begun && !w->failed)
		rc = ad_error_set(err, AD_ERR_ARG, "%s: finished before the header",
				  w->path);
	if (!rc && !w->failed) {
		n = snprintf(line, sizeof(line), "# status: %s\n",
			     complete ? "complete" : "incomplete");
		rc = buf_append(w, line, (size_t)n, err);
		if (!rc && reason && reason[0]) {
			char clean[900];
			ad_strlcpy(clean, reason, sizeof(clean));
			for (char *c = clean; *c; c++)
				if (*c == '\n' || *c == '\r')
					*c = ' ';
			n = snprintf(line, sizeof(line), "# reason: %s\n", clean);
			rc = buf_append(w, line, (size_t)n, err);
		}
		if (!rc) {
			n = snprintf(line, sizeof(line), "# scans: %llu\n",
				     (unsigned long long)w->rows);
			rc = buf_append(w, line, (size_t)n, err);
		}
		if (!rc)
			rc = runfile_sync(w, err);
	} else if (!rc) {
		rc = ad_error_set(err, AD_ERR_IO, "%s: an earlier write failed",
				  w->path);
	}
	if (close(w->fd) != 0 && !rc)
		rc = ad_error_set(err, AD_ERR_IO, "%s: close failed: %s", w->path,
				  strerror(errno));
	writer_free(w);
	return rc;
}

void runfile_abort(struct runfile_writer *w)
{
	if (!w)
		return;
	if (!w->failed && w->data_begun)
		runfile_sync(w, NULL);
	close(w->fd);
	writer_free(w);
}
