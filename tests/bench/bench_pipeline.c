/*
 * bench_pipeline.c - the acquisition pipeline at full speed: simulated
 * stand (speed=max) -> acquire loop -> run file, in ADC samples per
 * second (scans x channels), for 1 and 4 channels. Baselines measured in
 * the same run: the sim alone (generating into memory) and a bare write
 * loop writing the same number of bytes (the disk/page-cache ceiling,
 * what `dd` would measure). Then the same on a loaded machine: a spinning
 * child process per other core keeps every core but one busy while the
 * three are measured again. Goal: 10 M samples/s for one channel, quiet
 * and loaded. Not a test: prints figures (docs/sim.md, docs/benchmarks.md).
 */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/util.h"
#include "daq/acquire.h"
#include "daq/backend.h"
#include "common/format/rig.h"

/* The goal for the pipeline, quiet or loaded (docs/benchmarks.md). */
#define PIPELINE_GOAL_SAMPLES_S 10e6
/* At most this many spinners (one per other core). */
#define SPINNERS_MAX 64

static char dir[64];

static double file_bytes(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 ? (double)st.st_size : 0;
}

/* The pipeline: returns seconds; *bytes the run file's size. */
static double run_pipeline(size_t n_chan, double seconds, double rate, double *bytes,
			   uint64_t *rows)
{
	char rig_path[128], run_path[128];
	FILE *f;
	struct rig *r = calloc(1, sizeof(*r));
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = AD_ERROR_INIT(NULL);

	snprintf(rig_path, sizeof(rig_path), "%s/bench.rig", dir);
	snprintf(run_path, sizeof(run_path), "%s/bench.csv", dir);
	f = fopen(rig_path, "w");
	fprintf(f, "[rig]\nname = bench\n"
		   "device = sim:stand?noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&speed=max\n"
		   "rate_hz = %g\ntrigger = none\npretrigger_s = 0\nmax_duration_s = %g\n", rate, seconds);
	for (size_t c = 0; c < n_chan; c++)
		fprintf(f, "[channel c%zu]\nquantity = %s\nunit = N\nchannel = %zu\ncal_slope = 98.0665\n",
			c, c == 0 ? "force" : "voltage", c);
	fclose(f);
	if (rig_load(rig_path, r, &err) != 0) {
		fprintf(stderr, "bench: %s\n", err.msg);
		exit(1);
	}
	o.rig = r;
	o.out_path = run_path;
	o.overwrite = 1;
	double t0 = ad_now_s();
	if (acq_run(&o, &res, &err) != 0) {
		fprintf(stderr, "bench: %s\n", err.msg);
		exit(1);
	}
	double el = ad_now_s() - t0;
	*bytes = file_bytes(run_path);
	*rows = res.rows_written;
	free(r);
	return el;
}

/* The sim alone: n scans generated into memory through daq_sim_ops. */
static double run_sim_only(size_t n_chan, uint64_t scans, double rate)
{
	void *priv;
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct daq_channel_req req[4];
	struct daq_channel_info info[4];
	struct daq_stream_config cfg = { rate, n_chan, req, 0, 0 };
	double actual;
	size_t chunk = 65536;
	uint32_t *buf = malloc(chunk * n_chan * sizeof(uint32_t));

	for (size_t c = 0; c < n_chan; c++)
		req[c] = (struct daq_channel_req){ "c", 0, (int)c, 0, DAQ_AREF_GROUND };
	if (daq_sim_ops.open("stand?noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&speed=max", &priv, &err) ||
	    daq_sim_ops.configure(priv, &cfg, &actual, info, &err) || daq_sim_ops.start(priv, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		exit(1);
	}
	double t0 = ad_now_s();
	uint64_t got = 0;
	while (got < scans) {
		long r = daq_sim_ops.read(priv, buf, chunk, 0, &err);
		if (r <= 0)
			break;
		got += (uint64_t)r;
	}
	double el = ad_now_s() - t0;
	daq_sim_ops.close(priv);
	free(buf);
	return el;
}

/* The ceiling: the same bytes through write(2) in 1 MiB blocks, one fsync per second. */
static double run_bare_write(double bytes)
{
	char path[128];
	size_t blk = 1 << 20;
	char *b = malloc(blk);
	int fd;

	memset(b, '7', blk);
	snprintf(path, sizeof(path), "%s/bare.bin", dir);
	fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	double t0 = ad_now_s(), last = t0;
	for (double left = bytes; left > 0; left -= (double)blk) {
		size_t n = left < (double)blk ? (size_t)left : blk;
		if (write(fd, b, n) != (ssize_t)n)
			break;
		if (ad_now_s() - last >= 1.0) {
			fsync(fd);
			last = ad_now_s();
		}
	}
	fsync(fd);
	double el = ad_now_s() - t0;
	close(fd);
	unlink(path);
	free(b);
	return el;
}

/*
 * The load: one child per core but one, each spinning on the CPU until
 * killed (PR_SET_PDEATHSIG kills it if the benchmark dies first). Returns
 * how many were started; their pids in pid[].
 */
static int spinners_start(pid_t *pid)
{
	long cores = sysconf(_SC_NPROCESSORS_ONLN);
	int n = cores > 1 ? (int)(cores - 1) : 1, started = 0;

	if (n > SPINNERS_MAX)
		n = SPINNERS_MAX;
	for (int i = 0; i < n; i++) {
		pid_t p = fork();
		if (p == 0) {
			volatile unsigned long spin = 0;
			prctl(PR_SET_PDEATHSIG, SIGKILL);
			if (getppid() == 1)
				_exit(0);
			for (;;)
				spin++;
		}
		if (p < 0) {
			perror("bench_pipeline: fork");
			break;
		}
		pid[started++] = p;
	}
	return started;
}

static void spinners_stop(const pid_t *pid, int n)
{
	for (int i = 0; i < n; i++) {
		kill(pid[i], SIGKILL);
		waitpid(pid[i], NULL, 0);
	}
}

/* One measurement of nc channels; returns the pipeline's samples/s. */
static double measure(size_t nc, double rate)
{
	double seconds = (nc == 1 ? 8e6 : 3e6) / rate;	/* scans / rate */
	double bytes;
	uint64_t rows;
	double tp = run_pipeline(nc, seconds, rate, &bytes, &rows);
	double ts = run_sim_only(nc, rows, rate);
	double tw = run_bare_write(bytes);
	double samples = (double)rows * (double)nc, sps = samples / tp;
	char p[128];

	printf("  %zu channel%s: %llu scans, %.1f MB run file\n", nc, nc > 1 ? "s" : "",
	       (unsigned long long)rows, bytes / 1e6);
	printf("    pipeline     %6.3f s  %6.1f M samples/s  %6.1f MB/s  (goal >= %.0f M samples/s: "
	       "%.2fx of it, goal %s)\n", tp, sps / 1e6, bytes / tp / 1e6,
	       PIPELINE_GOAL_SAMPLES_S / 1e6, sps / PIPELINE_GOAL_SAMPLES_S,
	       sps >= PIPELINE_GOAL_SAMPLES_S ? "met" : "missed");
	printf("    sim alone    %6.3f s  %6.1f M samples/s\n", ts, samples / ts / 1e6);
	printf("    bare write   %6.3f s  %6.1f MB/s (same bytes)\n", tw, bytes / tw / 1e6);
	printf("    pipeline / bare write time: %.1fx; sim share of the pipeline: %.0f %%\n",
	       tp / tw, 100.0 * ts / tp);
	snprintf(p, sizeof(p), "%s/bench.csv", dir);
	unlink(p);
	return sps;
}

int main(void)
{
	const double rate = 1e6;	/* 1 MHz scans: the sim at full speed */
	const size_t chans[2] = { 1, 4 };
	double quiet[2], loaded[2], la[3] = { 0, 0, 0 };
	pid_t pid[SPINNERS_MAX];
	int n_spin;

	snprintf(dir, sizeof(dir), "/tmp/aerodaq-bench-XXXXXX");
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	if (getloadavg(la, 3) < 1)
		la[0] = -1;
	printf("bench_pipeline: sim:stand (noise, hum, drift on) at speed=max -> acquire -> run file "
	       "(load average %.2f, %ld cores)\n", la[0], sysconf(_SC_NPROCESSORS_ONLN));
	for (int i = 0; i < 2; i++)
		quiet[i] = measure(chans[i], rate);
	fflush(stdout);
	n_spin = spinners_start(pid);
	printf("bench_pipeline, loaded: the same while %d spinning process%s keep%s the other "
	       "core%s busy\n", n_spin, n_spin > 1 ? "es" : "", n_spin > 1 ? "" : "s",
	       n_spin > 1 ? "s" : "");
	for (int i = 0; i < 2; i++)
		loaded[i] = measure(chans[i], rate);
	spinners_stop(pid, n_spin);
	for (int i = 0; i < 2; i++)
		printf("  %zu channel%s: loaded / quiet = %.2f; loaded %.1f M samples/s = %.2fx the "
		       "goal (goal %s)\n", chans[i], chans[i] > 1 ? "s" : "", loaded[i] / quiet[i],
		       loaded[i] / 1e6, loaded[i] / PIPELINE_GOAL_SAMPLES_S,
		       loaded[i] >= PIPELINE_GOAL_SAMPLES_S ? "met" : "missed");
	char p[128];
	snprintf(p, sizeof(p), "%s/bench.rig", dir);
	unlink(p);
	rmdir(dir);
	return 0;
}
