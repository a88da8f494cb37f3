/*
 * store_import_tcdb.c - the thrustcurve-db JSON (the npm package of
 * ThrustCurve.org's data, docs/database.md) read with cJSON into an
 * import plan. A malformed file is refused with its line; a curve that
 * the .eng reader would refuse (common/format/motor.h) is left out with
 * a warning naming the motor, and the motor is kept.
 */
#include "analysis/db/store_import_int.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "common/log.h"
#include "common/util.h"

/* Largest JSON accepted, bytes: ThrustCurve's whole database is about 4 MB. */
#define TCDB_FILE_MAX (256u << 20)

/* The whole file, NUL-terminated, refusing one larger than TCDB_FILE_MAX. */
static int read_whole(const char *path, char **buf, size_t *len, struct ad_error *err)
{
	FILE *f = fopen(path, "rb");
	size_t cap = 1 << 16, n = 0, got;
	char *b = NULL;

	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	do {
		if (n + 1 >= cap || !b) {
			char *nb;
			cap = b ? 2 * cap : cap;
			if (cap > TCDB_FILE_MAX + 1) {
				free(b);
				fclose(f);
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s: larger than %u bytes: not a thrustcurve-db file",
						    path, TCDB_FILE_MAX);
			}
			if (!(nb = realloc(b, cap))) {
				free(b);
				fclose(f);
				return ad_error_set(err, AD_ERR_NOMEM, "%s: out of memory", path);
			}
			b = nb;
		}
		got = fread(b + n, 1, cap - n - 1, f);
		n += got;
	} while (got > 0);
	if (ferror(f)) {
		free(b);
		fclose(f);
		return ad_error_set(err, AD_ERR_IO, "%s: read error", path);
	}
	fclose(f);
	b[n] = '\0';
	*buf = b;
	*len = n;
	return 0;
}

static size_t line_of(const char *buf, size_t off)
{
	size_t line = 1;

	for (size_t i = 0; i < off && buf[i]; i++)
		line += buf[i] == '\n';
	return line;
}

/* "6,8,10" (ThrustCurve) -> "6-8-10" (RASP header). */
static void delays_to_rasp(const char *in, char *out, size_t size)
{
	ad_strlcpy(out, in, size);
	for (char *p = out; *p; p++)
		if (*p == ',')
			*p = '-';
}

/*
 * Line numbers of the top-level array elements, so that a bad element
 * can be reported with its line (cJSON gives only a parse-error pointer).
 */
static size_t *element_lines(const char *buf, size_t len, size_t *n)
{
	size_t *off = NULL, cap = 0, cnt = 0, line = 1;
	int depth = 0, in_str = 0;

	for (size_t i = 0; i < len; i++) {
		char c = buf[i];
		if (c == '\n')
			line++;
		if (in_str) {
			if (c == '\\')
				i++;
			else if (c == '"')
				in_str = 0;
			continue;
		}
		if (c == '"') {
			in_str = 1;
		} else if (c == '[' || c == '{') {
			if (depth == 1) {
				if (cnt == cap) {
					size_t nc = cap ? cap * 2 : 1024;
					size_t *p = realloc(off, nc * sizeof *p);
					if (!p) {
						free(off);
						return NULL;
					}
					off = p;
					cap = nc;
				}
				off[cnt++] = line;
			}
			depth++;
		} else if (c == ']' || c == '}') {
			depth--;
		}
	}
	*n = cnt;
	return off;
}

struct tc_ctx {
	const char *path;
	size_t line;
	size_t index;
	const char *name;
	struct ad_error *err;
};

static int tc_bad(struct tc_ctx *c, const char *key, const char *expected)
{
	return ad_error_set(c->err, AD_ERR_FORMAT,
			    "%s:%zu: motor %zu (%s): '%s': expected %s; nothing imported", c->path,
			    c->line, c->index + 1, c->name, key, expected);
}

/* Optional string member into buf; absent or null leaves buf empty. */
static int tc_str(struct tc_ctx *c, const cJSON *o, const char *key, char *buf, size_t size,
		  int required)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

	buf[0] = '\0';
	if (!v || cJSON_IsNull(v))
		return required ? tc_bad(c, key, "a string (required)") : 0;
	if (!cJSON_IsString(v) || !v->valuestring)
		return tc_bad(c, key, "a string");
	if (ad_strlcpy(buf, v->valuestring, size) >= size)
		return tc_bad(c, key, "a shorter string");
	return 0;
}

/* Optional non-negative number times factor; absent or null: NAN. */
static int tc_num(struct tc_ctx *c, const cJSON *o, const char *key, double factor,
		  double *out)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

	*out = NAN;
	if (!v || cJSON_IsNull(v))
		return 0;
	if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || v->valuedouble < 0)
		return tc_bad(c, key, "a non-negative number");
	*out = v->valuedouble * factor;
	return 0;
}

/* The samples as a curve; only their shape ([number, number] pairs) is checked here. */
static int tc_samples(struct tc_ctx *c, const cJSON *o, struct motor_curve *curve)
{
	const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, "samples");
	const cJSON *pt;
	size_t n = 0, cap;

	if (!s || cJSON_IsNull(s))
		return 0;
	if (!cJSON_IsArray(s))
		return tc_bad(c, "samples", "an array of [time, thrust] pairs");
	cap = (size_t)cJSON_GetArraySize(s);
	if (cap == 0)
		return 0;
	curve->t_s = malloc(cap * sizeof(double));
	curve->f_n = malloc(cap * sizeof(double));
	if (!curve->t_s || !curve->f_n)
		return ad_error_set(c->err, AD_ERR_NOMEM, "out of memory");
	cJSON_ArrayForEach(pt, s)
	{
		const cJSON *t = cJSON_GetArrayItem(pt, 0), *f = cJSON_GetArrayItem(pt, 1);
		if (!cJSON_IsArray(pt) || cJSON_GetArraySize(pt) != 2 || !cJSON_IsNumber(t) ||
		    !cJSON_IsNumber(f) || !isfinite(t->valuedouble) || !isfinite(f->valuedouble))
			return tc_bad(c, "samples", "[time, thrust] pairs of finite numbers");
		/* The (0,0) point is implied in a curve (motor.h); drop it. */
		if (t->valuedouble == 0 && f->valuedouble == 0)
			continue;
		curve->t_s[n] = t->valuedouble;
		curve->f_n[n] = f->valuedouble;
		n++;
	}
	curve->n = n;
	return 0;
}

static int tc_strings(struct tc_ctx *c, const cJSON *o, struct store_motor *m)
{
	char buf[64];
	int rc;

	if ((rc = tc_str(c, o, "manufacturerAbbrev", m->manufacturer_abbrev,
			 sizeof m->manufacturer_abbrev, 0)) < 0 ||
	    (rc = tc_str(c, o, "commonName", m->common_name, sizeof m->common_name, 0)) < 0 ||
	    (rc = tc_str(c, o, "impulseClass", m->impulse_class, sizeof m->impulse_class, 0)) < 0 ||
	    (rc = tc_str(c, o, "delays", buf, sizeof buf, 0)) < 0 ||
	    (rc = tc_str(c, o, "type", m->type, sizeof m->type, 0)) < 0 ||
	    (rc = tc_str(c, o, "certOrg", m->cert_org, sizeof m->cert_org, 0)) < 0 ||
	    (rc = tc_str(c, o, "caseInfo", m->case_info, sizeof m->case_info, 0)) < 0 ||
	    (rc = tc_str(c, o, "propInfo", m->prop_info, sizeof m->prop_info, 0)) < 0 ||
	    (rc = tc_str(c, o, "motorId", m->tc_motor_id, sizeof m->tc_motor_id, 0)) < 0)
		return rc;
	delays_to_rasp(buf, m->delays, sizeof m->delays);
	return 0;
}

static int tc_numbers(struct tc_ctx *c, const cJSON *o, struct store_motor *m)
{
	int rc;

	if ((rc = tc_num(c, o, "diameter", 1, &m->diameter_mm)) < 0 ||
	    (rc = tc_num(c, o, "length", 1, &m->length_mm)) < 0 ||
	    (rc = tc_num(c, o, "propWeightG", 1e-3, &m->prop_mass_kg)) < 0 ||
	    (rc = tc_num(c, o, "totalWeightG", 1e-3, &m->total_mass_kg)) < 0 ||
	    (rc = tc_num(c, o, "avgThrustN", 1, &m->average_thrust_n)) < 0 ||
	    (rc = tc_num(c, o, "maxThrustN", 1, &m->peak_thrust_n)) < 0 ||
	    (rc = tc_num(c, o, "totImpulseNs", 1, &m->total_impulse_ns)) < 0 ||
	    (rc = tc_num(c, o, "burnTimeS", 1, &m->burn_time_s)) < 0 ||
	    (rc = tc_num(c, o, "isp", 1, &m->isp_s)) < 0)
		return rc;
	/* ThrustCurve has a few records whose masses contradict each other: neither is kept */
	if (m->prop_mass_kg > m->total_mass_kg) {
		ad_warn(c->err, "%s:%zu: motor %zu (%s): propellant mass %g kg exceeds the total "
				"mass %g kg; both left unknown",
			c->path, c->line, c->index + 1, c->name, m->prop_mass_kg, m->total_mass_kg);
		m->prop_mass_kg = m->total_mass_kg = NAN;
	}
	return 0;
}

/* One element of the array into a motor record and its curve. */
static int tc_motor(struct tc_ctx *c, const cJSON *o, struct store_motor *m,
		    struct motor_curve *curve)
{
	struct ad_error e2 = AD_ERROR_INIT(NULL);
	int rc;

	if (!cJSON_IsObject(o))
		return tc_bad(c, "(element)", "an object");
	if ((rc = tc_str(c, o, "manufacturer", m->manufacturer, sizeof m->manufacturer, 1)) < 0 ||
	    (rc = tc_str(c, o, "designation", m->designation, sizeof m->designation, 1)) < 0)
		return rc;
	c->name = m->designation;
	if ((rc = tc_strings(c, o, m)) < 0 || (rc = tc_numbers(c, o, m)) < 0)
		return rc;
	/* ThrustCurve lists uncertified motors with certOrg "Uncertified"/"Unknown". */
	ad_strlcpy(m->source,
		   m->cert_org[0] && strcmp(m->cert_org, "Uncertified") && strcmp(m->cert_org, "Unknown")
			   ? "cert"
			   : "mfr",
		   sizeof m->source);
	snprintf(m->note, sizeof m->note, "ThrustCurve.org data (npm thrustcurve-db)");
	if (store_record_validate(STORE_REC_MOTOR, m, &e2) < 0)
		return ad_error_set(c->err, AD_ERR_FORMAT, "%s:%zu: motor %zu (%s): %s; nothing imported",
				    c->path, c->line, c->index + 1, c->name, e2.msg);
	ad_strlcpy(curve->name, m->designation, sizeof curve->name);
	return tc_samples(c, o, curve);
}

/* A curve the .eng reader would refuse is left out, with a warning naming the motor. */
static void tc_curve_rules(struct tc_ctx *c, const struct store_motor *m,
			   struct motor_curve *curve, struct import_plan *p)
{
	struct ad_error e2 = AD_ERROR_INIT(NULL);

	if (curve->n == 0 || store_curve_check(curve, &e2) == 0)
		return;
	ad_warn(c->err, "%s:%zu: motor %zu (%s %s): its curve is not imported: %s", c->path,
		c->line, c->index + 1, m->manufacturer, m->designation, e2.msg);
	motor_curve_free(curve);
	motor_curve_init(curve);
	p->curves_refused++;
}

static int tc_parse_error(const char *path, const char *buf, size_t len, struct ad_error *err)
{
	const char *at = cJSON_GetErrorPtr();
	int inside = at && at >= buf && at <= buf + len;

	return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: malformed JSON near '%.20s'; nothing imported",
			    path, line_of(buf, inside ? (size_t)(at - buf) : 0), inside ? at : "");
}

int import_read_tcdb(const char *path, struct import_plan *p, struct ad_error *err)
{
	char *buf = NULL, *json;
	size_t len = 0, n_off = 0, *off = NULL, i = 0;
	cJSON *root = NULL;
	const cJSON *el;
	int rc;

	if ((rc = read_whole(path, &buf, &len, err)) < 0)
		return rc;
	/* a byte order mark is allowed before the text (RFC 8259, 8.1: may be ignored) */
	json = strncmp(buf, IMPORT_UTF8_BOM, 3) == 0 ? buf + 3 : buf;
	if (!(root = cJSON_ParseWithLength(json, len - (size_t)(json - buf)))) {
		rc = tc_parse_error(path, buf, len, err);
		goto done;
	}
	if (!cJSON_IsArray(root)) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:1: expected the thrustcurve-db array of motors; nothing imported",
				  path);
		goto done;
	}
	off = element_lines(buf, len, &n_off);
	cJSON_ArrayForEach(el, root)
	{
		struct tc_ctx c = { path, off && i < n_off ? off[i] : 1, i, "?", err };
		struct import_item *it = import_plan_add(p, ITEM_MOTOR, c.line);
		if (!it) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto done;
		}
		if ((rc = tc_motor(&c, el, &it->u.motor.m, &it->u.motor.curve)) < 0)
			goto done;
		tc_curve_rules(&c, &it->u.motor.m, &it->u.motor.curve, p);
		i++;
	}
	rc = 0;
done:
	if (rc < 0)
		import_plan_free(p);
	cJSON_Delete(root);
	free(off);
	free(buf);
	return rc;
}
