/*
 * motor.c - RASP .eng and RockSim .rse motor files, and the reduction of
 * a dense measured curve to an exportable one.
 *
 * Rules (reference/static-test.md): readers are as tolerant as
 * OpenRocket is with the files users really have (ISO-8859-1, tabs,
 * comments after ';', a t = 0 first point with a warning, exponent
 * notation), but reject what makes a curve wrong: a header without 7
 * fields, non-numeric fields, non-increasing times, negative thrust,
 * propellant heavier than the motor, a motor without points. Writers obey
 * every rule for writing: 7 fields, no t = 0 point, strictly increasing
 * times, fixed notation, last point zero thrust, no placeholder fields.
 */
#include "common/format/motor.h"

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

/* RockSim writes delays="1000" for plugged; OpenRocket reads any delay >= 90 s as plugged. */
#define RSE_PLUGGED_DELAY 1000
#define RSE_PLUGGED_MIN 90
/* The largest file we read into memory (a motor file is a few kB). */
#define MOTOR_FILE_MAX (16u << 20)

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

/* ---- file reading helpers ------------------------------------------- */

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
 * Reads the whole file, NUL-terminated. Text that is not valid UTF-8 is
 * taken as ISO-8859-1 (OpenRocket's reading of .eng) and transcoded, so
 * comments keep their degree signs and accents.
 */
static int slurp(const char *path, char **out, struct ad_error *err)
{
	struct ad_infile in;
	unsigned char *buf, *u;
	size_t n, extra = 0;
	int rc;

	*out = NULL;
	/* bounded (a FIFO or /dev/zero ends), read() not mmap (common/infile.h) */
	if ((rc = ad_infile_read(&in, path, MOTOR_FILE_MAX, AD_INFILE_TEXT, err)))
		return rc;
	n = in.len;
	if (utf8_valid((const unsigned char *)in.data, n)) {
		buf = malloc(n + 1);
		if (buf)
			memcpy(buf, in.data, n + 1);
		ad_infile_free(&in);
		if (!buf)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		*out = (char *)buf;
		return 0;
	}
	buf = (unsigned char *)in.data;
	for (size_t i = 0; i < n; i++)
		extra += buf[i] >= 0x80;
	u = malloc(n + extra + 1);
	if (!u) {
		ad_infile_free(&in);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	for (size_t i = 0, j = 0; i <= n; i++) {
		unsigned char c = buf[i];
		if (c >= 0x80) {
			u[j++] = (unsigned char)(0xC0 | (c >> 6));
			u[j++] = (unsigned char)(0x80 | (c & 0x3F));
		} else {
			u[j++] = c;
		}
	}
	ad_infile_free(&in);
	*out = (char *)u;
	return 0;
}

/* Growable point arrays. */
struct pts {
	double *t, *f, *m, *cg;
	size_t n, cap;
};

static int pts_push(struct pts *p, double t, double f, double m, double cg)
{
	if (p->n == p->cap) {
		size_t cap = p->cap ? 2 * p->cap : 64;
		double *a = realloc(p->t, cap * sizeof(double));
		if (a)
			p->t = a;
		double *b = a ? realloc(p->f, cap * sizeof(double)) : NULL;
		if (b)
			p->f = b;
		double *c = b ? realloc(p->m, cap * sizeof(double)) : NULL;
		if (c)
			p->m = c;
		double *d = c ? realloc(p->cg, cap * sizeof(double)) : NULL;
		if (!d)
			return AD_ERR_NOMEM;
		p->cg = d;
		p->cap = cap;
	}
	p->t[p->n] = t;
	p->f[p->n] = f;
	p->m[p->n] = m;
	p->cg[p->n] = cg;
	p->n++;
	return 0;
}

static void pts_free(struct pts *p)
{
	free(p->t);
	free(p->f);
	free(p->m);
	free(p->cg);
	memset(p, 0, sizeof(*p));
}

/* Moves the points into m (with or without the .rse arrays). */
static void pts_give(struct pts *p, struct motor_curve *m, int with_mass)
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

static int looks_numeric(const char *s)
{
	return isdigit((unsigned char)s[0]) ||
	       ((s[0] == '.' || s[0] == '-' || s[0] == '+') &&
		(isdigit((unsigned char)s[1]) || s[1] == '.'));
}

/* Delays "5-10-15", "0", "P" (also "p"); nothing else. */
static int delays_valid(const char *d)
{
	if (strcasecmp(d, "P") == 0)
		return 1;
	if (!*d)
		return 0;
	for (const char *s = d; *s;) {
		if (!isdigit((unsigned char)*s))
			return 0;
		while (isdigit((unsigned char)*s))
			s++;
		if (*s == '-') {
			s++;
			if (!*s)
				return 0;
		} else if (*s) {
			return 0;
		}
	}
	return 1;
}

/* ---- .eng reader ------------------------------------------------------ */

struct eng_motor {
	struct motor_curve hdr;	/* header fields and comment; points in pts */
	struct pts pts;
	size_t header_line;
};

/* Checks a finished motor's points (called when its data ends). */
static int eng_finish_motor(const char *path, struct eng_motor *em, size_t last_line,
			    struct ad_error *err)
{
	if (em->pts.n == 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: expected thrust points (time thrust) after the "
				    "header of motor '%s', got none", path,
				    em->header_line, em->hdr.name);
	if (em->pts.f[em->pts.n - 1] != 0.0)
		ad_warn(err, "%s:%zu: motor '%s' does not end with a zero-thrust point", path,
			last_line, em->hdr.name);
	return 0;
}

int motor_read_eng(const char *path, size_t index, struct motor_curve *out,
		   size_t *count, struct ad_error *err)
{
	char *buf = NULL, *line, *next, pending_comment[512] = "";
	struct eng_motor cur;
	size_t lineno = 0, n_motors = 0, last_data_line = 0;
	int in_motor = 0, found = 0, rc = 0;

	memset(&cur, 0, sizeof(cur));
	motor_curve_init(out);
	rc = slurp(path, &buf, err);
	if (rc)
		return rc;
	for (line = buf; line && *line; line = next) {
		char *fields[8], *semi, *s;
		size_t nf;

		lineno++;
		next = strchr(line, '\n');
		if (next)
			*next++ = '\0';
		s = line;
		while (*s == ' ' || *s == '\t')
			s++;
		if (*s == ';') {
			char *c = ad_strtrim(s + 1);
			if (*c || pending_comment[0])
				comment_append(pending_comment, sizeof(pending_comment), c);
			continue;
		}
		/* OpenRocket strips a ';' comment at the end of a line too. */
		semi = strchr(s, ';');
		if (semi)
			*semi = '\0';
		for (char *c = s; *c; c++)
			if (*c == '\r')
				*c = ' ';
		nf = split_fields(s, fields, AD_ARRAY_SIZE(fields));
		if (nf == 0)
			continue;
		if (!looks_numeric(fields[0])) {
			/* a header: closes the previous motor */
			if (in_motor) {
				rc = eng_finish_motor(path, &cur, last_data_line, err);
				if (rc)
					goto cleanup;
				if (n_motors == index) {
					found = 1;
					pts_give(&cur.pts, out, 0);
				}
				n_motors++;
				pts_free(&cur.pts);
			}
			if (nf != 7) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected a header of 7 fields (name "
						  "diameter_mm length_mm delays prop_mass_kg "
						  "total_mass_kg manufacturer), got %zu field%s "
						  "starting '%s'", path, lineno, nf,
						  nf == 1 ? "" : "s", fields[0]);
				goto cleanup;
			}
			memset(&cur.hdr, 0, sizeof(cur.hdr));
			ad_strlcpy(cur.hdr.name, fields[0], sizeof(cur.hdr.name));
			ad_strlcpy(cur.hdr.delays, fields[3], sizeof(cur.hdr.delays));
			ad_strlcpy(cur.hdr.manufacturer, fields[6], sizeof(cur.hdr.manufacturer));
			ad_strlcpy(cur.hdr.comment, pending_comment, sizeof(cur.hdr.comment));
			pending_comment[0] = '\0';
			{
				static const char *const what[] = { NULL, "diameter (mm)",
					"length (mm)", NULL, "propellant mass (kg)",
					"total mass (kg)" };
				double *dst[] = { NULL, &cur.hdr.diameter_mm, &cur.hdr.length_mm,
						  NULL, &cur.hdr.prop_mass_kg,
						  &cur.hdr.total_mass_kg };
				for (int k = 1; k <= 5; k++) {
					if (!dst[k])
						continue;
					if (ad_parse_double(fields[k], dst[k]) != 0 || *dst[k] < 0) {
						rc = ad_error_set(err, AD_ERR_FORMAT,
								  "%s:%zu: header field %d: expected "
								  "the %s as a number >= 0, got '%s'",
								  path, lineno, k + 1, what[k],
								  fields[k]);
						goto cleanup;
					}
				}
			}
			if (!delays_valid(cur.hdr.delays))
				ad_warn(err, "%s:%zu: delays field '%s' is not a dash-separated "
					"list of seconds or P", path, lineno, cur.hdr.delays);
			if (cur.hdr.prop_mass_kg > cur.hdr.total_mass_kg) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected propellant mass <= total mass, "
						  "got %s kg > %s kg", path, lineno, fields[4],
						  fields[5]);
				goto cleanup;
			}
			cur.header_line = lineno;
			in_motor = 1;
			if (n_motors == index)
				*out = cur.hdr;
			continue;
		}
		if (!in_motor) {
			rc = ad_error_set(err, AD_ERR_FORMAT,
					  "%s:%zu: expected the 7-field header line before the "
					  "thrust points, got '%s'", path, lineno, fields[0]);
			goto cleanup;
		}
		{
			double t, f;
			if (nf != 2 || ad_parse_double(fields[0], &t) != 0 ||
			    ad_parse_double(fields[1], &f) != 0) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected two numbers 'time_s thrust_n', "
						  "got %zu field%s starting '%s'", path, lineno, nf,
						  nf == 1 ? "" : "s", fields[0]);
				goto cleanup;
			}
			if (t < 0 || (cur.pts.n > 0 && t <= cur.pts.t[cur.pts.n - 1])) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected a time greater than %g s "
						  "(times must strictly increase), got %s", path,
						  lineno, cur.pts.n ? cur.pts.t[cur.pts.n - 1] : 0.0,
						  fields[0]);
				goto cleanup;
			}
			if (f < 0) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected a thrust >= 0 N, got %s", path,
						  lineno, fields[1]);
				goto cleanup;
			}
			if (t == 0)
				ad_warn(err, "%s:%zu: a point at t = 0 (the (0,0) point is implied "
					"in .eng); accepted", path, lineno);
			if (pts_push(&cur.pts, t, f, 0, 0) != 0) {
				rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
				goto cleanup;
			}
			last_data_line = lineno;
		}
	}
	if (in_motor) {
		rc = eng_finish_motor(path, &cur, last_data_line, err);
		if (rc)
			goto cleanup;
		if (n_motors == index) {
			found = 1;
			pts_give(&cur.pts, out, 0);
		}
		n_motors++;
	}
	if (n_motors == 0) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:%zu: expected a motor (7-field header and thrust "
				  "points), got none", path, lineno ? lineno : 1);
		goto cleanup;
	}
	if (!found) {
		rc = ad_error_set(err, AD_ERR_NOTFOUND,
				  "%s: holds %zu motor%s, no motor number %zu", path, n_motors,
				  n_motors == 1 ? "" : "s", index + 1);
		goto cleanup;
	}
	if (count)
		*count = n_motors;
cleanup:
	pts_free(&cur.pts);
	free(buf);
	if (rc) {
		motor_curve_free(out);
		motor_curve_init(out);
	}
	return rc;
}

/* ---- .rse reader: a small tolerant XML scanner ------------------------- */

struct xml_attr {
	char *name, *value;
};

struct xml_tag {
	char *name;		/* points into the buffer */
	int closing;		/* </name> */
	int empty;		/* <name .../> */
	struct xml_attr attrs[48];
	size_t n_attrs;
	size_t line;
};

struct xml_scan {
	const char *path;
	char *p;		/* current position */
	size_t line;
};

/* Decodes the five XML entities and &#N; / &#xN; in place (UTF-8 out). */
static int xml_unescape(char *s)
{
	char *w = s;

	while (*s) {
		if (*s != '&') {
			*w++ = *s++;
			continue;
		}
		static const struct {
			const char *ent;
			char c;
		} ents[] = { { "&amp;", '&' }, { "&lt;", '<' }, { "&gt;", '>' },
			     { "&quot;", '"' }, { "&apos;", '\'' } };
		size_t k;
		for (k = 0; k < AD_ARRAY_SIZE(ents); k++)
			if (strncmp(s, ents[k].ent, strlen(ents[k].ent)) == 0)
				break;
		if (k < AD_ARRAY_SIZE(ents)) {
			*w++ = ents[k].c;
			s += strlen(ents[k].ent);
			continue;
		}
		if (s[1] == '#') {
			char *end;
			unsigned long cp = s[2] == 'x' ? strtoul(s + 3, &end, 16)
						       : strtoul(s + 2, &end, 10);
			if (*end != ';' || cp == 0 || cp > 0x10FFFF)
				return -1;
			if (cp < 0x80) {
				*w++ = (char)cp;
			} else if (cp < 0x800) {
				*w++ = (char)(0xC0 | (cp >> 6));
				*w++ = (char)(0x80 | (cp & 0x3F));
			} else {
				/* keep it simple: characters above U+07FF become '?' */
				*w++ = '?';
			}
			s = end + 1;
			continue;
		}
		return -1;
	}
	*w = '\0';
	return 0;
}

/*
 * Next tag, skipping text, <?...?>, <!-- --> and <!...>. Text before the
 * tag is returned in *text (NUL-terminated in place) when text != NULL.
 * Returns 1 with a tag, 0 at the end, < 0 on malformed input.
 */
static int xml_next(struct xml_scan *x, struct xml_tag *tag, char **text,
		    struct ad_error *err)
{
	char *p = x->p;

	for (;;) {
		char *lt = strchr(p, '<');
		if (text)
			*text = p;
		for (char *c = p; c < (lt ? lt : p + strlen(p)); c++)
			if (*c == '\n')
				x->line++;
		if (!lt) {
			x->p = p + strlen(p);
			return 0;
		}
		if (strncmp(lt, "<!--", 4) == 0) {
			char *end = strstr(lt + 4, "-->");
			if (!end)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: expected '-->' closing the comment, "
						    "got the end of the file", x->path, x->line);
			for (char *c = lt; c < end; c++)
				if (*c == '\n')
					x->line++;
			p = end + 3;
			continue;
		}
		if (lt[1] == '?' || lt[1] == '!') {
			char *end = strchr(lt, '>');
			if (!end)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: expected '>' closing '<%c', got the "
						    "end of the file", x->path, x->line, lt[1]);
			for (char *c = lt; c < end; c++)
				if (*c == '\n')
					x->line++;
			p = end + 1;
			continue;
		}
		*lt = '\0';	/* terminates the text */
		p = lt + 1;
		break;
	}
	memset(tag, 0, sizeof(*tag));
	tag->line = x->line;
	if (*p == '/') {
		tag->closing = 1;
		p++;
	}
	if (!isalpha((unsigned char)*p) && *p != '_')
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: expected a tag name after '<', got '%.10s'",
				    x->path, x->line, p);
	tag->name = p;
	while (isalnum((unsigned char)*p) || *p == '-' || *p == '_' || *p == '.' || *p == ':')
		p++;
	for (;;) {
		char *name, q;
		int had_space = 0;
		while (isspace((unsigned char)*p)) {
			if (*p == '\n')
				x->line++;
			*p++ = '\0';
			had_space = 1;
		}
		if (*p == '>') {
			*p++ = '\0';
			break;
		}
		if (p[0] == '/' && p[1] == '>') {
			*p = '\0';
			p += 2;
			tag->empty = 1;
			break;
		}
		if (!*p)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: expected '>' closing <%s>, got the end of "
					    "the file", x->path, tag->line, tag->name);
		if (!had_space || tag->closing)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: expected an attribute, '>' or '/>' in <%s%s>, "
					    "got '%c'", x->path, x->line, tag->closing ? "/" : "",
					    tag->name, *p);
		name = p;
		while (isalnum((unsigned char)*p) || *p == '-' || *p == '_' || *p == '.' || *p == ':')
			p++;
		if (p == name)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: expected an attribute name in <%s>, got '%c'",
					    x->path, x->line, tag->name, *p);
		{
			char *eq = p;
			while (isspace((unsigned char)*p)) {
				if (*p == '\n')
					x->line++;
				p++;
			}
			if (*p != '=')
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: expected '=' after attribute '%.*s' in "
						    "<%s>", x->path, x->line, (int)(eq - name), name,
						    tag->name);
			*eq = '\0';
			p++;
		}
		while (isspace((unsigned char)*p)) {
			if (*p == '\n')
				x->line++;
			p++;
		}
		q = *p;
		if (q != '"' && q != '\'')
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: expected a quoted value for attribute '%s' "
					    "in <%s>", x->path, x->line, name, tag->name);
		{
			char *v = ++p, *end = strchr(v, q);
			if (!end)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: expected the closing %c of attribute "
						    "'%s', got the end of the file", x->path, x->line,
						    q, name);
			for (char *c = v; c < end; c++) {
				if (*c == '\n')
					x->line++;
				if (*c == '<')
					return ad_error_set(err, AD_ERR_FORMAT,
							    "%s:%zu: expected no '<' inside "
							    "attribute '%s'", x->path, x->line, name);
			}
			*end = '\0';
			p = end + 1;
			if (xml_unescape(v) != 0)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: expected an XML entity (&amp; &lt; "
						    "...) in attribute '%s', got a bare '&'",
						    x->path, x->line, name);
			if (tag->n_attrs == AD_ARRAY_SIZE(tag->attrs))
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s:%zu: more than %zu attributes in <%s>",
						    x->path, x->line, AD_ARRAY_SIZE(tag->attrs),
						    tag->name);
			tag->attrs[tag->n_attrs].name = name;
			tag->attrs[tag->n_attrs].value = v;
			tag->n_attrs++;
		}
	}
	x->p = p;
	return 1;
}

static const char *xml_attr(const struct xml_tag *t, const char *name)
{
	for (size_t i = 0; i < t->n_attrs; i++)
		if (strcasecmp(t->attrs[i].name, name) == 0)
			return t->attrs[i].value;
	return NULL;
}

/* A required numeric attribute >= 0. */
static int rse_number(const char *path, const struct xml_tag *t, const char *name,
		      int required, double *out, struct ad_error *err)
{
	const char *v = xml_attr(t, name);

	if (!v) {
		if (!required)
			return 0;
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: expected attribute %s=\"...\" in <%s>", path,
				    t->line, name, t->name);
	}
	if (ad_parse_double(v, out) != 0 || *out < 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: attribute %s of <%s>: expected a number >= 0, "
				    "got '%s'", path, t->line, name, t->name, v);
	return 0;
}

/* RockSim delays "6,10,14" or "1000" (plugged) -> RASP "6-10-14" / "P". */
static void rse_delays_to_rasp(const char *v, char *out, size_t size)
{
	char tmp[64], *save = NULL, *tok;
	size_t len = 0;
	int plugged = 0;

	out[0] = '\0';
	ad_strlcpy(tmp, v, sizeof(tmp));
	for (tok = strtok_r(tmp, ",- \t", &save); tok; tok = strtok_r(NULL, ",- \t", &save)) {
		double d;
		if (strcasecmp(tok, "P") == 0 ||
		    (ad_parse_double(tok, &d) == 0 && d >= RSE_PLUGGED_MIN)) {
			plugged = 1;
			continue;
		}
		len += (size_t)snprintf(out + len, len < size ? size - len : 0, "%s%s",
					len ? "-" : "", tok);
	}
	if (!out[0])
		ad_strlcpy(out, plugged ? "P" : "", size);
}

int motor_read_rse(const char *path, size_t index, struct motor_curve *out,
		   size_t *count, struct ad_error *err)
{
	struct xml_scan x;
	struct xml_tag tag;
	struct pts pts;
	struct motor_curve cur;
	char *buf = NULL, *text;
	const char *stack[16];
	size_t depth = 0, n_motors = 0;
	int rc, in_engine = 0, in_comments = 0, found = 0;

	memset(&pts, 0, sizeof(pts));
	motor_curve_init(out);
	motor_curve_init(&cur);
	rc = slurp(path, &buf, err);
	if (rc)
		return rc;
	x.path = path;
	x.p = buf;
	x.line = 1;
	for (;;) {
		rc = xml_next(&x, &tag, &text, err);
		if (rc < 0)
			goto cleanup;
		if (rc == 0)
			break;
		rc = 0;
		if (in_comments && strcasecmp(tag.name, "comments") == 0 && tag.closing) {
			char *c = ad_strtrim(text);
			if (xml_unescape(c) != 0) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected an XML entity in <comments>, "
						  "got a bare '&'", path, tag.line);
				goto cleanup;
			}
			ad_strlcpy(cur.comment, c, sizeof(cur.comment));
			in_comments = 0;
		}
		if (tag.closing) {
			if (depth == 0 || strcasecmp(stack[depth - 1], tag.name) != 0) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected </%s>, got </%s>", path, tag.line,
						  depth ? stack[depth - 1] : "(nothing open)",
						  tag.name);
				goto cleanup;
			}
			depth--;
			if (strcasecmp(tag.name, "engine") == 0) {
				if (pts.n == 0) {
					rc = ad_error_set(err, AD_ERR_FORMAT,
							  "%s:%zu: expected <eng-data> points in "
							  "engine '%s', got none", path, tag.line,
							  cur.name);
					goto cleanup;
				}
				if (pts.f[pts.n - 1] != 0.0)
					ad_warn(err, "%s:%zu: engine '%s' does not end with a "
						"zero-thrust point", path, tag.line, cur.name);
				if (n_motors == index) {
					/* the explicit (0,0) start is implied in motor_curve */
					if (pts.t[0] == 0 && pts.f[0] == 0) {
						memmove(pts.t, pts.t + 1, (pts.n - 1) * sizeof(double));
						memmove(pts.f, pts.f + 1, (pts.n - 1) * sizeof(double));
						memmove(pts.m, pts.m + 1, (pts.n - 1) * sizeof(double));
						memmove(pts.cg, pts.cg + 1, (pts.n - 1) * sizeof(double));
						pts.n--;
					}
					*out = cur;
					pts_give(&pts, out, 1);
					found = 1;
				}
				pts_free(&pts);
				n_motors++;
				in_engine = 0;
			}
			continue;
		}
		if (strcasecmp(tag.name, "engine") == 0) {
			const char *v;
			double kg;
			if (in_engine) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected </engine> before a new <engine>",
						  path, tag.line);
				goto cleanup;
			}
			motor_curve_init(&cur);
			v = xml_attr(&tag, "code");
			if (!v || !*v) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected attribute code=\"...\" (the "
						  "motor's designation) in <engine>", path, tag.line);
				goto cleanup;
			}
			ad_strlcpy(cur.name, v, sizeof(cur.name));
			v = xml_attr(&tag, "mfg");
			ad_strlcpy(cur.manufacturer, v ? v : "", sizeof(cur.manufacturer));
			v = xml_attr(&tag, "Type");
			ad_strlcpy(cur.type, v ? v : "", sizeof(cur.type));
			v = xml_attr(&tag, "delays");
			rse_delays_to_rasp(v ? v : "", cur.delays, sizeof(cur.delays));
			if ((rc = rse_number(path, &tag, "dia", 1, &cur.diameter_mm, err)) ||
			    (rc = rse_number(path, &tag, "len", 1, &cur.length_mm, err)))
				goto cleanup;
			kg = 0;
			if ((rc = rse_number(path, &tag, "propWt", 1, &kg, err)))
				goto cleanup;
			cur.prop_mass_kg = kg / 1000.0;
			kg = 0;
			if ((rc = rse_number(path, &tag, "initWt", 1, &kg, err)))
				goto cleanup;
			cur.total_mass_kg = kg / 1000.0;
			if (cur.prop_mass_kg > cur.total_mass_kg) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected propWt <= initWt, got %g g > %g g",
						  path, tag.line, cur.prop_mass_kg * 1000,
						  cur.total_mass_kg * 1000);
				goto cleanup;
			}
			in_engine = 1;
		} else if (strcasecmp(tag.name, "eng-data") == 0) {
			double t = 0, f = 0, m = NAN, cg = NAN;
			if (!in_engine) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected <eng-data> inside <engine>",
						  path, tag.line);
				goto cleanup;
			}
			if ((rc = rse_number(path, &tag, "t", 1, &t, err)) ||
			    (rc = rse_number(path, &tag, "f", 1, &f, err)) ||
			    (rc = rse_number(path, &tag, "m", 0, &m, err)) ||
			    (rc = rse_number(path, &tag, "cg", 0, &cg, err)))
				goto cleanup;
			if (pts.n > 0 && t <= pts.t[pts.n - 1]) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected t greater than %g s (times must "
						  "strictly increase), got %g", path, tag.line,
						  pts.t[pts.n - 1], t);
				goto cleanup;
			}
			if (pts_push(&pts, t, f, m, cg) != 0) {
				rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
				goto cleanup;
			}
		} else if (strcasecmp(tag.name, "comments") == 0 && !tag.empty) {
			in_comments = 1;
		}
		if (!tag.empty) {
			if (depth == AD_ARRAY_SIZE(stack)) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: elements nested deeper than %zu", path,
						  tag.line, AD_ARRAY_SIZE(stack));
				goto cleanup;
			}
			stack[depth++] = tag.name;
		}
	}
	if (depth > 0) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:%zu: expected </%s>, got the end of the file", path,
				  x.line, stack[depth - 1]);
		goto cleanup;
	}
	if (n_motors == 0) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:%zu: expected an <engine> element with <eng-data> points, "
				  "got none", path, x.line);
		goto cleanup;
	}
	if (!found) {
		rc = ad_error_set(err, AD_ERR_NOTFOUND,
				  "%s: holds %zu engine%s, no engine number %zu", path,
				  n_motors, n_motors == 1 ? "" : "s", index + 1);
		goto cleanup;
	}
	if (count)
		*count = n_motors;
cleanup:
	pts_free(&pts);
	free(buf);
	if (rc) {
		motor_curve_free(out);
		motor_curve_init(out);
	}
	return rc;
}

int motor_read(const char *path, size_t index, struct motor_curve *out,
	       size_t *count, struct ad_error *err)
{
	const char *dot = strrchr(path, '.');

	if (dot && strcasecmp(dot, ".rse") == 0)
		return motor_read_rse(path, index, out, count, err);
	if (dot && strcasecmp(dot, ".eng") == 0)
		return motor_read_eng(path, index, out, count, err);
	motor_curve_init(out);
	return ad_error_set(err, AD_ERR_ARG,
			    "%s: expected a motor file ending in .eng or .rse", path);
}

/* ---- writers ---------------------------------------------------------- */

/* Fixed notation with at most decimals digits, trailing zeros trimmed. */
static void fmt_fixed(char *buf, size_t size, double v, int decimals)
{
	char *dot;

	snprintf(buf, size, "%.*f", decimals, v);
	dot = strchr(buf, '.');
	if (dot) {
		char *end = buf + strlen(buf) - 1;
		while (end > dot && *end == '0')
			*end-- = '\0';
		if (end == dot)
			*end = '\0';
	}
	if (strcmp(buf, "-0") == 0)
		strcpy(buf, "0");
}

static int has_space(const char *s)
{
	for (; *s; s++)
		if (isspace((unsigned char)*s))
			return 1;
	return 0;
}

/*
 * The header checks both writers share: each missing field names the
 * `aerodaq thrust` option that supplies it.
 */
static int check_header(const char *path, const struct motor_curve *m,
			struct ad_error *err)
{
	if (!m->name[0] || has_space(m->name))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the motor name: give --name (one word, e.g. "
				    "'I65W')", path, m->name[0] ? "no spaces allowed in" : "missing");
	if (!(m->diameter_mm > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the motor diameter: give --diameter-mm", path);
	if (!(m->length_mm > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the motor length: give --length-mm", path);
	if (!m->delays[0])
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the delays: give --delays (e.g. 5-10-15, 0, "
				    "or P for plugged)", path);
	if (!delays_valid(m->delays))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: --delays: expected a dash-separated list of whole "
				    "seconds or P, got '%s'", path, m->delays);
	if (!(m->prop_mass_kg > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the propellant mass: give --prop-mass (kg)", path);
	if (!(m->total_mass_kg > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the loaded motor mass: give --total-mass (kg)",
				    path);
	if (m->prop_mass_kg > m->total_mass_kg)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: --prop-mass %g kg exceeds --total-mass %g kg", path,
				    m->prop_mass_kg, m->total_mass_kg);
	if (!m->manufacturer[0] || has_space(m->manufacturer))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the manufacturer: give --mfr (one word, e.g. "
				    "'AT' or a club name)", path,
				    m->manufacturer[0] ? "no spaces allowed in" : "missing");
	return 0;
}

/*
 * Checks the points and chooses the number of decimals for the times so
 * that the printed times still strictly increase. first is the index of
 * the first point to write (a leading t = 0 point is the implied origin).
 */
static int check_points(const char *path, const struct motor_curve *m, size_t *first,
			int *t_decimals, struct ad_error *err)
{
	size_t i0 = 0;
	int dec;

	if (m->n > 0 && m->t_s[0] == 0) {
		if (m->f_n[0] != 0)
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: the curve has a thrust of %g N at t = 0; the "
					    "(0,0) point is implied", path, m->f_n[0]);
		i0 = 1;
	}
	if (m->n < i0 + 2)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: a thrust curve needs at least 2 points after t = 0",
				    path);
	for (size_t i = i0; i < m->n; i++) {
		if (!isfinite(m->t_s[i]) || !isfinite(m->f_n[i]) || m->f_n[i] < 0 ||
		    m->t_s[i] <= 0 || (i > i0 && m->t_s[i] <= m->t_s[i - 1]))
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: point %zu (%g s, %g N): expected increasing "
					    "times > 0 and thrust >= 0", path, i + 1, m->t_s[i],
					    m->f_n[i]);
		if (i + 1 < m->n && m->f_n[i] <= 0)
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: point %zu at %g s has zero thrust before the end "
					    "of the curve", path, i + 1, m->t_s[i]);
	}
	if (m->f_n[m->n - 1] != 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: the last point (%g s) must have zero thrust, got %g N",
				    path, m->t_s[m->n - 1], m->f_n[m->n - 1]);
	for (dec = 3; dec <= 9; dec++) {
		char a[64], b[64];
		int ok = 1;
		fmt_fixed(a, sizeof(a), m->t_s[i0], dec);
		if (strtod(a, NULL) <= 0)
			ok = 0;
		for (size_t i = i0 + 1; ok && i < m->n; i++) {
			fmt_fixed(b, sizeof(b), m->t_s[i], dec);
			if (strtod(b, NULL) <= strtod(a, NULL))
				ok = 0;
			memcpy(a, b, sizeof(a));
		}
		if (ok)
			break;
	}
	if (dec > 9)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: points closer than 1 ns cannot be written", path);
	*first = i0;
	*t_decimals = dec;
	return 0;
}

/* Thrust printed with 3 decimals (mN); an interior point that would
 * print as 0 is written as 0.001 so that no zero appears before the end. */
static void fmt_thrust(char *buf, size_t size, double f, int last)
{
	if (!last && f < 0.0005)
		f = 0.001;
	fmt_fixed(buf, size, f, 3);
}

static int write_close(FILE *f, const char *path, struct ad_error *err)
{
	int bad = ferror(f);

	if (fclose(f) != 0 || bad)
		return ad_error_set(err, AD_ERR_IO, "%s: write failed: %s", path,
				    strerror(errno));
	return 0;
}

int motor_write_eng(const char *path, const struct motor_curve *m,
		    struct ad_error *err)
{
	char d[32], l[32], pm[32], tm[32];
	size_t i0;
	int dec, rc;
	FILE *f;

	if ((rc = check_header(path, m, err)) || (rc = check_points(path, m, &i0, &dec, err)))
		return rc;
	f = fopen(path, "w");
	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: cannot write: %s", path,
				    strerror(errno));
	/* comment lines: every line of m->comment, prefixed "; " */
	for (const char *c = m->comment; *c;) {
		const char *nl = strchr(c, '\n');
		int len = nl ? (int)(nl - c) : (int)strlen(c);
		fprintf(f, "; %.*s\n", len, c);
		c += len + (nl ? 1 : 0);
	}
	fmt_fixed(d, sizeof(d), m->diameter_mm, 3);
	fmt_fixed(l, sizeof(l), m->length_mm, 3);
	fmt_fixed(pm, sizeof(pm), m->prop_mass_kg, 6);
	fmt_fixed(tm, sizeof(tm), m->total_mass_kg, 6);
	fprintf(f, "%s %s %s %s %s %s %s\n", m->name, d, l, m->delays, pm, tm,
		m->manufacturer);
	for (size_t i = i0; i < m->n; i++) {
		char t[64], th[64];
		fmt_fixed(t, sizeof(t), m->t_s[i], dec);
		fmt_thrust(th, sizeof(th), m->f_n[i], i + 1 == m->n);
		fprintf(f, "%s %s\n", t, th);
	}
	fputs(";\n", f);
	return write_close(f, path, err);
}

/* Writes s with &, <, >, " and ' escaped; control characters but \n, \t dropped. */
static void xml_escaped(FILE *f, const char *s)
{
	for (; *s; s++) {
		switch (*s) {
		case '&': fputs("&amp;", f); break;
		case '<': fputs("&lt;", f); break;
		case '>': fputs("&gt;", f); break;
		case '"': fputs("&quot;", f); break;
		case '\'': fputs("&apos;", f); break;
		default:
			if ((unsigned char)*s >= 0x20 || *s == '\n' || *s == '\t')
				fputc(*s, f);
		}
	}
}

/* RASP delays "5-10-15" -> RockSim "5,10,15"; "P" -> "1000". */
static void rasp_delays_to_rse(const char *d, char *out, size_t size)
{
	if (strcasecmp(d, "P") == 0) {
		snprintf(out, size, "%d", RSE_PLUGGED_DELAY);
		return;
	}
	ad_strlcpy(out, d, size);
	for (char *c = out; *c; c++)
		if (*c == '-')
			*c = ',';
}

/*
 * RockSim .rse. Header values come from the curve itself with the
 * definitions of thrust.h (5 % burn window, average = window impulse /
 * burn time). m is the propellant left at t, falling from propWt to 0 in
 * proportion to the impulse delivered so far (the usual assumption of
 * a constant effective exhaust velocity); cg, unknown from a static test,
 * is put at half the motor's length (OpenRocket's assumption for .eng).
 */
int motor_write_rse(const char *path, const struct motor_curve *m,
		    const struct motor_stats *st, struct ad_error *err)
{
	char s1[64], s2[64], s3[64], delays[64];
	double total, peak, burn, avg, isp, cum = 0;
	double *tt = NULL, *ff = NULL;
	size_t i0, n;
	int dec, rc;
	FILE *f;

	if ((rc = check_header(path, m, err)) || (rc = check_points(path, m, &i0, &dec, err)))
		return rc;
	if (!(st->peak_thrust_n > 0) || !(st->burn_time_s > 0))
		return ad_error_set(err, AD_ERR_RANGE, "%s: the curve has no thrust", path);
	/* curve with its explicit origin, for the remaining-mass column */
	n = m->n - i0 + 1;
	tt = malloc(n * sizeof(double));
	ff = malloc(n * sizeof(double));
	if (!tt || !ff) {
		free(tt);
		free(ff);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	tt[0] = ff[0] = 0;
	memcpy(tt + 1, m->t_s + i0, (n - 1) * sizeof(double));
	memcpy(ff + 1, m->f_n + i0, (n - 1) * sizeof(double));
	total = st->total_impulse_ns;
	peak = st->peak_thrust_n;
	burn = st->burn_time_s;
	avg = st->average_thrust_n;
	isp = total / (m->prop_mass_kg * AD_G0);
	f = fopen(path, "w");
	if (!f) {
		free(tt);
		free(ff);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot write: %s", path,
				    strerror(errno));
	}
	fputs("<engine-database>\n <engine-list>\n  <engine mfg=\"", f);
	xml_escaped(f, m->manufacturer);
	fputs("\" code=\"", f);
	xml_escaped(f, m->name);
	fputc('"', f);
	if (m->type[0]) {
		fputs(" Type=\"", f);
		xml_escaped(f, m->type);
		fputc('"', f);
	}
	fmt_fixed(s1, sizeof(s1), m->diameter_mm, 3);
	fmt_fixed(s2, sizeof(s2), m->length_mm, 3);
	fprintf(f, " dia=\"%s\" len=\"%s\"", s1, s2);
	fmt_fixed(s1, sizeof(s1), m->total_mass_kg * 1000, 3);
	fmt_fixed(s2, sizeof(s2), m->prop_mass_kg * 1000, 3);
	rasp_delays_to_rse(m->delays, delays, sizeof(delays));
	fprintf(f, " initWt=\"%s\" propWt=\"%s\" delays=\"%s\"", s1, s2, delays);
	fputs(" auto-calc-mass=\"1\" auto-calc-cg=\"1\"", f);
	fmt_fixed(s1, sizeof(s1), avg, 3);
	fmt_fixed(s2, sizeof(s2), peak, 3);
	fprintf(f, " avgThrust=\"%s\" peakThrust=\"%s\" throatDia=\"0.\" exitDia=\"0.\"", s1, s2);
	fmt_fixed(s1, sizeof(s1), total, 3);
	fmt_fixed(s2, sizeof(s2), burn, 4);
	fmt_fixed(s3, sizeof(s3), 100.0 * m->prop_mass_kg / m->total_mass_kg, 3);
	fprintf(f, " Itot=\"%s\" burn-time=\"%s\" massFrac=\"%s\"", s1, s2, s3);
	fmt_fixed(s1, sizeof(s1), isp, 2);
	fprintf(f, " Isp=\"%s\" tDiv=\"10\" tStep=\"-1.\" tFix=\"1\" FDiv=\"10\" "
		   "FStep=\"-1.\" FFix=\"1\" mDiv=\"10\" mStep=\"-1.\" mFix=\"1\" "
		   "cgDiv=\"10\" cgStep=\"-1.\" cgFix=\"1\">\n", s1);
	fputs("   <comments>", f);
	xml_escaped(f, m->comment);
	fputs("</comments>\n   <data>\n", f);
	fmt_fixed(s1, sizeof(s1), m->prop_mass_kg * 1000, 3);
	fmt_fixed(s3, sizeof(s3), m->length_mm / 2, 3);
	fprintf(f, "    <eng-data t=\"0\" f=\"0\" m=\"%s\" cg=\"%s\"/>\n", s1, s3);
	for (size_t i = 1; i < n; i++) {
		double rem;
		char th[64];
		cum += 0.5 * (ff[i] + ff[i - 1]) * (tt[i] - tt[i - 1]);
		rem = m->prop_mass_kg * 1000 * (1.0 - (total > 0 ? cum / total : 1.0));
		if (i + 1 == n || rem < 0)
			rem = 0;
		fmt_fixed(s1, sizeof(s1), tt[i], dec);
		fmt_thrust(th, sizeof(th), ff[i], i + 1 == n);
		fmt_fixed(s2, sizeof(s2), rem, 3);
		fprintf(f, "    <eng-data t=\"%s\" f=\"%s\" m=\"%s\" cg=\"%s\"/>\n", s1, th,
			s2, s3);
	}
	fputs("   </data>\n  </engine>\n </engine-list>\n</engine-database>\n", f);
	free(tt);
	free(ff);
	return write_close(f, path, err);
}
