/*
 * motor_rse.c - the RockSim .rse reader, on expat (libexpat, the XML
 * parser Debian ships): expat handles what an XML reader must -- the
 * predefined and character entities, the document's declared encoding
 * (UTF-8, UTF-16, ISO-8859-1, US-ASCII built in; windows-1252, which
 * RockSim on Windows writes, added here), and every kind of malformed
 * input, with the line of the fault. What is left here is RockSim's
 * schema (<engine> attributes, <eng-data> points, <comments>) and the
 * rules OpenRocket's RockSim loader applies (docs/export.md).
 *
 * An entity declaration (<!ENTITY ...>) is refused: a motor file has no
 * use for one, and an entity that expands to entities is how a few
 * hundred bytes of XML become gigabytes (expat's own amplification limit
 * stays as a second guard).
 */
#include "common/format/motor.h"
#include "common/format/motor_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <expat.h>

#include "common/infile.h"
#include "common/log.h"
#include "common/util.h"

/* Elements nested deeper than this are not a motor file. */
#define RSE_MAX_DEPTH 32
#define RSE_NAME_MAX 64

struct rse_reader {
	XML_Parser p;
	const char *path;
	struct ad_error *err;
	int rc;				/* first failure, 0 while all is well */
	char stack[RSE_MAX_DEPTH][RSE_NAME_MAX];
	size_t depth;
	int in_engine, in_comments;
	size_t engine_line;
	struct motor_curve cur;
	struct motor_pts pts;
	char text[sizeof(((struct motor_curve *)0)->comment)];	/* <comments> so far */
	size_t text_len;
	struct motor_list *out;
};

static size_t line_now(const struct rse_reader *r)
{
	return (size_t)XML_GetCurrentLineNumber(r->p);
}

static void rse_fail(struct rse_reader *r, int code, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Records the first failure as "PATH:LINE: ..." and stops the parser. */
static void rse_fail(struct rse_reader *r, int code, const char *fmt, ...)
{
	char msg[768];
	va_list ap;

	if (r->rc)
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	r->rc = ad_error_set(r->err, code, "%s:%zu: %s", r->path, line_now(r), msg);
	XML_StopParser(r->p, XML_FALSE);
}

static const char *attr(const char **atts, const char *name)
{
	for (size_t i = 0; atts[i]; i += 2)
		if (strcasecmp(atts[i], name) == 0)
			return atts[i + 1];
	return NULL;
}

/* A numeric attribute in [0, max]; absent: required fails, else *out untouched. */
static int rse_number(struct rse_reader *r, const char *elem, const char **atts,
		      const char *name, int required, double max, double *out)
{
	const char *v = attr(atts, name);

	if (!v) {
		if (required)
			rse_fail(r, AD_ERR_FORMAT, "expected attribute %s=\"...\" in <%s>", name, elem);
		return required ? -1 : 0;
	}
	if (ad_parse_double(v, out) != 0 || !motor_in_range(*out, max)) {
		rse_fail(r, AD_ERR_FORMAT,
			 "attribute %s of <%s>: expected a number >= 0 (at most %g), got '%s'", name,
			 elem, max, v);
		return -1;
	}
	return 0;
}

/* <engine code= mfg= Type= dia= len= initWt= propWt= delays= ...> */
static void rse_engine(struct rse_reader *r, const char **atts)
{
	const char *v;
	double g = 0;

	if (r->in_engine) {
		rse_fail(r, AD_ERR_FORMAT, "expected </engine> before a new <engine>");
		return;
	}
	motor_curve_init(&r->cur);
	r->in_engine = 1;
	r->engine_line = line_now(r);
	if (!(v = attr(atts, "code")) || !*v) {
		rse_fail(r, AD_ERR_FORMAT,
			 "expected attribute code=\"...\" (the motor's designation) in <engine>");
		return;
	}
	ad_strlcpy(r->cur.name, v, sizeof(r->cur.name));
	v = attr(atts, "mfg");
	ad_strlcpy(r->cur.manufacturer, v ? v : "", sizeof(r->cur.manufacturer));
	if ((v = attr(atts, "Type")) && *v) {
		const char *t = motor_type_name(v);
		if (t)
			ad_strlcpy(r->cur.type, t, sizeof(r->cur.type));
		else
			ad_warn(r->err, "%s:%zu: Type \"%s\" is none of single-use, reloadable, "
				"hybrid: read as unknown", r->path, line_now(r), v);
	}
	v = attr(atts, "delays");
	motor_delays_from_rse(v ? v : "", r->cur.delays, sizeof(r->cur.delays));
	if (rse_number(r, "engine", atts, "dia", 1, MOTOR_MAX_DIAMETER_MM, &r->cur.diameter_mm) ||
	    rse_number(r, "engine", atts, "len", 1, MOTOR_MAX_LENGTH_MM, &r->cur.length_mm) ||
	    rse_number(r, "engine", atts, "propWt", 1, MOTOR_MAX_MASS_KG * 1e3, &g))
		return;
	r->cur.prop_mass_kg = g / 1000.0;
	if (rse_number(r, "engine", atts, "initWt", 1, MOTOR_MAX_MASS_KG * 1e3, &g))
		return;
	r->cur.total_mass_kg = g / 1000.0;
	if (r->cur.prop_mass_kg > r->cur.total_mass_kg)
		rse_fail(r, AD_ERR_FORMAT, "expected propWt <= initWt, got %g g > %g g",
			 r->cur.prop_mass_kg * 1000, r->cur.total_mass_kg * 1000);
}

/* <eng-data t= f= m= cg=/> */
static void rse_point(struct rse_reader *r, const char **atts)
{
	const struct motor_pts *p = &r->pts;
	double t = 0, f = 0, m = NAN, cg = NAN;

	if (!r->in_engine) {
		rse_fail(r, AD_ERR_FORMAT, "expected <eng-data> inside <engine>");
		return;
	}
	if (rse_number(r, "eng-data", atts, "t", 1, MOTOR_MAX_TIME_S, &t) ||
	    rse_number(r, "eng-data", atts, "f", 1, MOTOR_MAX_THRUST_N, &f) ||
	    rse_number(r, "eng-data", atts, "m", 0, MOTOR_MAX_MASS_KG * 1e3, &m) ||
	    rse_number(r, "eng-data", atts, "cg", 0, MOTOR_MAX_LENGTH_MM, &cg))
		return;
	if (p->n > 0 && t <= p->t[p->n - 1]) {
		rse_fail(r, AD_ERR_FORMAT,
			 "expected t greater than %g s (times must strictly increase), got %g",
			 p->t[p->n - 1], t);
		return;
	}
	if (motor_pts_push(&r->pts, t, f, m, cg))
		rse_fail(r, AD_ERR_NOMEM, "out of memory");
}

/* </engine>: the motor is complete. */
static void rse_close_engine(struct rse_reader *r)
{
	struct motor_pts *p = &r->pts;

	r->in_engine = 0;
	if (p->n == 0) {
		rse_fail(r, AD_ERR_FORMAT, "expected <eng-data> points in engine '%s', got none",
			 r->cur.name);
		return;
	}
	if (p->f[p->n - 1] != 0.0)
		ad_warn(r->err, "%s:%zu: engine '%s' does not end with a zero-thrust point", r->path,
			line_now(r), r->cur.name);
	/* the explicit (0,0) start is implied in motor_curve */
	if (p->n > 1 && p->t[0] == 0 && p->f[0] == 0) {
		double *a[] = { p->t, p->f, p->m, p->cg };
		for (size_t k = 0; k < AD_ARRAY_SIZE(a); k++)
			memmove(a[k], a[k] + 1, (p->n - 1) * sizeof(double));
		p->n--;
	}
	motor_pts_give(p, &r->cur, 1);
	if (motor_list_push(r->out, &r->cur))
		rse_fail(r, AD_ERR_NOMEM, "out of memory");
}

static void XMLCALL on_start(void *user, const XML_Char *name, const XML_Char **atts)
{
	struct rse_reader *r = user;

	if (r->rc)
		return;
	if (r->depth == RSE_MAX_DEPTH) {
		rse_fail(r, AD_ERR_FORMAT, "elements nested deeper than %d", RSE_MAX_DEPTH);
		return;
	}
	ad_strlcpy(r->stack[r->depth++], name, RSE_NAME_MAX);
	if (strcasecmp(name, "engine") == 0)
		rse_engine(r, atts);
	else if (strcasecmp(name, "eng-data") == 0)
		rse_point(r, atts);
	else if (strcasecmp(name, "comments") == 0 && r->in_engine) {
		r->in_comments = 1;
		r->text_len = 0;
	}
}

static void XMLCALL on_end(void *user, const XML_Char *name)
{
	struct rse_reader *r = user;

	if (r->rc)
		return;
	if (r->depth)
		r->depth--;
	if (strcasecmp(name, "comments") == 0 && r->in_comments) {
		r->in_comments = 0;
		r->text[r->text_len] = '\0';
		ad_strlcpy(r->cur.comment, ad_strtrim(r->text), sizeof(r->cur.comment));
	} else if (strcasecmp(name, "engine") == 0 && r->in_engine) {
		rse_close_engine(r);
	}
}

static void XMLCALL on_text(void *user, const XML_Char *s, int len)
{
	struct rse_reader *r = user;
	size_t room = sizeof(r->text) - 1 - r->text_len;
	size_t n = (size_t)len < room ? (size_t)len : room;

	if (!r->in_comments || r->rc)
		return;
	memcpy(r->text + r->text_len, s, n);
	r->text_len += n;
}

static void XMLCALL on_entity_decl(void *user, const XML_Char *name, int is_param,
				   const XML_Char *value, int value_len, const XML_Char *base,
				   const XML_Char *system_id, const XML_Char *public_id,
				   const XML_Char *notation)
{
	(void)is_param, (void)value, (void)value_len, (void)base, (void)system_id,
		(void)public_id, (void)notation;
	rse_fail(user, AD_ERR_FORMAT,
		 "entity declaration <!ENTITY %s ...>: not accepted in a motor file", name);
}

/* windows-1252: RockSim is a Windows program. 0x80-0x9F differ from ISO-8859-1. */
static int XMLCALL on_unknown_encoding(void *data, const XML_Char *name, XML_Encoding *info)
{
	static const int c1[32] = {
		0x20AC, -1, 0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021,
		0x02C6, 0x2030, 0x0160, 0x2039, 0x0152, -1, 0x017D, -1,
		-1, 0x2018, 0x2019, 0x201C, 0x201D, 0x2022, 0x2013, 0x2014,
		0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, -1, 0x017E, 0x0178,
	};
	(void)data;
	if (strcasecmp(name, "windows-1252") != 0 && strcasecmp(name, "cp1252") != 0 &&
	    strcasecmp(name, "x-cp1252") != 0)
		return XML_STATUS_ERROR;
	for (int i = 0; i < 256; i++)
		info->map[i] = i >= 0x80 && i < 0xA0 ? c1[i - 0x80] : i;
	info->data = NULL;
	info->convert = NULL;
	info->release = NULL;
	return XML_STATUS_OK;
}

static int utf8_ok(const unsigned char *s, size_t n)
{
	for (size_t i = 0; i < n;) {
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
 * The encoding to impose: none when the file is UTF-8, starts with a
 * UTF-16 byte-order mark or declares one (expat honours the
 * declaration); ISO-8859-1 for undeclared 8-bit text (what RockSim and
 * hand editors leave), as the .eng reader does.
 */
static const char *imposed_encoding(const char *data, size_t n)
{
	const unsigned char *u = (const unsigned char *)data;
	const char *decl_end;

	if (utf8_ok(u, n) || (n >= 2 && ((u[0] == 0xFF && u[1] == 0xFE) ||
					 (u[0] == 0xFE && u[1] == 0xFF))))
		return NULL;
	if (n >= 5 && memcmp(data, "<?xml", 5) == 0 && (decl_end = memchr(data, '>', n)) &&
	    memmem(data, (size_t)(decl_end - data), "encoding", 8))
		return NULL;
	return "ISO-8859-1";
}

/* The message for an error expat found. */
static void expat_error(struct rse_reader *r)
{
	enum XML_Error e = XML_GetErrorCode(r->p);
	char extra[RSE_NAME_MAX + 32] = "";

	if (e == XML_ERROR_TAG_MISMATCH && r->depth)
		snprintf(extra, sizeof(extra), " (expected </%s>)", r->stack[r->depth - 1]);
	else if (e == XML_ERROR_NO_ELEMENTS && r->depth)
		snprintf(extra, sizeof(extra), " (expected </%s>)", r->stack[r->depth - 1]);
	r->rc = ad_error_set(r->err, AD_ERR_FORMAT, "%s:%lu: malformed XML: %s%s (column %lu)",
			     r->path, (unsigned long)XML_GetCurrentLineNumber(r->p),
			     XML_ErrorString(e), extra,
			     (unsigned long)XML_GetCurrentColumnNumber(r->p) + 1);
}

static int rse_parse(struct rse_reader *r, const char *data, size_t n)
{
	if (n > (size_t)INT32_MAX)
		return ad_error_set(r->err, AD_ERR_FORMAT, "%s: too large", r->path);
	r->p = XML_ParserCreate(imposed_encoding(data, n));
	if (!r->p)
		return ad_error_set(r->err, AD_ERR_NOMEM, "out of memory");
	XML_SetUserData(r->p, r);
	XML_SetElementHandler(r->p, on_start, on_end);
	XML_SetCharacterDataHandler(r->p, on_text);
	XML_SetEntityDeclHandler(r->p, on_entity_decl);
	XML_SetUnknownEncodingHandler(r->p, on_unknown_encoding, NULL);
	XML_SetParamEntityParsing(r->p, XML_PARAM_ENTITY_PARSING_NEVER);
	if (XML_Parse(r->p, data, (int)n, XML_TRUE) == XML_STATUS_ERROR && !r->rc)
		expat_error(r);
	if (!r->rc && r->out->n == 0)
		r->rc = ad_error_set(r->err, AD_ERR_FORMAT,
				     "%s:%lu: expected an <engine> element with <eng-data> points, got none",
				     r->path, (unsigned long)XML_GetCurrentLineNumber(r->p));
	XML_ParserFree(r->p);
	r->p = NULL;
	return r->rc;
}

int motor_read_rse_all(const char *path, struct motor_list *out, struct ad_error *err)
{
	struct rse_reader *r;
	struct ad_infile in;
	int rc;

	memset(out, 0, sizeof(*out));
	/* bytes as they are: expat decodes (a UTF-16 file holds NULs) */
	if ((rc = ad_infile_read(&in, path, MOTOR_FILE_MAX, AD_INFILE_STREAM_TEXT, err)))
		return rc;
	if (!(r = calloc(1, sizeof(*r)))) {
		ad_infile_free(&in);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	r->path = path;
	r->err = err;
	r->out = out;
	rc = rse_parse(r, in.data, in.len);
	motor_pts_free(&r->pts);
	motor_curve_free(&r->cur);
	free(r);
	ad_infile_free(&in);
	if (rc)
		motor_list_free(out);
	return rc;
}
