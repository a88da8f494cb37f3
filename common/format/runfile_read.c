/*
 * runfile_read.c - the table reader: aerodaq run files and foreign
 * CSV/TSV/';'/whitespace tables from other stands (docs/runfile.md,
 * "Reading").
 *
 * Speed matters (`aerodaq thrust` on a 1 M-row file in <= 0.3 s), so the
 * whole file is read at once (common/infile.h: read(), never a mapping,
 * which another program's truncation turns into SIGBUS), only the requested columns are
 * converted, and numbers go through a hand-written parser whose fast path
 * is exact: a decimal mantissa below 2^53 times or divided by a power of
 * ten up to 10^22 -- both exactly representable -- is one correctly
 * rounded IEEE operation (W. D. Clinger, "How to read floating point
 * numbers accurately", PLDI 1990). Anything else goes to strtod, so every
 * value is the correctly rounded double of its text.
 */
#include "common/format/runfile.h"
#include "common/format/runfile_int.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/infile.h"
#include "common/log.h"
#include "common/util.h"

#define MAX_COLUMNS 4096
/* Mantissas below this take one more digit without overflowing uint64. */
#define MANT_LIMIT 1000000000000000000ull	/* 1e18 */
#define TWO_POW_53 9007199254740992ull

static const double exact_pow10[23] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

static inline int is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

static inline int is_digit(char c)
{
	return (unsigned char)(c - '0') < 10;
}

/*
 * Parses a decimal number starting at s (no leading blanks), not reading
 * at or past end. Returns the first character after it, or NULL when s
 * does not start with a number or the number is out of double's range.
 */
static const char *parse_number(const char *s, const char *end, double *out)
{
	const char *p = s;
	uint64_t m = 0;
	int exp10 = 0, any = 0, slow = 0, neg = 0;

	if (p < end && (*p == '-' || *p == '+')) {
		neg = *p == '-';
		p++;
	}
	while (p < end && is_digit(*p)) {
		if (m < MANT_LIMIT)
			m = m * 10 + (uint64_t)(*p - '0');
		else {
			slow = 1;
		}
		p++;
		any = 1;
	}
	if (p < end && *p == '.') {
		p++;
		while (p < end && is_digit(*p)) {
			if (m < MANT_LIMIT) {
				m = m * 10 + (uint64_t)(*p - '0');
				exp10--;
			} else {
				slow = 1;
			}
			p++;
			any = 1;
		}
	}
	if (!any)
		return NULL;
	if (p < end && (*p == 'e' || *p == 'E')) {
		const char *q = p + 1;
		int eneg = 0, e = 0, edig = 0;
		if (q < end && (*q == '-' || *q == '+')) {
			eneg = *q == '-';
			q++;
		}
		while (q < end && is_digit(*q)) {
			if (e < 100000)
				e = e * 10 + (*q - '0');
			q++;
			edig = 1;
		}
		if (!edig)
			return NULL;
		exp10 += eneg ? -e : e;
		p = q;
	}
	if (!slow && m < TWO_POW_53 && exp10 >= -22 && exp10 <= 22) {
		double v = (double)m;
		v = exp10 >= 0 ? v * exact_pow10[exp10] : v / exact_pow10[-exp10];
		*out = neg ? -v : v;
		return p;
	}
	/* Rare: long mantissa or large exponent. strtod is correctly rounded. */
	{
		char small[128], *buf = small, *e;
		size_t n = (size_t)(p - s);
		double v;
		if (n >= sizeof(small) && !(buf = malloc(n + 1)))
			return NULL;
		memcpy(buf, s, n);
		buf[n] = '\0';
		errno = 0;
		v = strtod(buf, &e);
		if (buf != small)
			free(buf);
		if (errno == ERANGE && !(fabs(v) < 1e-300))
			return NULL;	/* overflow */
		if (!isfinite(v))
			return NULL;
		*out = v;
		return p;
	}
}

struct reader {
	const char *path;
	char *buf;
	const char *end;	/* of the text (a NUL tail cut off) */
	size_t line;
	char delim;		/* ',', '\t', ';' or ' ' (runs of blanks) */
	struct ad_table *t;
	size_t meta_cap;
	size_t jump_cap;
	size_t n_fields;	/* fields of the first content line */
	size_t header_line;
	int truncated_nul;	/* the file ended in NUL bytes */
	struct ad_error *err;
};

/*
 * A column array. Large ones are 2 MiB aligned and marked for transparent
 * huge pages: filling a fresh 8 MB array otherwise costs ~2000 page
 * faults, which on a VM is as much time as parsing the numbers.
 */
#define HUGE_PAGE_BYTES (2u << 20)
static double *column_alloc(size_t n)
{
	size_t bytes = n * sizeof(double);
	void *p = NULL;

	if (bytes < 2 * HUGE_PAGE_BYTES)
		return malloc(bytes ? bytes : 1);
	bytes = (bytes + HUGE_PAGE_BYTES - 1) / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
	if (posix_memalign(&p, HUGE_PAGE_BYTES, bytes) != 0)
		return NULL;
	madvise(p, bytes, MADV_HUGEPAGE);	/* advice only: failure is harmless */
	return p;
}

static const char *line_end(const char *p, const char *end)
{
	const char *nl = memchr(p, '\n', (size_t)(end - p));
	return nl ? nl : end;
}

static int add_meta(struct reader *r, const char *key, size_t klen, const char *val,
		    size_t vlen)
{
	struct ad_table *t = r->t;
	char *k, *v;

	if (t->n_meta == r->meta_cap) {
		size_t cap = r->meta_cap ? 2 * r->meta_cap : 32;
		char **nk = realloc(t->meta_keys, cap * sizeof(char *));
		if (!nk)
			return AD_ERR_NOMEM;
		t->meta_keys = nk;
		char **nv = realloc(t->meta_values, cap * sizeof(char *));
		if (!nv)
			return AD_ERR_NOMEM;
		t->meta_values = nv;
		r->meta_cap = cap;
	}
	k = strndup(key, klen);
	v = strndup(val, vlen);
	if (!k || !v) {
		free(k);
		free(v);
		return AD_ERR_NOMEM;
	}
	t->meta_keys[t->n_meta] = k;
	t->meta_values[t->n_meta] = v;
	t->n_meta++;
	return 0;
}

/* "# key: value" -> metadata; other comments are ignored. */
static int comment_line(struct reader *r, const char *p, const char *e)
{
	const char *k, *ke, *v, *ve;

	p++;	/* '#' */
	while (p < e && is_blank(*p))
		p++;
	k = p;
	while (p < e && *p != ':' && *p != ' ' && *p != '\t')
		p++;
	if (p == k || p >= e || *p != ':')
		return 0;
	ke = p++;
	while (p < e && is_blank(*p))
		p++;
	v = p;
	ve = e;
	while (ve > v && is_blank(ve[-1]))
		ve--;
	if (add_meta(r, k, (size_t)(ke - k), v, (size_t)(ve - v)))
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	if (r->t->is_runfile) {
		/* a number is range-checked where it is read (runfile_meta.c) */
		struct ad_table *t = r->t;
		char why[300];
		int rc = runfile_meta_take(t, t->meta_keys[t->n_meta - 1],
					   t->meta_values[t->n_meta - 1], why, sizeof(why));
		if (rc == AD_ERR_NOMEM)
			return ad_error_set(r->err, rc, "out of memory");
		if (rc)
			return ad_error_set(r->err, rc, "%s:%zu: %s: %s", r->path, r->line,
					    t->meta_keys[t->n_meta - 1], why);
	}
	return 0;
}

static int blank_line(const char *p, const char *e)
{
	while (p < e && is_blank(*p))
		p++;
	return p == e;
}

/*
 * Splits [p, e) into fields for the header or the first data line
 * (slow, generic). Fields are trimmed and unquoted; returns the count.
 */
static size_t split_fields(const struct reader *r, const char *p, const char *e,
			   char **fields, size_t max)
{
	size_t n = 0;

	if (r->delim == ' ') {
		while (p < e) {
			while (p < e && is_blank(*p))
				p++;
			if (p >= e)
				break;
			const char *s = p;
			while (p < e && !is_blank(*p))
				p++;
			if (n < max)
				fields[n] = strndup(s, (size_t)(p - s));
			n++;
		}
		return n;
	}
	for (;;) {
		const char *s = p, *fe;
		while (p < e && *p != r->delim)
			p++;
		fe = p;
		while (s < fe && is_blank(*s))
			s++;
		while (fe > s && is_blank(fe[-1]))
			fe--;
		if (fe - s >= 2 && *s == '"' && fe[-1] == '"') {
			s++;
			fe--;
		}
		if (n < max)
			fields[n] = strndup(s, (size_t)(fe - s));
		n++;
		if (p >= e)
			break;
		p++;
	}
	return n;
}

static char detect_delimiter(const char *p, const char *e)
{
	if (memchr(p, '\t', (size_t)(e - p)))
		return '\t';
	if (memchr(p, ';', (size_t)(e - p)))
		return ';';
	if (memchr(p, ',', (size_t)(e - p)))
		return ',';
	return ' ';
}

static int whole_number(const char *s)
{
	double v;
	const char *e = s + strlen(s);
	const char *q = parse_number(s, e, &v);
	return q == e;
}

/* 1 if nothing but blank and comment lines follow p. */
static int nothing_follows(const char *p, const char *end)
{
	while (p < end) {
		const char *e = line_end(p, end);
		const char *q = p;
		while (q < e && is_blank(*q))
			q++;
		if (q < e && *q != '#')
			return 0;
		p = e + 1;
	}
	return 1;
}

static int add_jump(struct reader *r, size_t row, size_t line)
{
	struct ad_table *t = r->t;
	if (t->n_jumps == r->jump_cap) {
		size_t cap = r->jump_cap ? 2 * r->jump_cap : 16;
		size_t *a = realloc(t->jump_row, cap * sizeof(size_t));
		if (!a)
			return AD_ERR_NOMEM;
		t->jump_row = a;
		a = realloc(t->jump_line, cap * sizeof(size_t));
		if (!a)
			return AD_ERR_NOMEM;
		t->jump_line = a;
		r->jump_cap = cap;
	}
	t->jump_row[t->n_jumps] = row;
	t->jump_line[t->n_jumps] = line;
	t->n_jumps++;
	return 0;
}

/* Copies at most 40 characters of [s, e) for a message, never more than size - 1. */
static void quote_field(const char *s, const char *e, char *buf, size_t size)
{
	size_t n = (size_t)(e - s), cap = size > 4 ? size - 4 : 0;
	if (cap > 40)
		cap = 40;
	if (n > cap)
		n = cap;
	while (n > 0 && is_blank(s[n - 1]))
		n--;
	memcpy(buf, s, n);
	buf[n] = '\0';
	if ((size_t)(e - s) > n)
		strcat(buf, "...");
}

/*
 * Parses one data line [p, e) into row `row` of the wanted columns.
 * Returns the number of fields, or -1 with bad_col, bad_s and bad_e set to
 * the first wanted field that is not a number.
 */
static long parse_row(const struct reader *r, const char *p, const char *e,
		      const unsigned char *want, double *const *cols, size_t row,
		      size_t *bad_col, const char **bad_s, const char **bad_e)
{
	const size_t nc = r->t->n_cols;
	const char delim = r->delim;
	size_t c = 0;

	if (delim == ' ') {
		for (;;) {
			while (p < e && is_blank(*p))
				p++;
			if (p >= e)
				return (long)c;
			const char *s = p;
			if (c < nc && want[c]) {
				double v;
				const char *q = parse_number(p, e, &v);
				if (!q || (q < e && !is_blank(*q))) {
					while (p < e && !is_blank(*p))
						p++;
					*bad_col = c;
					*bad_s = s;
					*bad_e = p;
					return -1;
				}
				cols[c][row] = v;
				p = q;
			} else {
				while (p < e && !is_blank(*p))
					p++;
			}
			c++;
		}
	}
	for (;;) {
		const char *s = p;
		if (c < nc && want[c]) {
			double v;
			const char *q;
			while (p < e && (*p == ' ' || *p == '\t') && *p != delim)
				p++;
			q = parse_number(p, e, &v);
			if (q)
				while (q < e && is_blank(*q) && *q != delim)
					q++;
			if (!q || (q < e && *q != delim)) {
				/* maybe a quoted number: "1.5" */
				const char *fe = p;
				while (fe < e && *fe != delim)
					fe++;
				const char *a = p, *b = fe;
				while (b > a && is_blank(b[-1]))
					b--;
				if (b - a >= 3 && *a == '"' && b[-1] == '"' &&
				    parse_number(a + 1, b - 1, &v) == b - 1) {
					q = fe;
				} else {
					*bad_col = c;
					*bad_s = s;
					*bad_e = fe;
					return -1;
				}
			}
			cols[c][row] = v;
			p = q;
		} else {
			while (p < e && *p != delim)
				p++;
		}
		c++;
		if (p >= e)
			return (long)c;
		p++;	/* the delimiter */
	}
}

static int resolve_columns(struct reader *r, const struct table_read_opts *opts,
			   unsigned char *want)
{
	struct ad_table *t = r->t;
	int rc;

	if (opts && opts->select) {
		rc = opts->select(t, want, opts->select_user, r->err);
		return rc;
	}
	if (!opts || !opts->columns || opts->n_columns == 0) {
		memset(want, 1, t->n_cols);
		return 0;
	}
	for (size_t i = 0; i < opts->n_columns; i++) {
		int c = table_column(t, opts->columns[i]);
		if (c < 0) {
			char list[512] = "";
			size_t len = 0;
			for (size_t k = 0; k < t->n_cols && len < sizeof(list) - 40; k++)
				len += (size_t)snprintf(list + len, sizeof(list) - len, "%s%s",
							k ? ", " : "", t->col_names[k]);
			return ad_error_set(r->err, AD_ERR_NOTFOUND,
					    "%s: no column '%s' (columns: %s)", r->path,
					    opts->columns[i], list);
		}
		want[c] = 1;
	}
	return 0;
}

/*
 * The input, whole, NUL-terminated. NUL bytes: a tail of NULs is what a
 * power loss leaves on some file systems (size updated, blocks not): cut
 * it as a truncation. NULs anywhere else mean binary data. Returns the
 * first byte of text (after a UTF-8 byte-order mark).
 */
static int read_input(struct reader *r, struct ad_infile *in, const struct table_read_opts *opts,
		      const char **start)
{
	const char *nul;
	size_t size;
	int rc;

	/* read(), not mmap: a file truncated under a mapping raises SIGBUS */
	if ((rc = ad_infile_read(in, r->path, opts ? opts->max_bytes : 0, AD_INFILE_STREAM_TEXT,
				 r->err)))
		return rc == AD_ERR_NOTFOUND ? AD_ERR_ARG : rc;
	r->buf = in->data;
	size = in->len;
	if (size == 0)
		return ad_error_set(r->err, AD_ERR_FORMAT, "%s: empty file", r->path);
	if ((nul = memchr(r->buf, '\0', size))) {
		const char *q = nul;
		size_t ln = 1;
		while (q < r->buf + size && *q == '\0')
			q++;
		for (const char *c = r->buf; c < nul; c++)
			ln += *c == '\n';
		if (q < r->buf + size || nul == r->buf)
			return ad_error_set(r->err, AD_ERR_FORMAT,
					    "%s:%zu: binary data (NUL byte): not a text table", r->path,
					    ln);
		size = (size_t)(nul - r->buf);
		r->truncated_nul = 1;
		ad_warn(r->err, "%s:%zu: the file ends in NUL bytes (interrupted write?); ignored them",
			r->path, ln);
	}
	r->end = r->buf + size;
	*start = r->buf;
	if (size >= 3 && (unsigned char)r->buf[0] == 0xEF && (unsigned char)r->buf[1] == 0xBB &&
	    (unsigned char)r->buf[2] == 0xBF)
		*start += 3;
	return 0;
}

/* The first line: "# aerodaq-run: N" makes a run file. */
static int read_magic(struct reader *r, const char *p)
{
	static const char magic[] = "# aerodaq-run:";
	const char *e = line_end(p, r->end), *v, *ve;
	char vbuf[32];
	long version;

	r->line = 1;
	if ((size_t)(e - p) < sizeof(magic) - 1 || memcmp(p, magic, sizeof(magic) - 1) != 0)
		return 0;
	v = p + sizeof(magic) - 1;
	ve = e;
	while (v < ve && is_blank(*v))
		v++;
	while (ve > v && is_blank(ve[-1]))
		ve--;
	quote_field(v, ve, vbuf, sizeof(vbuf));
	if (ad_parse_long(vbuf, &version) != 0 || version < 1)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:1: expected a run-file format version (a positive integer), got '%s'",
				    r->path, vbuf);
	if (version > RUNFILE_FORMAT_VERSION)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:1: run-file format version %ld is newer than this aerodaq reads (%d); update aerodaq",
				    r->path, version, RUNFILE_FORMAT_VERSION);
	r->t->is_runfile = 1;
	return 0;
}

/* Metadata and comments up to the first content line, which *p then points to. */
static int read_leading_meta(struct reader *r, const char **p)
{
	int rc;

	for (;;) {
		const char *e;
		if (*p >= r->end)
			return ad_error_set(r->err, AD_ERR_FORMAT,
					    "%s: no data (only comments and blank lines)", r->path);
		e = line_end(*p, r->end);
		if (**p == '#') {
			if ((rc = comment_line(r, *p, e)))
				return rc;
		} else if (!blank_line(*p, e)) {
			return 0;
		}
		*p = e + 1;
		r->line++;
	}
}

/*
 * The first content line [p, e): the delimiter, the column count, and
 * whether it is a header (any field not a number); the column names.
 */
static int read_header(struct reader *r, const char *p, const char *e,
		       const struct table_read_opts *opts, char **fields)
{
	struct ad_table *t = r->t;
	size_t nf;

	r->delim = opts && opts->delimiter ? opts->delimiter : detect_delimiter(p, e);
	if (r->delim == '\n' || r->delim == '\r' || r->delim == '"' || r->delim == '#')
		return ad_error_set(r->err, AD_ERR_ARG, "bad delimiter");
	nf = r->n_fields = split_fields(r, p, e, fields, MAX_COLUMNS);
	if (nf > MAX_COLUMNS)
		return ad_error_set(r->err, AD_ERR_FORMAT, "%s:%zu: %zu columns (at most %d)",
				    r->path, r->line, nf, MAX_COLUMNS);
	for (size_t i = 0; i < nf; i++)
		if (!fields[i])
			return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < nf && !t->has_header; i++)
		if (!whole_number(fields[i]))
			t->has_header = 1;
	if (t->is_runfile && !t->has_header)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected the column header (time_s,...) after the metadata, got numbers",
				    r->path, r->line);
	t->n_cols = nf;
	if (!(t->col_names = calloc(nf, sizeof(char *))))
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < nf; i++) {
		char name[24];
		if (t->has_header && fields[i][0]) {
			t->col_names[i] = fields[i];
			fields[i] = NULL;
			continue;
		}
		snprintf(name, sizeof(name), "col%zu", i + 1);
		if (!(t->col_names[i] = ad_strdup(name)))
			return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	}
	r->header_line = r->line;
	return 0;
}

/* The chosen columns' arrays, sized for every line left in the file. */
static int alloc_columns(struct reader *r, const struct table_read_opts *opts, const char *p,
			 unsigned char **want)
{
	struct ad_table *t = r->t;
	size_t max_rows = 1;
	int rc;

	*want = calloc(t->n_cols, 1);
	t->cols = calloc(t->n_cols, sizeof(double *));
	if (!*want || !t->cols)
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	if ((rc = resolve_columns(r, opts, *want)))
		return rc;
	for (const char *q = p; q < r->end && (q = memchr(q, '\n', (size_t)(r->end - q))); q++)
		max_rows++;
	for (size_t c = 0; c < t->n_cols; c++)
		if ((*want)[c] && !(t->cols[c] = column_alloc(max_rows)))
			return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory (%zu rows)", max_rows);
	return 0;
}

/*
 * A data line that did not parse: dropped with a warning when it is a
 * truncated last line, else the error. 1: dropped (stop reading).
 */
static int bad_row(struct reader *r, const char *e, long got, size_t bad_col,
		   const char *bad_s, const char *bad_e)
{
	const size_t nf = r->t->n_cols;
	int no_newline = e == r->end;
	int last = no_newline || nothing_follows(e + 1, r->end);
	char q[48];

	if (last && (no_newline || (got >= 0 && got < (long)nf) || (got < 0 && r->truncated_nul))) {
		ad_warn(r->err, "%s:%zu: truncated last line dropped (%s)", r->path, r->line,
			got >= 0 ? "too few fields" : "incomplete number");
		return 1;
	}
	if (got >= 0)
		return ad_error_set(r->err, AD_ERR_FORMAT, "%s:%zu: expected %zu fields, got %ld",
				    r->path, r->line, nf, got);
	quote_field(bad_s, bad_e, q, sizeof(q));
	return ad_error_set(r->err, AD_ERR_FORMAT,
			    "%s:%zu: expected a number in column '%s', got '%s'", r->path, r->line,
			    r->t->col_names[bad_col], q);
}

/* A comment or blank line among the rows: 1 if so (metadata is taken). */
static int row_comment(struct reader *r, const char *p, const char *e, int *rc)
{
	const char *q = p;

	*rc = 0;
	if (*p == '#') {
		*rc = comment_line(r, p, e);
		return 1;
	}
	if (!is_blank(*p) && *p != '\n')
		return 0;
	while (q < e && is_blank(*q))
		q++;
	if (q == e)
		return 1;
	if (*q == '#') {
		*rc = comment_line(r, q, e);
		return 1;
	}
	return 0;
}

/* Records where row lives in the file when it is not the line after the previous row's. */
static int note_row_line(struct reader *r, size_t row)
{
	struct ad_table *t = r->t;
	size_t expect;

	if (row == 0) {
		t->first_data_line = r->line;
		return 0;
	}
	expect = t->n_jumps ? t->jump_line[t->n_jumps - 1] + (row - t->jump_row[t->n_jumps - 1])
			    : t->first_data_line + row;
	if (r->line != expect && add_jump(r, row, r->line))
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	return 0;
}

/* The rows from p on. */
static int read_rows(struct reader *r, const char *p, const unsigned char *want)
{
	struct ad_table *t = r->t;
	size_t row = 0;
	int rc;

	for (const char *e; p < r->end; p = e + 1, r->line++) {
		size_t bad_col = 0;
		const char *bad_s = NULL, *bad_e = NULL;
		long got;

		e = line_end(p, r->end);
		if (row_comment(r, p, e, &rc)) {
			if (rc)
				return rc;
			continue;
		}
		if (e == r->end && t->is_runfile) {
			/* a run file's writer ends every line: this one was cut */
			ad_warn(r->err, "%s:%zu: truncated last line dropped (no end of line)",
				r->path, r->line);
			break;
		}
		got = parse_row(r, p, e, want, t->cols, row, &bad_col, &bad_s, &bad_e);
		if (got != (long)t->n_cols || got < 0) {
			if ((rc = bad_row(r, e, got, bad_col, bad_s, bad_e)) == 1)
				break;
			return rc;
		}
		if ((rc = note_row_line(r, row)))
			return rc;
		row++;
		if (e >= r->end)
			break;
	}
	t->n_rows = row;
	if (row == 0)
		return t->has_header ? ad_error_set(r->err, AD_ERR_FORMAT,
						    "%s:%zu: header only, no data rows", r->path,
						    r->header_line)
				     : ad_error_set(r->err, AD_ERR_FORMAT, "%s: no data rows", r->path);
	return 0;
}

/* A run file's trailer: complete or not, and the scan count it states. */
static void read_trailer(struct reader *r)
{
	struct ad_table *t = r->t;
	const char *status = table_meta(t, "status");
	const char *scans = table_meta(t, "scans");
	long n;

	t->complete = status && strcmp(status, "complete") == 0;
	if (!status)
		ad_warn(r->err, "%s: recording was interrupted (no end marker); %zu rows read",
			r->path, t->n_rows);
	/* scans was range-checked where it was read */
	if (scans && ad_parse_long(scans, &n) == 0 && (size_t)n != t->n_rows)
		ad_warn(r->err, "%s: trailer says %ld scans, the file holds %zu rows", r->path, n,
			t->n_rows);
}

int table_read(const char *path, const struct table_read_opts *opts,
	       struct ad_table **out, struct ad_error *err)
{
	struct reader r = { 0 };
	struct ad_infile in = { 0 };
	unsigned char *want = NULL;
	char **fields = NULL;
	const char *p = NULL;
	char why[300];
	int rc;

	*out = NULL;
	r.path = path;
	r.err = err;
	if (!(fields = calloc(MAX_COLUMNS, sizeof(char *))) || !(r.t = calloc(1, sizeof(*r.t))) ||
	    !(r.t->path = ad_strdup(path))) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto done;
	}
	if ((rc = read_input(&r, &in, opts, &p)) || (rc = read_magic(&r, p)) ||
	    (rc = read_leading_meta(&r, &p)) ||
	    (rc = read_header(&r, p, line_end(p, r.end), opts, fields)))
		goto done;
	if (r.t->has_header) {
		p = line_end(p, r.end) + 1;
		r.line++;
	}
	/* the channels' rules across keys, before anyone chooses by them */
	if (r.t->is_runfile && (rc = runfile_channels_check(r.t, why, sizeof(why)))) {
		rc = ad_error_set(err, rc, "%s: %s", path, why);
		goto done;
	}
	if ((rc = alloc_columns(&r, opts, p, &want)) || (rc = read_rows(&r, p, want)))
		goto done;
	if (r.t->is_runfile)
		read_trailer(&r);
done:
	free(want);
	for (size_t i = 0; fields && i < r.n_fields && i < MAX_COLUMNS; i++)
		free(fields[i]);
	free(fields);
	ad_infile_free(&in);
	if (rc)
		table_free(r.t);
	else
		*out = r.t;
	return rc;
}

void table_free(struct ad_table *t)
{
	if (!t)
		return;
	for (size_t c = 0; c < t->n_cols; c++) {
		if (t->col_names)
			free(t->col_names[c]);
		if (t->cols)
			free(t->cols[c]);
	}
	free(t->col_names);
	free(t->cols);
	for (size_t i = 0; i < t->n_meta; i++) {
		free(t->meta_keys[i]);
		free(t->meta_values[i]);
	}
	free(t->meta_keys);
	free(t->meta_values);
	free(t->jump_row);
	free(t->jump_line);
	runfile_channels_free(t);
	free(t->path);
	free(t);
}

const char *table_meta(const struct ad_table *t, const char *key)
{
	/* the last one wins: a trailer may restate a key */
	for (size_t i = t->n_meta; i-- > 0;)
		if (strcmp(t->meta_keys[i], key) == 0)
			return t->meta_values[i];
	return NULL;
}

int table_column(const struct ad_table *t, const char *name_or_index)
{
	long idx;

	for (size_t c = 0; c < t->n_cols; c++)
		if (strcmp(t->col_names[c], name_or_index) == 0)
			return (int)c;
	for (size_t c = 0; c < t->n_cols; c++)
		if (strcasecmp(t->col_names[c], name_or_index) == 0)
			return (int)c;
	if (ad_parse_long(name_or_index, &idx) == 0 && idx >= 1 && (size_t)idx <= t->n_cols)
		return (int)(idx - 1);
	return -1;
}

size_t table_row_line(const struct ad_table *t, size_t row)
{
	size_t lo = 0, hi = t->n_jumps;

	/* last jump with jump_row <= row */
	while (lo < hi) {
		size_t mid = (lo + hi) / 2;
		if (t->jump_row[mid] <= row)
			lo = mid + 1;
		else
			hi = mid;
	}
	if (lo == 0)
		return t->first_data_line + row;
	return t->jump_line[lo - 1] + (row - t->jump_row[lo - 1]);
}
