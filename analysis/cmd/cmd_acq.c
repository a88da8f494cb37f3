#include "analysis/cmd/cmd_acq.h"

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "analysis/cmd/cli.h"
#include "common/util.h"

static void on_signal(int sig)
{
	(void)sig;
	acq_request_stop();
}

void acq_cli_signals_install(void)
{
	static const int sigs[] = { SIGINT, SIGTERM };

	cli_catch_signals(on_signal, sigs, AD_ARRAY_SIZE(sigs));
	acq_reset_stop();
}

void acq_cli_signals_restore(void)
{
	signal(SIGINT, SIG_DFL);
	signal(SIGTERM, SIG_DFL);
}

int acq_cli_unfinished(int rc, const struct acq_result *res, const struct ad_error *err)
{
	if (res->finished)
		return 0;
	return cli_fail(rc == AD_ERR_NOMEM || rc == AD_ERR_IO ? 1 : 2, "%s", err->msg);
}

void acq_cli_print_result(const char *path, const struct acq_result *res, int show_trigger)
{
	printf("run file: %s\n", path);
	printf("status: %s (%s)\n", res->complete ? "complete" : "incomplete", res->reason);
	printf("rows: %llu at %.6g Hz, t = %.4f .. %.4f s\n",
	       (unsigned long long)res->rows_written, res->rate_hz, res->first_time_s,
	       res->last_time_s);
	if (show_trigger && res->triggered && isfinite(res->peak))
		printf("peak: %.2f %s at t = %.4f s\n", res->peak, res->trigger_unit,
		       res->peak_time_s);
	else if (show_trigger && !res->triggered)
		printf("trigger: never came (times are from the start of the acquisition)\n");
	if (res->clipped)
		printf("clipped: %llu samples at the ends of the ADC range\n",
		       (unsigned long long)res->clipped);
}

int acq_cli_exit_status(int rc, const struct acq_result *res, const struct ad_error *err,
			const char *path)
{
	fflush(stdout);
	if (rc) {
		fprintf(stderr, "%s: %s\n", cli_command(), err->msg);
		return 1;
	}
	if (res->stop == ACQ_STOP_CANCEL) {
		fprintf(stderr, "%s: cancelled; the data so far is in %s (marked incomplete)\n",
			cli_command(), path);
		return 1;
	}
	return 0;
}

void acq_cli_options(const struct acq_cli *c, struct rig *rig, struct acq_options *o)
{
	memset(o, 0, sizeof(*o));
	o->status_interval_s = 0.1;
	o->out_path = c->out_path;
	o->overwrite = c->overwrite;
	o->device = c->device;
	o->duration_s = c->duration_s;
	o->note = c->note;
	o->rig = rig;
}

int acq_cli_end(int rc, const struct acq_result *res, const struct ad_error *err,
		const char *path, int show_trigger)
{
	if (!res->finished)
		return acq_cli_unfinished(rc, res, err);
	acq_cli_print_result(path, res, show_trigger);
	return acq_cli_exit_status(rc, res, err, path);
}
