/*
 * cmd_fire.c - `aerodaq fire`: a static-fire acquisition with the rig's
 * device into a run file (daq/acquire.h does the work; this file parses
 * options, installs the signal handlers, shows the live status and
 * prints the summary). Manual: docs/man/aerodaq-fire.1.
 */
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"
#include "analysis/cmd/cmd_acq.h"
#include "daq/acquire.h"
#include "analysis/cmd/cmd_fire_arm.h"
#include "common/format/rig.h"

int cmd_fire(int argc, char **argv);

struct fire_cli {
	struct acq_cli acq;
	int arm, yes;
};

#define OFF(f) offsetof(struct fire_cli, f)

static const struct cli_opt fire_opts[] = {
	{ .name = "rig", .short_name = 'r', .type = CLI_STRING, .off = OFF(acq.rig_path), .arg = "RIG",
	  .flags = CLI_REQUIRED, .help = "rig file (rigs/*.rig)" },
	ACQ_CLI_OPTS(struct fire_cli),
	{ .name = "arm", .type = CLI_FLAG, .off = OFF(arm),
	  .help = "run the igniter safety sequence ([igniter] section): type the rig's name, "
		  "continuity check, countdown, firing pulse (t = 0); any key or Ctrl-C aborts" },
	{ .name = "yes", .type = CLI_FLAG, .off = OFF(yes),
	  .help = "skip typing the name (simulated devices only)" },
};

static const struct cli_spec spec_fire = {
	.name = "fire",
	.usage = "fire --rig RIG -o RUN.csv [OPTIONS]",
	.about = "Records a static fire with the rig's device: a pre-trigger ring buffer,\n"
		 "the trigger (fire command on the simulated stand, a force threshold, or at\n"
		 "once), and an automatic stop after burnout plus the tail, at the maximum\n"
		 "duration, or on Ctrl-C (the first keeps the data, a second cancels).\n",
	.epilog = "On a terminal the live line shows elapsed time, force now, peak, samples\n"
		  "and dropped scans; otherwise a log line is printed every second.\n"
		  "Exit status: 0 recorded (also after one Ctrl-C), 1 cancelled, overrun or\n"
		  "device failure (the data up to it is kept), 2 bad rig, device or options.\n",
	.max_args = 0,
	.opts = CLI_TABLE(fire_opts),
};

struct live {
	int tty, quiet;
	double last_print;
	int printed;
};

static void show_status(const struct acq_status *st, void *user)
{
	struct live *lv = user;
	char tbuf[32], pbuf[48];

	if (lv->quiet)
		return;
	if (st->triggered)
		snprintf(tbuf, sizeof(tbuf), "t=%+8.3f s", st->time_s);
	else
		snprintf(tbuf, sizeof(tbuf), "pre-trigger %5.1f s", st->elapsed_s);
	if (isfinite(st->peak))
		snprintf(pbuf, sizeof(pbuf), "%9.2f %s", st->peak, st->unit);
	else
		snprintf(pbuf, sizeof(pbuf), "%9s %s", "-", st->unit);
	if (lv->tty) {
		fprintf(stderr, "\r%s  force %9.2f %s  peak %s  samples %llu  dropped %llu%s",
			tbuf, st->force_now, st->unit, pbuf, (unsigned long long)st->samples,
			(unsigned long long)st->dropped,
			st->stopping ? "  stopping (Ctrl-C again cancels)" : " ");
		lv->printed = 1;
	} else {
		double now = ad_now_s();
		if (now - lv->last_print < 1.0 && lv->printed)
			return;
		lv->last_print = now;
		lv->printed = 1;
		fprintf(stderr, "aerodaq fire: %s force %.2f %s peak %s samples %llu dropped %llu%s\n",
			tbuf, st->force_now, st->unit, pbuf, (unsigned long long)st->samples,
			(unsigned long long)st->dropped,
			st->stopping ? " stopping (Ctrl-C again cancels)" : "");
	}
	fflush(stderr);
}

/* The armed sequence, when --arm: 0 or the exit status. */
static int arm_setup(const struct fire_cli *c, const struct rig *rig, struct acq_options *o,
		     struct fire_arm **fa)
{
	struct ad_error err = CLI_ERROR;

	*fa = NULL;
	if (c->yes && !c->arm)
		return cli_usage("--yes only goes with --arm");
	if (!c->arm)
		return 0;
	if (fire_arm_new(rig, c->acq.device ? c->acq.device : rig->device, c->yes, fa, &err))
		return cli_fail_err(&err);
	fire_arm_attach(*fa, o);
	return 0;
}

/* The acquisition with the live display, the armed sequence around it. */
static int record(const struct fire_cli *c, struct rig *rig)
{
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = CLI_ERROR;
	struct live lv = { 0 };
	struct fire_arm *fa = NULL;
	int rc;

	acq_cli_options(&c->acq, rig, &o);
	lv.quiet = c->acq.quiet;
	if ((rc = arm_setup(c, rig, &o, &fa)))
		return rc;
	if (fa)
		lv.quiet = 1;	/* the sequence owns the terminal */
	lv.tty = isatty(STDERR_FILENO);
	o.status = show_status;
	o.status_user = &lv;
	acq_cli_signals_install();
	if (fa)
		fire_arm_install_signals();

	rc = acq_run(&o, &res, &err);
	if (fa) {
		struct ad_error aerr = CLI_ERROR;
		int arc = fire_arm_finish(fa, rc, &err, &aerr);
		fire_arm_free(fa);
		if (arc && !rc) {
			rc = arc;
			err = aerr;
		}
	}
	if (lv.tty && lv.printed && !lv.quiet)
		fputc('\n', stderr);
	acq_cli_signals_restore();
	/* nothing recorded: a setup error names the rig key to fix */
	return acq_cli_end(rc, &res, &err, o.out_path, 1);
}

int cmd_fire(int argc, char **argv)
{
	struct fire_cli c = { 0 };
	struct cli_parsed p;
	struct rig *rig;
	int rc;

	if ((rc = cli_parse(&spec_fire, argc, argv, &c, &p)))
		return rc;
	cli_parsed_free(&p);
	if (!c.acq.overwrite && access(c.acq.out_path, F_OK) == 0)
		return cli_fail(2, "%s exists; choose another name or use --force to overwrite it",
				c.acq.out_path);
	if ((rc = cli_rig_load(c.acq.rig_path, &rig)))
		return rc;
	rc = record(&c, rig);
	free(rig);
	return rc;
}

AD_COMMAND(fire, "record a static fire from the rig's device into a run file");
