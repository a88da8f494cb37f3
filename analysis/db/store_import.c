/*
 * store_import.c - the file formats `aerodaq db import` reads, turned
 * into store records: the thrustcurve-db JSON (cJSON), RASP .eng and
 * RockSim .rse (analysis/motor.h), and aerodaq records files (the INI
 * of fixtures/db/, docs/database.md). store_import() in store.c runs
 * each of these inside one transaction, so a malformed file adds
 * nothing; errors name the file and line.
 */
#include "analysis/db/store.h"
#include "analysis/db/store_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "common/format/motor.h"
#include "common/log.h"
#include "common/util.h"

/* ---- helpers --------------------------------------------------------- */

static int read_whole(const char *path, char **buf, size_t *len, struct ad_error *err)
{
	FILE *f = fopen(path, "rb");
	long sz;

	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	if (fseek(f, 0, SEEK_END) != 0 || (sz = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
		fclose(f);
		return ad_error_set(err, AD_ERR_IO, "%s: cannot size the file", path);
	}
	*buf = malloc((size_t)sz + 1);
	if (!*buf) {
		fclose(f);
		return ad_error_set(err, AD_ERR_NOMEM, "%s: out of memory", path);
	}
	*len = fread(*buf, 1, (size_t)sz, f);
	fclose(f);
	if (*len != (size_t)sz) {
		free(*buf);
		return ad_error_set(err, AD_ERR_IO, "%s: read error", path);
	}
	(*buf)[*len] = '\0';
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

/* ---- thrustcurve-db JSON -------------------------------------------- */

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

/* Optional positive number times factor; absent or null: NAN. */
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
		    !cJSON_IsNumber(f) || t->valuedouble < 0 || !isfinite(f->valuedouble))
			return tc_bad(c, "samples", "[time >= 0, thrust] number pairs");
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

/* One element of the array into a motor record and its curve. */
static int tc_motor(struct tc_ctx *c, const cJSON *o, struct store_motor *m,
		    struct motor_curve *curve)
{
	char buf[64];
	int rc;

	store_motor_init(m);
	if (!cJSON_IsObject(o))
		return tc_bad(c, "(element)", "an object");
	if ((rc = tc_str(c, o, "manufacturer", m->manufacturer, sizeof m->manufacturer, 1)) < 0 ||
	    (rc = tc_str(c, o, "designation", m->designation, sizeof m->designation, 1)) < 0)
		return rc;
	c->name = m->designation;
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
	if (m->type[0] && strcmp(m->type, "SU") && strcmp(m->type, "reload") &&
	    strcmp(m->type, "hybrid"))
		return tc_bad(c, "type", "SU, reload or hybrid");
	/* ThrustCurve lists uncertified motors with certOrg "Uncertified"/"Unknown". */
	ad_strlcpy(m->source,
		   m->cert_org[0] && strcmp(m->cert_org, "Uncertified") && strcmp(m->cert_org, "Unknown")
			   ? "cert"
			   : "mfr",
		   sizeof m->source);
	snprintf(m->note, sizeof m->note, "ThrustCurve.org data (npm thrustcurve-db)");
	ad_strlcpy(curve->name, m->designation, sizeof curve->name);
	return tc_samples(c, o, curve);
}

int store_import_tcdb(struct store *st, const char *path, const char *sha256,
		      int64_t file_id, struct store_import_result *res,
		      struct ad_error *err)
{
	char *buf = NULL;
	size_t len = 0, n_off = 0, *off = NULL, i = 0;
	cJSON *root = NULL;
	const cJSON *el;
	int rc;

	if ((rc = read_whole(path, &buf, &len, err)) < 0)
		return rc;
	root = cJSON_ParseWithLength(buf, len);
	if (!root) {
		const char *at = cJSON_GetErrorPtr();
		size_t o = at && at >= buf && at <= buf + len ? (size_t)(at - buf) : 0;
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s:%zu: malformed JSON near '%.20s'; nothing imported", path,
				  line_of(buf, o), at && at >= buf && at <= buf + len ? at : "");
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
		struct store_motor m;
		struct motor_curve curve;
		struct tc_ctx c = { path, off && i < n_off ? off[i] : 1, i, "?", err };

		motor_curve_init(&curve);
		rc = tc_motor(&c, el, &m, &curve);
		if (rc == 0)
			rc = store_put_motor(st, &m, curve.n ? &curve : NULL, "thrustcurve-db", path,
					     sha256, file_id, res, NULL, NULL, err);
		motor_curve_free(&curve);
		if (rc < 0) {
			if (rc != AD_ERR_FORMAT)
				ad_error_prefix(err, "%s:%zu: motor %zu", path, c.line, i + 1);
			goto done;
		}
		i++;
	}
	rc = 0;
done:
	cJSON_Delete(root);
	free(off);
	free(buf);
	return rc;
}

/* ---- RASP .eng and RockSim .rse ------------------------------------- */

int store_import_motor_file(struct store *st, const char *path, const char *sha256,
			    int64_t file_id, int rse, struct store_import_result *res,
			    struct ad_error *err)
{
	struct motor_list all;
	int rc;

	/* every motor in one pass, not a re-parse of the file per motor */
	rc = rse ? motor_read_rse_all(path, &all, err) : motor_read_eng_all(path, &all, err);
	if (rc < 0)
		return rc;
	for (size_t i = 0; i < all.n && rc == 0; i++) {
		struct motor_curve curve = all.m[i];
		struct store_motor m;
		struct store_curve stats;
		const char *full;

		store_motor_init(&m);
		full = store_manufacturer_alias(curve.manufacturer);
		ad_strlcpy(m.manufacturer, full ? full : curve.manufacturer, sizeof m.manufacturer);
		ad_strlcpy(m.manufacturer_abbrev, curve.manufacturer, sizeof m.manufacturer_abbrev);
		ad_strlcpy(m.designation, curve.name, sizeof m.designation);
		store_common_name(curve.name, m.common_name, sizeof m.common_name);
		store_curve_stats(curve.t_s, curve.f_n, curve.n, &stats);
		ad_strlcpy(m.impulse_class, stats.impulse_class, sizeof m.impulse_class);
		m.diameter_mm = curve.diameter_mm > 0 ? curve.diameter_mm : NAN;
		m.length_mm = curve.length_mm > 0 ? curve.length_mm : NAN;
		ad_strlcpy(m.delays, curve.delays, sizeof m.delays);
		m.prop_mass_kg = curve.prop_mass_kg > 0 ? curve.prop_mass_kg : NAN;
		m.total_mass_kg = curve.total_mass_kg > 0 ? curve.total_mass_kg : NAN;
		ad_strlcpy(m.source, store_import_source(st), sizeof m.source);
		ad_strlcpy(m.note, curve.comment, sizeof m.note);
		rc = store_put_motor(st, &m, &curve, rse ? "RockSim" : "RASP", path, sha256, file_id,
				     res, NULL, NULL, err);
	}
	motor_list_free(&all);
	return rc;
}

/* ---- aerodaq records files (INI) ------------------------------------ */

enum rec_section { SEC_NONE, SEC_VEHICLE, SEC_MOTOR, SEC_FLIGHT };

struct rec_state {
	struct store *st;
	const char *path;
	int64_t file_id;
	struct store_import_result *res;
	enum rec_section sec;
	size_t sec_line;
	struct store_vehicle v;
	struct store_motor m;
	struct store_flight f;
	char original[256];	/* non-SI values as written, for the note */
};

static void append_note(char *note, size_t size, const char *text)
{
	size_t len = strlen(note);

	if (!*text)
		return;
	snprintf(note + len, size - len, "%s%s", len ? "; " : "", text);
}

/* Writes the record of the section that just ended. */
static int rec_flush(struct rec_state *s, struct ad_error *err)
{
	char orig[300];
	int rc = 0;

	if (s->original[0])
		snprintf(orig, sizeof orig, "original: %s", s->original);
	else
		orig[0] = '\0';
	switch (s->sec) {
	case SEC_NONE:
		return 0;
	case SEC_VEHICLE: {
		struct store_vehicle old;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		if (!s->v.name[0])
			return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: [vehicle] without name =",
					    s->path, s->sec_line);
		append_note(s->v.note, sizeof s->v.note, orig);
		if (store_find_vehicle(s->st, s->v.name, &old, &e2) == 0)
			return 0;	/* kept as stored: the file does not overwrite */
		rc = store_add_vehicle(s->st, &s->v, &s->v.id, err);
		if (rc == 0)
			rc = store_set_import_file(s->st, "vehicles", s->v.id, s->file_id, err);
		if (rc == 0)
			s->res->vehicles_added++;
		break;
	}
	case SEC_MOTOR:
		if (!s->m.manufacturer[0] || !s->m.designation[0])
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: [motor] needs manufacturer = and designation =",
					    s->path, s->sec_line);
		if (!s->m.source[0])
			ad_strlcpy(s->m.source, "user", sizeof s->m.source);
		if (!s->m.common_name[0])
			store_common_name(s->m.designation, s->m.common_name,
					  sizeof s->m.common_name);
		/* The class is the common name's letter part ("I65" -> "I", "1/2A3" -> "1/2A"). */
		if (!s->m.impulse_class[0] && s->m.common_name[0]) {
			size_t k = strcspn(s->m.common_name, "0123456789");
			if (strncmp(s->m.common_name, "1/", 2) == 0)
				k = 3 + strcspn(s->m.common_name + 3, "0123456789");
			if (k > 0 && k < sizeof s->m.impulse_class && s->m.common_name[k])
				memcpy(s->m.impulse_class, s->m.common_name, k),
					s->m.impulse_class[k] = '\0';
		}
		append_note(s->m.note, sizeof s->m.note, orig);
		rc = store_put_motor(s->st, &s->m, NULL, "", s->path, "", s->file_id, s->res, NULL,
				     NULL, err);
		break;
	case SEC_FLIGHT: {
		struct store_vehicle veh;
		int exists = 0;
		if (!s->f.vehicle_name[0] || !s->f.motor_name[0])
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: [flight] needs vehicle = and motor =", s->path,
					    s->sec_line);
		rc = store_find_vehicle(s->st, s->f.vehicle_name, &veh, err);
		if (rc < 0) {
			ad_error_prefix(err, "%s:%zu: [flight]", s->path, s->sec_line);
			return AD_ERR_FORMAT;
		}
		s->f.vehicle_id = veh.id;
		append_note(s->f.note, sizeof s->f.note, orig);
		rc = store_flight_exists(s->st, &s->f, &exists, err);
		if (rc == 0 && !exists) {
			rc = store_add_flight(s->st, &s->f, &s->f.id, err);
			if (rc == 0)
				rc = store_set_import_file(s->st, "flights", s->f.id, s->file_id, err);
			if (rc == 0)
				s->res->flights_added++;
		}
		break;
	}
	}
	if (rc < 0)
		ad_error_prefix(err, "%s:%zu", s->path, s->sec_line);
	return rc;
}

static int rec_section(struct rec_state *s, const char *name, size_t line, struct ad_error *err)
{
	int rc = rec_flush(s, err);

	if (rc < 0)
		return rc;
	s->original[0] = '\0';
	s->sec_line = line;
	if (strcmp(name, "vehicle") == 0) {
		s->sec = SEC_VEHICLE;
		store_vehicle_init(&s->v);
	} else if (strcmp(name, "motor") == 0) {
		s->sec = SEC_MOTOR;
		store_motor_init(&s->m);
	} else if (strcmp(name, "flight") == 0) {
		s->sec = SEC_FLIGHT;
		store_flight_init(&s->f);
	} else {
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: expected [vehicle], [motor] or [flight], got '[%s]'",
				    s->path, line, name);
	}
	return 0;
}

static int rec_key(struct rec_state *s, const char *key, const char *value, size_t line,
		   struct ad_error *err)
{
	static const enum store_record_kind kinds[] = { 0, STORE_REC_VEHICLE, STORE_REC_MOTOR,
							STORE_REC_FLIGHT };
	void *rec = s->sec == SEC_VEHICLE ? (void *)&s->v
		    : s->sec == SEC_MOTOR ? (void *)&s->m
					  : (void *)&s->f;
	int converted = 0, rc;

	if (s->sec == SEC_NONE)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: '%s' before any [vehicle], [motor] or [flight] section",
				    s->path, line, key);
	rc = store_record_set(kinds[s->sec], rec, key, value, &converted, err);
	if (rc < 0) {
		ad_error_prefix(err, "%s:%zu", s->path, line);
		/* a bad key or value is a malformed file, whatever the reason */
		if (err)
			err->code = AD_ERR_FORMAT;
		return AD_ERR_FORMAT;
	}
	if (converted) {
		size_t len = strlen(s->original);
		snprintf(s->original + len, sizeof s->original - len, "%s%s %s", len ? ", " : "",
			 key, value);
	}
	return 0;
}

int store_import_records(struct store *st, const char *path, int64_t file_id,
			 struct store_import_result *res, struct ad_error *err)
{
	struct rec_state *s;
	char line[4096];
	size_t lineno = 0;
	FILE *f;
	int rc = 0;

	if (!(f = fopen(path, "r")))
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	s = calloc(1, sizeof *s);
	if (!s) {
		fclose(f);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	s->st = st;
	s->path = path;
	s->file_id = file_id;
	s->res = res;
	while (rc == 0 && fgets(line, sizeof line, f)) {
		char *p, *eq;
		lineno++;
		if (!strchr(line, '\n') && !feof(f)) {
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: line longer than %zu characters",
					  path, lineno, sizeof line - 2);
			break;
		}
		p = ad_strtrim(line);
		if (!*p || *p == '#' || *p == ';')
			continue;
		if (*p == '[') {
			char *close = strchr(p, ']');
			if (!close || close[1]) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: expected '[section]', got '%s'", path,
						  lineno, p);
				break;
			}
			*close = '\0';
			rc = rec_section(s, ad_strtrim(p + 1), lineno, err);
			continue;
		}
		eq = strchr(p, '=');
		if (!eq) {
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: expected 'key = value', got '%s'",
					  path, lineno, p);
			break;
		}
		*eq = '\0';
		rc = rec_key(s, ad_strtrim(p), ad_strtrim(eq + 1), lineno, err);
	}
	if (rc == 0 && ferror(f))
		rc = ad_error_set(err, AD_ERR_IO, "%s: read error", path);
	if (rc == 0)
		rc = rec_flush(s, err);
	if (rc == 0 && lineno == 0)
		rc = ad_error_set(err, AD_ERR_FORMAT, "%s:1: empty records file", path);
	fclose(f);
	free(s);
	return rc;
}
