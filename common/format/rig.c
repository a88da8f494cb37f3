/*
 * rig.c - rig files (INI, parsed by inih). One key table drives parsing,
 * bounds and enum validation, defaults and the documentation printed by
 * `aerodaq rig keys` and copied into docs/rigfile.md (redis' config-table
 * habit). inih does the lexing; this file adds what inih does not know:
 * line numbers for every key (we feed inih line by line through our own
 * reader), duplicate keys, unknown sections and keys, and cross-key rules.
 */
#include "common/format/rig.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ini.h>

#include "common/grain.h"
#include "common/infile.h"
#include "common/outfile.h"
#include "common/units.h"
#include "common/util.h"

/*
 * The firing pulse's hard cap. A nichrome or pyrogen igniter fires within
 * tens of milliseconds at its all-fire current; holding the relay longer
 * only heats the wiring and the battery. 3 s is the cap (issue 3:
 * "default <= 3 s, with a hard cap") and cannot be raised from a rig file.
 */
#define RIG_PULSE_HARD_CAP_S 3.0

enum key_section { SEC_RIG, SEC_CHANNEL, SEC_IGNITER, SEC_BALANCE, SEC_MOTOR, SEC_COUNT };
enum key_type { KT_STRING, KT_DOUBLE, KT_INT, KT_ENUM, KT_BOOL, KT_POLY };

static const char *const section_names[SEC_COUNT] = { "rig", "channel NAME",
						      "igniter", "balance", "motor" };
static const char *const type_names[] = { "string", "number", "integer",
					  "choice", "boolean", "polynomial" };

static const char *const trigger_values[] = { "command", "threshold", "none", NULL };
static const char *const aref_values[] = { "ground", "common", "diff", "other", NULL };
static const char *const output_values[] = { "dio", "ao", NULL };
static const char *const role_values[] = { "none", "chamber", NULL };
static const char *const pref_values[] = { "gauge", "absolute", NULL };

struct rig_key {
	enum key_section section;
	const char *name;
	enum key_type type;
	double min, max;	/* bounds for numbers, length limit unused */
	const char *def;	/* default as text; NULL: required; "": none */
	const char *help;
	const char *const *values;	/* KT_ENUM */
	size_t offset;		/* into the section's struct */
	size_t size;		/* KT_STRING buffer size */
};

#define R(f) offsetof(struct rig, f), sizeof(((struct rig *)0)->f)
#define C(f) offsetof(struct rig_channel, f), sizeof(((struct rig_channel *)0)->f)
#define I(f) offsetof(struct rig_igniter, f), sizeof(((struct rig_igniter *)0)->f)
#define B(f) offsetof(struct rig_balance, f), sizeof(((struct rig_balance *)0)->f)
#define MO(f) offsetof(struct rig_motor, f), sizeof(((struct rig_motor *)0)->f)

static const struct rig_key keys[] = {
	{ SEC_RIG, "name", KT_STRING, 0, 0, NULL,
	  "Name of the rig, written into every run file.", NULL, R(name) },
	{ SEC_RIG, "device", KT_STRING, 0, 0, NULL,
	  "Device URI: sim:stand?..., sim:balance?..., replay:PATH, comedi:/dev/comediN.",
	  NULL, R(device) },
	{ SEC_RIG, "rate_hz", KT_DOUBLE, 1, 1e7, NULL,
	  "Scan rate in Hz (the device may adjust it; the run file records the actual rate).",
	  NULL, R(rate_hz) },
	{ SEC_RIG, "pretrigger_s", KT_DOUBLE, 0, 600, "1",
	  "Seconds of data kept from before the trigger (ring buffer).", NULL,
	  R(pretrigger_s) },
	{ SEC_RIG, "trigger", KT_ENUM, 0, 0, "command",
	  "What starts the recording: the fire command, a force threshold, or nothing (record at once).",
	  trigger_values, R(trigger) },
	{ SEC_RIG, "trigger_channel", KT_STRING, 0, 0, "",
	  "Channel watched by trigger = threshold (default: the first force channel).",
	  NULL, R(trigger_channel) },
	{ SEC_RIG, "trigger_threshold", KT_DOUBLE, 0, 1e9, "0",
	  "Threshold in the trigger channel's unit; required (> 0) with trigger = threshold.",
	  NULL, R(trigger_threshold) },
	{ SEC_RIG, "tail_s", KT_DOUBLE, 0, 600, "1",
	  "Seconds recorded after burnout before the automatic stop.", NULL,
	  R(tail_s) },
	{ SEC_RIG, "max_duration_s", KT_DOUBLE, 0.1, 86400, "60",
	  "Hard stop after this many seconds of recording.", NULL,
	  R(max_duration_s) },
	{ SEC_RIG, "vertical", KT_BOOL, 0, 0, "false",
	  "Vertical stand: the motor's weight rests on the load cell.", NULL,
	  R(vertical) },
	{ SEC_RIG, "ambient_pa", KT_DOUBLE, 0, 2e5, "0",
	  "The site's ambient (barometric) pressure, Pa: a gauge transducer reads above it (0: unknown).",
	  NULL, R(ambient_pa) },

	{ SEC_CHANNEL, "quantity", KT_STRING, 0, 0, "voltage",
	  "What the channel measures: force, pressure, angle, temperature, voltage, ...",
	  NULL, C(quantity) },
	{ SEC_CHANNEL, "unit", KT_STRING, 0, 0, "V",
	  "Unit of the calibrated value (force: N kN lbf kgf gf; angle: deg rad).",
	  NULL, C(unit) },
	{ SEC_CHANNEL, "subdevice", KT_INT, -1, 255, "-1",
	  "Comedi subdevice (-1: the device's streaming analog-input subdevice).",
	  NULL, C(subdevice) },
	{ SEC_CHANNEL, "channel", KT_INT, 0, 255, "0",
	  "Channel number on the subdevice.", NULL, C(channel) },
	{ SEC_CHANNEL, "range", KT_INT, 0, 255, "0",
	  "Range index (aerodaq devices lists them).", NULL, C(range) },
	{ SEC_CHANNEL, "aref", KT_ENUM, 0, 0, "ground",
	  "Analog reference: ground, common, diff (differential), other.",
	  aref_values, C(aref) },
	{ SEC_CHANNEL, "cal_slope", KT_DOUBLE, -1e12, 1e12, "1",
	  "Calibration slope: unit per range unit (e.g. N per V).", NULL,
	  C(cal_poly[1]) },
	{ SEC_CHANNEL, "cal_offset", KT_DOUBLE, -1e12, 1e12, "0",
	  "Calibration offset in the channel's unit.", NULL, C(cal_poly[0]) },
	{ SEC_CHANNEL, "cal_poly", KT_POLY, -1e12, 1e12, "",
	  "Calibration polynomial \"c0 c1 c2 ...\" (value = sum c_i v^i); excludes cal_slope/cal_offset.",
	  NULL, C(cal_poly) },
	{ SEC_CHANNEL, "cal_date", KT_STRING, 0, 0, "",
	  "Date of the calibration (ISO 8601).", NULL, C(cal_date) },
	{ SEC_CHANNEL, "cal_uncertainty", KT_DOUBLE, 0, 1e12, "0",
	  "Standard uncertainty of the slope, unit per range unit (0: unknown).",
	  NULL, C(cal_uncertainty) },
	{ SEC_CHANNEL, "role", KT_ENUM, 0, 0, "none",
	  "What the analysis takes the channel for: chamber = the motor's chamber pressure (quantity = pressure).",
	  role_values, C(role) },
	{ SEC_CHANNEL, "pressure_reference", KT_ENUM, 0, 0, "gauge",
	  "A pressure transducer's reference: gauge (reads P - ambient) or absolute.",
	  pref_values, C(pressure_reference) },

	{ SEC_IGNITER, "output", KT_ENUM, 0, 0, "dio",
	  "Igniter relay driven by a digital line (dio) or an analog output (ao).",
	  output_values, I(output.analog) },
	{ SEC_IGNITER, "output_device", KT_STRING, 0, 0, "",
	  "Device URI of the output when it is another board than [rig] device (comedi:/dev/comedi1); the continuity channel stays on [rig] device.",
	  NULL, I(output_device) },
	{ SEC_IGNITER, "output_subdevice", KT_INT, -1, 255, "-1",
	  "Subdevice of the output (-1: the first DIO or AO subdevice).", NULL,
	  I(output.subdevice) },
	{ SEC_IGNITER, "output_channel", KT_INT, 0, 255, "0",
	  "Line or channel of the output.", NULL, I(output.channel) },
	{ SEC_IGNITER, "on_voltage", KT_DOUBLE, -10, 10, "5",
	  "Analog output voltage when on (output = ao).", NULL,
	  I(output.on_value) },
	{ SEC_IGNITER, "ao_range", KT_INT, 0, 255, "0",
	  "Range index of the analog output (output = ao).", NULL,
	  I(output.range) },
	{ SEC_IGNITER, "continuity_subdevice", KT_INT, -1, 255, "-1",
	  "Analog-input subdevice sensing igniter continuity.", NULL,
	  I(continuity.subdevice) },
	{ SEC_IGNITER, "continuity_channel", KT_INT, -1, 255, "-1",
	  "Channel sensing continuity (-1: no continuity check).", NULL,
	  I(continuity.channel) },
	{ SEC_IGNITER, "continuity_range", KT_INT, 0, 255, "0",
	  "Range index of the continuity channel.", NULL, I(continuity.range) },
	{ SEC_IGNITER, "continuity_min_v", KT_DOUBLE, -10, 10, "0.5",
	  "Lowest acceptable continuity reading, V (below: shorted igniter or firing line).", NULL,
	  I(continuity_min) },
	{ SEC_IGNITER, "continuity_max_v", KT_DOUBLE, -10, 10, "4.5",
	  "Highest acceptable continuity reading, V (above: open igniter or broken line).",
	  NULL, I(continuity_max) },
	{ SEC_IGNITER, "arm_timeout_s", KT_DOUBLE, 1, 120, "20",
	  "Seconds an armed system waits for the countdown before disarming.",
	  NULL, I(arm_timeout_s) },
	{ SEC_IGNITER, "countdown_s", KT_DOUBLE, 0, 60, "5",
	  "Countdown length in seconds.", NULL, I(countdown_s) },
	{ SEC_IGNITER, "pulse_s", KT_DOUBLE, 0.01, RIG_PULSE_HARD_CAP_S, "1",
	  "Firing pulse length in seconds; hard cap 3 s.", NULL, I(pulse_s) },

	{ SEC_BALANCE, "inertia_kgm2", KT_DOUBLE, 0, 1e3, "0",
	  "Moment of inertia I_L of model plus balance about the pivot, kg m^2 (0: unknown).",
	  NULL, B(inertia_kgm2) },
	{ SEC_BALANCE, "angle_channel", KT_STRING, 0, 0, "",
	  "Channel holding the yaw angle (default: the first angle channel).",
	  NULL, B(angle_channel) },
	{ SEC_BALANCE, "pitot_channel", KT_STRING, 0, 0, "",
	  "Channel holding the pitot differential pressure (Pa).", NULL,
	  B(pitot_channel) },
	{ SEC_BALANCE, "temperature_channel", KT_STRING, 0, 0, "",
	  "Channel holding the tunnel air temperature.", NULL,
	  B(temperature_channel) },
	{ SEC_BALANCE, "release_threshold_deg", KT_DOUBLE, 0.01, 45, "2",
	  "Angle change from the held position that counts as a release, deg.",
	  NULL, B(release_threshold_deg) },
	{ SEC_BALANCE, "ref_area_m2", KT_DOUBLE, 0, 100, "0",
	  "Reference area for Cm coefficients, m^2 (0: unknown).", NULL,
	  B(ref_area_m2) },
	{ SEC_BALANCE, "ref_length_m", KT_DOUBLE, 0, 100, "0",
	  "Reference length for Cm coefficients, m (0: unknown).", NULL,
	  B(ref_length_m) },

	{ SEC_MOTOR, "throat_mm", KT_DOUBLE, 0, 500, "0",
	  "Nozzle throat diameter, mm (0: unknown).", NULL, MO(throat_mm) },
	{ SEC_MOTOR, "exit_mm", KT_DOUBLE, 0, 2000, "0",
	  "Nozzle exit diameter, mm (0: unknown).", NULL, MO(exit_mm) },
	{ SEC_MOTOR, "grain", KT_STRING, 0, 0, "",
	  "The grains: bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none, one or both].",
	  NULL, MO(grain) },
	{ SEC_MOTOR, "prop_mass_kg", KT_DOUBLE, 0, 1e4, "0",
	  "Propellant mass, kg (0: unknown).", NULL, MO(prop_mass_kg) },
};

#define N_KEYS AD_ARRAY_SIZE(keys)

struct parse_state {
	const char *path;
	const char *text, *text_end;	/* the whole file; next line at text */
	struct rig *rig;
	int line;		/* line just handed to inih */
	int indented;		/* that line began with a blank */
	enum key_section sec;
	int in_section;		/* a section header was seen */
	struct rig_channel *chan;	/* current channel section */
	int *seen;		/* line of each key in the current section */
	int rig_seen[N_KEYS];
	int ig_seen[N_KEYS];
	int bal_seen[N_KEYS];
	int mot_seen[N_KEYS];
	int chan_seen[RIG_MAX_CHANNELS][N_KEYS];
	int rig_line;		/* line of [rig], 0: none */
	int failed;
	struct ad_error *err;
};

static void *section_base(struct parse_state *ps, enum key_section s)
{
	switch (s) {
	case SEC_RIG: return ps->rig;
	case SEC_CHANNEL: return ps->chan;
	case SEC_IGNITER: return &ps->rig->igniter;
	case SEC_BALANCE: return &ps->rig->balance;
	case SEC_MOTOR: return &ps->rig->motor;
	default: return NULL;
	}
}

static int parse_bool(const char *v, int *out)
{
	static const char *const t[] = { "true", "yes", "on", "1" };
	static const char *const f[] = { "false", "no", "off", "0" };
	for (size_t i = 0; i < AD_ARRAY_SIZE(t); i++) {
		if (strcasecmp(v, t[i]) == 0) {
			*out = 1;
			return 0;
		}
		if (strcasecmp(v, f[i]) == 0) {
			*out = 0;
			return 0;
		}
	}
	return -1;
}

static void enum_list(const char *const *values, char *buf, size_t size)
{
	size_t len = 0;
	buf[0] = '\0';
	for (size_t i = 0; values[i]; i++) {
		int w = snprintf(buf + len, size - len, "%s%s", i ? ", " : "", values[i]);
		if (w < 0 || (size_t)w >= size - len)
			break;
		len += (size_t)w;
	}
}

/* KT_STRING: name = "My stand" -- the quotes are not part of the value. */
static int set_string(const struct rig_key *k, char *field, const char *value, char *why,
		      size_t why_size)
{
	size_t n = strlen(value);

	if (n >= 2 && value[0] == '"' && value[n - 1] == '"') {
		value++;
		n -= 2;
	}
	if (n >= k->size) {
		snprintf(why, why_size, "value is too long (at most %zu characters)", k->size - 1);
		return -1;
	}
	memcpy(field, value, n);
	field[n] = '\0';
	return 0;
}

static int set_double(const struct rig_key *k, char *field, const char *value, char *why,
		      size_t why_size)
{
	double d;

	if (ad_parse_double(value, &d) != 0) {
		snprintf(why, why_size, "expected a number, got '%s'", value);
		return -1;
	}
	if (d < k->min || d > k->max) {
		if (k->max == RIG_PULSE_HARD_CAP_S && d > k->max)
			snprintf(why, why_size,
				 "%s s exceeds the hard cap of %g s (safety: the pulse cannot be longer)",
				 value, RIG_PULSE_HARD_CAP_S);
		else
			snprintf(why, why_size, "%s is out of range [%g, %g]", value, k->min, k->max);
		return -1;
	}
	memcpy(field, &d, sizeof(d));
	return 0;
}

static int set_int(const struct rig_key *k, char *field, const char *value, char *why,
		   size_t why_size)
{
	long l;
	int iv;

	if (ad_parse_long(value, &l) != 0) {
		snprintf(why, why_size, "expected an integer, got '%s'", value);
		return -1;
	}
	if ((double)l < k->min || (double)l > k->max) {
		snprintf(why, why_size, "%s is out of range [%g, %g]", value, k->min, k->max);
		return -1;
	}
	iv = (int)l;
	memcpy(field, &iv, sizeof(iv));
	return 0;
}

static int set_enum(const struct rig_key *k, char *field, const char *value, char *why,
		    size_t why_size)
{
	char list[128];

	for (int i = 0; k->values[i]; i++)
		if (strcasecmp(value, k->values[i]) == 0) {
			memcpy(field, &i, sizeof(i));
			return 0;
		}
	enum_list(k->values, list, sizeof(list));
	snprintf(why, why_size, "expected one of %s; got '%s'", list, value);
	return -1;
}

static int set_bool(char *field, const char *value, char *why, size_t why_size)
{
	int b;

	if (parse_bool(value, &b) != 0) {
		snprintf(why, why_size, "expected true or false, got '%s'", value);
		return -1;
	}
	memcpy(field, &b, sizeof(b));
	return 0;
}

/* KT_POLY: "c0 c1 c2 ..." into the channel's calibration. */
static int set_poly(struct rig_channel *ch, const char *value, char *why, size_t why_size)
{
	double c[RIG_MAX_POLY];
	unsigned n = 0;
	char buf[512], *save = NULL, *tok;

	if (!value[0])
		return 0;	/* the empty default: no polynomial */
	ad_strlcpy(buf, value, sizeof(buf));
	for (tok = strtok_r(buf, " \t,", &save); tok; tok = strtok_r(NULL, " \t,", &save)) {
		if (n == RIG_MAX_POLY) {
			snprintf(why, why_size, "more than %d coefficients", RIG_MAX_POLY);
			return -1;
		}
		if (ad_parse_double(tok, &c[n]) != 0) {
			snprintf(why, why_size, "expected numbers \"c0 c1 c2 ...\", got '%s'", tok);
			return -1;
		}
		n++;
	}
	if (n < 2) {
		snprintf(why, why_size, "expected at least two coefficients \"c0 c1 ...\", got '%s'",
			 value);
		return -1;
	}
	memset(ch->cal_poly, 0, sizeof(ch->cal_poly));
	memcpy(ch->cal_poly, c, n * sizeof(c[0]));
	ch->cal_order = n - 1;
	return 0;
}

/*
 * Stores value (text) into the key's field; on failure writes the reason
 * (without file:line) into why.
 */
static int set_value(const struct rig_key *k, void *base, const char *value,
		     char *why, size_t why_size)
{
	char *field = (char *)base + k->offset;

	switch (k->type) {
	case KT_STRING: return set_string(k, field, value, why, why_size);
	case KT_DOUBLE: return set_double(k, field, value, why, why_size);
	case KT_INT: return set_int(k, field, value, why, why_size);
	case KT_ENUM: return set_enum(k, field, value, why, why_size);
	case KT_BOOL: return set_bool(field, value, why, why_size);
	case KT_POLY: return set_poly(base, value, why, why_size);
	}
	return -1;
}

static int fail(struct parse_state *ps, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

static int fail(struct parse_state *ps, int line, const char *fmt, ...)
{
	char msg[768];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	if (!ps->failed) {
		if (line > 0)
			ad_error_set(ps->err, AD_ERR_FORMAT, "%s:%d: %s", ps->path, line, msg);
		else
			ad_error_set(ps->err, AD_ERR_FORMAT, "%s: %s", ps->path, msg);
	}
	ps->failed = 1;
	return 0;
}

static void apply_defaults(struct parse_state *ps, enum key_section s)
{
	void *base = section_base(ps, s);
	char why[256];

	for (size_t i = 0; i < N_KEYS; i++)
		if (keys[i].section == s && keys[i].def)
			set_value(&keys[i], base, keys[i].def, why, sizeof(why));
}

/* A "[...]" line: switch sections, creating a channel. 0 on error. */
static int begin_section(struct parse_state *ps, char *text)
{
	char *name = ad_strtrim(text), *arg;

	if (strncmp(name, "channel", 7) == 0 && (name[7] == ' ' || name[7] == '\t' || !name[7])) {
		struct rig *r = ps->rig;
		arg = ad_strtrim(name + 7);
		if (!*arg)
			return fail(ps, ps->line,
				    "[channel] needs a name: [channel NAME]");
		for (char *c = arg; *c; c++)
			if (!isalnum((unsigned char)*c) && *c != '_' && *c != '-')
				return fail(ps, ps->line,
					    "channel name '%s': use letters, digits, '_' and '-'",
					    arg);
		if (strlen(arg) >= sizeof(r->channels[0].name))
			return fail(ps, ps->line, "channel name '%s' is too long", arg);
		if (rig_find_channel(r, arg) >= 0)
			return fail(ps, ps->line, "duplicate section [channel %s] (first at line %d)",
				    arg, r->channels[rig_find_channel(r, arg)].line);
		if (r->n_channels == RIG_MAX_CHANNELS)
			return fail(ps, ps->line, "too many channels (at most %d)",
				    RIG_MAX_CHANNELS);
		ps->chan = &r->channels[r->n_channels];
		memset(ps->chan, 0, sizeof(*ps->chan));
		ad_strlcpy(ps->chan->name, arg, sizeof(ps->chan->name));
		ps->chan->line = ps->line;
		ps->chan->cal_order = 1;
		ps->seen = ps->chan_seen[r->n_channels];
		r->n_channels++;
		ps->sec = SEC_CHANNEL;
		apply_defaults(ps, SEC_CHANNEL);
	} else if (strcmp(name, "rig") == 0) {
		if (ps->rig_line)
			return fail(ps, ps->line, "duplicate section [rig] (first at line %d)",
				    ps->rig_line);
		ps->rig_line = ps->line;
		ps->sec = SEC_RIG;
		ps->seen = ps->rig_seen;
	} else if (strcmp(name, "igniter") == 0) {
		if (ps->rig->igniter.present)
			return fail(ps, ps->line, "duplicate section [igniter] (first at line %d)",
				    ps->rig->igniter.line);
		ps->rig->igniter.present = 1;
		ps->rig->igniter.line = ps->line;
		ps->sec = SEC_IGNITER;
		ps->seen = ps->ig_seen;
	} else if (strcmp(name, "balance") == 0) {
		if (ps->rig->balance.present)
			return fail(ps, ps->line, "duplicate section [balance] (first at line %d)",
				    ps->rig->balance.line);
		ps->rig->balance.present = 1;
		ps->rig->balance.line = ps->line;
		ps->sec = SEC_BALANCE;
		ps->seen = ps->bal_seen;
	} else if (strcmp(name, "motor") == 0) {
		if (ps->rig->motor.present)
			return fail(ps, ps->line, "duplicate section [motor] (first at line %d)",
				    ps->rig->motor.line);
		ps->rig->motor.present = 1;
		ps->rig->motor.line = ps->line;
		ps->sec = SEC_MOTOR;
		ps->seen = ps->mot_seen;
	} else {
		return fail(ps, ps->line,
			    "unknown section [%s] (known: [rig], [channel NAME], [igniter], [balance], [motor])",
			    name);
	}
	ps->in_section = 1;
	return 1;
}

/*
 * inih's line source: one line per call, so ps->line is the line inih is
 * working on when it calls the handler. Section headers are taken here
 * too, so that empty and unknown sections are seen (inih reports sections
 * only with their keys).
 */
static char *rig_reader(char *str, int num, void *stream)
{
	struct parse_state *ps = stream;
	const char *nl;
	size_t len;
	char *p;

	if (ps->failed || ps->text >= ps->text_end)
		return NULL;
	nl = memchr(ps->text, '\n', (size_t)(ps->text_end - ps->text));
	len = nl ? (size_t)(nl + 1 - ps->text) : (size_t)(ps->text_end - ps->text);
	ps->line++;
	if (len > (size_t)num - 1) {
		fail(ps, ps->line, "line is longer than %d characters", num - 2);
		return NULL;
	}
	memcpy(str, ps->text, len);
	str[len] = '\0';
	ps->text += len;
	p = str;
	if (ps->line == 1 && (unsigned char)p[0] == 0xEF &&
	    (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
		p += 3;
	ps->indented = (*p == ' ' || *p == '\t');
	while (*p == ' ' || *p == '\t')
		p++;
	if (*p == '[') {
		char buf[256], *end = strchr(p, ']');
		if (!end) {
			/*
			 * Said here: inih would report it only at the end, after
			 * the keys below had gone into the previous section (and
			 * failed there as "duplicate key").
			 */
			char *eol = strpbrk(p, "\r\n");
			if (eol)
				*eol = '\0';
			fail(ps, ps->line, "expected ']' closing the section header '%.60s'", p);
			return NULL;
		}
		*end = '\0';
		ad_strlcpy(buf, p + 1, sizeof(buf));
		*end = ']';
		if (!begin_section(ps, buf))
			return NULL;
	}
	return str;
}

static int rig_handler(void *user, const char *section, const char *name,
		       const char *value)
{
	struct parse_state *ps = user;
	const struct rig_key *k = NULL;
	size_t idx = 0;
	char why[512];

	(void)section;
	if (ps->failed)
		return 0;
	if (!ps->in_section)
		return fail(ps, ps->line, "key '%s' before any section (start with [rig])",
			    name);
	for (idx = 0; idx < N_KEYS; idx++)
		if (keys[idx].section == ps->sec && strcmp(keys[idx].name, name) == 0) {
			k = &keys[idx];
			break;
		}
	if (!k) {
		char list[768];
		size_t len = 0;
		list[0] = '\0';
		for (size_t i = 0; i < N_KEYS; i++)
			if (keys[i].section == ps->sec) {
				int w = snprintf(list + len, sizeof(list) - len, "%s%s",
						 len ? ", " : "", keys[i].name);
				if (w > 0 && (size_t)w < sizeof(list) - len)
					len += (size_t)w;
			}
		return fail(ps, ps->line, "unknown key '%s' in [%s] (known: %s)", name,
			    section_names[ps->sec], list);
	}
	if (ps->seen[idx]) {
		if (ps->indented)
			return fail(ps, ps->line,
				    "indented line is read as a continuation of '%s' (line %d); remove the indentation",
				    name, ps->seen[idx]);
		return fail(ps, ps->line, "duplicate key '%s' (first at line %d)", name,
			    ps->seen[idx]);
	}
	ps->seen[idx] = ps->line;
	if (!value[0] && k->type != KT_STRING)
		return fail(ps, ps->line, "%s: empty value", name);
	if (set_value(k, section_base(ps, ps->sec), value, why, sizeof(why)) != 0)
		return fail(ps, ps->line, "[%s] %s: %s",
			    ps->sec == SEC_CHANNEL ? ps->chan->name : section_names[ps->sec],
			    name, why);
	return 1;
}

static size_t key_index(enum key_section s, const char *name)
{
	for (size_t i = 0; i < N_KEYS; i++)
		if (keys[i].section == s && strcmp(keys[i].name, name) == 0)
			return i;
	return 0;	/* not reached: names below are in the table */
}

/*
 * A channel of a quantity the unit table knows (force, angle, pressure,
 * temperature, length, mass, time) has a unit of that quantity; other
 * quantities (voltage, ...) take any unit.
 */
static int check_unit(struct parse_state *ps, struct rig_channel *ch, int unit_line)
{
	enum ad_quantity q = ad_quantity_from_name(ch->quantity);
	char list[128];

	if (q == AD_Q_ANY || ad_unit_find(ch->unit, q))
		return 1;
	return fail(ps, unit_line ? unit_line : ch->line,
		    "[channel %s] unit '%s' is not a%s %s unit (%s)", ch->name, ch->unit,
		    q == AD_Q_ANGLE ? "n" : "", ch->quantity, ad_unit_list(q, ", ", list, sizeof(list)));
}

/*
 * The chamber channel (one, a pressure) and the [motor] section's grain
 * (common/grain.h's form).
 */
static int validate_chamber(struct parse_state *ps)
{
	struct rig *r = ps->rig;
	int first = -1;

	for (size_t c = 0; c < r->n_channels; c++) {
		struct rig_channel *ch = &r->channels[c];
		int line = ps->chan_seen[c][key_index(SEC_CHANNEL, "role")];
		if (ch->role != RIG_ROLE_CHAMBER)
			continue;
		if (strcmp(ch->quantity, "pressure") != 0)
			return fail(ps, line, "[channel %s] role = chamber needs quantity = pressure, not '%s'",
				    ch->name, ch->quantity);
		if (first >= 0)
			return fail(ps, line, "[channel %s] role = chamber: [channel %s] has it already",
				    ch->name, r->channels[first].name);
		first = (int)c;
	}
	if (r->motor.present && r->motor.grain[0]) {
		struct grain_bates g;
		char why[256];
		if (grain_parse(r->motor.grain, &g, why, sizeof(why)) != 0)
			return fail(ps, ps->mot_seen[key_index(SEC_MOTOR, "grain")], "[motor] grain: %s, got '%s'",
				    why, r->motor.grain);
	}
	if (r->motor.present && r->motor.exit_mm > 0 && r->motor.exit_mm < r->motor.throat_mm)
		return fail(ps, ps->mot_seen[key_index(SEC_MOTOR, "exit_mm")],
			    "[motor] exit_mm (%g) is smaller than throat_mm (%g)", r->motor.exit_mm,
			    r->motor.throat_mm);
	return 1;
}

/* Rules that span keys, run after the whole file was read. */
static int validate(struct parse_state *ps)
{
	struct rig *r = ps->rig;
	static const char *const required[] = { "name", "device", "rate_hz" };

	if (!ps->rig_line)
		return fail(ps, 0, "no [rig] section (it needs at least name, device, rate_hz)");
	for (size_t i = 0; i < AD_ARRAY_SIZE(required); i++)
		if (!ps->rig_seen[key_index(SEC_RIG, required[i])])
			return fail(ps, 0, "[rig] lacks the required key '%s'", required[i]);
	if (r->n_channels == 0)
		return fail(ps, 0, "no [channel NAME] section: a rig needs at least one channel");

	for (size_t c = 0; c < r->n_channels; c++) {
		struct rig_channel *ch = &r->channels[c];
		int *seen = ps->chan_seen[c];
		int slope = seen[key_index(SEC_CHANNEL, "cal_slope")];
		int offset = seen[key_index(SEC_CHANNEL, "cal_offset")];
		int poly = seen[key_index(SEC_CHANNEL, "cal_poly")];

		if (poly && (slope || offset)) {
			int other = slope ? slope : offset;
			return fail(ps, poly > other ? poly : other,
				    "[channel %s] give either cal_slope/cal_offset (line %d) or cal_poly (line %d), not both",
				    ch->name, other, poly);
		}
		if (!poly)
			ch->cal_order = 1;
		if (!check_unit(ps, ch, seen[key_index(SEC_CHANNEL, "unit")]))
			return 0;
		for (size_t d = 0; d < c; d++)
			if (r->channels[d].subdevice == ch->subdevice &&
			    r->channels[d].channel == ch->channel)
				return fail(ps, ch->line,
					    "[channel %s] reads the same input (subdevice %d, channel %d) as [channel %s]",
					    ch->name, ch->subdevice, ch->channel,
					    r->channels[d].name);
	}

	if (r->trigger_channel[0]) {
		if (rig_find_channel(r, r->trigger_channel) < 0)
			return fail(ps, ps->rig_seen[key_index(SEC_RIG, "trigger_channel")],
				    "trigger_channel '%s' is not a [channel] of this rig",
				    r->trigger_channel);
	} else {
		int f = rig_find_quantity(r, "force");
		if (f >= 0)
			ad_strlcpy(r->trigger_channel, r->channels[f].name,
				   sizeof(r->trigger_channel));
	}
	if (r->trigger == RIG_TRIGGER_THRESHOLD) {
		int tl = ps->rig_seen[key_index(SEC_RIG, "trigger")];
		if (!r->trigger_channel[0])
			return fail(ps, tl, "trigger = threshold needs trigger_channel (no force channel to default to)");
		if (!(r->trigger_threshold > 0))
			return fail(ps, tl, "trigger = threshold needs trigger_threshold > 0");
	}
	if (r->pretrigger_s >= r->max_duration_s)
		return fail(ps, ps->rig_seen[key_index(SEC_RIG, "pretrigger_s")],
			    "pretrigger_s (%g) must be shorter than max_duration_s (%g)",
			    r->pretrigger_s, r->max_duration_s);

	if (r->igniter.present) {
		struct rig_igniter *ig = &r->igniter;
		ig->continuity_present = ig->continuity.channel >= 0;
		ig->continuity.aref = RIG_AREF_GROUND;
		if (ig->continuity_present && !(ig->continuity_min < ig->continuity_max))
			return fail(ps, ps->ig_seen[key_index(SEC_IGNITER, "continuity_max_v")]
						? ps->ig_seen[key_index(SEC_IGNITER, "continuity_max_v")]
						: ig->line,
				    "continuity_min_v (%g) must be below continuity_max_v (%g)",
				    ig->continuity_min, ig->continuity_max);
	}
	if (!validate_chamber(ps))
		return 0;
	if (r->balance.present) {
		struct rig_balance *b = &r->balance;
		static const char *const refs[] = { "angle_channel", "pitot_channel",
						    "temperature_channel" };
		char *fields[] = { b->angle_channel, b->pitot_channel,
				   b->temperature_channel };
		for (size_t i = 0; i < AD_ARRAY_SIZE(refs); i++)
			if (fields[i][0] && rig_find_channel(r, fields[i]) < 0)
				return fail(ps, ps->bal_seen[key_index(SEC_BALANCE, refs[i])],
					    "%s '%s' is not a [channel] of this rig", refs[i],
					    fields[i]);
		if (!b->angle_channel[0]) {
			int a = rig_find_quantity(r, "angle");
			if (a >= 0)
				ad_strlcpy(b->angle_channel, r->channels[a].name,
					   sizeof(b->angle_channel));
		}
	}
	return 1;
}

/* Rig files are small; anything larger is not one. */
#define RIG_MAX_FILE_BYTES (1u << 20)

int rig_load(const char *path, struct rig *out, struct ad_error *err)
{
	struct parse_state *ps;
	struct ad_infile in;
	char *text = NULL;
	size_t size = 0;
	int rc;

	memset(out, 0, sizeof(*out));
	if (strlen(path) >= sizeof(out->path))
		return ad_error_set(err, AD_ERR_ARG, "%s: path too long", path);
	/* bounded, so that a FIFO or /dev/zero ends (common/infile.h) */
	if ((rc = ad_infile_read(&in, path, RIG_MAX_FILE_BYTES, AD_INFILE_TEXT, err))) {
		if (rc == AD_ERR_NOTFOUND)
			return ad_error_set(err, AD_ERR_ARG, "%s: cannot open rig file: %s", path,
					    strerror(ENOENT));
		return rc;
	}
	text = in.data;
	size = in.len;
	ps = calloc(1, sizeof(*ps));
	if (!ps) {
		ad_infile_free(&in);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	ps->path = path;
	ps->rig = out;
	ps->err = err;
	ps->text = text;
	ps->text_end = text + size;
	ad_strlcpy(out->path, path, sizeof(out->path));
	apply_defaults(ps, SEC_RIG);
	apply_defaults(ps, SEC_IGNITER);
	apply_defaults(ps, SEC_BALANCE);
	apply_defaults(ps, SEC_MOTOR);

	rc = ini_parse_stream(rig_reader, ps, rig_handler, ps);
	if (!ps->failed && rc > 0)
		fail(ps, rc, "expected 'key = value', '[section]' or a comment");
	else if (!ps->failed && rc < 0)
		fail(ps, 0, "inih failed (%d)", rc);
	if (!ps->failed)
		validate(ps);
	rc = ps->failed ? AD_ERR_FORMAT : 0;
	free(ps);
	ad_infile_free(&in);
	return rc;
}

int rig_find_channel(const struct rig *r, const char *name)
{
	for (size_t i = 0; i < r->n_channels; i++)
		if (strcmp(r->channels[i].name, name) == 0)
			return (int)i;
	return -1;
}

int rig_find_role(const struct rig *r, int role)
{
	for (size_t i = 0; i < r->n_channels; i++)
		if (r->channels[i].role == role)
			return (int)i;
	return -1;
}

const char *rig_role_name(int role)
{
	return role == RIG_ROLE_CHAMBER ? role_values[1] : role_values[0];
}

const char *rig_pressure_reference_name(int ref)
{
	return ref == RIG_PRESSURE_ABSOLUTE ? pref_values[1] : pref_values[0];
}

int rig_find_quantity(const struct rig *r, const char *quantity)
{
	for (size_t i = 0; i < r->n_channels; i++)
		if (strcmp(r->channels[i].quantity, quantity) == 0)
			return (int)i;
	return -1;
}

const char *rig_aref_name(enum rig_aref a)
{
	return (unsigned)a < AD_ARRAY_SIZE(aref_values) - 1 ? aref_values[a] : "ground";
}

double rig_channel_to_physical(const struct rig_channel *ch, double v)
{
	double y = 0.0;
	for (unsigned i = ch->cal_order + 1; i-- > 0;)
		y = y * v + ch->cal_poly[i];
	return y;
}

/* Allowed values: "1 .. 1e+07", "a|b|c" (text) or "a, b, c" (markdown). */
static void key_bounds(const struct rig_key *k, int markdown, char *buf, size_t size)
{
	const char *sep = markdown ? ", " : "|";
	size_t len = 0;

	buf[0] = '\0';
	if (k->type == KT_DOUBLE || k->type == KT_INT || k->type == KT_POLY)
		snprintf(buf, size, "%g .. %g%s", k->min, k->max,
			 k->type == KT_POLY ? " each" : "");
	else if (k->type == KT_ENUM)
		for (size_t i = 0; k->values[i] && len < size; i++)
			len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? sep : "",
						k->values[i]);
	else if (k->type == KT_BOOL)
		snprintf(buf, size, "true%sfalse", sep);
}

void rig_print_keys(FILE *out, int markdown)
{
	for (int s = 0; s < SEC_COUNT; s++) {
		if (markdown)
			fprintf(out, "%s### [%s]\n\n| key | type | default | allowed | description |\n"
				     "|---|---|---|---|---|\n", s ? "\n" : "", section_names[s]);
		else
			fprintf(out, "%s[%s]\n", s ? "\n" : "", section_names[s]);
		for (size_t i = 0; i < N_KEYS; i++) {
			const struct rig_key *k = &keys[i];
			char bounds[128], def[64];
			if ((int)k->section != s)
				continue;
			key_bounds(k, markdown, bounds, sizeof(bounds));
			if (!k->def)
				snprintf(def, sizeof(def), markdown ? "*required*" : "required");
			else if (!k->def[0])
				snprintf(def, sizeof(def), markdown ? "*empty*" : "-");
			else
				snprintf(def, sizeof(def), markdown ? "`%s`" : "%s", k->def);
			if (markdown)
				fprintf(out, "| `%s` | %s | %s | %s | %s |\n", k->name,
					type_names[k->type], def, bounds, k->help);
			else
				fprintf(out, "  %-22s %-10s %-10s %-24s %s\n", k->name,
					type_names[k->type], def, bounds, k->help);
		}
	}
}

/* ---- rig_update_calibration ------------------------------------------- */

struct text_line {
	char *text;	/* without the line ending */
	const char *eol;	/* "\n", "\r\n" or "" */
};

static int is_cal_key(const char *key)
{
	return strcmp(key, "cal_slope") == 0 || strcmp(key, "cal_offset") == 0 ||
	       strcmp(key, "cal_poly") == 0 || strcmp(key, "cal_date") == 0 ||
	       strcmp(key, "cal_uncertainty") == 0;
}

/* The key of a "key = value" line into key (empty when not such a line). */
static void line_key(const char *text, char *key, size_t size)
{
	const char *p = text, *e;
	key[0] = '\0';
	while (*p == ' ' || *p == '\t')
		p++;
	if (*p == ';' || *p == '#' || *p == '[' || !*p)
		return;
	e = p;
	while (*e && *e != '=' && *e != ':')
		e++;
	if (!*e)
		return;
	while (e > p && (e[-1] == ' ' || e[-1] == '\t'))
		e--;
	if ((size_t)(e - p) < size) {
		memcpy(key, p, (size_t)(e - p));
		key[e - p] = '\0';
	}
}

/* 1: a section header; name (trimmed, inner blanks collapsed) into buf. */
static int line_section(const char *text, char *buf, size_t size)
{
	const char *p = text, *e;
	size_t o = 0;
	while (*p == ' ' || *p == '\t')
		p++;
	if (*p != '[' || !(e = strchr(p, ']')))
		return 0;
	p++;
	while (p < e && (*p == ' ' || *p == '\t'))
		p++;
	for (; p < e && o + 1 < size; p++) {
		if (*p == ' ' || *p == '\t') {
			if (o && buf[o - 1] != ' ')
				buf[o++] = ' ';
		} else
			buf[o++] = *p;
	}
	if (o && buf[o - 1] == ' ')
		o--;
	buf[o] = '\0';
	return 1;
}

/* A cal key's new "key = value" text (with the old line's inline comment). */
static int cal_line(const char *key, const struct rig_channel *cal, const char *old,
		    char *buf, size_t size)
{
	char value[512] = "";
	const char *comment = NULL;

	if (strcmp(key, "cal_slope") == 0)
		snprintf(value, sizeof(value), "%.12g", cal->cal_poly[1]);
	else if (strcmp(key, "cal_offset") == 0)
		snprintf(value, sizeof(value), "%.12g", cal->cal_poly[0]);
	else if (strcmp(key, "cal_poly") == 0) {
		size_t len = 0;
		for (unsigned i = 0; i <= cal->cal_order && i < RIG_MAX_POLY; i++)
			len += (size_t)snprintf(value + len, sizeof(value) - len, "%s%.12g",
						i ? " " : "", cal->cal_poly[i]);
	} else if (strcmp(key, "cal_date") == 0)
		snprintf(value, sizeof(value), "%s", cal->cal_date);
	else
		snprintf(value, sizeof(value), "%.6g", cal->cal_uncertainty);
	/* keep an inline "; comment" of the line being replaced */
	if (old) {
		for (const char *c = strchr(old, '='); c && *c; c++)
			if (*c == ';' && (c[-1] == ' ' || c[-1] == '\t')) {
				comment = c;
				break;
			}
	}
	return snprintf(buf, size, "%s = %s%s%s", key, value, comment ? "  " : "",
			comment ? comment : "") >= (int)size ? -1 : 0;
}

static void free_lines(struct text_line *lines, size_t n)
{
	for (size_t i = 0; i < n; i++)
		free(lines[i].text);
	free(lines);
}

/* The keys a calibration of this order writes, in the order they are written. */
static size_t cal_keys(const struct rig_channel *cal, const char **out)
{
	size_t n = 0;

	if (cal->cal_order == 1) {
		out[n++] = "cal_slope";
		out[n++] = "cal_offset";
	} else {
		out[n++] = "cal_poly";
	}
	if (cal->cal_date[0])
		out[n++] = "cal_date";
	out[n++] = "cal_uncertainty";
	return n;
}

/* The file's lines, each with its line ending (bounded read: common/infile.h). */
static int read_lines(const char *path, struct text_line **out, size_t *n_out,
		      struct ad_error *err)
{
	struct ad_infile in;
	struct text_line *lines = NULL;
	size_t n = 0, cap = 0;
	int rc;

	if ((rc = ad_infile_read(&in, path, RIG_MAX_FILE_BYTES, AD_INFILE_TEXT, err)))
		return rc;
	for (char *p = in.data; *p && !rc;) {
		char *nl = strchr(p, '\n'), *e = nl ? nl : p + strlen(p);
		struct text_line tl = { NULL, nl ? "\n" : "" };
		if (nl && e > p && e[-1] == '\r') {
			tl.eol = "\r\n";
			e--;
		}
		if (n == cap) {
			struct text_line *g = realloc(lines, (cap = cap ? 2 * cap : 64) * sizeof(*g));
			if (!g) {
				rc = AD_ERR_NOMEM;
				break;
			}
			lines = g;
		}
		if (!(tl.text = strndup(p, (size_t)(e - p)))) {
			rc = AD_ERR_NOMEM;
			break;
		}
		lines[n++] = tl;
		p = nl ? nl + 1 : e;
	}
	ad_infile_free(&in);
	if (rc) {
		free_lines(lines, n);
		return ad_error_set(err, rc, "out of memory");
	}
	*out = lines;
	*n_out = n;
	return 0;
}

struct cal_edit {
	const struct rig_channel *cal;
	const char *keys[5];
	size_t n_keys;
	int done[5];		/* keys[i] rewritten in place */
	size_t last_key;	/* the section's last key line: missing keys go after it */
};

/*
 * Rewrites the cal lines of section want in place: a wanted key's line
 * gets the new value (keeping its inline comment), a cal key the new
 * calibration does not use (slope vs poly) is dropped. 1 if found.
 */
static int rewrite_section(struct text_line *lines, size_t n, const char *want,
			   struct cal_edit *ed, struct ad_error *err)
{
	int found = 0;

	for (size_t i = 0; i < n; i++) {
		char sec[128], key[64], tmp[600];
		size_t w;
		if (line_section(lines[i].text, sec, sizeof(sec))) {
			if (found)
				break;
			if (strcmp(sec, want) == 0) {
				found = 1;
				ed->last_key = i;
			}
			continue;
		}
		if (!found)
			continue;
		line_key(lines[i].text, key, sizeof(key));
		if (!key[0])
			continue;
		ed->last_key = i;
		if (!is_cal_key(key))
			continue;
		for (w = 0; w < ed->n_keys && strcmp(key, ed->keys[w]) != 0; w++)
			;
		if (w < ed->n_keys && !ed->done[w] &&
		    cal_line(key, ed->cal, lines[i].text, tmp, sizeof(tmp)) != 0)
			return ad_error_set(err, AD_ERR_ARG, "calibration line too long");
		free(lines[i].text);
		lines[i].text = NULL;
		if (w == ed->n_keys || ed->done[w])
			continue;	/* a cal key the new calibration does not use */
		if (!(lines[i].text = ad_strdup(tmp)))
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		ed->done[w] = 1;
	}
	return found;
}

/* Lines as they were, the missing keys after the section's last key. */
static void write_lines(FILE *fp, const struct text_line *lines, size_t n,
			const struct cal_edit *ed)
{
	for (size_t i = 0; i < n; i++) {
		const char *eol = lines[i].eol[0] ? lines[i].eol : "\n";
		if (lines[i].text)
			fprintf(fp, "%s%s", lines[i].text, lines[i].eol);
		if (i != ed->last_key)
			continue;
		if (!lines[i].eol[0])
			fputs("\n", fp);
		for (size_t w = 0; w < ed->n_keys; w++) {
			char buf[600];
			if (!ed->done[w] && cal_line(ed->keys[w], ed->cal, NULL, buf, sizeof(buf)) == 0)
				fprintf(fp, "%s%s", buf, eol);
		}
	}
}

/* The rewritten file must parse before it replaces the original. */
static int check_parses(const char *path, const char *tmp, struct ad_error *err)
{
	struct rig *check = malloc(sizeof(*check));
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	int rc;

	if (!check)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	rc = rig_load(tmp, check, &e2);
	free(check);
	if (rc)
		return ad_error_set(err, rc, "%s: the updated rig file would not parse: %s", path,
				    e2.msg);
	return 0;
}

int rig_update_calibration(const char *path, const char *name,
			   const struct rig_channel *cal, struct ad_error *err)
{
	static const struct ad_out_opts update = { .flags = AD_OUT_UPDATE };
	struct text_line *lines = NULL;
	struct cal_edit ed = { .cal = cal };
	struct ad_out o;
	char want[64];
	size_t n = 0;
	int rc;

	if (cal->cal_order < 1 || cal->cal_order >= RIG_MAX_POLY)
		return ad_error_set(err, AD_ERR_ARG, "calibration order %u (expected 1..%d)",
				    cal->cal_order, RIG_MAX_POLY - 1);
	ed.n_keys = cal_keys(cal, ed.keys);
	snprintf(want, sizeof(want), "channel %s", name);
	if ((rc = read_lines(path, &lines, &n, err)))
		return rc;
	if ((rc = rewrite_section(lines, n, want, &ed, err)) <= 0) {
		if (rc == 0)
			rc = ad_error_set(err, AD_ERR_NOTFOUND, "%s: no section [channel %s]", path,
					  name);
		free_lines(lines, n);
		return rc;
	}
	/*
	 * Through a symlink, the file it leads to is rewritten and the link
	 * stays (common/outfile.h, AD_OUT_UPDATE): a temporary file beside
	 * that file, checked, then renamed onto it.
	 */
	if ((rc = ad_out_open(&o, path, &update, err)) == 0) {
		write_lines(o.fp, lines, n, &ed);
		if ((rc = ad_out_flush(&o, err)) == 0 &&
		    (rc = check_parses(path, ad_out_tmp_path(&o), err)) == 0)
			rc = ad_out_commit(&o, err);
		else
			ad_out_abort(&o);
	}
	free_lines(lines, n);
	return rc;
}
