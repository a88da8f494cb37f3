#include "analysis/cmd/cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "common/log.h"
#include "common/util.h"

/*
 * The commands, by name (sigrok-cli's flat dispatch): an explicit table,
 * no registration at start-up. A new command adds its line here.
 */
extern const struct ad_command ad_cmd_calibrate, ad_cmd_damping, ad_cmd_db, ad_cmd_devices,
	ad_cmd_fire, ad_cmd_inertia, ad_cmd_predict, ad_cmd_rig, ad_cmd_swing, ad_cmd_thrust;
static const struct ad_command *const commands[] = {
	&ad_cmd_calibrate, &ad_cmd_damping, &ad_cmd_db, &ad_cmd_devices, &ad_cmd_fire,
	&ad_cmd_inertia, &ad_cmd_predict, &ad_cmd_rig, &ad_cmd_swing, &ad_cmd_thrust,
};

static char command_name[64] = "aerodaq";

const struct ad_command *const *ad_command_list(size_t *n)
{
	*n = AD_ARRAY_SIZE(commands);
	return commands;
}

const struct ad_command *ad_command_find(const char *name)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(commands); i++)
		if (strcmp(commands[i]->name, name) == 0)
			return commands[i];
	return NULL;
}

void cli_set_command(const char *name)
{
	snprintf(command_name, sizeof(command_name), "aerodaq %s", name);
}

const char *cli_command(void)
{
	return command_name;
}

void cli_die(int status, const char *fmt, ...)
{
	va_list ap;

	fflush(stdout);
	fprintf(stderr, "%s: ", command_name);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	exit(status);
}

void cli_die_err(const struct ad_error *err)
{
	cli_die(ad_exit_status(err->code), "%s",
		err->msg[0] ? err->msg : ad_strerror(err->code));
}

void cli_usage_error(const char *fmt, ...)
{
	va_list ap;

	fflush(stdout);
	fprintf(stderr, "%s: ", command_name);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, "\nTry '%s --help'.\n", command_name);
	exit(2);
}

double cli_double(const char *opt, const char *value, double min, double max)
{
	double v;

	if (ad_parse_double(value, &v) != 0)
		cli_usage_error("%s: expected a number, got '%s'", opt, value);
	if (v < min || v > max)
		cli_usage_error("%s: %s is out of range [%g, %g]", opt, value,
				min, max);
	return v;
}

long cli_long(const char *opt, const char *value, long min, long max)
{
	long v;

	if (ad_parse_long(value, &v) != 0)
		cli_usage_error("%s: expected an integer, got '%s'", opt, value);
	if (v < min || v > max)
		cli_usage_error("%s: %s is out of range [%ld, %ld]", opt, value,
				min, max);
	return v;
}

static void cli_log(enum ad_log_level level, const char *msg, void *user)
{
	static const char *const names[] = { "error", "warning", "", "" };
	int verbose = *(int *)user;

	if (level >= AD_LOG_INFO && !verbose)
		return;
	if (level >= AD_LOG_INFO)
		fprintf(stderr, "%s: %s\n", command_name, msg);
	else
		fprintf(stderr, "%s: %s: %s\n", command_name, names[level], msg);
}

/* The program's one sink: stderr (a process has one). */
static int log_verbose;
static struct ad_log program_log = { cli_log, &log_verbose, 0 };

void cli_install_log(int verbose)
{
	log_verbose = verbose;
}

struct ad_log *cli_log_sink(void)
{
	return &program_log;
}
