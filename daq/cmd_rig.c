/*
 * cmd_rig.c - `aerodaq rig`: check a rig file, and print the documentation
 * of every rig key from the one key table (daq/rig.c).
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "common/cli.h"
#include "common/util.h"
#include "daq/rig.h"

int cmd_rig(int argc, char **argv);
void help_rig(FILE *out);

void help_rig(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq rig check RIGFILE [--json]\n"
		"       aerodaq rig keys [--markdown]\n"
		"\n"
		"check   Parse and validate a rig file (every key, bound, choice and\n"
		"        cross-key rule) and print what it describes; --json prints it\n"
		"        as one JSON object. A bad file is reported as FILE:LINE: reason\n"
		"        and exits with status 2.\n"
		"keys    Print every rig-file key: section, type, default, allowed values\n"
		"        and meaning (--markdown: as the tables of docs/rigfile.md).\n"
		"\n"
		"See docs/rigfile.md and aerodaq-rig(1).\n");
}

static const char *trigger_name(enum rig_trigger t)
{
	return t == RIG_TRIGGER_THRESHOLD ? "threshold" : t == RIG_TRIGGER_NONE ? "none" : "command";
}

static const char *aref_name(enum daq_aref a)
{
	static const char *const n[] = { "ground", "common", "diff", "other" };
	return (unsigned)a < 4 ? n[a] : "?";
}

static void print_text(const struct rig *r)
{
	printf("%s: ok\n", r->path);
	printf("  rig        %s\n", r->name);
	printf("  device     %s\n", r->device);
	printf("  rate       %g Hz\n", r->rate_hz);
	printf("  trigger    %s", trigger_name(r->trigger));
	if (r->trigger == RIG_TRIGGER_THRESHOLD)
		printf(" (%s > %g)", r->trigger_channel, r->trigger_threshold);
	printf("\n  recording  %g s pre-trigger, %g s tail, at most %g s%s\n", r->pretrigger_s,
	       r->tail_s, r->max_duration_s, r->vertical ? ", vertical stand" : "");
	for (size_t i = 0; i < r->n_channels; i++) {
		const struct rig_channel *c = &r->channels[i];
		printf("  channel    %-12s %-11s %-4s subdevice %d channel %d range %d aref %s, "
		       "cal", c->name, c->quantity, c->unit, c->subdevice, c->channel, c->range,
		       aref_name(c->aref));
		for (unsigned k = 0; k <= c->cal_order; k++)
			printf(" %g", c->cal_poly[k]);
		if (c->cal_date[0])
			printf(" (%s)", c->cal_date);
		if (c->cal_uncertainty > 0)
			printf(" u(slope) %g", c->cal_uncertainty);
		printf("\n");
	}
	if (r->igniter.present) {
		const struct rig_igniter *g = &r->igniter;
		printf("  igniter    %s subdevice %d channel %d", g->output.analog ? "ao" : "dio",
		       g->output.subdevice, g->output.channel);
		if (g->output_device[0])
			printf(" of %s", g->output_device);
		if (g->output.analog)
			printf(" on %g V", g->output.on_value);
		if (g->continuity_present)
			printf(", continuity channel %d (%g..%g V)", g->continuity.channel,
			       g->continuity_min, g->continuity_max);
		printf(", arm timeout %g s, countdown %g s, pulse %g s\n", g->arm_timeout_s,
		       g->countdown_s, g->pulse_s);
	}
	if (r->balance.present) {
		const struct rig_balance *b = &r->balance;
		printf("  balance    angle '%s', pitot '%s', temperature '%s', I_L %g kg m^2, "
		       "release %g deg\n", b->angle_channel, b->pitot_channel,
		       b->temperature_channel, b->inertia_kgm2, b->release_threshold_deg);
	}
}

static void print_json(const struct rig *r)
{
	cJSON *o = cJSON_CreateObject(), *chs;
	char *s;

	cJSON_AddStringToObject(o, "path", r->path);
	cJSON_AddStringToObject(o, "name", r->name);
	cJSON_AddStringToObject(o, "device", r->device);
	cJSON_AddNumberToObject(o, "rate_hz", r->rate_hz);
	cJSON_AddNumberToObject(o, "pretrigger_s", r->pretrigger_s);
	cJSON_AddStringToObject(o, "trigger", trigger_name(r->trigger));
	cJSON_AddStringToObject(o, "trigger_channel", r->trigger_channel);
	cJSON_AddNumberToObject(o, "trigger_threshold", r->trigger_threshold);
	cJSON_AddNumberToObject(o, "tail_s", r->tail_s);
	cJSON_AddNumberToObject(o, "max_duration_s", r->max_duration_s);
	cJSON_AddBoolToObject(o, "vertical", r->vertical);
	chs = cJSON_AddArrayToObject(o, "channels");
	for (size_t i = 0; i < r->n_channels; i++) {
		const struct rig_channel *c = &r->channels[i];
		cJSON *j = cJSON_CreateObject(), *poly = cJSON_AddArrayToObject(j, "calibration");
		cJSON_AddStringToObject(j, "name", c->name);
		cJSON_AddStringToObject(j, "quantity", c->quantity);
		cJSON_AddStringToObject(j, "unit", c->unit);
		cJSON_AddNumberToObject(j, "subdevice", c->subdevice);
		cJSON_AddNumberToObject(j, "channel", c->channel);
		cJSON_AddNumberToObject(j, "range", c->range);
		cJSON_AddStringToObject(j, "aref", aref_name(c->aref));
		for (unsigned k = 0; k <= c->cal_order; k++)
			cJSON_AddItemToArray(poly, cJSON_CreateNumber(c->cal_poly[k]));
		if (c->cal_date[0])
			cJSON_AddStringToObject(j, "cal_date", c->cal_date);
		else
			cJSON_AddNullToObject(j, "cal_date");
		cJSON_AddNumberToObject(j, "cal_uncertainty", c->cal_uncertainty);
		cJSON_AddItemToArray(chs, j);
	}
	if (r->igniter.present) {
		const struct rig_igniter *g = &r->igniter;
		cJSON *j = cJSON_AddObjectToObject(o, "igniter");
		cJSON_AddStringToObject(j, "output", g->output.analog ? "ao" : "dio");
		cJSON_AddStringToObject(j, "output_device",
					g->output_device[0] ? g->output_device : r->device);
		cJSON_AddNumberToObject(j, "output_subdevice", g->output.subdevice);
		cJSON_AddNumberToObject(j, "output_channel", g->output.channel);
		cJSON_AddNumberToObject(j, "on_voltage", g->output.on_value);
		cJSON_AddBoolToObject(j, "continuity", g->continuity_present);
		cJSON_AddNumberToObject(j, "continuity_channel", g->continuity.channel);
		cJSON_AddNumberToObject(j, "continuity_min_v", g->continuity_min);
		cJSON_AddNumberToObject(j, "continuity_max_v", g->continuity_max);
		cJSON_AddNumberToObject(j, "arm_timeout_s", g->arm_timeout_s);
		cJSON_AddNumberToObject(j, "countdown_s", g->countdown_s);
		cJSON_AddNumberToObject(j, "pulse_s", g->pulse_s);
	} else {
		cJSON_AddNullToObject(o, "igniter");
	}
	if (r->balance.present) {
		const struct rig_balance *b = &r->balance;
		cJSON *j = cJSON_AddObjectToObject(o, "balance");
		cJSON_AddNumberToObject(j, "inertia_kgm2", b->inertia_kgm2);
		cJSON_AddStringToObject(j, "angle_channel", b->angle_channel);
		cJSON_AddStringToObject(j, "pitot_channel", b->pitot_channel);
		cJSON_AddStringToObject(j, "temperature_channel", b->temperature_channel);
		cJSON_AddNumberToObject(j, "release_threshold_deg", b->release_threshold_deg);
		cJSON_AddNumberToObject(j, "ref_area_m2", b->ref_area_m2);
		cJSON_AddNumberToObject(j, "ref_length_m", b->ref_length_m);
	} else {
		cJSON_AddNullToObject(o, "balance");
	}
	s = cJSON_Print(o);
	if (!s)
		cli_die(1, "out of memory");
	puts(s);
	free(s);
	cJSON_Delete(o);
}

int cmd_rig(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "json", no_argument, NULL, 'j' },
		{ "markdown", no_argument, NULL, 'm' },
		{ NULL, 0, NULL, 0 },
	};
	const char *sub;
	int json = 0, markdown = 0, c;

	cli_install_log(0);
	if (argc < 2)
		cli_usage_error("expected a subcommand: check RIGFILE, keys");
	sub = argv[1];
	argc--;
	argv++;
	optind = 1;
	while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (c) {
		case 'j': json = 1; break;
		case 'm': markdown = 1; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (strcmp(sub, "keys") == 0) {
		if (optind != argc)
			cli_usage_error("keys takes no file");
		if (json)
			cli_usage_error("keys: --json is not supported (use --markdown)");
		rig_print_keys(stdout, markdown);
		return 0;
	}
	if (strcmp(sub, "check") == 0) {
		static struct rig r;
		struct ad_error err = { 0 };
		if (markdown)
			cli_usage_error("check: --markdown is for 'keys'");
		if (optind + 1 != argc)
			cli_usage_error("check needs exactly one RIGFILE");
		if (rig_load(argv[optind], &r, &err) != 0)
			cli_die_err(&err);
		if (json)
			print_json(&r);
		else
			print_text(&r);
		return 0;
	}
	cli_usage_error("unknown subcommand '%s' (expected check or keys)", sub);
}

AD_COMMAND(rig, "check rig files and list every rig-file key")
