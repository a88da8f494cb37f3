/* Run-file writer and table reader: format, round trips, foreign files, corrupt files. */
#include "tests/test.h"

#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/log.h"
#include "common/util.h"
#include "daq/device.h"
#include "common/format/rig.h"
#include "common/format/runfile.h"
#include "daq/wiring.h"




/* Writes one row of one column and returns the text of that cell. */
static const char *format_one(double x, int dec)
{
	static char cell[512];
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_column col = { "x", dec };
	const char *p = test_tmp_path("fmt.csv");
	char *text, *line;

	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(runfile_begin_data(w, 1, &col, &err), 0);
	CHECK_INT(runfile_write_rows(w, &x, 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	text = test_read_file(p, NULL);
	line = strstr(text, "\nx\n");
	cell[0] = '\0';
	if (line) {
		line += 3;
		size_t n = strcspn(line, "\n");
		memcpy(cell, line, n);
		cell[n] = '\0';
	}
	free(text);
	return cell;
}

TEST(formatter_fixed_notation)
{
	CHECK_STR(format_one(0.0, 3), "0.000");
	CHECK_STR(format_one(1.5, 3), "1.500");
	CHECK_STR(format_one(-1.5, 1), "-1.5");
	CHECK_STR(format_one(-0.0001, 2), "0.00");	/* no "-0.00" */
	CHECK_STR(format_one(0.000123, 6), "0.000123");
	CHECK_STR(format_one(-0.000123, 6), "-0.000123");
	CHECK_STR(format_one(123456.789, 2), "123456.79");
	CHECK_STR(format_one(9.9996, 3), "10.000");
	CHECK_STR(format_one(32768.0, -1), "32768");
	CHECK_STR(format_one(65535.4, -1), "65535");
	CHECK_STR(format_one(1e-20, 4), "0.0000");
	/* huge values fall back to %.*f: still fixed notation, no exponent */
	CHECK_STR(format_one(1e20, 1), "100000000000000000000.0");
	CHECK_STR(format_one(-2.5e15, 0), "-2500000000000000");
}

/* The fast formatter agrees with printf("%.*f") away from exact ties. */
TEST(formatter_matches_printf)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_column cols[4] = { { "a", 0 }, { "b", 3 }, { "c", 6 }, { "d", 9 } };
	const char *p = test_tmp_path("fmt2.csv");
	enum { N = 20000 };
	double *v = malloc(N * 4 * sizeof(double));
	unsigned long long s = 12345;
	int bad = 0;

	for (int i = 0; i < N * 4; i++) {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		double u = (double)(s >> 11) / 9007199254740992.0;	/* [0,1) */
		double mag = pow(10.0, (double)(i % 13) - 4);
		v[i] = (u - 0.5) * mag;
	}
	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(runfile_begin_data(w, 4, cols, &err), 0);
	CHECK_INT(runfile_write_rows(w, v, N, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	char *text = test_read_file(p, NULL), *q = strstr(text, "a,b,c,d\n") + 8;
	for (int r = 0; r < N && !bad; r++)
		for (int c = 0; c < 4; c++) {
			char want[64];
			int dec = cols[c].decimals;
			size_t n = strcspn(q, ",\n");
			snprintf(want, sizeof(want), "%.*f", dec, v[r * 4 + c]);
			if (strcmp(want, "-0") == 0 || strncmp(want, "-0.", 3) == 0) {
				/* printf keeps the sign of a value that rounds to zero */
				int zero = 1;
				for (char *z = want + 1; *z; z++)
					if (*z != '0' && *z != '.')
						zero = 0;
				if (zero)
					memmove(want, want + 1, strlen(want));
			}
			if (strlen(want) != n || strncmp(want, q, n) != 0) {
				/* a tie within an ulp may round either way */
				double got = strtod(q, NULL), exact = strtod(want, NULL);
				if (fabs(got - exact) > 1.01 * pow(10.0, -dec) + 4 * 2.2e-16 * fabs(exact)) {
					test_fail(__FILE__, __LINE__, "row %d col %d: %.17g -> '%.*s', want '%s'",
						  r, c, v[r * 4 + c], (int)n, q, want);
					bad = 1;
				}
			}
			q += n + 1;
		}
	free(text);
	free(v);
}

TEST(decimals_for_lsb)
{
	CHECK_INT(runfile_decimals_for(1.0), 1);
	CHECK_INT(runfile_decimals_for(0.1), 2);
	CHECK_INT(runfile_decimals_for(0.05), 3);
	CHECK_INT(runfile_decimals_for(20.0 / 65535), 5);	/* 16-bit, +-10 V */
	CHECK_INT(runfile_decimals_for(1e-4), 5);
	CHECK_INT(runfile_decimals_for(100.0), 1);
}

TEST(writer_format_exact)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_column cols[3] = { { "time_s", 4 }, { "thrust_n", 3 }, { "thrust_raw", -1 } };
	double rows[6] = { -0.5, 1.25, 32768, 0.0001, -12.0625, 100 };
	const char *p = test_tmp_path("exact.csv");
	char *text;

	CHECK_INT(runfile_create(p, 0, &w, &err), 0);
	CHECK_INT(runfile_meta(w, "rig_name", "%s", "test stand"), 0);
	CHECK_INT(runfile_meta(w, "rate_hz", "%g", 10000.0), 0);
	CHECK(runfile_meta(w, "bad key", "x") != 0);
	CHECK(runfile_meta(w, "k", "two\nlines") != 0);
	CHECK_INT(runfile_begin_data(w, 3, cols, &err), 0);
	CHECK(runfile_meta(w, "late", "x") != 0);
	CHECK_INT(runfile_write_rows(w, rows, 2, &err), 0);
	CHECK_INT(runfile_finish(w, 0, "overrun at t=1.5 s", &err), 0);
	text = test_read_file(p, NULL);
	CHECK_STR(text, "# aerodaq-run: 1\n# rig_name: test stand\n# rate_hz: 10000\n"
			"time_s,thrust_n,thrust_raw\n-0.5000,1.250,32768\n0.0001,-12.063,100\n"
			"# status: incomplete\n# reason: overrun at t=1.5 s\n# scans: 2\n");
	free(text);
	/* O_EXCL: an existing run is never overwritten by accident */
	CHECK_INT(runfile_create(p, 0, &w, &err), AD_ERR_IO);
	CHECK(strstr(err.msg, p) != NULL);
}

TEST(writer_rejects_non_finite)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_column col = { "x_n", 2 };
	double v[2] = { 1.0, NAN };

	CHECK_INT(runfile_create(test_tmp_path("nan.csv"), 1, &w, &err), 0);
	CHECK_INT(runfile_begin_data(w, 1, &col, &err), 0);
	CHECK_INT(runfile_write_rows(w, v, 2, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "row 2, column 'x_n'") && strstr(err.msg, "not finite"));
	/* the call was refused whole: the writer goes on, the file stays clean */
	CHECK_INT(runfile_write_rows(w, v, 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	struct ad_table *t;
	CHECK_INT(table_read(test_tmp_path("nan.csv"), NULL, &t, &err), 0);
	CHECK_INT(t ? t->n_rows : 0, 1);
	CHECK(t && t->complete);
	table_free(t);
	struct runfile_column dup[2] = { { "a", 1 }, { "a", 1 } };
	CHECK_INT(runfile_create(test_tmp_path("dup.csv"), 1, &w, &err), 0);
	CHECK_INT(runfile_begin_data(w, 2, dup, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'a' given twice") != NULL);
	runfile_abort(w);
}

TEST(roundtrip_runfile)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_column cols[3] = { { "time_s", 5 }, { "thrust_n", 4 }, { "thrust_raw", -1 } };
	enum { N = 5000 };
	double *v = malloc(N * 3 * sizeof(double));
	struct ad_table *t;
	const char *p = test_tmp_path("rt.csv");

	for (int i = 0; i < N; i++) {
		v[3 * i] = i / 10000.0 - 0.1;
		v[3 * i + 1] = 50.0 * sin(i * 0.01);
		v[3 * i + 2] = 32768 + i;
	}
	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(runfile_meta(w, "rate_hz", "10000"), 0);
	CHECK_INT(runfile_begin_data(w, 3, cols, &err), 0);
	CHECK_INT(runfile_write_rows(w, v, N / 2, &err), 0);
	CHECK_INT(runfile_sync(w, &err), 0);
	CHECK_INT(runfile_write_rows(w, v + 3 * (N / 2), N - N / 2, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);

	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK(t->is_runfile);
	CHECK(t->complete);
	CHECK_INT(t->n_rows, N);
	CHECK_INT(t->n_cols, 3);
	CHECK_STR(t->col_names[1], "thrust_n");
	CHECK_STR(table_meta(t, "rate_hz"), "10000");
	CHECK_STR(table_meta(t, "scans"), "5000");
	CHECK_INT(t->first_data_line, 4);
	CHECK_INT(table_row_line(t, 10), 14);
	for (int i = 0; i < N; i++) {
		if (fabs(t->cols[0][i] - v[3 * i]) > 0.5e-5 + 1e-12 ||
		    fabs(t->cols[1][i] - v[3 * i + 1]) > 0.5e-4 + 1e-12 ||
		    t->cols[2][i] != v[3 * i + 2]) {
			CHECK_MSG(0, "row %d differs", i);
			break;
		}
	}
	CHECK_INT(table_column(t, "thrust_raw"), 2);
	CHECK_INT(table_column(t, "2"), 1);
	CHECK_INT(table_column(t, "4"), -1);
	CHECK_INT(table_column(t, "nope"), -1);
	table_free(t);
	free(v);
}

/*
 * No resolution lost: a 16-bit channel over +-10 V with a 98.0665 N/V
 * calibration, every raw count 0..65535 written as a value with
 * runfile_decimals_for(one LSB in N) decimals, read back, and the raw count
 * recovered from the value column alone.
 */
TEST(sixteen_bit_counts_recoverable)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	const double vmin = -10, vmax = 10, slope = 98.0665, offset = -3.2;
	const uint32_t maxdata = 65535;
	const double lsb_v = (vmax - vmin) / maxdata, lsb_n = lsb_v * slope;
	struct runfile_column cols[2] = { { "thrust_n", runfile_decimals_for(lsb_n) },
					  { "thrust_raw", -1 } };
	double *v = malloc((maxdata + 1) * 2 * sizeof(double));
	struct ad_table *t;
	const char *p = test_tmp_path("q16.csv");
	int bad = 0;

	for (uint32_t raw = 0; raw <= maxdata; raw++) {
		v[2 * raw] = offset + slope * (vmin + raw * lsb_v);
		v[2 * raw + 1] = raw;
	}
	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(runfile_begin_data(w, 2, cols, &err), 0);
	CHECK_INT(runfile_write_rows(w, v, maxdata + 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK_INT(t->n_rows, maxdata + 1);
	for (uint32_t raw = 0; raw <= maxdata && !bad; raw++) {
		double back = ((t->cols[0][raw] - offset) / slope - vmin) / lsb_v;
		if (lround(back) != (long)raw || t->cols[1][raw] != raw) {
			CHECK_MSG(0, "raw %u read back as %.6f", raw, back);
			bad = 1;
		}
	}
	table_free(t);
	free(v);
}

/* The exact fast path and the strtod fallback give strtod's answer. */
TEST(number_parser_correctly_rounded)
{
	const char *p = test_tmp_path("nums.csv");
	FILE *f = fopen(p, "w");
	enum { N = 3000 };
	static char texts[N][40];
	unsigned long long s = 99;
	struct ad_table *t;
	struct ad_error err = TEST_ERROR;

	fprintf(f, "x\n");
	for (int i = 0; i < N; i++) {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		switch (i % 6) {
		case 0: snprintf(texts[i], 40, "%llu.%03llu", (s >> 40) % 100000, (s >> 20) % 1000); break;
		case 1: snprintf(texts[i], 40, "-%.17g", (double)(s >> 11) * 1e-10); break;
		case 2: snprintf(texts[i], 40, "%.6e", (double)(s >> 12) * 1e-30); break;
		case 3: snprintf(texts[i], 40, "%llu", s >> 1); break;	/* > 2^53: fallback */
		case 4: snprintf(texts[i], 40, "0.%020llu", s % 100000000000000000ull); break;
		default: snprintf(texts[i], 40, "+%g", (double)(s >> 30) / 1024.0); break;
		}
		fprintf(f, "%s\n", texts[i]);
	}
	fclose(f);
	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK_INT(t->n_rows, N);
	for (int i = 0; i < N && t->n_rows == N; i++)
		if (t->cols[0][i] != strtod(texts[i], NULL)) {
			CHECK_MSG(0, "'%s' -> %.17g, strtod %.17g", texts[i], t->cols[0][i],
				  strtod(texts[i], NULL));
			break;
		}
	table_free(t);
}

static struct ad_table *read_text(const char *name, const char *text, int *rc,
				  struct ad_error *err)
{
	struct ad_table *t = NULL;
	const char *p = test_tmp_path(name);
	test_write_file(p, text);
	*rc = table_read(p, NULL, &t, err);
	return t;
}

TEST(foreign_csv_header_comments_crlf_bom)
{
	struct ad_error err = TEST_ERROR;
	int rc;
	struct ad_table *t = read_text("f1.csv",
		"\xEF\xBB\xBF# logged by HX711 stand\r\n\"Time (s)\", \"Force (N)\"\r\n"
		"0.0, 1.5\r\n# a note\r\n0.1, 2.5\r\n\r\n0.2,\"3.5\"\r\n", &rc, &err);
	CHECK_INT(rc, 0);
	if (!t)
		return;
	CHECK(!t->is_runfile);
	CHECK_INT(t->n_rows, 3);
	CHECK_STR(t->col_names[0], "Time (s)");
	CHECK_STR(t->col_names[1], "Force (N)");
	CHECK_NEAR(t->cols[1][2], 3.5, 0);
	CHECK_INT(t->first_data_line, 3);
	CHECK_INT(table_row_line(t, 1), 5);
	CHECK_INT(table_row_line(t, 2), 7);
	table_free(t);
}

TEST(foreign_tsv_semicolon_whitespace_headerless)
{
	struct ad_error err = TEST_ERROR;
	int rc;
	struct ad_table *t;

	t = read_text("f2.tsv", "t\tf\n0\t1\n1\t2\n", &rc, &err);
	CHECK_INT(rc, 0);
	CHECK_INT(t ? t->n_rows : 0, 2);
	table_free(t);
	t = read_text("f3.csv", "t;f\n0;1\n1;-2e-3\n", &rc, &err);
	CHECK_INT(rc, 0);
	CHECK_NEAR(t ? t->cols[1][1] : 0, -2e-3, 0);
	table_free(t);
	t = read_text("f4.txt", "  0.000   1.0\n  # indented comment\n  0.001   2.0  \n\t\n0.002 3.0", &rc, &err);
	CHECK_INT(rc, 0);
	if (t) {
		CHECK_INT(t->n_rows, 3);	/* foreign: a complete last line without newline is kept */
		CHECK_STR(t->col_names[0], "col1");
		CHECK_STR(t->col_names[1], "col2");
		CHECK_NEAR(t->cols[1][2], 3.0, 0);
	}
	table_free(t);
}

TEST(column_selection_skips_others)
{
	struct ad_error err = TEST_ERROR;
	struct ad_table *t = NULL;
	const char *cols[] = { "b", "3" };
	struct table_read_opts o = { .columns = cols, .n_columns = 2 };
	const char *p = test_tmp_path("sel.csv");

	/* column a holds text: not parsed, so not an error */
	test_write_file(p, "a,b,c\nx,1,2\ny,3,4\n");
	CHECK_INT(table_read(p, &o, &t, &err), 0);
	if (t) {
		CHECK(t->cols[0] == NULL);
		CHECK_NEAR(t->cols[1][1], 3, 0);
		CHECK_NEAR(t->cols[2][1], 4, 0);
	}
	table_free(t);
	cols[0] = "zz";
	CHECK_INT(table_read(p, &o, &t, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "'zz'") && strstr(err.msg, "a, b, c"));
}

static void expect_error(const char *fixture, int code, const char *line_tag,
			 const char *text)
{
	struct ad_error err = TEST_ERROR;
	struct ad_table *t = NULL;
	char want[4200];
	const char *p = test_fixture(fixture);
	int rc = table_read(p, NULL, &t, &err);

	CHECK_MSG(rc == code, "%s: rc %d, want %d (%s)", fixture, rc, code, err.msg);
	snprintf(want, sizeof(want), "%s%s", p, line_tag);
	CHECK_MSG(strstr(err.msg, want) != NULL, "%s: message '%s' lacks '%s'", fixture,
		  err.msg, want);
	CHECK_MSG(strstr(err.msg, text) != NULL, "%s: message '%s' lacks '%s'", fixture,
		  err.msg, text);
	table_free(t);
}

TEST(corrupt_runfiles)
{
	expect_error("corrupt/runfile/field-count.csv", AD_ERR_FORMAT, ":8:",
		     "expected 3 fields, got 2");
	expect_error("corrupt/runfile/non-numeric.csv", AD_ERR_FORMAT, ":7:",
		     "expected a number in column 'thrust_n', got 'abc'");
	expect_error("corrupt/runfile/version-99.csv", AD_ERR_FORMAT, ":1:",
		     "version 99 is newer");
	expect_error("corrupt/runfile/bad-version.csv", AD_ERR_FORMAT, ":1:",
		     "expected a run-file format version");
	expect_error("corrupt/runfile/no-header.csv", AD_ERR_FORMAT, ":3:",
		     "expected the column header");
	expect_error("corrupt/runfile/header-only.csv", AD_ERR_FORMAT, ":3:",
		     "header only, no data rows");
	expect_error("corrupt/runfile/binary.csv", AD_ERR_FORMAT, ":4:", "binary data");
	/* found by `make fuzz`: a long version field overflowed the quote buffer */
	expect_error("corrupt/runfile/fuzz-long-version.csv", AD_ERR_FORMAT, ":1:",
		     "expected a run-file format version");
}

TEST(corrupt_csv)
{
	expect_error("corrupt/csv/empty.csv", AD_ERR_FORMAT, ": ", "empty file");
	expect_error("corrupt/csv/header-only.csv", AD_ERR_FORMAT, ":1:",
		     "header only, no data rows");
	expect_error("corrupt/csv/comments-only.csv", AD_ERR_FORMAT, ": ",
		     "no data (only comments");
	expect_error("corrupt/csv/field-count.csv", AD_ERR_FORMAT, ":4:",
		     "expected 2 fields, got 3");
	expect_error("corrupt/csv/non-numeric.csv", AD_ERR_FORMAT, ":3:",
		     "expected a number in column 'thrust_n', got 'abc'");
	expect_error("corrupt/csv/binary.bin", AD_ERR_FORMAT, ":1:", "binary data");
	expect_error("corrupt/csv/decimal-comma.csv", AD_ERR_FORMAT, ":2:",
		     "expected a number in column 'force_n', got '1,5'");
}

TEST(truncated_last_line_dropped)
{
	struct ad_error err = TEST_ERROR;
	struct ad_table *t = NULL;
	unsigned w0 = test_log()->warnings;

	CHECK_INT(table_read(test_fixture("runs/truncated.csv"), NULL, &t, &err), 0);
	if (t) {
		CHECK_INT(t->n_rows, 4);
		CHECK(!t->complete);
	}
	/* one for the cut line, one for the missing end marker */
	CHECK_INT(test_log()->warnings - w0, 2);
	table_free(t);

	/* foreign file: a last line with too few fields is dropped too */
	int rc;
	w0 = test_log()->warnings;
	t = read_text("trunc2.csv", "t,f\n0,1\n1,2\n2\n", &rc, &err);
	CHECK_INT(rc, 0);
	CHECK_INT(t ? t->n_rows : 0, 2);
	CHECK_INT(test_log()->warnings - w0, 1);
	table_free(t);
	/* ...but not in the middle */
	t = read_text("trunc3.csv", "t,f\n0,1\n1\n2,3\n", &rc, &err);
	CHECK_INT(rc, AD_ERR_FORMAT);
	CHECK(strstr(err.msg, ":3: expected 2 fields, got 1") != NULL);
	table_free(t);
	/* a tail of NUL bytes (power loss) is cut like a truncation */
	{
		const char *p = test_tmp_path("nul.csv");
		FILE *f = fopen(p, "wb");
		fputs("# aerodaq-run: 1\ntime_s,x\n0.0,1\n0.1,2\n0.2,", f);
		for (int i = 0; i < 100; i++)
			fputc(0, f);
		fclose(f);
		CHECK_INT(table_read(p, NULL, &t, &err), 0);
		CHECK_INT(t ? t->n_rows : 0, 2);
		table_free(t);
	}
}

/*
 * SIGKILL at an arbitrary moment: a child writes rows as fast as it can,
 * syncing every 20000 rows and reporting the synced count through a pipe;
 * after ~1.5 s it is killed. Every row it had synced must read back
 * intact, with no error, and the cut last line dropped with a warning.
 */
TEST(sigkill_leaves_readable_file)
{
	const char *p = test_tmp_path("killed.csv");
	int fds[2];
	pid_t pid;
	unsigned long long synced = 0, got;
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;
	char path[4096];

	ad_strlcpy(path, p, sizeof(path));
	CHECK_INT(pipe(fds), 0);
	pid = fork();
	if (pid == 0) {
		struct runfile_writer *w;
		struct runfile_column cols[3] = { { "time_s", 5 }, { "thrust_n", 3 }, { "thrust_raw", -1 } };
		double rows[3 * 1000];
		unsigned long long n = 0;
		close(fds[0]);
		if (runfile_create(path, 1, &w, NULL) || runfile_meta(w, "rate_hz", "100000") ||
		    runfile_begin_data(w, 3, cols, NULL))
			_exit(1);
		for (;;) {
			for (int i = 0; i < 1000; i++, n++) {
				rows[3 * i] = n / 100000.0;
				rows[3 * i + 1] = (double)(n % 1000) * 0.125;
				rows[3 * i + 2] = (double)(n % 65536);
			}
			if (runfile_write_rows(w, rows, 1000, NULL))
				_exit(1);
			if (n % 20000 == 0) {
				if (runfile_sync(w, NULL))
					_exit(1);
				if (write(fds[1], &n, sizeof(n)) != sizeof(n))
					_exit(1);
			}
		}
	}
	close(fds[1]);
	struct timespec ts = { 1, 500000000 };
	nanosleep(&ts, NULL);
	kill(pid, SIGKILL);
	waitpid(pid, NULL, 0);
	while (read(fds[0], &got, sizeof(got)) == sizeof(got))
		synced = got;
	close(fds[0]);
	CHECK(synced >= 20000);

	unsigned w0 = test_log()->warnings;
	CHECK_INT(table_read(path, NULL, &t, &err), 0);
	if (!t) {
		CHECK_MSG(0, "%s", err.msg);
		return;
	}
	CHECK_MSG(t->n_rows >= synced, "read %zu rows, %llu were synced", t->n_rows, synced);
	CHECK(!t->complete);
	CHECK(test_log()->warnings > w0);	/* interrupted (and probably a cut line) */
	for (size_t i = 0; i < t->n_rows; i++)
		if (t->cols[2][i] != (double)(i % 65536) ||
		    fabs(t->cols[1][i] - (double)(i % 1000) * 0.125) > 1e-9 ||
		    fabs(t->cols[0][i] - i / 100000.0) > 0.6e-5) {
			CHECK_MSG(0, "row %zu corrupt", i);
			break;
		}
	table_free(t);
}

TEST(channel_metadata_written)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct rig_channel rc = { .name = "thrust", .quantity = "force", .unit = "N",
				  .subdevice = 0, .channel = 2, .range = 1,
				  .aref = RIG_AREF_DIFF, .cal_order = 1,
				  .cal_poly = { -0.5, 98.0665 }, .cal_date = "2026-12-01",
				  .cal_uncertainty = 0.05 };
	struct daq_channel_info in = { .maxdata = 65535, .range_min = -10, .range_max = 10,
				       .range_unit = "V", .conv = { 1, { -10, 20.0 / 65535 }, 0 },
				       .conv_source = "linear" };
	struct ad_table *t;
	struct runfile_column col = { "thrust_raw", -1 };
	double one = 1;
	const char *p = test_tmp_path("meta.csv");

	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(daq_meta_channel(w, &rc, &in, "thrust_n", "thrust_raw"), 0);
	CHECK_INT(runfile_begin_data(w, 1, &col, &err), 0);
	CHECK_INT(runfile_write_rows(w, &one, 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK_STR(table_meta(t, "channel.thrust.quantity"), "force");
	CHECK_STR(table_meta(t, "channel.thrust.unit"), "N");
	CHECK_STR(table_meta(t, "channel.thrust.column"), "thrust_n");
	CHECK_STR(table_meta(t, "channel.thrust.raw_column"), "thrust_raw");
	CHECK_STR(table_meta(t, "channel.thrust.aref"), "diff");
	CHECK_STR(table_meta(t, "channel.thrust.maxdata"), "65535");
	CHECK_STR(table_meta(t, "channel.thrust.range_min"), "-10");
	CHECK_STR(table_meta(t, "channel.thrust.conversion_order"), "1");
	CHECK_STR(table_meta(t, "channel.thrust.calibration"), "-0.5 98.0665");
	CHECK_STR(table_meta(t, "channel.thrust.cal_date"), "2026-12-01");
	double slope;
	CHECK_INT(ad_parse_double(strchr(table_meta(t, "channel.thrust.conversion_coef"), ' '), &slope), 0);
	CHECK(slope == 20.0 / 65535);	/* %.17g round-trips exactly */
	table_free(t);
}

/* The typed description: every key written is read back into the same field. */
TEST(channel_description_round_trip)
{
	struct runfile_writer *w;
	struct ad_error err = TEST_ERROR;
	struct runfile_channel d = {
		.name = "pc-1", .quantity = "pressure", .unit = "psi", .column = "pc_psi",
		.raw_column = "pc_raw", .subdevice = -1, .channel = 7, .range = 3, .aref = "common",
		.maxdata = 4294967295u, .range_min = -0.1, .range_max = 1.0 / 3, .range_unit = "mA",
		.conversion_order = 3, .conversion_origin = 2048.5, .n_conversion_coef = 4,
		.conversion_coef = { 1e-9, -2.5e-4, 3.0000000000000004, 0.1 },
		.conv_source = "softcal", .n_calibration = 6,
		.calibration = { 1, 2, 3, 4, 5, 6.000000000000001 }, .cal_date = "2026-12-01",
		.cal_uncertainty = 0.0123,
		.have = RUNFILE_HAVE_QUANTITY | RUNFILE_HAVE_UNIT | RUNFILE_HAVE_COLUMN |
			RUNFILE_HAVE_RAW_COLUMN | RUNFILE_HAVE_WIRING | RUNFILE_HAVE_DEVICE |
			RUNFILE_HAVE_CALIBRATION | RUNFILE_HAVE_CAL_DATE | RUNFILE_HAVE_CAL_UNCERTAINTY,
	};
	struct runfile_column cols[2] = { { "pc_psi", 3 }, { "pc_raw", -1 } };
	double row[2] = { 1, 2 };
	struct ad_table *t;
	const char *p = test_tmp_path("desc.csv");

	CHECK_INT(runfile_create(p, 1, &w, &err), 0);
	CHECK_INT(runfile_write_channel(w, &d, &err), 0);
	CHECK_INT(runfile_meta(w, "notes", "%s", "first fire"), 0);
	CHECK_INT(runfile_begin_data(w, 2, cols, &err), 0);
	CHECK_INT(runfile_write_rows(w, row, 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	CHECK_MSG(table_read(p, NULL, &t, &err) == 0, "%s", err.msg);
	CHECK_INT(t->n_channels, 1);
	const struct runfile_channel *r = runfile_channel_named(t, "pc-1");
	CHECK(r != NULL && r == runfile_channel_of_quantity(t, "pressure") &&
	      r == runfile_channel_of_column(t, "pc_psi"));
	CHECK_INT(r->have, d.have);
	CHECK_STR(r->unit, "psi");
	CHECK_STR(r->raw_column, "pc_raw");
	CHECK_STR(r->aref, "common");
	CHECK_INT(r->subdevice, -1);
	CHECK_INT(r->channel, 7);
	CHECK(r->maxdata == 4294967295u);
	CHECK(r->range_min == d.range_min && r->range_max == d.range_max);
	CHECK_INT(r->conversion_order, 3);
	CHECK_INT(r->n_conversion_coef, 4);
	for (size_t i = 0; i < 4; i++)
		CHECK(r->conversion_coef[i] == d.conversion_coef[i]);	/* exact */
	CHECK_INT(r->n_calibration, 6);
	CHECK(r->calibration[5] == d.calibration[5]);
	CHECK(r->cal_uncertainty == d.cal_uncertainty);
	CHECK_STR(runfile_notes(t), "first fire");
	table_free(t);
	/* a value the reader would refuse is not written, and nothing of it is */
	struct runfile_channel bad = d;
	bad.maxdata = 0;
	CHECK_INT(runfile_create(test_tmp_path("refused.csv"), 1, &w, &err), 0);
	CHECK_INT(runfile_write_channel(w, &bad, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "channel.pc-1.maxdata") != NULL);
	bad = d;
	bad.n_conversion_coef = 2;
	CHECK_INT(runfile_write_channel(w, &bad, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "conversion_coef") != NULL);
	bad = d;
	ad_strlcpy(bad.unit, "furlong", sizeof(bad.unit));
	CHECK_INT(runfile_write_channel(w, &bad, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "not a pressure unit") != NULL);
	bad = d;
	ad_strlcpy(bad.name, "a.b", sizeof(bad.name));
	CHECK_INT(runfile_write_channel(w, &bad, &err), AD_ERR_ARG);
	CHECK(runfile_meta(w, "rate_hz", "%g", 1e308) != 0);
	CHECK(runfile_meta(w, "channel.x.maxdata", "0") != 0);
	CHECK_INT(runfile_meta(w, "rate_hz", "%g", 5000.0), 0);
	CHECK_INT(runfile_begin_data(w, 2, cols, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	char *text = test_read_file(test_tmp_path("refused.csv"), NULL);
	CHECK(text && !strstr(text, "channel.") && strstr(text, "# rate_hz: 5000\n"));
	free(text);
}

/*
 * Every number of the metadata is range-checked where it is read
 * (docs/runfile.md "Metadata keys"): the reader refuses the file, naming
 * its line and the key. A rate_hz of 1e308 overflowed the acquisition's
 * ring size on replay.
 */
TEST(metadata_numbers_checked_where_read)
{
	static const struct {
		const char *line, *why;
	} cases[] = {
		{ "# rate_hz: 1e308", "rate_hz: expected a number 0.001 .. 1e+08" },
		{ "# rate_hz: 0", "rate_hz" },
		{ "# rate_hz: -5", "rate_hz" },
		{ "# rate_hz: fast", "rate_hz" },
		{ "# scans: -1", "scans: expected an integer" },
		{ "# trigger_time_s: 1e30", "trigger_time_s" },
		{ "# pretrigger_s: 1e9", "pretrigger_s" },
		{ "# channel.thrust.maxdata: 0", "channel.thrust.maxdata" },
		{ "# channel.thrust.maxdata: 4294967296", "channel.thrust.maxdata" },
		{ "# channel.thrust.maxdata: 1.5", "channel.thrust.maxdata" },
		{ "# channel.thrust.conversion_order: 7", "conversion_order: expected an integer 0 .. 3" },
		{ "# channel.thrust.conversion_coef: 1 2 3 4 5", "conversion_coef" },
		{ "# channel.thrust.calibration: 1 nan", "calibration" },
		{ "# channel.thrust.range_min: 1e300", "range_min" },
		{ "# channel.thrust.cal_uncertainty: -1", "cal_uncertainty" },
		{ "# channel.thrust.subdevice: 999", "subdevice" },
		{ "# channel.thrust.aref: sideways", "expected ground, common, diff or other" },
		{ "# channel.thrust.column: a,b", "not a column name" },
		{ "# channel.th.rust.unit: N", "a channel name has" },
		/* the custom-motor keys (docs/custom-motors.md) */
		{ "# channel.pc.role: thrust", "expected none or chamber, got 'thrust'" },
		{ "# channel.pc.pressure_reference: sealed", "expected gauge or absolute, got 'sealed'" },
		{ "# ambient_pa: 1e6", "ambient_pa: expected a number 0 .. 200000" },
		{ "# ambient_pa: -1", "ambient_pa" },
		{ "# motor.throat_mm: 600", "motor.throat_mm: expected a number 0 .. 500" },
		{ "# motor.exit_mm: wide", "motor.exit_mm" },
		{ "# motor.prop_mass_kg: 1e5", "motor.prop_mass_kg" },
		{ "# motor.grain: bates:44,18,72", "motor.grain: expected bates:OD_MM,CORE_MM,LENGTH_MM,COUNT" },
		{ "# motor.grain: ", "motor.grain" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char text[512], want[600];
		struct ad_table *t = NULL;
		struct ad_error err = TEST_ERROR;
		const char *p = test_tmp_path("hostile-meta.csv");
		snprintf(text, sizeof(text),
			 "# aerodaq-run: 1\n# rig_name: x\n%s\ntime_s,thrust_n\n0,1\n0.1,2\n",
			 cases[i].line);
		test_write_file(p, text);
		CHECK_INT(table_read(p, NULL, &t, &err), AD_ERR_FORMAT);
		snprintf(want, sizeof(want), "%s:3: ", p);
		CHECK_MSG(strncmp(err.msg, want, strlen(want)) == 0 && strstr(err.msg, cases[i].why),
			  "'%s': '%s' lacks '%s' / '%s'", cases[i].line, err.msg, want, cases[i].why);
		table_free(t);
	}
	/* the same lines in a foreign file are comments: nothing to check */
	test_write_file(test_tmp_path("foreign-meta.csv"), "# rate_hz: 1e308\ntime_s,thrust_n\n0,1\n0.1,2\n");
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(table_read(test_tmp_path("foreign-meta.csv"), NULL, &t, &err), 0);
	CHECK(t && t->rate_hz == 0);
	table_free(t);
	/* across keys: a coefficient count the order does not allow, an empty range */
	test_write_file(test_tmp_path("cross.csv"),
			"# aerodaq-run: 1\n# channel.t.conversion_order: 1\n"
			"# channel.t.conversion_coef: 1 2 3\ntime_s,x\n0,1\n");
	CHECK_INT(table_read(test_tmp_path("cross.csv"), NULL, &t, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "expected 2 numbers (conversion_order 1), got 3") != NULL);
	test_write_file(test_tmp_path("cross.csv"),
			"# aerodaq-run: 1\n# channel.t.range_min: 5\n# channel.t.range_max: 5\n"
			"time_s,x\n0,1\n");
	CHECK_INT(table_read(test_tmp_path("cross.csv"), NULL, &t, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "range_min 5 is not below range_max 5") != NULL);
	/* the chamber channel is a pressure (the rig file's rule) */
	test_write_file(test_tmp_path("cross.csv"),
			"# aerodaq-run: 1\n# channel.t.quantity: force\n# channel.t.role: chamber\n"
			"time_s,x\n0,1\n");
	CHECK_INT(table_read(test_tmp_path("cross.csv"), NULL, &t, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "channel.t.role: chamber is a pressure channel's, not a force one's") != NULL,
		  "%s", err.msg);
}

/*
 * The custom-motor keys through the key table: a chamber channel's role
 * and reference written from the description and typed back; the run's
 * ambient pressure and motor kept as text, each checked where it is read.
 */
TEST(chamber_keys_written_and_read)
{
	struct runfile_channel d;
	struct runfile_column cols[] = { { "time_s", 3 }, { "pc_pa", 1 } };
	struct runfile_writer *w = NULL;
	struct ad_error err = TEST_ERROR;
	struct ad_table *t = NULL;
	const struct runfile_channel *ch;
	const char *p = test_tmp_path("chamber-keys.csv");
	double row[2] = { 0, 101325 };

	memset(&d, 0, sizeof(d));
	ad_strlcpy(d.name, "pc", sizeof(d.name));
	ad_strlcpy(d.quantity, "pressure", sizeof(d.quantity));
	ad_strlcpy(d.unit, "Pa", sizeof(d.unit));
	ad_strlcpy(d.column, "pc_pa", sizeof(d.column));
	ad_strlcpy(d.role, "chamber", sizeof(d.role));
	ad_strlcpy(d.pressure_reference, "absolute", sizeof(d.pressure_reference));
	d.have = RUNFILE_HAVE_QUANTITY | RUNFILE_HAVE_UNIT | RUNFILE_HAVE_COLUMN | RUNFILE_HAVE_ROLE |
		 RUNFILE_HAVE_PRESSURE_REFERENCE;
	unlink(p);
	CHECK_INT(runfile_create(p, 0, &w, &err), 0);
	if (!w)
		return;
	CHECK_INT(runfile_meta(w, "rate_hz", "1000"), 0);
	CHECK_INT(runfile_meta(w, "ambient_pa", "95000"), 0);
	CHECK_INT(runfile_meta(w, "motor.grain", "bates:44,18,72,2"), 0);
	CHECK(runfile_meta(w, "motor.throat_mm", "-9") != 0);	/* refused: never written */
	CHECK_INT(runfile_write_channel(w, &d, &err), 0);
	{
		struct runfile_channel bad = d;
		ad_strlcpy(bad.name, "f", sizeof(bad.name));
		ad_strlcpy(bad.quantity, "force", sizeof(bad.quantity));
		ad_strlcpy(bad.unit, "N", sizeof(bad.unit));
		bad.have &= ~(unsigned)RUNFILE_HAVE_COLUMN;
		CHECK_INT(runfile_write_channel(w, &bad, &err), AD_ERR_ARG);
		CHECK(strstr(err.msg, "chamber is a pressure channel's") != NULL);
	}
	CHECK_INT(runfile_begin_data(w, 2, cols, &err), 0);
	CHECK_INT(runfile_write_rows(w, row, 1, &err), 0);
	CHECK_INT(runfile_finish(w, 1, NULL, &err), 0);
	CHECK_MSG(table_read(p, NULL, &t, &err) == 0, "%s", err.msg);
	if (!t)
		return;
	ch = runfile_channel_named(t, "pc");
	CHECK(ch != NULL);
	if (ch) {
		CHECK((ch->have & RUNFILE_HAVE_ROLE) && (ch->have & RUNFILE_HAVE_PRESSURE_REFERENCE));
		CHECK_STR(ch->role, "chamber");
		CHECK_STR(ch->pressure_reference, "absolute");
	}
	CHECK(runfile_channel_named(t, "f") == NULL);
	CHECK_STR(table_meta(t, "ambient_pa"), "95000");
	CHECK_STR(table_meta(t, "motor.grain"), "bates:44,18,72,2");
	CHECK(table_meta(t, "motor.throat_mm") == NULL);
	table_free(t);
}

/* The run's free text is "notes"; files of older versions (swing) wrote "note". */
TEST(notes_and_the_old_note)
{
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;
	const char *p = test_tmp_path("note.csv");

	test_write_file(p, "# aerodaq-run: 1\n# note: old swing\ntime_s,x\n0,1\n");
	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK_STR(runfile_notes(t), "old swing");
	table_free(t);
	test_write_file(p, "# aerodaq-run: 1\n# note: old\n# notes: new\ntime_s,x\n0,1\n");
	CHECK_INT(table_read(p, NULL, &t, &err), 0);
	CHECK_STR(runfile_notes(t), "new");
	table_free(t);
}

/*
 * Mutation fuzzing (deterministic): random byte flips, insertions and
 * cuts of a good run file never crash the reader (the sanitizer build
 * runs this too) and every failure names the file and a line.
 */
TEST(fuzz_mutations_never_crash)
{
	char *good = test_read_file(test_fixture("runs/replay-2ch.csv"), NULL);
	size_t n = strlen(good);
	char *buf = malloc(n + 64);
	unsigned long long s = 2026;
	const char *p = test_tmp_path("fuzz.csv");
	int bad = 0;

	for (int iter = 0; iter < 300 && !bad; iter++) {
		size_t len = n;
		memcpy(buf, good, n);
		for (int k = 0; k < 1 + iter % 8; k++) {
			s = s * 6364136223846793005ull + 1442695040888963407ull;
			size_t at = (size_t)(s >> 33) % len;
			switch ((s >> 20) % 4) {
			case 0: buf[at] = (char)(s >> 8); break;
			case 1: buf[at] = ",\n#.-e9 \r\""[(s >> 12) % 10]; break;
			case 2: len = at + 1; break;	/* cut */
			default: buf[at] = '\0'; break;
			}
		}
		FILE *f = fopen(p, "wb");
		fwrite(buf, 1, len, f);
		fclose(f);
		struct ad_table *t = NULL;
		struct ad_error err = TEST_ERROR;
		int rc = table_read(p, NULL, &t, &err);
		if (rc == 0) {
			CHECK(t && t->n_rows > 0 && t->n_cols > 0);
		} else if (!strstr(err.msg, p)) {
			CHECK_MSG(0, "iteration %d: message '%s' does not name the file", iter, err.msg);
			bad = 1;
		}
		table_free(t);
	}
	free(buf);
	free(good);
}

TEST(number_syntax)
{
	static const char *const good[] = { "1.", ".5", "+3", "-0.0", "1E3", " 2 ", "1e-400",
					    "123456789012345678901234567890", "4.9e-324" };
	static const double want[] = { 1, 0.5, 3, 0, 1000, 2, 0, 1.2345678901234568e29, 4.9e-324 };
	static const char *const bad[] = { "nan", "inf", "0x10", "1e400", "1.2.3", "--1", "1e",
					   "-", ".", "1,0", "12abc", "" };
	struct ad_error err = TEST_ERROR;
	char text[128];
	int rc;

	for (size_t i = 0; i < sizeof(good) / sizeof(good[0]); i++) {
		snprintf(text, sizeof(text), "x,y\n%s,1\n", good[i]);
		struct ad_table *t = read_text("num.csv", text, &rc, &err);
		CHECK_MSG(rc == 0, "'%s': %s", good[i], err.msg);
		if (t)
			CHECK_MSG(t->cols[0][0] == want[i], "'%s' -> %.17g", good[i], t->cols[0][0]);
		table_free(t);
	}
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(text, sizeof(text), "x,y\n%s,1\n2,3\n", bad[i]);
		struct ad_table *t = read_text("num.csv", text, &rc, &err);
		CHECK_MSG(rc == AD_ERR_FORMAT && strstr(err.msg, ":2: expected"),
			  "'%s' accepted or wrong message: %s", bad[i], err.msg);
		table_free(t);
	}
}

/*
 * A slow stream (20 rows/s, far from filling the buffer) still reaches the
 * file at least once a second: a child writes one row every 50 ms without
 * ever calling runfile_sync; 2.2 s in, the file must already hold the rows
 * of the first second or more.
 */
TEST(slow_stream_flushed_every_second)
{
	const char *p = test_tmp_path("slow.csv");
	char path[4096];
	pid_t pid;
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;

	ad_strlcpy(path, p, sizeof(path));
	pid = fork();
	if (pid == 0) {
		struct runfile_writer *w;
		struct runfile_column cols[2] = { { "time_s", 2 }, { "x_n", 1 } };
		struct timespec ts = { 0, 50000000 };
		if (runfile_create(path, 1, &w, NULL) || runfile_meta(w, "rate_hz", "20") ||
		    runfile_begin_data(w, 2, cols, NULL))
			_exit(1);
		for (int i = 0; i < 100; i++) {
			double row[2] = { i * 0.05, i };
			if (runfile_write_rows(w, row, 1, NULL))
				_exit(1);
			nanosleep(&ts, NULL);
		}
		_exit(0);
	}
	struct timespec wait = { 2, 200000000 };
	nanosleep(&wait, NULL);
	CHECK_INT(table_read(path, NULL, &t, &err), 0);
	/* >= 1.1 s of rows (22) must be out; without the per-call clock check none would be */
	CHECK_MSG(t && t->n_rows >= 22, "only %zu rows on disk after 2.2 s", t ? t->n_rows : 0);
	table_free(t);
	kill(pid, SIGKILL);
	waitpid(pid, NULL, 0);
}
