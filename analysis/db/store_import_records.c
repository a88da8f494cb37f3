/*
 * store_import_records.c - aerodaq records files (the INI of fixtures/db/,
 * docs/database.md): [vehicle], [motor] and [flight] sections of
 * `key = value` lines whose keys are the field table's (store_fields.c),
 * into an import plan. Every error names the file and line: a key given
 * twice in a section (in any of its spellings), a value the field refuses,
 * a section without what it needs.
 */
#include "analysis/db/store_import_int.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* Longest line of a records file. */
#define REC_LINE_MAX 4096
/* Keys one section may set. */
#define REC_KEYS_MAX 64

enum rec_section { SEC_NONE, SEC_VEHICLE, SEC_MOTOR, SEC_FLIGHT };

static const enum store_record_kind rec_kind[] = { STORE_REC_VEHICLE, STORE_REC_VEHICLE,
						   STORE_REC_MOTOR, STORE_REC_FLIGHT };

struct rec_state {
	const char *path;
	struct import_plan *p;
	enum rec_section sec;
	size_t sec_line;
	size_t item;			/* index of the section's item in the plan */
	char original[256];		/* non-SI values as written, for the note */
	struct {
		long member;
		size_t line;
	} seen[REC_KEYS_MAX];		/* keys of this section so far */
	size_t n_seen;
};

static void append_note(char *note, size_t size, const char *original)
{
	size_t len = strlen(note);

	if (*original)
		snprintf(note + len, size - len, "%soriginal: %s", len ? "; " : "", original);
}

/* The motor's defaults that the file may leave out: source, common name, class. */
static void motor_defaults(struct store_motor *m)
{
	if (!m->source[0])
		ad_strlcpy(m->source, "user", sizeof m->source);
	if (!m->common_name[0])
		store_common_name(m->designation, m->common_name, sizeof m->common_name);
	if (!m->impulse_class[0] && m->common_name[0])
		store_class_of_common_name(m->common_name, m->impulse_class, sizeof m->impulse_class);
}

/* Checks the record of the section that just ended. */
static int rec_flush(struct rec_state *s, struct ad_error *err)
{
	struct ad_error e2 = AD_ERROR_INIT(NULL);
	struct import_item *it;
	const void *rec = NULL;

	if (s->sec == SEC_NONE)
		return 0;
	it = &s->p->items[s->item];
	switch (s->sec) {
	case SEC_NONE:
		return 0;
	case SEC_VEHICLE:
		if (!it->u.v.name[0])
			return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: [vehicle] without name =",
					    s->path, s->sec_line);
		append_note(it->u.v.note, sizeof it->u.v.note, s->original);
		rec = &it->u.v;
		break;
	case SEC_MOTOR:
		if (!it->u.motor.m.manufacturer[0] || !it->u.motor.m.designation[0])
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: [motor] needs manufacturer = and designation =",
					    s->path, s->sec_line);
		motor_defaults(&it->u.motor.m);
		append_note(it->u.motor.m.note, sizeof it->u.motor.m.note, s->original);
		rec = &it->u.motor.m;
		break;
	case SEC_FLIGHT:
		if (!it->u.f.vehicle_name[0] || !it->u.f.motor_name[0])
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: [flight] needs vehicle = and motor =", s->path,
					    s->sec_line);
		append_note(it->u.f.note, sizeof it->u.f.note, s->original);
		rec = &it->u.f;
		break;
	}
	if (store_record_validate(rec_kind[s->sec], rec, &e2) < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: %s", s->path, s->sec_line, e2.msg);
	return 0;
}

static int rec_section(struct rec_state *s, const char *name, size_t line, struct ad_error *err)
{
	static const char *const names[] = { "", "vehicle", "motor", "flight" };
	static const enum import_item_kind items[] = { ITEM_VEHICLE, ITEM_VEHICLE, ITEM_MOTOR,
						       ITEM_FLIGHT };
	enum rec_section sec = SEC_NONE;
	int rc = rec_flush(s, err);

	if (rc < 0)
		return rc;
	for (int k = SEC_VEHICLE; k <= SEC_FLIGHT; k++)
		if (strcmp(name, names[k]) == 0)
			sec = (enum rec_section)k;
	if (sec == SEC_NONE)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: expected [vehicle], [motor] or [flight], got '[%s]'",
				    s->path, line, name);
	if (!import_plan_add(s->p, items[sec], line))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	s->sec = sec;
	s->sec_line = line;
	s->item = s->p->n - 1;
	s->original[0] = '\0';
	s->n_seen = 0;
	return 0;
}

/* A key given twice in one section, in any of its spellings, is refused. */
static int rec_once(struct rec_state *s, const char *key, size_t line, struct ad_error *err)
{
	long member = store_record_member(rec_kind[s->sec], key);

	if (member < 0)
		return 0;	/* unknown: store_record_set says so */
	for (size_t i = 0; i < s->n_seen; i++)
		if (s->seen[i].member == member)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: '%s' sets what line %zu already set in this "
					    "section; give each value once",
					    s->path, line, key, s->seen[i].line);
	if (s->n_seen == REC_KEYS_MAX)
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: more than %d keys in one section",
				    s->path, line, REC_KEYS_MAX);
	s->seen[s->n_seen].member = member;
	s->seen[s->n_seen++].line = line;
	return 0;
}

static int rec_key(struct rec_state *s, const char *key, const char *value, size_t line,
		   struct ad_error *err)
{
	struct import_item *it;
	struct ad_error e2 = AD_ERROR_INIT(NULL);
	void *rec;
	int converted = 0, rc;

	if (s->sec == SEC_NONE)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s:%zu: '%s' before any [vehicle], [motor] or [flight] section",
				    s->path, line, key);
	if ((rc = rec_once(s, key, line, err)) < 0)
		return rc;
	it = &s->p->items[s->item];
	rec = s->sec == SEC_VEHICLE ? (void *)&it->u.v
	      : s->sec == SEC_MOTOR ? (void *)&it->u.motor.m
				    : (void *)&it->u.f;
	/* a bad key or value is a malformed file, whatever the reason */
	if (store_record_set(rec_kind[s->sec], rec, key, value, &converted, &e2) < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: %s", s->path, line, e2.msg);
	if (converted) {
		size_t len = strlen(s->original);
		snprintf(s->original + len, sizeof s->original - len, "%s%s %s", len ? ", " : "",
			 key, value);
	}
	return 0;
}

/* One line (without its newline); blank lines and # or ; comments are skipped. */
static int rec_line(struct rec_state *s, char *line, size_t lineno, struct ad_error *err)
{
	char *p = ad_strtrim(line), *eq, *close;

	if (!*p || *p == '#' || *p == ';')
		return 0;
	if (*p == '[') {
		close = strchr(p, ']');
		if (!close || close[1])
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: expected '[section]', got '%s'", s->path, lineno,
					    p);
		*close = '\0';
		return rec_section(s, ad_strtrim(p + 1), lineno, err);
	}
	if (!(eq = strchr(p, '=')))
		return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: expected 'key = value', got '%s'",
				    s->path, lineno, p);
	*eq = '\0';
	return rec_key(s, ad_strtrim(p), ad_strtrim(eq + 1), lineno, err);
}

int import_read_records(const char *path, struct import_plan *p, struct ad_error *err)
{
	struct rec_state *s;
	char line[REC_LINE_MAX];
	size_t lineno = 0;
	FILE *f;
	int rc = 0;

	if (!(f = fopen(path, "r")))
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	if (!(s = calloc(1, sizeof *s))) {
		fclose(f);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	s->path = path;
	s->p = p;
	while (rc == 0 && fgets(line, sizeof line, f)) {
		char *text = line;
		lineno++;
		if (!strchr(line, '\n') && !feof(f)) {
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: line longer than %zu characters",
					  path, lineno, sizeof line - 2);
			break;
		}
		/* a byte order mark before the first line is not part of it */
		if (lineno == 1 && strncmp(text, IMPORT_UTF8_BOM, 3) == 0)
			text += 3;
		rc = rec_line(s, text, lineno, err);
	}
	if (rc == 0 && ferror(f))
		rc = ad_error_set(err, AD_ERR_IO, "%s: read error", path);
	if (rc == 0)
		rc = rec_flush(s, err);
	if (rc == 0 && p->n == 0)
		rc = ad_error_set(err, AD_ERR_FORMAT, "%s:1: no [vehicle], [motor] or [flight] section",
				  path);
	fclose(f);
	free(s);
	if (rc < 0)
		import_plan_free(p);
	return rc;
}
