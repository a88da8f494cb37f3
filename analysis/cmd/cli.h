/*
 * cli.h - what every aerodaq command shares (STYLE.md §8): registration
 * in the front end's flat dispatch, fatal-error helpers with the exit
 * status convention (0 ok, 1 failure, 2 usage or bad input), and strict
 * option-value parsing.
 *
 * A command is a file that defines `int cmd_NAME(int argc, char **argv)`
 * and `void help_NAME(FILE *out)` and names them with AD_COMMAND(), listed
 * in cli.c's table;
 * argv[0] is the command's name, so getopt_long works as usual.
 */
#ifndef AD_CLI_H
#define AD_CLI_H

#include <stdio.h>

#include "common/err.h"
#include "common/log.h"

#include "common/version.h"

struct ad_command {
	const char *name;
	const char *summary;	/* one line for `aerodaq help` */
	int (*main)(int argc, char **argv);
	void (*help)(FILE *out);
};

const struct ad_command *ad_command_find(const char *name);
/* Commands sorted by name; *n receives the count. */
const struct ad_command *const *ad_command_list(size_t *n);

/* Defines the command ad_cmd_IDENT (listed in cli.c's table). */
#define AD_COMMAND(ident, summary_text)                                    \
	const struct ad_command ad_cmd_##ident = { #ident, summary_text, cmd_##ident, \
						   help_##ident }

/* Prints "aerodaq CMD: message" to stderr and exits with status. */
_Noreturn void cli_die(int status, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
/* Prints the error's message and exits with ad_exit_status(err->code). */
_Noreturn void cli_die_err(const struct ad_error *err);
/* Sets the name used in messages ("aerodaq thrust"). */
void cli_set_command(const char *name);
const char *cli_command(void);

/*
 * Parses an option's value as a double in [min, max]; on failure prints
 * "aerodaq CMD: --OPT: expected ..., got 'VALUE'" and exits 2.
 */
double cli_double(const char *opt, const char *value, double min, double max);
long cli_long(const char *opt, const char *value, long min, long max);
/* A usage error: message plus "Try 'aerodaq CMD --help'.", exit 2. */
_Noreturn void cli_usage_error(const char *fmt, ...)
	__attribute__((format(printf, 1, 2)));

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

#endif
