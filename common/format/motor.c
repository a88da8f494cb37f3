/*
 * motor.c - a motor's curve, and the RASP .eng reader (motor_rse.c reads
 * .rse, motor_write.c writes both).
 *
 * Rules (docs/export.md): the reader is as tolerant as OpenRocket's RASP
 * loader is with the files users really have (ISO-8859-1, tabs, comments
 * after ';', a header that starts with a digit, a t = 0 first point with
 * a warning, exponent notation), but rejects what makes a curve wrong: a
 * header without 7 fields, non-numeric or implausible fields,
 * non-increasing times, negative thrust, propellant heavier than the
 * motor, a motor without points. One pass reads every motor of a file
 * (motor_read_all); the single-motor reader picks one of them.
 */
#include "common/format/motor.h"
#include "common/format/motor_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/infile.h"
#include "common/log.h"
#include "common/util.h"

void motor_curve_init(struct motor_curve *m)
{
	memset(m, 0, sizeof(*m));
}

void motor_curve_free(struct motor_curve *m)
{
	free(m->t_s);
	free(m->f_n);
	free(m->m_g);
	free(m->cg_mm);
	m->t_s = m->f_n = m->m_g = m->cg_mm = NULL;
	m->n = 0;
}

double motor_total_impulse(const struct motor_curve *m)
{
	double sum = 0, tp = 0, fp = 0;

	for (size_t i = 0; i < m->n; i++) {
		sum += 0.5 * (m->f_n[i] + fp) * (m->t_s[i] - tp);
		tp = m->t_s[i];
		fp = m->f_n[i];
	}
	return sum;
}

double motor_thrust_at(const struct motor_curve *m, double t_s)
{
	double tp = 0, fp = 0;

	if (t_s < 0 || m->n == 0)
		return 0.0;
	for (size_t i = 0; i < m->n; i++) {
		if (t_s <= m->t_s[i]) {
			double dt = m->t_s[i] - tp;
			return dt > 0 ? fp + (m->f_n[i] - fp) * (t_s - tp) / dt : m->f_n[i];
		}
		tp = m->t_s[i];
		fp = m->f_n[i];
	}
	return 0.0;
}

/* ---- shared helpers (motor_int.h) ------------------------------------ */

int motor_pts_push(struct motor_pts *p, double t, double f, double m, double cg)
{
	if (p->n == p->cap) {
		size_t cap = p->cap ? 2 * p->cap : 64;
		double **arrays[] = { &p->t, &p->f, &p->m, &p->cg };
		for (size_t k = 0; k < AD_ARRAY_SIZE(arrays); k++) {
			double *a = realloc(*arrays[k], cap * sizeof(double));
			if (!a)
				return AD_ERR_NOMEM;
			*arrays[k] = a;
		}
		p->cap = cap;
	}
	p->t[p->n] = t;
	p->f[p->n] = f;
	p->m[p->n] = m;
	p->cg[p->n] = cg;
	p->n++;
	return 0;
}

void motor_pts_free(struct motor_pts *p)
{
	free(p->t);
	free(p->f);
	free(p->m);
	free(p->cg);
	memset(p, 0, sizeof(*p));
}

void motor_pts_give(struct motor_pts *p, struct motor_curve *m, int with_mass)
{
	m->n = p->n;
	m->t_s = p->t;
	m->f_n = p->f;
	if (with_mass) {
		m->m_g = p->m;
		m->cg_mm = p->cg;
	} else {
		free(p->m);
		free(p->cg);
	}
	memset(p, 0, sizeof(*p));
}

int motor_list_push(struct motor_list *l, struct motor_curve *m)
{
	struct motor_curve *a = realloc(l->m, (l->n + 1) * sizeof(*a));

	if (!a)
		return AD_ERR_NOMEM;
	l->m = a;
	l->m[l->n++] = *m;
	motor_curve_init(m);
	return 0;
}

void motor_list_free(struct motor_list *l)
{
	if (!l)
		return;
	for (size_t i = 0; i < l->n; i++)
		motor_curve_free(&l->m[i]);
	free(l->m);
	l->m = NULL;
	l->n = 0;
}

/* One delay token: a whole number (below ENG_DELAY_MAX when strict) or P. */
static int delay_token_ok(const char *s, size_t n, int strict)
{
	if ((n == 1 && (s[0] == 'P' || s[0] == 'p')) ||
	    (!strict && n == 7 && strncasecmp(s, "plugged", 7) == 0))
		return 1;
	if (n == 0 || n > 6)
		return 0;
	for (size_t i = 0; i < n; i++)
		if (!isdigit((unsigned char)s[i]))
			return 0;
	return !strict || atoi(s) < ENG_DELAY_MAX;
}

int motor_delays_valid(const char *d, int strict)
{
	const char *seps = strict ? "-" : "-,";

	if (!d || !*d)
		return 0;
	if (!strict && strcasecmp(d, "None") == 0)
		return 1;
	for (const char *s = d;;) {
		size_t n = strcspn(s, seps);
		if (!delay_token_ok(s, n, strict))
			return 0;
		if (!s[n])
			return 1;
		s += n + 1;
	}
}

void motor_delays_from_rse(const char *v, char *out, size_t size)
{
	char tmp[64], *save = NULL, *tok;
	size_t len = 0;
	int plugged = 0;

	out[0] = '\0';
	ad_strlcpy(tmp, v, sizeof(tmp));
	for (tok = strtok_r(tmp, ",- \t", &save); tok; tok = strtok_r(NULL, ",- \t", &save)) {
		double d;
		if (strcasecmp(tok, "P") == 0 || strcasecmp(tok, "plugged") == 0 ||
		    (ad_parse_double(tok, &d) == 0 && d >= RSE_PLUGGED_MIN)) {
			plugged = 1;
			continue;
		}
		len += (size_t)snprintf(out + len, len < size ? size - len : 0, "%s%s",
					len ? "-" : "", tok);
	}
	if (plugged && len < size)
		snprintf(out + len, size - len, "%sP", len ? "-" : "");
}

void motor_delays_to_rse(const char *d, char *out, size_t size)
{
	char tmp[64], *save = NULL, *tok;
	size_t len = 0;

	out[0] = '\0';
	ad_strlcpy(tmp, d, sizeof(tmp));
	for (tok = strtok_r(tmp, "-", &save); tok; tok = strtok_r(NULL, "-", &save)) {
		const char *v = tok;
		char plug[16];
		if (strcasecmp(tok, "P") == 0) {
			snprintf(plug, sizeof(plug), "%d", RSE_PLUGGED_DELAY);
			v = plug;
		}
		len += (size_t)snprintf(out + len, len < size ? size - len : 0, "%s%s",
					len ? "," : "", v);
	}
}

const char *motor_type_name(const char *t)
{
	static const struct {
		const char *word, *name;
	} types[] = {
		{ "single-use", "single-use" }, { "SU", "single-use" },
		{ "reloadable", "reloadable" }, { "reload", "reloadable" },
		{ "hybrid", "hybrid" },
	};
	for (size_t i = 0; t && i < AD_ARRAY_SIZE(types); i++)
		if (strcasecmp(t, types[i].word) == 0)
			return types[i].name;
	return NULL;
}

/* ---- file text --------------------------------------------------------- */

static int utf8_valid(const unsigned char *s, size_t n)
{
	size_t i = 0;

	while (i < n) {
		unsigned char c = s[i];
		size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3
			   : (c >> 3) == 30 ? 4 : 0;
		if (!len || i + len > n)
			return 0;
		for (size_t k = 1; k < len; k++)
			if ((s[i + k] & 0xC0) != 0x80)
				return 0;
		i += len;
	}
	return 1;
}

/*
 * Reads the whole file, NUL-terminated, bounded (common/infile.h). Text
 * that is not valid UTF-8 is taken as ISO-8859-1 (OpenRocket's reading
 * of .eng) and transcoded, so comments keep their degree signs and accents.
 */
static int slurp(const char *path, char **out, struct ad_error *err)
{
	struct ad_infile in;
	const unsigned char *b;
	unsigned char *u;
	size_t n, extra = 0;
	int rc;

	*out = NULL;
	if ((rc = ad_infile_read(&in, path, MOTOR_FILE_MAX, AD_INFILE_TEXT, err)))
		return rc;
	n = in.len;
	b = (const unsigned char *)in.data;
	if (!utf8_valid(b, n))
		for (size_t i = 0; i < n; i++)
			extra += b[i] >= 0x80;
	u = malloc(n + extra + 1);
	if (!u) {
		ad_infile_free(&in);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	if (!extra) {
		memcpy(u, b, n + 1);
	} else {
		for (size_t i = 0, j = 0; i <= n; i++) {
			if (b[i] >= 0x80) {
				u[j++] = (unsigned char)(0xC0 | (b[i] >> 6));
				u[j++] = (unsigned char)(0x80 | (b[i] & 0x3F));
			} else {
				u[j++] = b[i];
			}
		}
	}
	ad_infile_free(&in);
	*out = (char *)u;
	return 0;
}

/* ---- .eng reader ------------------------------------------------------ */

enum eng_state { ENG_HEADER, ENG_DATA };

struct eng_reader {
	const char *path;
	struct ad_error *err;
	size_t line;
	enum eng_state state;
	char pending_comment[512];	/* ';' lines before the next header */
	struct motor_curve cur;	/* header of the motor being read */
	struct motor_pts pts;	/* its points */
	int open;		/* a header was read and its motor not yet closed */
	size_t header_line, last_data_line;
	struct motor_list *out;
};

static void comment_append(char *dst, size_t size, const char *line)
{
	size_t len = strlen(dst);

	if (len && len + 1 < size) {
		dst[len++] = '\n';
		dst[len] = '\0';
	}
	ad_strlcpy(dst + len, line, size - len);
}

/* Splits s at blanks (spaces, tabs) into at most max fields; returns the count. */
static size_t split_fields(char *s, char **fields, size_t max)
{
	size_t n = 0;

	for (;;) {
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s)
			return n;
		if (n < max)
			fields[n] = s;
		n++;
		while (*s && *s != ' ' && *s != '\t')
			s++;
		if (*s)
			*s++ = '\0';
	}
}

static int is_number(const char *s)
{
	double v;
	return ad_parse_double(s, &v) == 0;
}

/* The motor being read is complete: check it and add it to the list. */
static int eng_close(struct eng_reader *r)
{
	if (!r->open)
		return 0;
	r->open = 0;
	if (r->pts.n == 0)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected thrust points (time thrust) after the "
				    "header of motor '%s', got none", r->path, r->header_line,
				    r->cur.name);
	if (r->pts.f[r->pts.n - 1] != 0.0)
		ad_warn(r->err, "%s:%zu: motor '%s' does not end with a zero-thrust point", r->path,
			r->last_data_line, r->cur.name);
	motor_pts_give(&r->pts, &r->cur, 0);
	return motor_list_push(r->out, &r->cur) ? ad_error_set(r->err, AD_ERR_NOMEM,
								  "out of memory")
						  : 0;
}

/* Header fields 2, 3, 5, 6: numbers >= 0 within the MOTOR_MAX_ bounds. */
static int eng_header_numbers(struct eng_reader *r, char **fields)
{
	static const struct {
		int field;
		const char *what;
		double max;
	} nums[] = {
		{ 1, "diameter (mm)", MOTOR_MAX_DIAMETER_MM },
		{ 2, "length (mm)", MOTOR_MAX_LENGTH_MM },
		{ 4, "propellant mass (kg)", MOTOR_MAX_MASS_KG },
		{ 5, "total mass (kg)", MOTOR_MAX_MASS_KG },
	};
	double *dst[] = { &r->cur.diameter_mm, &r->cur.length_mm, &r->cur.prop_mass_kg,
			  &r->cur.total_mass_kg };

	for (size_t k = 0; k < AD_ARRAY_SIZE(nums); k++) {
		const char *v = fields[nums[k].field];
		if (ad_parse_double(v, dst[k]) != 0 || !motor_in_range(*dst[k], nums[k].max))
			return ad_error_set(r->err, AD_ERR_FORMAT,
					    "%s:%zu: header field %d: expected the %s as a number "
					    "0 .. %g, got '%s'", r->path, r->line, nums[k].field + 1,
					    nums[k].what, nums[k].max, v);
	}
	if (r->cur.prop_mass_kg > r->cur.total_mass_kg)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected propellant mass <= total mass, got %s kg > %s kg",
				    r->path, r->line, fields[4], fields[5]);
	return 0;
}

/* A motor's header line: name diameter length delays prop_mass total_mass mfr. */
static int eng_header(struct eng_reader *r, char **fields, size_t nf)
{
	int rc;

	if ((rc = eng_close(r)))
		return rc;
	if (nf == 2 && is_number(fields[0]) && is_number(fields[1]))
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected the 7-field header line before the thrust "
				    "points, got '%s %s'", r->path, r->line, fields[0], fields[1]);
	if (nf != 7)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected a header of 7 fields (name diameter_mm "
				    "length_mm delays prop_mass_kg total_mass_kg manufacturer), got "
				    "%zu field%s starting '%s'", r->path, r->line, nf,
				    nf == 1 ? "" : "s", fields[0]);
	motor_curve_init(&r->cur);
	ad_strlcpy(r->cur.name, fields[0], sizeof(r->cur.name));
	ad_strlcpy(r->cur.delays, fields[3], sizeof(r->cur.delays));
	ad_strlcpy(r->cur.manufacturer, fields[6], sizeof(r->cur.manufacturer));
	ad_strlcpy(r->cur.comment, r->pending_comment, sizeof(r->cur.comment));
	r->pending_comment[0] = '\0';
	if ((rc = eng_header_numbers(r, fields)))
		return rc;
	if (!motor_delays_valid(r->cur.delays, 0))
		ad_warn(r->err, "%s:%zu: delays field '%s' is not a list of whole seconds or P "
			"separated by '-'", r->path, r->line, r->cur.delays);
	r->header_line = r->line;
	r->open = 1;
	r->state = ENG_DATA;
	return 0;
}

/* A "time thrust" line. */
static int eng_point(struct eng_reader *r, char **fields, size_t nf)
{
	const struct motor_pts *p = &r->pts;
	double t, f;

	if (nf != 2 || ad_parse_double(fields[0], &t) != 0 || ad_parse_double(fields[1], &f) != 0)
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected two numbers 'time_s thrust_n', got %zu field%s "
				    "starting '%s'", r->path, r->line, nf, nf == 1 ? "" : "s",
				    fields[0]);
	if (!motor_in_range(t, MOTOR_MAX_TIME_S) || (p->n > 0 && t <= p->t[p->n - 1]))
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected a time greater than %g s and at most %g s "
				    "(times must strictly increase), got %s", r->path, r->line,
				    p->n ? p->t[p->n - 1] : 0.0, MOTOR_MAX_TIME_S, fields[0]);
	if (!motor_in_range(f, MOTOR_MAX_THRUST_N))
		return ad_error_set(r->err, AD_ERR_FORMAT,
				    "%s:%zu: expected a thrust >= 0 N and at most %g N, got %s",
				    r->path, r->line, MOTOR_MAX_THRUST_N, fields[1]);
	if (t == 0)
		ad_warn(r->err, "%s:%zu: a point at t = 0 (the (0,0) point is implied in .eng); "
			"accepted", r->path, r->line);
	if (motor_pts_push(&r->pts, t, f, 0, 0))
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	r->last_data_line = r->line;
	return 0;
}

/*
 * One line. A ';' line is a comment: after data it ends the motor's data
 * (OpenRocket's rule), and the next content line is a header whatever it
 * starts with. In the data, a 2-field line is a point; a 7-field line
 * whose first field is not a number starts the next motor; any other line
 * whose first field is not a number is taken as a (bad) header.
 */
static int eng_line(struct eng_reader *r, char *s)
{
	char *fields[8], *semi;
	size_t nf;

	while (*s == ' ' || *s == '\t')
		s++;
	if (*s == ';') {
		char *c = ad_strtrim(s + 1);
		if (*c || r->pending_comment[0])
			comment_append(r->pending_comment, sizeof(r->pending_comment), c);
		if (r->state == ENG_DATA && r->pts.n > 0)
			r->state = ENG_HEADER;
		return 0;
	}
	if ((semi = strchr(s, ';')))
		*semi = '\0';
	for (char *c = s; *c; c++)
		if (*c == '\r')
			*c = ' ';
	nf = split_fields(s, fields, AD_ARRAY_SIZE(fields));
	if (nf == 0)
		return 0;
	if (r->state == ENG_HEADER && !(r->open && nf == 2 && is_number(fields[0]) &&
					 is_number(fields[1])))
		return eng_header(r, fields, nf);
	if (nf == 2 || is_number(fields[0]))
		return eng_point(r, fields, nf);
	return eng_header(r, fields, nf);
}

int motor_read_eng_all(const char *path, struct motor_list *out, struct ad_error *err)
{
	struct eng_reader r;
	char *buf = NULL, *line, *next;
	int rc;

	memset(&r, 0, sizeof(r));
	memset(out, 0, sizeof(*out));
	r.path = path;
	r.err = err;
	r.out = out;
	if ((rc = slurp(path, &buf, err)))
		return rc;
	for (line = buf; line && *line && !rc; line = next) {
		r.line++;
		if ((next = strchr(line, '\n')))
			*next++ = '\0';
		rc = eng_line(&r, line);
	}
	if (!rc)
		rc = eng_close(&r);
	if (!rc && out->n == 0)
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:%zu: expected a motor (7-field header and thrust points), got none",
				  path, r.line ? r.line : 1);
	motor_pts_free(&r.pts);
	free(buf);
	if (rc)
		motor_list_free(out);
	return rc;
}

/* ---- by file ------------------------------------------------------------ */

/* Motor index of the list into out (moved), the others freed. */
static int pick(const char *path, struct motor_list *l, size_t index, struct motor_curve *out,
		size_t *count, const char *what, struct ad_error *err)
{
	int rc = 0;

	if (index >= l->n)
		rc = ad_error_set(err, AD_ERR_NOTFOUND, "%s: holds %zu %s%s, no %s number %zu", path,
				  l->n, what, l->n == 1 ? "" : "s", what, index + 1);
	else {
		*out = l->m[index];
		motor_curve_init(&l->m[index]);
		if (count)
			*count = l->n;
	}
	motor_list_free(l);
	return rc;
}

int motor_read_eng(const char *path, size_t index, struct motor_curve *out, size_t *count,
		   struct ad_error *err)
{
	struct motor_list l;
	int rc;

	motor_curve_init(out);
	if ((rc = motor_read_eng_all(path, &l, err)))
		return rc;
	return pick(path, &l, index, out, count, "motor", err);
}

int motor_read_rse(const char *path, size_t index, struct motor_curve *out, size_t *count,
		   struct ad_error *err)
{
	struct motor_list l;
	int rc;

	motor_curve_init(out);
	if ((rc = motor_read_rse_all(path, &l, err)))
		return rc;
	return pick(path, &l, index, out, count, "engine", err);
}

static int kind_of(const char *path)
{
	const char *dot = strrchr(path, '.');

	if (dot && strcasecmp(dot, ".rse") == 0)
		return 'r';
	if (dot && strcasecmp(dot, ".eng") == 0)
		return 'e';
	return 0;
}

int motor_read(const char *path, size_t index, struct motor_curve *out, size_t *count,
	       struct ad_error *err)
{
	switch (kind_of(path)) {
	case 'r':
		return motor_read_rse(path, index, out, count, err);
	case 'e':
		return motor_read_eng(path, index, out, count, err);
	}
	motor_curve_init(out);
	return ad_error_set(err, AD_ERR_ARG, "%s: expected a motor file ending in .eng or .rse",
			    path);
}

int motor_read_all(const char *path, struct motor_list *out, struct ad_error *err)
{
	memset(out, 0, sizeof(*out));
	switch (kind_of(path)) {
	case 'r':
		return motor_read_rse_all(path, out, err);
	case 'e':
		return motor_read_eng_all(path, out, err);
	}
	return ad_error_set(err, AD_ERR_ARG, "%s: expected a motor file ending in .eng or .rse",
			    path);
}
