/*
 * cli_opt.h - the one option mechanism of every command (STYLE.md §8,
 * after redis' configuration table and sigrok-cli's option tables).
 *
 * A command describes its options in one table, a row an option: long
 * name, short name, the old spellings it still accepts, the value's type
 * (a number with its unit and range, an integer, a choice, a string, a
 * flag, or a value with a parser of its own), the default, the help line
 * and where the value goes (an offset into the command's option struct).
 * The same table drives
 *   - parsing (GNU style: options and arguments in any order, --opt=value,
 *     --opt value, -o value, -abc, "--" ends the options),
 *   - validation (type, unit, range; alternatives that exclude each other;
 *     required options; the count of arguments),
 *   - `aerodaq CMD --help` (cli_help) and
 *   - the manual page's SYNOPSIS (cli_synopsis; tests/cli/test_options.sh
 *     checks every docs/man page against it).
 *
 * Every usage error is one line on stderr, "aerodaq CMD: --OPT: expected
 * ..., got '...'" (or "--OPT needs a value", "unknown option '--x'"),
 * followed by "Try 'aerodaq CMD --help'.", and exit status 2. An old
 * spelling works as before (converted when its unit differs) and prints
 * one line, "aerodaq CMD: note: --old is now --new". docs/options.md lists
 * the options of every command and their old spellings.
 */
#ifndef AD_CLI_OPT_H
#define AD_CLI_OPT_H

#include <stddef.h>
#include <stdio.h>

enum cli_type {
	CLI_SECTION,	/* not an option: a heading of --help (help is its text) */
	CLI_FLAG,	/* no value: int target set to 1 */
	CLI_STRING,	/* const char * target (points into argv) */
	CLI_NUMBER,	/* double target: a finite number in unit, within [min, max] */
	CLI_INTEGER,	/* long target, within [min, max] */
	CLI_CHOICE,	/* const char * target: one of choices ("deg|rad") */
	CLI_CUSTOM,	/* parse(value, target, ...) checks and stores the value */
};

/* cli_opt.flags */
#define CLI_MIN_OPEN 0x01	/* the value must be > min (not >= min) */
#define CLI_MAX_OPEN 0x02	/* the value must be < max */
#define CLI_OPTIONAL 0x04	/* the value may be left out: --fit-cd [APOGEE_M] */
#define CLI_HIDDEN 0x08		/* in neither --help nor the synopsis */
#define CLI_REQUIRED 0x10	/* "--rig RIG is required" when not given */
#define CLI_JOIN 0x20		/* one alternative with the row before (see group) */

/* An old spelling: "--diameter" in metres for "--diameter-mm". */
struct cli_alias {
	const char *name;	/* without the dashes; NULL ends the list */
	const char *unit;	/* CLI_NUMBER: the unit it took (NULL: the option's) */
	double to_unit;		/* its value times this is in the option's unit (0: 1) */
	int synonym;		/* an equal spelling, not an old one: no note */
};

#define CLI_MAX_ALIASES 2

struct cli_opt {
	const char *name;	/* long name without the dashes: "diameter-mm" */
	char short_name;	/* 'v', or 0 */
	enum cli_type type;
	size_t off;		/* offsetof(the command's option struct, field) */
	const char *arg;	/* the value's name in help and synopsis: "MM" */
	const char *help;	/* one line (wrapped by cli_help) */
	const char *def;	/* default as text, set before parsing and shown in --help */
	const char *unit;	/* CLI_NUMBER: "mm", "kg", "" for a pure number */
	double min, max;	/* CLI_NUMBER, CLI_INTEGER: the range in unit (both 0: any;
				   +-INFINITY: open on that side) */
	unsigned flags;		/* CLI_MIN_OPEN ... */
	double scale;		/* the field gets value * scale (0: 1): mm into metres */
	const char *choices;	/* CLI_CHOICE: "single-use|reload|hybrid" */
	/*
	 * CLI_CUSTOM: stores value into target (the field at off); on a bad
	 * value returns non-zero with what was expected in `expected`
	 * ("lowpass:HZ or notch:HZ[:WIDTH]").
	 */
	int (*parse)(const char *value, void *target, char *expected, size_t size);
	/*
	 * > 0: the rows of this group (adjacent in the table) are alternatives
	 * that exclude each other; a CLI_JOIN row belongs to the alternative of
	 * the row before it. The synopsis prints [a | b] ({a | b} if the group
	 * is required, struct cli_group).
	 */
	int group;
	struct cli_alias alias[CLI_MAX_ALIASES];
};

struct cli_group {
	int id;
	const char *what;	/* "motor": "conflicting motor options: ..." (NULL: generic) */
	int required;		/* shown in braces; the command says what is missing */
	const char *why;	/* said after a conflict: "(both remove ...)" */
};

struct cli_spec {
	const char *name;	/* "thrust", or a subcommand's own name: "import" */
	const char *summary;	/* a subcommand's one line in --help */
	const char *usage;	/* lines after "Usage: aerodaq ", '\n'-separated */
	const char *about;	/* description in --help */
	const char *epilog;	/* after the options: notes, exit status */
	const char *args;	/* the arguments in the synopsis: "RUN", "[URI]", "FILE..." */
	int min_args, max_args;	/* max_args < 0: any number */
	const char *args_missing; /* too few arguments: "expected a run file (RUN)" */
	const struct cli_opt *opts;
	size_t n_opts;
	const struct cli_group *groups;
	size_t n_groups;
	const struct cli_spec *subs;	/* subcommands (db, rig, inertia) */
	size_t n_subs;
	const char *sub_what;	/* "subcommand" or "method" in messages */
	int pass_unknown;	/* unknown --KEY[=V] tokens are arguments (db add-*, edit) */
};

#define CLI_TABLE(t) (t), (sizeof(t) / sizeof((t)[0]))

struct cli_parsed {
	const struct cli_spec *sub;	/* the subcommand given, or NULL */
	char **args;			/* the arguments in order (malloc'd array) */
	int n_args;
	const struct cli_opt **given;	/* the rows given (malloc'd) */
	const char **typed;		/* given[i] as the user spelled it: "--delay", "-o" */
	size_t n_given;
	char *names;			/* storage of typed */
};

/*
 * Parses argv[1..argc) (argv[0] is the command's name) by spec into target
 * (the command's option struct): defaults first, then every option, then
 * the checks. Returns 0, or 2 after printing the usage error; out is then
 * freed already. cli_parsed_free frees out (NULL-safe on a zeroed one).
 */
int cli_parse(const struct cli_spec *spec, int argc, char **argv, void *target,
	      struct cli_parsed *out);
void cli_parsed_free(struct cli_parsed *p);
/* 1 if the option with this long name was given. */
int cli_given(const struct cli_parsed *p, const char *name);
/*
 * The option as the user spelled it ("--watch" for --watch-s), for a
 * message about it; "--NAME" when it was not given.
 */
const char *cli_typed(const struct cli_parsed *p, const char *name);

/* --help from the table (usage, about, options with defaults, epilog). */
void cli_help(const struct cli_spec *spec, FILE *out);
/* The manual page's SYNOPSIS section body (roff), from the table. */
void cli_synopsis(const struct cli_spec *spec, FILE *out);
/*
 * One line an option, "CMD[ SUB]<TAB>--name<TAB>unit<TAB>--old,--old": what
 * docs/options.md lists (tests/cli/test_options.sh compares them).
 */
void cli_option_list(const struct cli_spec *spec, FILE *out);

#endif
