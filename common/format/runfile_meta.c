/*
 * runfile_meta.c - the run file's metadata keys as one table (redis'
 * config-table habit, as common/format/rig.c does for rig files): each
 * key's type, bounds and place in struct runfile_channel. The writer
 * (runfile_write_channel, runfile_meta) and the reader (table_read, via
 * runfile_meta_take) both go through it, so a key written is a key read
 * and a value the reader would refuse is never written. docs/runfile.md
 * lists the keys and their bounds.
 */
#include "common/format/runfile.h"
#include "common/format/runfile_int.h"

#include <ctype.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/grain.h"
#include "common/units.h"
#include "common/util.h"

/*
 * Bounds. A scan rate ten times the rig file's own limit (1e7 Hz: room
 * for a device that rounds the rate up) or below one scan in 1000 s is
 * not a recording aerodaq made: refusing it where it is read keeps every
 * later product (a day of pre-trigger at that rate, 8.6e12 scans; sample
 * counts) far inside the range of the integers they become. Durations up
 * to a day; counts up to 2^53 (exact in a double).
 */
#define META_RATE_MIN_HZ 1e-3
#define META_RATE_MAX_HZ 1e8
#define META_DURATION_MAX_S 86400.0
#define META_TIME_MAX_S 1e6
#define META_COUNT_MAX 9007199254740992.0
#define META_VALUE_MAX 1e12	/* device ranges, coefficients, thresholds */
/* The motor on the stand: the rig file's bounds of the same keys (common/format/rig.c). */
#define META_AMBIENT_MAX_PA 2e5
#define META_THROAT_MAX_MM 500.0
#define META_EXIT_MAX_MM 2000.0
#define META_PROP_MASS_MAX_KG 1e4

/*
 * K_STRING / K_COLUMN / K_ENUM: min = 1 means a value is required (not
 * empty); K_INT an int field, K_U32 a uint32_t/unsigned one; K_GRAIN a
 * grain in common/grain.h's form.
 */
enum key_type { K_STRING, K_COLUMN, K_ENUM, K_INT, K_U32, K_DOUBLE, K_COEFS, K_GRAIN };

struct meta_key {
	const char *key;
	enum key_type type;
	double min, max;
	unsigned have;		/* channel keys: the bit; run keys: 0 */
	size_t offset, size;	/* channel keys: the field; K_COEFS: size = max count */
	size_t count_offset;	/* K_COEFS: its size_t count */
	const char *const *values;	/* K_ENUM */
};

static const char *const aref_words[] = { "ground", "common", "diff", "other", NULL };
/* The rig file's [channel] role and pressure_reference (docs/custom-motors.md). */
static const char *const role_words[] = { "none", "chamber", NULL };
static const char *const reference_words[] = { "gauge", "absolute", NULL };

#define CH(f) offsetof(struct runfile_channel, f), sizeof(((struct runfile_channel *)0)->f), 0
#define CO(f, n) offsetof(struct runfile_channel, f), RUNFILE_##n##_MAX, \
		offsetof(struct runfile_channel, n_##f)

/* Run-level keys that hold numbers (the others are free text). */
static const struct meta_key run_keys[] = {
	{ "rate_hz", K_DOUBLE, META_RATE_MIN_HZ, META_RATE_MAX_HZ, 0, 0, 0, 0, NULL },
	{ "requested_rate_hz", K_DOUBLE, META_RATE_MIN_HZ, META_RATE_MAX_HZ, 0, 0, 0, 0, NULL },
	{ "pretrigger_s", K_DOUBLE, 0, META_DURATION_MAX_S, 0, 0, 0, 0, NULL },
	{ "tail_s", K_DOUBLE, 0, META_DURATION_MAX_S, 0, 0, 0, 0, NULL },
	{ "trigger_time_s", K_DOUBLE, -META_TIME_MAX_S, META_TIME_MAX_S, 0, 0, 0, 0, NULL },
	{ "trigger_threshold", K_DOUBLE, 0, META_VALUE_MAX, 0, 0, 0, 0, NULL },
	{ "pretrigger_scans", K_INT, 0, META_COUNT_MAX, 0, 0, 0, 0, NULL },
	{ "scans", K_INT, 0, META_COUNT_MAX, 0, 0, 0, 0, NULL },
	{ "vertical", K_INT, 0, 1, 0, 0, 0, 0, NULL },
	/* the site and the motor on the stand (the rig's ambient_pa and [motor]) */
	{ "ambient_pa", K_DOUBLE, 0, META_AMBIENT_MAX_PA, 0, 0, 0, 0, NULL },
	{ "motor.throat_mm", K_DOUBLE, 0, META_THROAT_MAX_MM, 0, 0, 0, 0, NULL },
	{ "motor.exit_mm", K_DOUBLE, 0, META_EXIT_MAX_MM, 0, 0, 0, 0, NULL },
	{ "motor.grain", K_GRAIN, 1, 0, 0, 0, 0, 0, NULL },
	{ "motor.prop_mass_kg", K_DOUBLE, 0, META_PROP_MASS_MAX_KG, 0, 0, 0, 0, NULL },
};

/* channel.NAME.KEY, in the order the writer writes them. */
static const struct meta_key channel_keys[] = {
	{ "quantity", K_STRING, 1, 0, RUNFILE_HAVE_QUANTITY, CH(quantity), NULL },
	{ "unit", K_STRING, 1, 0, RUNFILE_HAVE_UNIT, CH(unit), NULL },
	{ "column", K_COLUMN, 1, 0, RUNFILE_HAVE_COLUMN, CH(column), NULL },
	{ "raw_column", K_COLUMN, 1, 0, RUNFILE_HAVE_RAW_COLUMN, CH(raw_column), NULL },
	{ "subdevice", K_INT, -1, 255, RUNFILE_HAVE_SUBDEVICE, CH(subdevice), NULL },
	{ "channel", K_INT, 0, 255, RUNFILE_HAVE_CHANNEL, CH(channel), NULL },
	{ "range", K_INT, 0, 255, RUNFILE_HAVE_RANGE, CH(range), NULL },
	{ "aref", K_ENUM, 0, 0, RUNFILE_HAVE_AREF, CH(aref), aref_words },
	{ "maxdata", K_U32, 1, 4294967295.0, RUNFILE_HAVE_MAXDATA, CH(maxdata), NULL },
	{ "range_min", K_DOUBLE, -META_VALUE_MAX, META_VALUE_MAX, RUNFILE_HAVE_RANGE_MIN,
	  CH(range_min), NULL },
	{ "range_max", K_DOUBLE, -META_VALUE_MAX, META_VALUE_MAX, RUNFILE_HAVE_RANGE_MAX,
	  CH(range_max), NULL },
	{ "range_unit", K_STRING, 0, 0, RUNFILE_HAVE_RANGE_UNIT, CH(range_unit), NULL },
	{ "conversion_order", K_U32, 0, RUNFILE_CONV_MAX - 1, RUNFILE_HAVE_CONVERSION_ORDER,
	  CH(conversion_order), NULL },
	{ "conversion_origin", K_DOUBLE, -META_VALUE_MAX, META_VALUE_MAX,
	  RUNFILE_HAVE_CONVERSION_ORIGIN, CH(conversion_origin), NULL },
	{ "conversion_coef", K_COEFS, -META_VALUE_MAX, META_VALUE_MAX,
	  RUNFILE_HAVE_CONVERSION_COEF, CO(conversion_coef, CONV), NULL },
	{ "conv_source", K_STRING, 1, 0, RUNFILE_HAVE_CONV_SOURCE, CH(conv_source), NULL },
	{ "calibration", K_COEFS, -META_VALUE_MAX, META_VALUE_MAX, RUNFILE_HAVE_CALIBRATION,
	  CO(calibration, CAL), NULL },
	{ "cal_date", K_STRING, 1, 0, RUNFILE_HAVE_CAL_DATE, CH(cal_date), NULL },
	{ "cal_uncertainty", K_DOUBLE, 0, META_VALUE_MAX, RUNFILE_HAVE_CAL_UNCERTAINTY,
	  CH(cal_uncertainty), NULL },
	{ "role", K_ENUM, 1, 0, RUNFILE_HAVE_ROLE, CH(role), role_words },
	{ "pressure_reference", K_ENUM, 1, 0, RUNFILE_HAVE_PRESSURE_REFERENCE,
	  CH(pressure_reference), reference_words },
};

/* ---- keys ---------------------------------------------------------------- */

static const struct meta_key *find_key(const struct meta_key *tab, size_t n, const char *k)
{
	for (size_t i = 0; i < n; i++)
		if (strcmp(tab[i].key, k) == 0)
			return &tab[i];
	return NULL;
}

/* A channel name as the rig file allows it: letters, digits, '_', '-'. */
static int name_ok(const char *s, size_t n)
{
	if (n == 0 || n >= sizeof(((struct runfile_channel *)0)->name))
		return 0;
	for (size_t i = 0; i < n; i++)
		if (!isalnum((unsigned char)s[i]) && s[i] != '_' && s[i] != '-')
			return 0;
	return 1;
}

/*
 * Splits "channel.NAME.KEY" (KEY after the last '.'); *k is NULL when
 * key is not a channel key the table knows. Returns 0, or -1 when it is
 * one but NAME is not a valid channel name.
 */
static int channel_key(const char *key, char *name, size_t nsize, const struct meta_key **k)
{
	const char *dot;
	size_t len;

	*k = NULL;
	if (strncmp(key, "channel.", 8) != 0 || !(dot = strrchr(key + 8, '.')))
		return 0;
	if (!(*k = find_key(channel_keys, AD_ARRAY_SIZE(channel_keys), dot + 1)))
		return 0;
	len = (size_t)(dot - (key + 8));
	if (!name_ok(key + 8, len) || len >= nsize)
		return -1;
	memcpy(name, key + 8, len);
	name[len] = '\0';
	return 0;
}

/* ---- values -------------------------------------------------------------- */

static int column_ok(const char *s)
{
	return s[0] && !strpbrk(s, ",\t\r\n\"# ");
}

/*
 * Parses value as key k into base (a struct runfile_channel, or NULL for
 * a run key: only checked). Returns 0 or -1 with why.
 */
static int parse_value(const struct meta_key *k, const char *value, void *base, char *why,
		       size_t wsize)
{
	char *field = base ? (char *)base + k->offset : NULL;
	double d;
	long l;

	switch (k->type) {
	case K_GRAIN: {
		struct grain_bates g;
		if (grain_parse(value, &g, why, wsize) != 0)
			return -1;
		return 0;
	}
	case K_STRING:
	case K_COLUMN:
	case K_ENUM:
		if (k->min > 0 && !value[0]) {
			snprintf(why, wsize, "empty value");
			return -1;
		}
		if (k->type == K_ENUM) {
			size_t i, len = 0;
			for (i = 0; k->values[i] && strcmp(k->values[i], value) != 0; i++)
				;
			if (!k->values[i]) {
				len = (size_t)snprintf(why, wsize, "expected ");
				for (i = 0; k->values[i] && len < wsize; i++)
					len += (size_t)snprintf(why + len, wsize - len, "%s%s",
								i == 0 ? "" : k->values[i + 1] ? ", " : " or ",
								k->values[i]);
				if (len < wsize)
					snprintf(why + len, wsize - len, ", got '%s'", value);
				return -1;
			}
		}
		if (k->size && strlen(value) >= k->size) {
			snprintf(why, wsize, "'%.40s...' is too long (at most %zu characters)",
				 value, k->size - 1);
			return -1;
		}
		if (k->type == K_COLUMN && !column_ok(value)) {
			snprintf(why, wsize, "'%s' is not a column name (no commas, blanks, quotes or '#')",
				 value);
			return -1;
		}
		if (field)
			ad_strlcpy(field, value, k->size);
		return 0;
	case K_INT:
	case K_U32:
		if (ad_parse_long(value, &l) != 0 || (double)l < k->min || (double)l > k->max) {
			snprintf(why, wsize, "expected an integer %.0f .. %.0f, got '%s'", k->min,
				 k->max, value);
			return -1;
		}
		if (field && k->type == K_INT) {
			int iv = (int)l;
			memcpy(field, &iv, sizeof(iv));
		} else if (field) {
			uint32_t uv = (uint32_t)l;
			memcpy(field, &uv, sizeof(uv));
		}
		return 0;
	case K_DOUBLE:
		if (ad_parse_double(value, &d) != 0 || d < k->min || d > k->max) {
			snprintf(why, wsize, "expected a number %g .. %g, got '%s'", k->min, k->max,
				 value);
			return -1;
		}
		if (field)
			memcpy(field, &d, sizeof(d));
		return 0;
	case K_COEFS: {
		char buf[1024], *save = NULL, *tok;
		double c[RUNFILE_CAL_MAX > RUNFILE_CONV_MAX ? RUNFILE_CAL_MAX : RUNFILE_CONV_MAX];
		size_t n = 0;
		if (ad_strlcpy(buf, value, sizeof(buf)) >= sizeof(buf)) {
			snprintf(why, wsize, "too long");
			return -1;
		}
		for (tok = strtok_r(buf, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
			if (n == k->size || ad_parse_double(tok, &c[n]) != 0 || c[n] < k->min ||
			    c[n] > k->max) {
				snprintf(why, wsize,
					 "expected 1 to %zu numbers %g .. %g separated by blanks, got '%s'",
					 k->size, k->min, k->max, value);
				return -1;
			}
			n++;
		}
		if (n == 0) {
			snprintf(why, wsize, "expected 1 to %zu numbers, got none", k->size);
			return -1;
		}
		if (field) {
			memcpy(field, c, n * sizeof(double));
			memcpy((char *)base + k->count_offset, &n, sizeof(n));
		}
		return 0;
	}
	}
	return -1;
}

/* The shortest %g text that reads back as exactly x (15, 16 or 17 digits). */
static const char *exact_text(double x, char *buf, size_t size)
{
	for (int digits = 15; digits <= 17; digits++) {
		snprintf(buf, size, "%.*g", digits, x);
		if (strtod(buf, NULL) == x)
			break;
	}
	return buf;
}

/* The text of ch's value for k into buf. */
static void format_value(const struct meta_key *k, const struct runfile_channel *ch, char *buf,
			 size_t size)
{
	const char *field = (const char *)ch + k->offset;
	char num[40];

	buf[0] = '\0';
	switch (k->type) {
	case K_STRING:
	case K_COLUMN:
	case K_ENUM:
	case K_GRAIN:
		snprintf(buf, size, "%s", field);
		break;
	case K_INT:
	case K_U32:
		if (k->type == K_INT) {
			int iv;
			memcpy(&iv, field, sizeof(iv));
			snprintf(buf, size, "%d", iv);
		} else {
			uint32_t uv;
			memcpy(&uv, field, sizeof(uv));
			snprintf(buf, size, "%lu", (unsigned long)uv);
		}
		break;
	case K_DOUBLE: {
		double d;
		memcpy(&d, field, sizeof(d));
		snprintf(buf, size, "%s", exact_text(d, num, sizeof(num)));
		break;
	}
	case K_COEFS: {
		size_t n, len = 0;
		memcpy(&n, (const char *)ch + k->count_offset, sizeof(n));
		for (size_t i = 0; i < n && i < k->size && len < size; i++) {
			double d;
			memcpy(&d, field + i * sizeof(double), sizeof(d));
			len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? " " : "",
						exact_text(d, num, sizeof(num)));
		}
		break;
	}
	}
}

int runfile_meta_check(const char *key, const char *value, char *why, size_t why_size)
{
	const struct meta_key *k = find_key(run_keys, AD_ARRAY_SIZE(run_keys), key);
	struct runfile_channel scratch;
	char name[64];

	if (k)
		return parse_value(k, value, NULL, why, why_size) ? AD_ERR_RANGE : 0;
	if (channel_key(key, name, sizeof(name), &k) != 0) {
		snprintf(why, why_size, "a channel name has letters, digits, '_' and '-' only");
		return AD_ERR_RANGE;
	}
	if (!k)
		return 0;
	memset(&scratch, 0, sizeof(scratch));
	return parse_value(k, value, &scratch, why, why_size) ? AD_ERR_RANGE : 0;
}

/* ---- the rules across keys ---------------------------------------------- */

static int channel_check(const struct runfile_channel *ch, char *why, size_t wsize)
{
	const unsigned h = ch->have;

	if ((h & RUNFILE_HAVE_QUANTITY) && (h & RUNFILE_HAVE_UNIT)) {
		enum ad_quantity q = ad_quantity_from_name(ch->quantity);
		if (q != AD_Q_ANY && !ad_unit_find(ch->unit, q)) {
			char list[128];
			snprintf(why, wsize, "channel.%s.unit: '%s' is not a %s unit (%s)", ch->name,
				 ch->unit, ch->quantity, ad_unit_list(q, ", ", list, sizeof(list)));
			return -1;
		}
	}
	if ((h & RUNFILE_HAVE_CONVERSION_ORDER) && (h & RUNFILE_HAVE_CONVERSION_COEF) &&
	    ch->n_conversion_coef != ch->conversion_order + 1) {
		snprintf(why, wsize,
			 "channel.%s.conversion_coef: expected %u numbers (conversion_order %u), got %zu",
			 ch->name, ch->conversion_order + 1, ch->conversion_order,
			 ch->n_conversion_coef);
		return -1;
	}
	if ((h & RUNFILE_HAVE_RANGE_MIN) && (h & RUNFILE_HAVE_RANGE_MAX) &&
	    !(ch->range_min < ch->range_max)) {
		snprintf(why, wsize, "channel.%s: range_min %g is not below range_max %g", ch->name,
			 ch->range_min, ch->range_max);
		return -1;
	}
	/* the rig file's rule: the chamber channel is a pressure */
	if ((h & RUNFILE_HAVE_ROLE) && strcmp(ch->role, "chamber") == 0 &&
	    (h & RUNFILE_HAVE_QUANTITY) && strcmp(ch->quantity, "pressure") != 0) {
		snprintf(why, wsize, "channel.%s.role: chamber is a pressure channel's, not a %s one's",
			 ch->name, ch->quantity);
		return -1;
	}
	if ((h & RUNFILE_HAVE_COLUMN) && (h & RUNFILE_HAVE_RAW_COLUMN) &&
	    strcmp(ch->column, ch->raw_column) == 0) {
		snprintf(why, wsize, "channel.%s: column and raw_column are both '%s'", ch->name,
			 ch->column);
		return -1;
	}
	return 0;
}

int runfile_channels_check(const struct ad_table *t, char *why, size_t why_size)
{
	for (size_t i = 0; i < t->n_channels; i++)
		if (channel_check(&t->channels[i], why, why_size))
			return AD_ERR_FORMAT;
	return 0;
}

/* ---- reader side -------------------------------------------------------- */

static struct runfile_channel *channel_slot(struct ad_table *t, const char *name)
{
	struct runfile_channel *c;

	for (size_t i = 0; i < t->n_channels; i++)
		if (strcmp(t->channels[i].name, name) == 0)
			return &t->channels[i];
	if (t->n_channels == RUNFILE_MAX_CHANNELS)
		return NULL;
	c = realloc(t->channels, (t->n_channels + 1) * sizeof(*c));
	if (!c)
		return NULL;
	t->channels = c;
	c = &t->channels[t->n_channels++];
	memset(c, 0, sizeof(*c));
	ad_strlcpy(c->name, name, sizeof(c->name));
	return c;
}

int runfile_meta_take(struct ad_table *t, const char *key, const char *value, char *why,
		      size_t why_size)
{
	const struct meta_key *k;
	struct runfile_channel *ch, tmp;
	char name[64];

	if (runfile_meta_check(key, value, why, why_size))
		return AD_ERR_FORMAT;
	if (strcmp(key, "rate_hz") == 0)
		return ad_parse_double(value, &t->rate_hz) ? AD_ERR_FORMAT : 0;
	if (channel_key(key, name, sizeof(name), &k) != 0 || !k)
		return 0;
	if (!(ch = channel_slot(t, name))) {
		if (t->n_channels == RUNFILE_MAX_CHANNELS) {
			snprintf(why, why_size, "more than %d channels", RUNFILE_MAX_CHANNELS);
			return AD_ERR_FORMAT;
		}
		return AD_ERR_NOMEM;
	}
	tmp = *ch;
	if (parse_value(k, value, &tmp, why, why_size))
		return AD_ERR_FORMAT;
	tmp.have |= k->have;
	*ch = tmp;
	return 0;
}

void runfile_channels_free(struct ad_table *t)
{
	free(t->channels);
	t->channels = NULL;
	t->n_channels = 0;
}

const struct runfile_channel *runfile_channel_named(const struct ad_table *t, const char *name)
{
	for (size_t i = 0; name && i < t->n_channels; i++)
		if (strcmp(t->channels[i].name, name) == 0)
			return &t->channels[i];
	return NULL;
}

const struct runfile_channel *runfile_channel_of_quantity(const struct ad_table *t,
							  const char *quantity)
{
	for (size_t i = 0; quantity && i < t->n_channels; i++)
		if ((t->channels[i].have & RUNFILE_HAVE_QUANTITY) &&
		    strcmp(t->channels[i].quantity, quantity) == 0)
			return &t->channels[i];
	return NULL;
}

const struct runfile_channel *runfile_channel_of_column(const struct ad_table *t,
							const char *column)
{
	for (size_t i = 0; column && i < t->n_channels; i++)
		if ((t->channels[i].have & RUNFILE_HAVE_COLUMN) &&
		    strcmp(t->channels[i].column, column) == 0)
			return &t->channels[i];
	return NULL;
}

const char *runfile_notes(const struct ad_table *t)
{
	const char *n = table_meta(t, "notes");
	return n ? n : table_meta(t, "note");
}

/* ---- writer side ---------------------------------------------------------- */

int runfile_write_channel(struct runfile_writer *w, const struct runfile_channel *ch,
			  struct ad_error *err)
{
	char key[128], value[1100], why[256];
	int rc;

	if (!name_ok(ch->name, strlen(ch->name)))
		return ad_error_set(err, AD_ERR_ARG,
				    "channel '%s': a run-file channel name has letters, digits, '_' and '-' only",
				    ch->name);
	/* everything checked before the first line, so a refusal writes nothing */
	for (size_t i = 0; i < AD_ARRAY_SIZE(channel_keys); i++) {
		const struct meta_key *k = &channel_keys[i];
		if (!(ch->have & k->have))
			continue;
		snprintf(key, sizeof(key), "channel.%s.%s", ch->name, k->key);
		format_value(k, ch, value, sizeof(value));
		if (runfile_meta_check(key, value, why, sizeof(why)))
			return ad_error_set(err, AD_ERR_ARG, "%s: %s", key, why);
	}
	if (channel_check(ch, why, sizeof(why)))
		return ad_error_set(err, AD_ERR_ARG, "%s", why);
	for (size_t i = 0; i < AD_ARRAY_SIZE(channel_keys); i++) {
		const struct meta_key *k = &channel_keys[i];
		if (!(ch->have & k->have))
			continue;
		snprintf(key, sizeof(key), "channel.%s.%s", ch->name, k->key);
		format_value(k, ch, value, sizeof(value));
		if ((rc = runfile_meta(w, key, "%s", value)))
			return ad_error_set(err, rc, "%s: cannot write the metadata line", key);
	}
	return 0;
}

_Static_assert(sizeof(((struct runfile_channel *)0)->conversion_order) == sizeof(uint32_t) &&
		       sizeof(((struct runfile_channel *)0)->maxdata) == sizeof(uint32_t),
	       "K_U32 fields are 32 bits");
