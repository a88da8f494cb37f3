/*
 * cmd_fire.c - `aerodaq fire`: a static-fire acquisition with the rig's
 * device into a run file (daq/acquire.h does the work; this file parses
 * options, installs the signal handlers, shows the live status and
 * prints the summary). Manual: docs/man/aerodaq-fire.1.
 */
#include <getopt.h>
#include <math.h>
#include <signal.h>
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
void help_fire(FILE *out);

void help_fire(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq fire --rig RIG -o RUN.csv [options]\n"
		"\n"
		"Records a static fire with the rig's device: a pre-trigger ring buffer,\n"
		"the trigger (fire command on the simulated stand, a force threshold, or at\n"
		"once), and an automatic stop after burnout plus the tail, at the maximum\n"
		"duration, or on Ctrl-C (the first keeps the data, a second cancels).\n"
		"\n"
		"  -r, --rig RIG        rig file (rigs/*.rig)\n"
		"  -o, --output RUN     run file to write (refuses to overwrite)\n"
		"  -f, --force          overwrite RUN if it exists (also --overwrite)\n"
		"  -d, --device URI     use this device instead of the rig's [rig] device\n"
		"      --duration S     stop after S seconds (instead of max_duration_s)\n"
		"  -n, --note TEXT      a note written into the run file\n"
		"  -q, --quiet          no live display or log lines, only the summary\n"
		"      --arm            run the igniter safety sequence ([igniter] section):\n"
		"                       type the rig's name, continuity check, countdown,\n"
		"                       firing pulse (t = 0); any key or Ctrl-C aborts\n"
		"      --yes            skip typing the name (simulated devices only)\n"
		"\n"
		"On a terminal the live line shows elapsed time, force now, peak, samples\n"
		"and dropped scans; otherwise a log line is printed every second.\n"
		"Exit status: 0 recorded (also after one Ctrl-C), 1 cancelled, overrun or\n"
		"device failure (the data up to it is kept), 2 bad rig, device or options.\n");
}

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

int cmd_fire(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "rig", required_argument, NULL, 'r' },
		{ "output", required_argument, NULL, 'o' },
		{ "force", no_argument, NULL, 'f' },
		{ "overwrite", no_argument, NULL, 'f' },
		{ "device", required_argument, NULL, 'd' },
		{ "duration", required_argument, NULL, 'D' },
		{ "note", required_argument, NULL, 'n' },
		{ "quiet", no_argument, NULL, 'q' },
		{ "arm", no_argument, NULL, 'A' },
		{ "yes", no_argument, NULL, 'Y' },
		{ NULL, 0, NULL, 0 },
	};
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = CLI_ERROR;
	struct rig *rig = NULL;
	struct live lv = { 0 };
	const char *rig_path = NULL;
	int c, rc;
	int arm = 0, yes = 0;
	struct fire_arm *fa = NULL;

	o.status_interval_s = 0.1;
	while ((c = getopt_long(argc, argv, "r:o:fd:n:q", longopts, NULL)) != -1) {
		switch (c) {
		case 'r': rig_path = optarg; break;
		case 'o': o.out_path = optarg; break;
		case 'f': o.overwrite = 1; break;
		case 'd': o.device = optarg; break;
		case 'D': o.duration_s = cli_double("--duration", optarg, 1e-3, 86400 * 7); break;
		case 'n': o.note = optarg; break;
		case 'q': lv.quiet = 1; break;
		case 'A': arm = 1; break;
		case 'Y': yes = 1; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind < argc)
		cli_usage_error("unexpected argument '%s'", argv[optind]);
	if (!rig_path)
		cli_usage_error("--rig RIG is required");
	if (!o.out_path)
		cli_usage_error("-o RUN.csv is required");
	cli_install_log(0);
	if (!o.overwrite && access(o.out_path, F_OK) == 0)
		cli_die(2, "%s exists; choose another name or use --force to overwrite it", o.out_path);

	rig = calloc(1, sizeof(*rig));
	if (!rig)
		cli_die(1, "out of memory");
	rc = rig_load(rig_path, rig, &err);
	if (rc)
		cli_die_err(&err);
	o.rig = rig;
	if (yes && !arm)
		cli_usage_error("--yes only goes with --arm");
	if (arm) {
		rc = fire_arm_new(rig, o.device ? o.device : rig->device, yes, &fa, &err);
		if (rc)
			cli_die_err(&err);
		fire_arm_attach(fa, &o);
		lv.quiet = 1;	/* the sequence owns the terminal */
	}

	lv.tty = isatty(STDERR_FILENO);
	o.status = show_status;
	o.status_user = &lv;
	o.stop_requests = acq_cli_signals_install();
	if (fa)
		fire_arm_install_signals(o.stop_requests);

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
	free(rig);
	/* nothing recorded: a setup error names the rig key to fix */
	acq_cli_die_if_unfinished(rc, &res, &err);
	acq_cli_print_result(o.out_path, &res, 1);
	return acq_cli_exit_status(rc, &res, &err, o.out_path);
}

AD_COMMAND(fire, "record a static fire from the rig's device into a run file");
