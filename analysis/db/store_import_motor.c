/*
 * store_import_motor.c - RASP .eng and RockSim .rse files (every motor
 * of the file) into an import plan, read by the readers of
 * common/format/motor.h, so that the database takes exactly what the
 * rest of the suite takes.
 *
 * Those readers return one motor of a file per call and parse the whole
 * file each time, which makes a file of n motors cost n^2. The whole
 * file is read once (that call checks every motor and gives every
 * warning with its line); a .eng file's motors are then read one at a
 * time from their own lines, and a motor whose lines do not read back to
 * exactly one motor of the same name is read from the file by index
 * instead. Only the speed depends on the splitting, never the result.
 */
#include "analysis/db/store_import_int.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>	/* memfd_create (_GNU_SOURCE) */
#include <unistd.h>

#include "common/log.h"
#include "common/util.h"

/* ---- one motor of a file into the plan ------------------------------ */

/* .rse Type values (OpenRocket's and aerodaq's own) as the store's types. */
static const char *store_type(const char *rse_type)
{
	if (strcmp(rse_type, "single-use") == 0)
		return "SU";
	if (strcmp(rse_type, "reload") == 0 || strcmp(rse_type, "reloadable") == 0)
		return "reload";
	if (strcmp(rse_type, "hybrid") == 0)
		return "hybrid";
	return "";
}

static void motor_header(struct store_motor *m, const struct motor_curve *curve,
			 const char *source)
{
	const char *full = store_manufacturer_alias(curve->manufacturer);

	ad_strlcpy(m->manufacturer, full ? full : curve->manufacturer, sizeof m->manufacturer);
	ad_strlcpy(m->manufacturer_abbrev, curve->manufacturer, sizeof m->manufacturer_abbrev);
	ad_strlcpy(m->designation, curve->name, sizeof m->designation);
	store_common_name(curve->name, m->common_name, sizeof m->common_name);
	m->diameter_mm = curve->diameter_mm > 0 ? curve->diameter_mm : NAN;
	m->length_mm = curve->length_mm > 0 ? curve->length_mm : NAN;
	ad_strlcpy(m->delays, curve->delays, sizeof m->delays);
	m->prop_mass_kg = curve->prop_mass_kg > 0 ? curve->prop_mass_kg : NAN;
	m->total_mass_kg = curve->total_mass_kg > 0 ? curve->total_mass_kg : NAN;
	ad_strlcpy(m->type, store_type(curve->type), sizeof m->type);
	ad_strlcpy(m->source, source, sizeof m->source);
	ad_strlcpy(m->note, curve->comment, sizeof m->note);
}

int import_motor_item(struct import_plan *p, struct motor_curve *curve, const char *source,
		      size_t line, struct ad_error *err)
{
	struct ad_error e2 = AD_ERROR_INIT(NULL);
	struct store_curve numbers;
	struct import_item *it;
	struct store_motor *m;

	if (!(it = import_plan_add(p, ITEM_MOTOR, line)))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	m = &it->u.motor.m;
	motor_header(m, curve, source);
	if (store_curve_check(curve, &e2) < 0 || store_curve_numbers(curve, &numbers, &e2) < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: motor '%s': its curve: %s; nothing "
							"imported",
				    p->path, line, curve->name, e2.msg);
	ad_strlcpy(m->impulse_class, numbers.impulse_class, sizeof m->impulse_class);
	if (store_record_validate(STORE_REC_MOTOR, m, &e2) < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: motor '%s': %s; nothing imported",
				    p->path, line, curve->name, e2.msg);
	it->u.motor.curve = *curve;	/* the item owns the points now */
	motor_curve_init(curve);
	return 0;
}

/* ---- a .eng file's motors from their own lines ---------------------- */

/* A line of a .eng file as the reader sees it. */
enum eng_line { ENG_BLANK, ENG_COMMENT, ENG_HEADER, ENG_DATA };

/* Blanks as the reader splits fields (a CR is read as a blank). */
static int is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/*
 * After the whole file passed the reader, every header has 7 fields and
 * every data line 2 (its rules, common/format/motor.h): that tells them
 * apart whatever a header starts with.
 */
static enum eng_line eng_classify(const char *s, size_t len)
{
	size_t i = 0, fields = 0;

	while (i < len && (s[i] == ' ' || s[i] == '\t'))
		i++;
	if (i < len && s[i] == ';')
		return ENG_COMMENT;
	while (i < len && s[i] != ';') {
		while (i < len && is_blank(s[i]))
			i++;
		if (i >= len || s[i] == ';')
			break;
		fields++;
		while (i < len && !is_blank(s[i]) && s[i] != ';')
			i++;
	}
	return fields == 0 ? ENG_BLANK : fields == 7 ? ENG_HEADER : ENG_DATA;
}

struct eng_lines {
	size_t *start;		/* offset of each line */
	unsigned char *kind;	/* enum eng_line of each */
	size_t n;
};

static int eng_scan(const char *buf, size_t len, struct eng_lines *l)
{
	size_t cap = 1024;

	l->n = 0;
	l->start = malloc(cap * sizeof *l->start);
	l->kind = malloc(cap);
	for (size_t off = 0; l->start && l->kind && off < len;) {
		const char *nl = memchr(buf + off, '\n', len - off);
		size_t end = nl ? (size_t)(nl - buf) + 1 : len;
		if (l->n == cap) {
			size_t *a = realloc(l->start, 2 * cap * sizeof *a);
			unsigned char *b = a ? realloc(l->kind, 2 * cap) : NULL;
			if (a)
				l->start = a;
			if (!b)
				return AD_ERR_NOMEM;
			l->kind = b;
			cap *= 2;
		}
		l->start[l->n] = off;
		l->kind[l->n++] = (unsigned char)eng_classify(buf + off, end - off);
		off = end;
	}
	return l->start && l->kind ? 0 : AD_ERR_NOMEM;
}

/* Replaces the contents of the memory file fd with len bytes of text. */
static int memfile_put(int fd, const char *text, size_t len)
{
	if (ftruncate(fd, 0) != 0)
		return -1;
	for (size_t done = 0; done < len;) {
		ssize_t w = pwrite(fd, text + done, len - done, (off_t)done);
		if (w <= 0)
			return -1;
		done += (size_t)w;
	}
	return 0;
}

/*
 * The lines of the motor whose header is line h (the previous header at
 * line prev, or none): the comments since prev (the reader gives them
 * to the next header), then the header and its data up to the next one.
 */
static size_t eng_motor_text(const char *buf, size_t len, const struct eng_lines *l,
			     size_t prev, size_t h, size_t next, char *out)
{
	size_t k = 0;

	for (size_t i = prev; i < h; i++)
		if (l->kind[i] == ENG_COMMENT) {
			size_t e = i + 1 < l->n ? l->start[i + 1] : len;
			memcpy(out + k, buf + l->start[i], e - l->start[i]);
			k += e - l->start[i];
		}
	{
		size_t a = l->start[h], e = next < l->n ? l->start[next] : len;
		memcpy(out + k, buf + a, e - a);
		k += e - a;
	}
	return k;
}

/* Motor index (from 0) of the file, the slow exact way. */
static int eng_by_index(const char *path, size_t index, struct motor_curve *c)
{
	struct ad_error quiet = AD_ERROR_INIT(NULL);

	return motor_read_eng(path, index, c, NULL, &quiet);
}

/* Motor k from its own lines, checked against the header it must hold. */
static int eng_from_lines(int fd, const char *text, size_t len, const char *buf, size_t hdr,
			  struct motor_curve *c)
{
	struct ad_error quiet = AD_ERROR_INIT(NULL);
	char name[64], fdpath[64];
	size_t count = 0, i = hdr, k = 0;

	while (buf[i] == ' ' || buf[i] == '\t')
		i++;
	while (buf[i] && buf[i] != ' ' && buf[i] != '\t' && k + 1 < sizeof name)
		name[k++] = buf[i++];
	name[k] = '\0';
	snprintf(fdpath, sizeof fdpath, "/proc/self/fd/%d", fd);
	if (fd < 0 || memfile_put(fd, text, len) != 0 ||
	    motor_read_eng(fdpath, 0, c, &count, &quiet) != 0)
		return -1;
	if (count != 1 || strcmp(c->name, name) != 0) {
		motor_curve_free(c);
		motor_curve_init(c);
		return -1;
	}
	return 0;
}

struct eng_file {
	const char *path, *source;
	char *buf;
	size_t len;
	struct eng_lines lines;
	char *text;		/* one motor's lines */
	int fd;			/* memory file the reader reads them from */
};

/* Every motor of a checked .eng file into the plan, each read once. */
static int eng_each(struct eng_file *e, size_t count, struct import_plan *p,
		    struct ad_error *err)
{
	size_t prev = 0, motor = 0;
	int rc = 0, fast = store_utf8_valid(e->buf, e->len);	/* the reader's encoding rule holds per motor */

	for (size_t h = 0; rc == 0 && h < e->lines.n; h++) {
		struct motor_curve c;
		size_t next = h + 1;
		if (e->lines.kind[h] != ENG_HEADER)
			continue;
		while (next < e->lines.n && e->lines.kind[next] != ENG_HEADER)
			next++;
		motor_curve_init(&c);
		if (!fast || eng_from_lines(e->fd, e->text,
					    eng_motor_text(e->buf, e->len, &e->lines, prev, h, next,
							   e->text),
					    e->buf, e->lines.start[h], &c) != 0) {
			if ((rc = eng_by_index(e->path, motor, &c)) < 0)
				rc = ad_error_set(err, rc, "%s: motor %zu could not be read again",
						  e->path, motor + 1);
		}
		if (rc == 0)
			rc = import_motor_item(p, &c, e->source, h + 1, err);
		motor_curve_free(&c);
		prev = h + 1;
		motor++;
	}
	if (rc == 0 && motor != count)
		rc = ad_error_set(err, AD_ERR_FORMAT, "%s: %zu motors read, the reader counts %zu",
				  e->path, motor, count);
	return rc;
}

static int read_eng(const char *path, const char *source, size_t count, struct import_plan *p,
		    struct ad_error *err)
{
	struct eng_file e = { path, source, NULL, 0, { NULL, NULL, 0 }, NULL, -1 };
	FILE *f = fopen(path, "rb");
	long size;
	int rc;

	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0 ||
	    !(e.buf = malloc((size_t)size + 1)) ||
	    fread(e.buf, 1, (size_t)size, f) != (size_t)size) {
		fclose(f);
		free(e.buf);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot read it again", path);
	}
	fclose(f);
	e.len = (size_t)size;
	e.buf[e.len] = '\0';
	e.text = malloc(e.len + 1);	/* a motor's lines are disjoint parts of the file */
	e.fd = memfd_create("aerodaq-eng-motor", MFD_CLOEXEC);
	rc = e.text ? eng_scan(e.buf, e.len, &e.lines) : AD_ERR_NOMEM;
	if (rc < 0)
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	else
		rc = eng_each(&e, count, p, err);
	if (e.fd >= 0)
		close(e.fd);
	free(e.lines.start);
	free(e.lines.kind);
	free(e.text);
	free(e.buf);
	return rc;
}

/* ---- the file -------------------------------------------------------- */

int import_read_motor_file(const char *path, int rse, const char *source,
			   struct import_plan *p, struct ad_error *err)
{
	struct motor_curve c;
	size_t count = 0;
	int rc;

	/* The whole file through the reader once: its errors and warnings, with lines. */
	motor_curve_init(&c);
	rc = rse ? motor_read_rse(path, 0, &c, &count, err) : motor_read_eng(path, 0, &c, &count, err);
	if (rc < 0)
		return rc;
	if (!rse) {
		motor_curve_free(&c);
		rc = read_eng(path, source, count, p, err);
	} else {
		rc = import_motor_item(p, &c, source, 1, err);
		motor_curve_free(&c);
		for (size_t i = 1; rc == 0 && i < count; i++) {
			struct ad_error quiet = AD_ERROR_INIT(NULL);
			motor_curve_init(&c);
			rc = motor_read_rse(path, i, &c, NULL, &quiet);
			if (rc < 0)
				rc = ad_error_set(err, rc, "%s", quiet.msg);
			else
				rc = import_motor_item(p, &c, source, 1, err);
			motor_curve_free(&c);
		}
	}
	if (rc < 0)
		import_plan_free(p);
	return rc;
}
