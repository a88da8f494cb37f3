/*
 * cli_opt.c - option tables: parsing, validation, --help and the manual
 * page's synopsis (cli_opt.h).
 */
#include "analysis/cmd/cli_opt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/cmd/cli.h"
#include "common/util.h"

/* --help: the option column's width and the line length. */
#define HELP_LEFT 30
#define HELP_WIDTH 79

/* The tables an argv is parsed against: the command's, and a subcommand's. */
struct ctx {
	const struct cli_spec *spec[2];
	size_t n_spec;
	char *target;
	struct cli_parsed *out;
	size_t n_names, size_names;	/* out->names: used, allocated */
};

/* A NUL-terminated copy of s[0..len) that lives until the parse ends. */
static const char *intern(struct ctx *c, const char *s, size_t len)
{
	char *p;

	if (c->n_names + len + 1 > c->size_names)
		return "--?";	/* cannot happen: the pool holds all of argv */
	p = c->out->names + c->n_names;
	memcpy(p, s, len);
	p[len] = '\0';
	c->n_names += len + 1;
	return p;
}

/* An old spelling whose value is in another unit (converted, and said so). */
static int converts(const struct cli_alias *al)
{
	return al && al->unit && al->to_unit != 0 && al->to_unit != 1;
}

static int is_option_row(const struct cli_opt *o)
{
	return o->type != CLI_SECTION;
}

static int takes_value(const struct cli_opt *o)
{
	return o->type != CLI_FLAG && o->type != CLI_SECTION;
}

/* The row called name (or an old spelling of it) in the specs; *alias its index or -1. */
static const struct cli_opt *find_long(const struct cli_spec *const *spec, size_t n_spec,
				       const char *name, size_t len, int *alias)
{
	for (size_t s = 0; s < n_spec; s++)
		for (size_t i = 0; i < spec[s]->n_opts; i++) {
			const struct cli_opt *o = &spec[s]->opts[i];
			if (!is_option_row(o))
				continue;
			if (strlen(o->name) == len && strncmp(o->name, name, len) == 0) {
				*alias = -1;
				return o;
			}
			for (int a = 0; a < CLI_MAX_ALIASES && o->alias[a].name; a++)
				if (strlen(o->alias[a].name) == len &&
				    strncmp(o->alias[a].name, name, len) == 0) {
					*alias = a;
					return o;
				}
		}
	return NULL;
}

static const struct cli_opt *find_short(const struct ctx *c, char ch)
{
	for (size_t s = 0; s < c->n_spec; s++)
		for (size_t i = 0; i < c->spec[s]->n_opts; i++)
			if (is_option_row(&c->spec[s]->opts[i]) && c->spec[s]->opts[i].short_name == ch)
				return &c->spec[s]->opts[i];
	return NULL;
}

/* "in (0, 100000]", "> 0", ">= 0", "<= 5"; f converts to the unit shown. */
static void range_text(const struct cli_opt *o, double f, char *buf, size_t size)
{
	int lo = o->min != 0 || o->max != 0 ? isfinite(o->min) : 0;
	int hi = o->min != 0 || o->max != 0 ? isfinite(o->max) : 0;

	if (lo && hi)
		snprintf(buf, size, " in %c%g, %g%c", o->flags & CLI_MIN_OPEN ? '(' : '[', o->min * f,
			 o->max * f, o->flags & CLI_MAX_OPEN ? ')' : ']');
	else if (lo)
		snprintf(buf, size, " %s %g", o->flags & CLI_MIN_OPEN ? ">" : ">=", o->min * f);
	else if (hi)
		snprintf(buf, size, " %s %g", o->flags & CLI_MAX_OPEN ? "<" : "<=", o->max * f);
	else
		buf[0] = '\0';
}

static int in_range(const struct cli_opt *o, double v)
{
	if (o->min == 0 && o->max == 0)
		return 1;
	if (o->flags & CLI_MIN_OPEN ? !(v > o->min) : !(v >= o->min))
		return 0;
	return o->flags & CLI_MAX_OPEN ? v < o->max : v <= o->max;
}

/* "deg|rad" -> "deg or rad"; "a|b|c" -> "a, b or c". */
static void choice_text(const char *choices, char *buf, size_t size)
{
	size_t n = 0, k = 0, total = 1;

	for (const char *c = choices; *c; c++)
		total += *c == '|';
	buf[0] = '\0';
	for (const char *c = choices; *c && n + 8 < size; c++) {
		if (*c == '|') {
			k++;
			n += (size_t)snprintf(buf + n, size - n, k + 1 == total ? " or " : ", ");
		} else {
			buf[n++] = *c;
			buf[n] = '\0';
		}
	}
}

static int choice_ok(const char *choices, const char *v)
{
	size_t len = strlen(v);

	for (const char *c = choices; *c;) {
		const char *bar = strchr(c, '|');
		size_t l = bar ? (size_t)(bar - c) : strlen(c);
		if (l == len && strncmp(c, v, l) == 0)
			return 1;
		c += l + (bar ? 1 : 0);
	}
	return 0;
}

/* Stores value into the row's field; 0, or 2 after printing the usage error. */
static int store(const struct cli_opt *o, const struct cli_alias *al, const char *typed,
		 const char *value, char *target)
{
	void *field = target + o->off;
	char why[160], range[96];
	double v, f = al && al->to_unit != 0 ? al->to_unit : 1.0;
	long l;

	switch (o->type) {
	case CLI_FLAG:
		*(int *)field = 1;
		return 0;
	case CLI_STRING:
		*(const char **)field = value;
		return 0;
	case CLI_CHOICE:
		if (!choice_ok(o->choices, value)) {
			choice_text(o->choices, why, sizeof(why));
			return cli_usage("%s: expected %s, got '%s'", typed, why, value);
		}
		*(const char **)field = value;
		return 0;
	case CLI_NUMBER:
		if (ad_parse_double(value, &v) != 0)
			return cli_usage("%s: expected a number, got '%s'", typed, value);
		if (!in_range(o, v * f)) {
			const char *unit = al && al->unit ? al->unit : o->unit;
			range_text(o, 1.0 / f, range, sizeof(range));
			return cli_usage("%s: expected a number%s%s%s%s, got '%s'", typed, range,
					 unit && unit[0] ? " (" : "", unit ? unit : "",
					 unit && unit[0] ? ")" : "", value);
		}
		if (converts(al))
			cli_note("--%s is now --%s (%s %s read as %g %s)", al->name, o->name, value,
				 al->unit, v * f, o->unit);
		*(double *)field = v * f * (o->scale != 0 ? o->scale : 1.0);
		return 0;
	case CLI_INTEGER:
		if (ad_parse_long(value, &l) != 0)
			return cli_usage("%s: expected an integer, got '%s'", typed, value);
		if (!in_range(o, (double)l)) {
			range_text(o, 1.0, range, sizeof(range));
			return cli_usage("%s: expected an integer%s, got '%s'", typed, range, value);
		}
		*(long *)field = l;
		return 0;
	case CLI_CUSTOM:
		why[0] = '\0';
		if (o->parse(value, field, why, sizeof(why)) != 0)
			return cli_usage("%s: expected %s, got '%s'", typed, why[0] ? why : "a valid value",
					 value);
		return 0;
	case CLI_SECTION:
		break;
	}
	return 0;
}

static void set_defaults(const struct cli_spec *spec, char *target)
{
	for (size_t i = 0; i < spec->n_opts; i++) {
		const struct cli_opt *o = &spec->opts[i];
		char why[8];
		double v;
		long l;

		if (!o->def || !is_option_row(o))
			continue;
		if (o->type == CLI_NUMBER && ad_parse_double(o->def, &v) == 0)
			*(double *)(target + o->off) = v * (o->scale != 0 ? o->scale : 1.0);
		else if (o->type == CLI_INTEGER && ad_parse_long(o->def, &l) == 0)
			*(long *)(target + o->off) = l;
		else if (o->type == CLI_STRING || o->type == CLI_CHOICE)
			*(const char **)(target + o->off) = o->def;
		else if (o->type == CLI_CUSTOM)
			o->parse(o->def, target + o->off, why, sizeof(why));
	}
}

/* The spec whose table holds row o. */
static const struct cli_spec *owner(const struct ctx *c, const struct cli_opt *o)
{
	for (size_t s = 0; s < c->n_spec; s++)
		if (o >= c->spec[s]->opts && o < c->spec[s]->opts + c->spec[s]->n_opts)
			return c->spec[s];
	return c->spec[0];
}

/* The first row of o's alternative in its group (CLI_JOIN rows go with the row before). */
static const struct cli_opt *alternative(const struct cli_spec *s, const struct cli_opt *o)
{
	while (o > s->opts && (o->flags & CLI_JOIN))
		o--;
	return o;
}

static int conflict(const struct ctx *c, const struct cli_opt *o, const char *typed)
{
	const struct cli_spec *s = owner(c, o);

	if (o->group <= 0)
		return 0;
	for (size_t i = 0; i < c->out->n_given; i++) {
		const struct cli_opt *g = c->out->given[i];
		if (g->group != o->group || owner(c, g) != s ||
		    alternative(s, g) == alternative(s, o))
			continue;
		const struct cli_group *gr = NULL;
		for (size_t k = 0; k < s->n_groups; k++)
			if (s->groups[k].id == o->group)
				gr = &s->groups[k];
		if (gr && gr->what)
			return cli_usage("conflicting %s options: %s and %s exclude each other; "
					 "give only one%s%s%s", gr->what, c->out->typed[i], typed,
					 gr->why ? " (" : "", gr->why ? gr->why : "", gr->why ? ")" : "");
		return cli_usage("%s and %s conflict: give one of them%s%s%s", c->out->typed[i], typed,
				 gr && gr->why ? " (" : "", gr && gr->why ? gr->why : "",
				 gr && gr->why ? ")" : "");
	}
	return 0;
}

static int record_given(struct ctx *c, const struct cli_opt *o, const char *typed)
{
	int rc = conflict(c, o, typed);

	if (rc)
		return rc;
	for (size_t i = 0; i < c->out->n_given; i++)
		if (c->out->given[i] == o)
			return 0;
	c->out->given[c->out->n_given] = o;
	c->out->typed[c->out->n_given++] = typed;
	return 0;
}

/* A value that is missing: nothing left, or the next token is an option. */
static int missing(int i, int argc, char **argv)
{
	return i >= argc || (strncmp(argv[i], "--", 2) == 0);
}

/* --name[=value] at argv[*i]; 0 or 2. */
static int parse_long_opt(struct ctx *c, int argc, char **argv, int *i, int pass_unknown)
{
	const char *tok = argv[*i], *name = tok + 2, *eq = strchr(name, '=');
	const char *value = eq ? eq + 1 : NULL, *typed;
	size_t len = eq ? (size_t)(eq - name) : strlen(name);
	int a, rc;
	const struct cli_opt *o = find_long(c->spec, c->n_spec, name, len, &a);
	const struct cli_alias *al = o && a >= 0 ? &o->alias[a] : NULL;

	typed = intern(c, tok, len + 2);
	if (!o) {
		if (!pass_unknown)
			return cli_usage("unknown option '%s'", typed);
		c->out->args[c->out->n_args++] = argv[*i];
		if (!eq && *i + 1 < argc)	/* --KEY VALUE: the value goes with it */
			c->out->args[c->out->n_args++] = argv[++*i];
		return 0;
	}
	if (al && !al->synonym && !converts(al))
		cli_note("--%s is now --%s", al->name, o->name);
	if (o->type == CLI_FLAG && value)
		return cli_usage("%s takes no value, got '%s'", typed, value);
	if ((rc = record_given(c, o, typed)))
		return rc;
	if (takes_value(o) && !value) {
		double v;
		if (!(o->flags & CLI_OPTIONAL) && missing(*i + 1, argc, argv))
			return cli_usage("%s needs a value (%s)", typed, o->arg ? o->arg : "a value");
		if (!(o->flags & CLI_OPTIONAL) ||
		    (*i + 1 < argc && argv[*i + 1][0] != '-' && ad_parse_double(argv[*i + 1], &v) == 0))
			value = argv[++*i];
		else
			return 0;	/* an optional value left out */
	}
	return store(o, al, typed, value, c->target);
}

/* -abc or -o VALUE at argv[*i]; 0 or 2. */
static int parse_short_opts(struct ctx *c, int argc, char **argv, int *i)
{
	const char *tok = argv[*i];

	for (const char *p = tok + 1; *p; p++) {
		const struct cli_opt *o = find_short(c, *p);
		char t[3] = { '-', *p, '\0' };
		const char *typed = intern(c, t, 2);
		int rc;

		if (!o)
			return cli_usage("unknown option '%s'", typed);
		if ((rc = record_given(c, o, typed)))
			return rc;
		if (!takes_value(o)) {
			if ((rc = store(o, NULL, typed, NULL, c->target)))
				return rc;
			continue;
		}
		if (p[1])
			return store(o, NULL, typed, p + 1, c->target);
		if (missing(*i + 1, argc, argv))
			return cli_usage("%s needs a value (%s)", typed, o->arg ? o->arg : "a value");
		return store(o, NULL, typed, argv[++*i], c->target);
	}
	return 0;
}

static void join_names(const struct cli_spec *spec, char *buf, size_t size)
{
	size_t n = 0;

	buf[0] = '\0';
	for (size_t i = 0; i < spec->n_subs && n < size; i++)
		n += (size_t)snprintf(buf + n, size - n, "%s%s",
				      i == 0 ? "" : i + 1 == spec->n_subs ? " or " : ", ",
				      spec->subs[i].name);
}

/*
 * The subcommand: the first argument that is not an option's value (any
 * table's options count, so that `inertia --ref-inertia-kgm2 1 torsion`
 * finds torsion). *at its index in argv, or -1.
 */
static int find_sub(const struct cli_spec *spec, int argc, char **argv, int *at)
{
	const struct cli_spec *all[16];
	size_t n = 0;
	char names[256];

	all[n++] = spec;
	for (size_t s = 0; s < spec->n_subs && n < AD_ARRAY_SIZE(all); s++)
		all[n++] = &spec->subs[s];
	*at = -1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		int al;
		if (strcmp(a, "--") == 0) {
			if (i + 1 < argc)
				*at = i + 1;
			break;
		}
		if (a[0] != '-' || !a[1]) {
			*at = i;
			break;
		}
		if (a[1] == '-' && !strchr(a, '=')) {
			const struct cli_opt *o = find_long(all, n, a + 2, strlen(a + 2), &al);
			if (o && takes_value(o) && !(o->flags & CLI_OPTIONAL))
				i++;
		}
	}
	join_names(spec, names, sizeof(names));
	if (*at < 0)
		return cli_usage("expected a %s: %s", spec->sub_what ? spec->sub_what : "subcommand",
				 names);
	for (size_t s = 0; s < spec->n_subs; s++)
		if (strcmp(spec->subs[s].name, argv[*at]) == 0)
			return 0;
	return cli_usage("unknown %s '%s' (expected %s)", spec->sub_what ? spec->sub_what : "subcommand",
			 argv[*at], names);
}

/* After the options: required ones, and the count of arguments. */
static int final_checks(struct ctx *c)
{
	const struct cli_spec *args_spec = c->spec[c->n_spec - 1];

	for (size_t s = 0; s < c->n_spec; s++)
		for (size_t i = 0; i < c->spec[s]->n_opts; i++) {
			const struct cli_opt *o = &c->spec[s]->opts[i];
			if (!(o->flags & CLI_REQUIRED) || !is_option_row(o) || cli_given(c->out, o->name))
				continue;
			if (o->short_name)
				return cli_usage("--%s%s%s is required (-%c%s%s)", o->name,
						 o->arg ? " " : "", o->arg ? o->arg : "", o->short_name,
						 o->arg ? " " : "", o->arg ? o->arg : "");
			return cli_usage("--%s%s%s is required", o->name, o->arg ? " " : "",
					 o->arg ? o->arg : "");
		}
	if (c->out->n_args < args_spec->min_args) {
		if (args_spec->args_missing)
			return cli_usage("%s", args_spec->args_missing);
		return cli_usage("expected %s", args_spec->args ? args_spec->args : "an argument");
	}
	if (args_spec->max_args >= 0 && c->out->n_args > args_spec->max_args)
		return cli_usage("unexpected argument '%s'", c->out->args[args_spec->max_args]);
	return 0;
}

int cli_parse(const struct cli_spec *spec, int argc, char **argv, void *target,
	      struct cli_parsed *out)
{
	struct ctx c = { { spec }, 1, target, out, 0, 0 };
	int sub_at = -1, rc = 0, opts_done = 0;

	memset(out, 0, sizeof(*out));
	if (spec->n_subs) {
		if ((rc = find_sub(spec, argc, argv, &sub_at)))
			return rc;
		for (size_t s = 0; s < spec->n_subs; s++)
			if (strcmp(spec->subs[s].name, argv[sub_at]) == 0)
				out->sub = &spec->subs[s];
		c.spec[c.n_spec++] = out->sub;
	}
	out->args = calloc((size_t)argc + 1, sizeof(*out->args));
	out->given = calloc((size_t)argc + 1, sizeof(*out->given));
	out->typed = calloc((size_t)argc + 1, sizeof(*out->typed));
	/* every spelling kept: a long one is at most its token, -abc makes three of 3 bytes */
	for (int i = 0; i < argc; i++)
		c.size_names += 3 * strlen(argv[i]) + 3;
	out->names = malloc(c.size_names);
	if (!out->args || !out->given || !out->typed || !out->names) {
		cli_parsed_free(out);
		return cli_fail(1, "out of memory");
	}
	for (size_t s = 0; s < c.n_spec; s++)
		set_defaults(c.spec[s], target);
	for (int i = 1; i < argc && !rc; i++) {
		const char *a = argv[i];
		if (i == sub_at)
			continue;
		if (opts_done || a[0] != '-' || !a[1])
			out->args[out->n_args++] = argv[i];
		else if (strcmp(a, "--") == 0)
			opts_done = 1;
		else if (a[1] == '-')
			rc = parse_long_opt(&c, argc, argv, &i, c.spec[c.n_spec - 1]->pass_unknown);
		else
			rc = parse_short_opts(&c, argc, argv, &i);
	}
	if (!rc)
		rc = final_checks(&c);
	if (rc)
		cli_parsed_free(out);
	return rc;
}

void cli_parsed_free(struct cli_parsed *p)
{
	free(p->args);
	free(p->given);
	free(p->typed);
	free(p->names);
	memset(p, 0, sizeof(*p));
}

int cli_given(const struct cli_parsed *p, const char *name)
{
	for (size_t i = 0; i < p->n_given; i++)
		if (strcmp(p->given[i]->name, name) == 0)
			return 1;
	return 0;
}

const char *cli_typed(const struct cli_parsed *p, const char *name)
{
	for (size_t i = 0; i < p->n_given; i++)
		if (strcmp(p->given[i]->name, name) == 0)
			return p->typed[i];
	return NULL;
}

/* ---- --help --------------------------------------------------------- */

/* text starting at column col, wrapped at HELP_WIDTH, continued at column indent. */
static void wrap(FILE *out, const char *text, size_t col, size_t indent)
{
	const char *p = text;

	while (*p) {
		size_t room = HELP_WIDTH > col + 20 ? HELP_WIDTH - col : 20, len = 0;
		/* the most whole words that fit (at least one) */
		for (size_t k = 0; p[k];) {
			size_t w = k;
			while (p[w] && p[w] != ' ')
				w++;
			if (w > room && len > 0)
				break;
			len = w;
			k = w;
			while (p[k] == ' ')
				k++;
		}
		fprintf(out, "%.*s\n", (int)len, p);
		p += len;
		while (*p == ' ')
			p++;
		if (*p)
			fprintf(out, "%*s", (int)indent, "");
		col = indent;
	}
	if (!*text)
		fputc('\n', out);
}

static void help_row(FILE *out, const struct cli_opt *o)
{
	char left[96], text[512];
	size_t n;

	if (o->type == CLI_SECTION) {
		fprintf(out, "\n%s\n", o->help);
		return;
	}
	if (o->flags & CLI_HIDDEN)
		return;
	if (o->short_name)
		n = (size_t)snprintf(left, sizeof(left), "  -%c, --%s", o->short_name, o->name);
	else
		n = (size_t)snprintf(left, sizeof(left), "      --%s", o->name);
	if (o->arg && n < sizeof(left))
		snprintf(left + n, sizeof(left) - n, o->flags & CLI_OPTIONAL ? " [%s]" : " %s", o->arg);
	n = (size_t)snprintf(text, sizeof(text), "%s", o->help ? o->help : "");
	if (o->def && n < sizeof(text))
		snprintf(text + n, sizeof(text) - n, " (default %s%s%s)", o->def,
			 o->type == CLI_NUMBER && o->unit && o->unit[0] ? " " : "",
			 o->type == CLI_NUMBER && o->unit ? o->unit : "");
	if (strlen(left) >= HELP_LEFT) {
		fprintf(out, "%s\n%*s", left, HELP_LEFT + 1, "");
	} else {
		fprintf(out, "%-*s ", HELP_LEFT, left);
	}
	wrap(out, text, HELP_LEFT + 1, HELP_LEFT + 1);
}

static void help_rows(FILE *out, const struct cli_spec *s, const char *heading)
{
	if (!s->n_opts)
		return;
	if (s->opts[0].type != CLI_SECTION)
		fprintf(out, "\n%s\n", heading);
	for (size_t i = 0; i < s->n_opts; i++)
		help_row(out, &s->opts[i]);
}

void cli_help(const struct cli_spec *spec, FILE *out)
{
	const char *u = spec->usage ? spec->usage : spec->name;
	int first = 1;

	while (*u) {
		const char *nl = strchr(u, '\n');
		int len = nl ? (int)(nl - u) : (int)strlen(u);
		fprintf(out, "%s aerodaq %.*s\n", first ? "Usage:" : "      ", len, u);
		first = 0;
		u += len + (nl ? 1 : 0);
	}
	if (spec->about)
		fprintf(out, "\n%s", spec->about);
	help_rows(out, spec, spec->n_subs ? "Options of every subcommand:" : "Options:");
	for (size_t s = 0; s < spec->n_subs; s++) {
		const struct cli_spec *sub = &spec->subs[s];
		fprintf(out, "\n%s %s\n", sub->name, sub->args ? sub->args : "");
		if (sub->summary) {
			fputs("  ", out);
			wrap(out, sub->summary, 2, 2);
		}
		for (size_t i = 0; i < sub->n_opts; i++)
			help_row(out, &sub->opts[i]);
	}
	if (spec->epilog)
		fprintf(out, "\n%s", spec->epilog);
}

/* ---- the manual page's synopsis (roff) ------------------------------ */

/* s with '-' and '\' escaped for roff. */
static void roff(FILE *out, const char *s)
{
	for (; *s; s++) {
		if (*s == '-' || *s == '\\')
			fputc('\\', out);
		fputc(*s, out);
	}
}

static void roff_word(FILE *out, const char *font, const char *s, size_t len)
{
	fprintf(out, "\\f%s", font);
	for (size_t i = 0; i < len; i++) {
		if (s[i] == '-' || s[i] == '\\')
			fputc('\\', out);
		fputc(s[i], out);
	}
	fputs("\\fR", out);
}

/* "[motor|vehicle] NAME...": words in capitals italic, others bold. */
static void roff_args(FILE *out, const char *args)
{
	const char *p = args;

	while (*p) {
		size_t len = strcspn(p, " []{}|.");
		if (len) {
			int caps = 1;
			for (size_t i = 0; i < len; i++)
				if (p[i] >= 'a' && p[i] <= 'z')
					caps = 0;
			roff_word(out, caps ? "I" : "B", p, len);
			p += len;
		} else {
			fputc(*p++, out);
		}
	}
}

static void roff_opt(FILE *out, const struct cli_opt *o)
{
	fputs("\\fB\\-\\-", out);
	roff(out, o->name);
	fputs("\\fR", out);
	if (o->arg) {
		fputs(o->flags & CLI_OPTIONAL ? " [\\fI" : " \\fI", out);
		roff(out, o->arg);
		fputs(o->flags & CLI_OPTIONAL ? "\\fR]" : "\\fR", out);
	}
}

static int group_required(const struct cli_spec *s, int id)
{
	for (size_t k = 0; k < s->n_groups; k++)
		if (s->groups[k].id == id)
			return s->groups[k].required;
	return 0;
}

static void synopsis_rows(FILE *out, const struct cli_spec *s)
{
	for (size_t i = 0; i < s->n_opts; i++) {
		const struct cli_opt *o = &s->opts[i];
		if (!is_option_row(o) || (o->flags & CLI_HIDDEN))
			continue;
		if (o->group > 0) {
			int req = group_required(s, o->group);
			size_t j = i;
			/* an alternative a line: "{a", "| b", "| c}" */
			fputs(req ? "{" : "[", out);
			for (; j < s->n_opts && s->opts[j].group == o->group; j++) {
				if (j > i)
					fputs(s->opts[j].flags & CLI_JOIN ? " " : "\n| ", out);
				roff_opt(out, &s->opts[j]);
			}
			fputs(req ? "}\n" : "]\n", out);
			i = j - 1;
			continue;
		}
		if (!(o->flags & CLI_REQUIRED))
			fputc('[', out);
		roff_opt(out, o);
		fputs(o->flags & CLI_REQUIRED ? "\n" : "]\n", out);
	}
}

void cli_synopsis(const struct cli_spec *spec, FILE *out)
{
	size_t forms = spec->n_subs ? spec->n_subs : 1;

	for (size_t f = 0; f < forms; f++) {
		const struct cli_spec *sub = spec->n_subs ? &spec->subs[f] : NULL;
		const char *args = sub ? sub->args : spec->args;
		if (f > 0)
			fputs(".br\n", out);
		fputs(".B aerodaq ", out);
		roff(out, spec->name);
		fputc('\n', out);
		synopsis_rows(out, spec);
		if (sub) {
			roff_word(out, "B", sub->name, strlen(sub->name));
			fputc('\n', out);
			synopsis_rows(out, sub);
		}
		if (args && args[0]) {
			roff_args(out, args);
			fputc('\n', out);
		}
	}
}

/* ---- the option list of docs/options.md ----------------------------- */

static void list_rows(const char *cmd, const char *sub, const struct cli_spec *s, FILE *out)
{
	for (size_t i = 0; i < s->n_opts; i++) {
		const struct cli_opt *o = &s->opts[i];
		if (!is_option_row(o) || (o->flags & CLI_HIDDEN))
			continue;
		fprintf(out, "%s%s%s\t--%s\t%s\t", cmd, sub ? " " : "", sub ? sub : "", o->name,
			o->type == CLI_NUMBER && o->unit ? o->unit : "");
		for (int a = 0; a < CLI_MAX_ALIASES && o->alias[a].name; a++)
			fprintf(out, "%s--%s", a ? "," : "", o->alias[a].name);
		fputc('\n', out);
	}
}

void cli_option_list(const struct cli_spec *spec, FILE *out)
{
	list_rows(spec->name, NULL, spec, out);
	for (size_t s = 0; s < spec->n_subs; s++)
		list_rows(spec->name, spec->subs[s].name, &spec->subs[s], out);
}
