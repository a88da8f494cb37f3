/*
 * bench_runfile - run-file writer and reader throughput (make bench).
 *
 * Writer: rows/s and channel samples/s for 1 and 4 channels (a row is
 * time_s plus, per channel, the physical value and the raw count), to a
 * file in $TMPDIR (fsync once a second as in a real run).
 * Reader: table_read of a 1 M-row, 3-column run file, all columns and
 * the two a thrust analysis needs, as time and as a ratio to a bare
 * read() of the same file (page cache warm for both).
 */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/util.h"
#include "common/format/runfile.h"
#include "common/format/series.h"

static double bench_write(const char *path, size_t n_ch, size_t n_rows, double *mb)
{
	struct runfile_column cols[1 + 2 * 8];
	char names[1 + 2 * 8][32];
	size_t nc = 1 + 2 * n_ch, chunk = 4096;
	double *buf = malloc(chunk * nc * sizeof(double)), t0, spent = 0;
	struct runfile_writer *w;
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct stat st;

	cols[0] = (struct runfile_column){ "time_s", 5 };
	for (size_t c = 0; c < n_ch; c++) {
		snprintf(names[1 + 2 * c], 32, "ch%zu_n", c);
		snprintf(names[2 + 2 * c], 32, "ch%zu_raw", c);
		cols[1 + 2 * c] = (struct runfile_column){ names[1 + 2 * c], 4 };
		cols[2 + 2 * c] = (struct runfile_column){ names[2 + 2 * c], -1 };
	}
	if (runfile_create(path, 1, &w, &err) || runfile_meta(w, "rate_hz", "100000") ||
	    runfile_begin_data(w, nc, cols, &err)) {
		fprintf(stderr, "bench_runfile: %s\n", err.msg);
		exit(1);
	}
	for (size_t r0 = 0; r0 < n_rows; r0 += chunk) {
		size_t n = n_rows - r0 < chunk ? n_rows - r0 : chunk;
		for (size_t r = 0; r < n; r++) {
			double *row = buf + r * nc;
			size_t i = r0 + r;
			row[0] = (double)i * 1e-5;
			for (size_t c = 0; c < n_ch; c++) {
				uint32_t raw = (uint32_t)(32768 + 20000 * sin((double)i * 1e-3 + c));
				row[1 + 2 * c] = (raw - 32768.0) * 0.0299;
				row[2 + 2 * c] = raw;
			}
		}
		/* the sine above is the producer's cost, not the writer's: time only the write */
		double a = ad_now_s();
		if (runfile_write_rows(w, buf, n, &err)) {
			fprintf(stderr, "bench_runfile: %s\n", err.msg);
			exit(1);
		}
		spent += ad_now_s() - a;
	}
	t0 = ad_now_s();
	if (runfile_finish(w, 1, NULL, &err)) {
		fprintf(stderr, "bench_runfile: %s\n", err.msg);
		exit(1);
	}
	spent += ad_now_s() - t0;
	free(buf);
	stat(path, &st);
	*mb = (double)st.st_size / 1e6;
	return spent;
}

int main(void)
{
	const char *dir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	char path[4096];
	double mb, t, best_read = 1e9, best_all = 1e9, best_two = 1e9, first_two, series_s;
	size_t n1 = 2000000, n4 = 1000000, nr = 1000000;
	struct ad_table *tab;
	struct ad_error err = AD_ERROR_INIT(NULL);
	const char *two[] = { "time_s", "ch0_n" };
	struct table_read_opts o2 = { .columns = two, .n_columns = 2 };

	snprintf(path, sizeof(path), "%s/bench_runfile_%d.csv", dir, (int)getpid());
	printf("run-file writer (fixed-decimal formatter, 4 MiB buffer, fsync 1/s)\n");
	t = bench_write(path, 1, n1, &mb);
	printf("  1 channel : %zu rows in %.3f s = %.2f M rows/s = %.2f M samples/s "
	       "(%.2f M values/s, %.0f MB/s)\n", n1, t, n1 / t / 1e6, n1 / t / 1e6,
	       3 * n1 / t / 1e6, mb / t);
	t = bench_write(path, 4, n4, &mb);
	printf("  4 channels: %zu rows in %.3f s = %.2f M rows/s = %.2f M samples/s "
	       "(%.2f M values/s, %.0f MB/s)\n", n4, t, n4 / t / 1e6, 4 * n4 / t / 1e6,
	       9 * n4 / t / 1e6, mb / t);

	/* reader: 1 M rows x 3 columns (time_s, ch0_n, ch0_raw) */
	bench_write(path, 1, nr, &mb);
	{
		/* first read in this process, as `aerodaq thrust` does it */
		double a = ad_now_s();
		if (table_read(path, &o2, &tab, &err)) {
			fprintf(stderr, "bench_runfile: %s\n", err.msg);
			return 1;
		}
		first_two = ad_now_s() - a;
		table_free(tab);
	}
	{
		/* series_load: what `aerodaq thrust` calls (choice, 2 columns, SI, checks) */
		struct series ser;
		struct series_opts so = { .quantity = "force", .value_col = "ch0_n",
					  .value_unit = "N" };
		double a = ad_now_s();
		if (series_load(path, &so, &ser, &err)) {
			fprintf(stderr, "bench_runfile: %s\n", err.msg);
			return 1;
		}
		series_s = ad_now_s() - a;
		series_free(&ser);
	}
	for (int rep = 0; rep < 3; rep++) {
		/* baseline: what `wc -l` does -- read() 1 MiB at a time, count newlines */
		static char chunk[1 << 20];
		int fd = open(path, O_RDONLY);
		double a = ad_now_s();
		size_t lines = 0;
		ssize_t k;
		while ((k = read(fd, chunk, sizeof(chunk))) > 0)
			for (const char *q = chunk; (q = memchr(q, '\n', (size_t)(chunk + k - q))); q++)
				lines++;
		double b = ad_now_s();
		close(fd);
		if (lines < nr)
			return 1;
		if (b - a < best_read)
			best_read = b - a;

		a = ad_now_s();
		if (table_read(path, NULL, &tab, &err)) {
			fprintf(stderr, "bench_runfile: %s\n", err.msg);
			return 1;
		}
		b = ad_now_s();
		table_free(tab);
		if (b - a < best_all)
			best_all = b - a;

		a = ad_now_s();
		if (table_read(path, &o2, &tab, &err)) {
			fprintf(stderr, "bench_runfile: %s\n", err.msg);
			return 1;
		}
		b = ad_now_s();
		table_free(tab);
		if (b - a < best_two)
			best_two = b - a;
	}
	printf("run-file reader, %zu rows x 3 columns, %.1f MB (page cache warm)\n", nr, mb);
	printf("  baseline read()+count lines (wc -l): %.4f s\n", best_read);
	printf("  table_read, 2 of 3 cols, first call : %.4f s = %.1f x baseline\n", first_two,
	       first_two / best_read);
	printf("  table_read, 2 of 3 cols, best of 3  : %.4f s = %.1f x baseline\n", best_two,
	       best_two / best_read);
 	printf("  series_load (time + force, SI)     : %.4f s = %.1f x baseline\n", series_s,
	       series_s / best_read);
	printf("  table_read, 3 cols, best of 3       : %.4f s = %.1f x baseline = %.1f M values/s\n",
	       best_all, best_all / best_read, 3 * nr / best_all / 1e6);
	unlink(path);
	return 0;
}
