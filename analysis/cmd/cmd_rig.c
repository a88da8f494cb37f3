/*
 * cmd_rig.c - `aerodaq rig`: check a rig file, and print the documentation
 * of every rig key from the one key table (daq/rig.c).
 */
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli.h"
#include "common/util.h"
#include "common/format/rig.h"

int cmd_rig(int argc, char **argv);

struct rig_cli {
	int json, markdown;
};

static const struct cli_opt rig_check_opts[] = {
	{ .name = "json", .type = CLI_FLAG, .off = offsetof(struct rig_cli, json),
	  .help = "print what the file describes as one JSON object" },
};

static const struct cli_opt rig_keys_opts[] = {
	{ .name = "markdown", .type = CLI_FLAG, .off = offsetof(struct rig_cli, markdown),
	  .help = "as the tables of docs/rigfile.md" },
};

static const struct cli_spec rig_subs[] = {
	{ .name = "check", .args = "RIGFILE", .min_args = 1, .max_args = 1,
	  .args_missing = "check needs exactly one RIGFILE",
	  .summary = "parse and validate a rig file (every key, bound, choice and cross-key "
		     "rule) and print what it describes; a bad file is reported as FILE:LINE: "
		     "reason and exits with status 2",
	  .opts = CLI_TABLE(rig_check_opts) },
	{ .name = "keys", .max_args = 0,
	  .summary = "print every rig-file key: section, type, default, allowed values and meaning",
	  .opts = CLI_TABLE(rig_keys_opts) },
};

static const struct cli_spec spec_rig = {
	.name = "rig",
	.usage = "rig check RIGFILE [--json]\nrig keys [--markdown]",
	.about = "Checks rig files and documents every rig-file key from the one key table.\n",
	.epilog = "See docs/rigfile.md and aerodaq-rig(1).\n",
	.subs = CLI_TABLE(rig_subs),
};

static const char *trigger_name(enum rig_trigger t)
{
	return t == RIG_TRIGGER_THRESHOLD ? "threshold" : t == RIG_TRIGGER_NONE ? "none" : "command";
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
		       rig_aref_name(c->aref));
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
	if (r->motor.present)
		printf("  motor      throat %g mm, exit %g mm, grain %s, propellant %g kg (0: unknown)\n",
		       r->motor.throat_mm, r->motor.exit_mm, r->motor.grain[0] ? r->motor.grain : "unknown",
		       r->motor.prop_mass_kg);
}

static int print_json(const struct rig *r)
{
	cJSON *o = cJSON_CreateObject(), *chs;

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
		cJSON_AddStringToObject(j, "aref", rig_aref_name(c->aref));
		for (unsigned k = 0; k <= c->cal_order; k++)
			cJSON_AddItemToArray(poly, cJSON_CreateNumber(c->cal_poly[k]));
		if (c->cal_date[0])
			cJSON_AddStringToObject(j, "cal_date", c->cal_date);
		else
			cJSON_AddNullToObject(j, "cal_date");
		cJSON_AddNumberToObject(j, "cal_uncertainty", c->cal_uncertainty);
		cJSON_AddStringToObject(j, "role", rig_role_name(c->role));
		cJSON_AddStringToObject(j, "pressure_reference", rig_pressure_reference_name(c->pressure_reference));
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
	cli_json_num(o, "ambient_pa", r->ambient_pa > 0 ? r->ambient_pa : NAN);
	if (r->motor.present) {
		cJSON *j = cJSON_AddObjectToObject(o, "motor");
		cli_json_num(j, "throat_mm", r->motor.throat_mm > 0 ? r->motor.throat_mm : NAN);
		cli_json_num(j, "exit_mm", r->motor.exit_mm > 0 ? r->motor.exit_mm : NAN);
		cli_json_str(j, "grain", r->motor.grain);
		cli_json_num(j, "prop_mass_kg", r->motor.prop_mass_kg > 0 ? r->motor.prop_mass_kg : NAN);
	} else {
		cJSON_AddNullToObject(o, "motor");
	}
	return cli_json_print(o, 1);
}

int cmd_rig(int argc, char **argv)
{
	struct rig_cli o = { 0 };
	struct cli_parsed p;
	struct ad_error err = CLI_ERROR;
	struct rig *r;
	int rc;

	if ((rc = cli_parse(&spec_rig, argc, argv, &o, &p)))
		return rc;
	if (strcmp(p.sub->name, "keys") == 0) {
		cli_parsed_free(&p);
		rig_print_keys(stdout, o.markdown);
		return 0;
	}
	r = calloc(1, sizeof(*r));
	if (!r)
		rc = cli_fail(1, "out of memory");
	else if (rig_load(p.args[0], r, &err) != 0)
		rc = cli_fail_err(&err);
	else if (o.json)
		rc = print_json(r);
	else
		print_text(r);
	free(r);
	cli_parsed_free(&p);
	return rc;
}

AD_COMMAND(rig, "check rig files and list every rig-file key");
