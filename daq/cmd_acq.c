#include "daq/cmd_acq.h"

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "common/cli.h"

/*
 * SIGINT and SIGTERM: one stop request each (a second cancels). SIGHUP
 * (the terminal or the ssh link is gone) and SIGPIPE (the output pipe of
 * a session without a terminal is gone) are one lost link, however many
 * signals it brings (a shell relays SIGHUP to its jobs, every later write
 * raises SIGPIPE): the first Ctrl-C's clean stop, asked once, never a
 * cancel (docs/hardware.md, "Operating over ssh").
 */
static void on_signal(int sig)
{
	if ((sig == SIGHUP || sig == SIGPIPE) && acq_stop_requests() > 0)
		return;
	acq_request_stop();
}

void acq_cli_signals_install(void)
{
	static const int sigs[] = { SIGINT, SIGTERM, SIGHUP, SIGPIPE };
	struct sigaction sa;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	for (size_t i = 0; i < sizeof(sigs) / sizeof(sigs[0]); i++)
		sigaddset(&sa.sa_mask, sigs[i]);	/* one handler at a time */
	sa.sa_flags = 0;	/* no SA_RESTART: a blocked read returns at once */
	for (size_t i = 0; i < sizeof(sigs) / sizeof(sigs[0]); i++)
		sigaction(sigs[i], &sa, NULL);
	acq_reset_stop();
}

void acq_cli_signals_restore(void)
{
	signal(SIGINT, SIG_DFL);
	signal(SIGTERM, SIG_DFL);
	signal(SIGHUP, SIG_DFL);
	signal(SIGPIPE, SIG_DFL);
}

void acq_cli_die_if_unfinished(int rc, const struct acq_result *res,
			       const struct ad_error *err)
{
	if (!res->finished)
		cli_die(rc == AD_ERR_NOMEM || rc == AD_ERR_IO ? 1 : 2, "%s", err->msg);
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
