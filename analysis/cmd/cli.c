#include "analysis/cmd/cli.h"

#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/plot.h"
#include "common/format/rig.h"
#include "common/log.h"
#include "common/util.h"

/*
 * The commands, by name (sigrok-cli's flat dispatch): an explicit table,
 * no registration at start-up. A new command adds its line here.
 */
extern const struct ad_command ad_cmd_burnrate, ad_cmd_calibrate, ad_cmd_damping, ad_cmd_db,
	ad_cmd_devices, ad_cmd_fire, ad_cmd_inertia, ad_cmd_predict, ad_cmd_rig, ad_cmd_swing,
	ad_cmd_thrust;
static const struct ad_command *const commands[] = {
	&ad_cmd_burnrate, &ad_cmd_calibrate, &ad_cmd_damping, &ad_cmd_db, &ad_cmd_devices, &ad_cmd_fire,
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

/* ---- messages -------------------------------------------------------- */

static void vsay(const char *what, const char *fmt, va_list ap)
{
	fflush(stdout);
	fprintf(stderr, "%s: %s", command_name, what);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
}

int cli_usage(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsay("", fmt, ap);
	va_end(ap);
	fprintf(stderr, "Try '%s --help'.\n", command_name);
	return 2;
}

int cli_fail(int status, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsay("", fmt, ap);
	va_end(ap);
	return status;
}

int cli_fail_err(const struct ad_error *err)
{
	return cli_fail(ad_exit_status(err->code), "%s",
			err->msg[0] ? err->msg : ad_strerror(err->code));
}

void cli_note(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsay("note: ", fmt, ap);
	va_end(ap);
}

/* ---- the log sink ----------------------------------------------------- */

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

/* ---- JSON -------------------------------------------------------------- */

cJSON *cli_json_num(cJSON *o, const char *key, double v)
{
	if (isfinite(v))
		return cJSON_AddNumberToObject(o, key, v);
	return cJSON_AddNullToObject(o, key);
}

cJSON *cli_json_str(cJSON *o, const char *key, const char *v)
{
	if (v && *v)
		return cJSON_AddStringToObject(o, key, v);
	return cJSON_AddNullToObject(o, key);
}

cJSON *cli_json_id(cJSON *o, const char *key, int64_t id)
{
	if (id)
		return cJSON_AddNumberToObject(o, key, (double)id);
	return cJSON_AddNullToObject(o, key);
}

int cli_json_print(cJSON *o, int pretty)
{
	char *s = o ? (pretty ? cJSON_Print(o) : cJSON_PrintUnformatted(o)) : NULL;

	cJSON_Delete(o);
	if (!s)
		return cli_fail(1, "out of memory printing JSON");
	fputs(s, stdout);
	fputc('\n', stdout);
	free(s);
	return 0;
}

/* ---- plots ------------------------------------------------------------- */

int cli_plot_finish(int rc, const struct ad_error *err)
{
	if (rc == 0)
		return 0;
	fflush(stdout);
	cli_warn("no plot: %s", err->msg[0] ? err->msg : ad_strerror(rc));
	return CLI_PLOT_FAILED;
}

int cli_parse_plot(const char *value, void *target, char *expected, size_t size)
{
	if (plot_name_check(value, NULL) != 0) {
		snprintf(expected, size, "an image name ending in .png, .svg, .pdf or .txt");
		return -1;
	}
	*(const char **)target = value;
	return 0;
}

/* ---- values ------------------------------------------------------------ */

/* A unit the unit table knows (factor() == 0): stored as typed, else what was expected. */
static int parse_unit(int (*factor)(const char *, double *), const char *names, const char *v,
		      void *target, char *expected, size_t size)
{
	double f;

	snprintf(expected, size, "%s", names);
	if (factor(v, &f) != 0)
		return -1;
	*(const char **)target = v;
	return 0;
}

int cli_parse_time_unit(const char *v, void *target, char *expected, size_t size)
{
	return parse_unit(ad_time_unit_factor, "s, ms or us", v, target, expected, size);
}

int cli_parse_force_unit(const char *v, void *target, char *expected, size_t size)
{
	return parse_unit(ad_force_unit_factor, "N, kN, lbf, kgf or gf", v, target, expected, size);
}

/* ---- rig files ----------------------------------------------------------- */

int cli_rig_load(const char *path, struct rig **rig)
{
	struct ad_error err = CLI_ERROR;

	*rig = calloc(1, sizeof(**rig));
	if (!*rig)
		return cli_fail(1, "out of memory");
	if (rig_load(path, *rig, &err) != 0) {
		free(*rig);
		*rig = NULL;
		return cli_fail_err(&err);
	}
	return 0;
}

/* ---- the database ------------------------------------------------------ */

int cli_store_open(const char *db, struct store **st)
{
	struct ad_error err = CLI_ERROR;

	*st = NULL;
	if (store_open(db, st, &err) != 0)
		return cli_fail_err(&err);
	return 0;
}

/* ---- signals ---------------------------------------------------------- */

void cli_catch_signals(void (*handler)(int), const int *sigs, size_t n)
{
	struct sigaction sa;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = handler;
	sigemptyset(&sa.sa_mask);
	/* one handler at a time: signals that arrive together are then seen
	 * in the order they came, not last-first */
	for (size_t i = 0; i < n; i++)
		sigaddset(&sa.sa_mask, sigs[i]);
	sa.sa_flags = 0;	/* no SA_RESTART: a blocked read returns at once */
	for (size_t i = 0; i < n; i++)
		sigaction(sigs[i], &sa, NULL);
}

/* ---- the command line ---------------------------------------------------- */

/* Characters a POSIX shell takes literally in a word. */
static int shell_plain(const char *s)
{
	if (!*s)
		return 0;
	for (; *s; s++)
		if (!strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
			    "_@%+=:,./-", *s))
			return 0;
	return 1;
}

void cli_command_line(int argc, char **argv, char *buf, size_t size)
{
	size_t n = (size_t)snprintf(buf, size, "aerodaq");

	for (int i = 0; i < argc && n + 1 < size; i++) {
		const char *a = argv[i];
		if (shell_plain(a)) {
			n += (size_t)snprintf(buf + n, size - n, " %s", a);
			continue;
		}
		/* 'it'\''s': a single quote ends the quoting, is escaped, reopens it */
		n += (size_t)snprintf(buf + n, size - n, " '");
		for (; *a && n + 5 < size; a++)
			n += (size_t)(*a == '\'' ? snprintf(buf + n, size - n, "'\\''")
						: snprintf(buf + n, size - n, "%c", *a));
		if (n + 1 < size)
			n += (size_t)snprintf(buf + n, size - n, "'");
	}
}
