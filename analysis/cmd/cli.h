/*
 * cli.h - what every aerodaq command shares (STYLE.md §8): its entry in
 * the front end's flat dispatch, the messages and exit statuses (0 ok,
 * 1 failure, 2 usage or bad input), the log sink, and the small helpers
 * several commands need once: JSON values, the end of a plot, the
 * database, the command line as typed.
 *
 * A command is a file that defines `int cmd_NAME(int argc, char **argv)`
 * and `static const struct cli_spec spec_NAME` (its option table,
 * cli_opt.h) and names them with AD_COMMAND(), listed in cli.c's table.
 * argv[0] is the command's name. A command returns its exit status; no
 * helper exits: each returns a status up to the command's main.
 */
#ifndef AD_CLI_H
#define AD_CLI_H

#include <stdint.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli_opt.h"
#include "analysis/db/store.h"
#include "common/err.h"
#include "common/log.h"
#include "common/version.h"

struct ad_command {
	const char *name;
	const char *summary;	/* one line for `aerodaq help` */
	int (*main)(int argc, char **argv);
	const struct cli_spec *spec;	/* options: parsing, --help, synopsis */
};

const struct ad_command *ad_command_find(const char *name);
/* Commands sorted by name; *n receives the count. */
const struct ad_command *const *ad_command_list(size_t *n);

/* Defines the command ad_cmd_IDENT (listed in cli.c's table). */
#define AD_COMMAND(ident, summary_text)                                              \
	const struct ad_command ad_cmd_##ident = { #ident, summary_text, cmd_##ident, \
						   &spec_##ident }

/* Sets the name used in messages ("aerodaq thrust"). */
void cli_set_command(const char *name);
const char *cli_command(void);

/* ---- messages: each prints one line and returns the exit status ------ */

/* "aerodaq CMD: message" and "Try 'aerodaq CMD --help'."; returns 2. */
int cli_usage(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* "aerodaq CMD: message"; returns status. */
int cli_fail(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The error's message; returns ad_exit_status(err->code). */
int cli_fail_err(const struct ad_error *err);
/* "aerodaq CMD: note: message" (an old option spelling, a hint). */
void cli_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/*
 * The program's log sink: warnings and errors to stderr prefixed with the
 * command's name, info and debug too when verbose. Every error object a
 * command hands to the library carries it: struct ad_error err = CLI_ERROR;
 */
void cli_install_log(int verbose);
struct ad_log *cli_log_sink(void);
#define CLI_ERROR AD_ERROR_INIT(cli_log_sink())
/* A command's own warnings and notes, through the same sink. */
#define cli_warn(...) ad_log_msg(cli_log_sink(), AD_LOG_WARN, __VA_ARGS__)
#define cli_info(...) ad_log_msg(cli_log_sink(), AD_LOG_INFO, __VA_ARGS__)

/* ---- JSON (cJSON): a value that is not known is null, never NaN ------- */

cJSON *cli_json_num(cJSON *o, const char *key, double v);
/* NULL or "" is null. */
cJSON *cli_json_str(cJSON *o, const char *key, const char *v);
/* A record id; 0 (none) is null. */
cJSON *cli_json_id(cJSON *o, const char *key, int64_t id);
/* Prints o (indented if pretty) and a newline, deletes it; 0, or 1 out of memory. */
int cli_json_print(cJSON *o, int pretty);

/* ---- the end of a plot ------------------------------------------------ */

/*
 * Every command ends a plot alike: rc 0 (the plot was made) returns 0;
 * otherwise the one warning "aerodaq CMD: warning: no plot: MESSAGE" (the
 * script and data files are kept when they were written) and exit status
 * CLI_PLOT_FAILED. The numbers are printed all the same, before.
 */
#define CLI_PLOT_FAILED 1
int cli_plot_finish(int rc, const struct ad_error *err);
/* --plot's value check (a CLI_CUSTOM parser): an image name plot_new accepts. */
int cli_parse_plot(const char *value, void *target, char *expected, size_t size);

/* ---- values several commands take -------------------------------------- */

/* A time unit of the unit table (s, ms, us; case-insensitive): CLI_CUSTOM. */
int cli_parse_time_unit(const char *value, void *target, char *expected, size_t size);
/* A force unit of the unit table (N, kN, lbf, kgf, gf): CLI_CUSTOM. */
int cli_parse_force_unit(const char *value, void *target, char *expected, size_t size);

/*
 * The four options of a foreign balance record, the same in every command
 * that reads one (docs/options.md): rows for a table whose struct T has
 * the fields angle_unit, angle_col, time_col and time_unit.
 */
#define CLI_OPTS_ANGLE_RECORD(T)                                                              \
	{ .name = "angle-unit", .type = CLI_CHOICE, .choices = "deg|rad",                      \
	  .off = offsetof(T, angle_unit), .arg = "deg|rad",                                 \
	  .help = "angle unit of a foreign file" },                                            \
	{ .name = "angle-column", .type = CLI_STRING, .off = offsetof(T, angle_col),        \
	  .arg = "COL", .help = "angle column of a foreign file (name or 1-based index)" },    \
	{ .name = "time-column", .type = CLI_STRING, .off = offsetof(T, time_col),          \
	  .arg = "COL", .help = "time column of a foreign file (name or 1-based index)" },     \
	{ .name = "time-unit", .type = CLI_CUSTOM, .parse = cli_parse_time_unit,               \
	  .off = offsetof(T, time_unit), .arg = "s|ms|us",                                  \
	  .help = "time unit of a foreign file" }

/* ---- rig files ------------------------------------------------------- */

struct rig;
/* The rig file at path, loaded into *rig (malloc'd; free it); 0 or the exit status. */
int cli_rig_load(const char *path, struct rig **rig);

/* ---- the database ---------------------------------------------------- */

/*
 * Opens the database of --db (NULL: $AERODAQ_DB or the default path,
 * analysis/db/store.h). Returns 0, or the exit status after printing why.
 */
int cli_store_open(const char *db, struct store **st);

/* ---- signals --------------------------------------------------------- */

/*
 * One sigaction for the n signals: handler, no SA_RESTART (a blocked
 * read returns at once with EINTR), nothing blocked while it runs. The
 * commands that watch for Ctrl-C (fire, swing, fire --arm, devices --watch)
 * all install theirs through it.
 */
void cli_catch_signals(void (*handler)(int), const int *sigs, size_t n);

/* ---- the command line as typed -------------------------------------- */

/*
 * "aerodaq CMD ARG..." into buf, each argument quoted for a POSIX shell
 * where it needs it (so the line can be pasted back): stored with a
 * result (--store) to say how it was made. Truncated to size.
 */
void cli_command_line(int argc, char **argv, char *buf, size_t size);

#endif
