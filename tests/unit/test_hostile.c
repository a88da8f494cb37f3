/*
 * Hostile input to the file formats (the format layer's part of the
 * hostile-input suite): files that change while they are read, inputs
 * that never end, values at and past their bounds, names that would not
 * read back, outputs that are symlinks or the input itself. Every case
 * ends with a clear error naming the file, never a crash (this binary
 * runs under ASan + UBSan in `make SANITIZE=1 check`).
 */
#include "tests/test.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/format/motor.h"
#include "common/format/rig.h"
#include "common/format/runfile.h"
#include "common/outfile.h"
#include "common/util.h"
#include "daq/device.h"

/* A run file of n rows, returned as text (caller frees). */
static char *runfile_text(size_t n, size_t *len)
{
	size_t cap = 64 + n * 24, off = 0;
	char *s = malloc(cap);
	off += (size_t)snprintf(s, cap, "# aerodaq-run: 1\n# rate_hz: 1000\ntime_s,thrust_n\n");
	for (size_t i = 0; i < n; i++)
		off += (size_t)snprintf(s + off, cap - off, "%.3f,%zu.5\n", i / 1000.0, i % 997);
	*len = off;
	return s;
}

/*
 * A run file that shrinks while it is read (another program rewriting
 * it): the reader mapped the file, and a page past the new end raised
 * SIGBUS. Now every read ends with the rows or with a clear error. The
 * reads run in a child, so that a signal shows as a failure here.
 */
TEST(runfile_shrinking_while_read)
{
	const char *p = test_tmp_path("shrinking.csv");
	size_t len;
	char *text = runfile_text(400000, &len);
	pid_t writer, reader;
	int status;

	test_write_file(p, text);
	writer = fork();
	if (writer == 0) {
		/* cut the file to a third and write the rest back, over and over */
		int fd = open(p, O_WRONLY);
		for (;;) {
			if (ftruncate(fd, (off_t)(len / 3)) != 0 ||
			    pwrite(fd, text + len / 3, len - len / 3, (off_t)(len / 3)) < 0)
				_exit(1);
		}
	}
	reader = fork();
	if (reader == 0) {
		int ok = 0, refused = 0;
		for (int i = 0; i < 60; i++) {
			struct ad_table *t = NULL;
			struct ad_error err = AD_ERROR_INIT(NULL);
			if (table_read(p, NULL, &t, &err) == 0) {
				ok++;
				table_free(t);
			} else if (strstr(err.msg, p)) {
				refused++;
			} else {
				_exit(3);
			}
		}
		_exit(ok + refused == 60 ? 0 : 2);
	}
	waitpid(reader, &status, 0);
	kill(writer, SIGKILL);
	waitpid(writer, NULL, 0);
	CHECK_MSG(!WIFSIGNALED(status), "the reader was killed by signal %d (%s)",
		  WIFSIGNALED(status) ? WTERMSIG(status) : 0,
		  WIFSIGNALED(status) ? strsignal(WTERMSIG(status)) : "");
	CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "reader status %d", status);
	free(text);
}

/*
 * The message a shrink gives, deterministically: a sysfs file says 4096
 * bytes and holds fewer, which is what a file truncated between the
 * reader's fstat and its last read() looks like.
 */
TEST(runfile_shrunk_message)
{
	const char *p = "/sys/devices/system/cpu/online";
	struct stat st;
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;

	if (stat(p, &st) != 0 || st.st_size != 4096) {
		test_skip("%s is not a 4096-byte sysfs file here", p);
		return;
	}
	CHECK_INT(table_read(p, NULL, &t, &err), AD_ERR_IO);
	CHECK_MSG(strstr(err.msg, p) && strstr(err.msg, "shrank while it was read") &&
		  strstr(err.msg, "of 4096 bytes"), "%s", err.msg);
}

/* Infinite inputs: a device of zeros, a FIFO that never ends. */
TEST(infinite_inputs_end_with_a_clear_error)
{
	struct ad_table *t = NULL;
	struct ad_error err = TEST_ERROR;
	struct motor_curve m;
	static struct rig r;

	CHECK_INT(table_read("/dev/zero", NULL, &t, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "/dev/zero:1: binary data") != NULL, "%s", err.msg);
	CHECK_INT(motor_read_eng("/dev/zero", 0, &m, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "/dev/zero") && strstr(err.msg, "NUL"), "%s", err.msg);
	CHECK_INT(rig_load("/dev/zero", &r, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "/dev/zero") && strstr(err.msg, "NUL"), "%s", err.msg);

	/* a FIFO fed text forever: the read stops at the bound */
	const char *fifo = test_tmp_path("endless.fifo");
	unlink(fifo);
	CHECK_INT(mkfifo(fifo, 0600), 0);
	pid_t pid = fork();
	if (pid == 0) {
		int fd = open(fifo, O_WRONLY);
		static const char line[] = "1.5,2.5\n";
		char block[8192];
		for (size_t i = 0; i + sizeof(line) - 1 <= sizeof(block); i += sizeof(line) - 1)
			memcpy(block + i, line, sizeof(line) - 1);
		for (;;)
			if (write(fd, block, sizeof(block) / 8 * 8) < 0)
				_exit(0);
	}
	struct table_read_opts o = { .max_bytes = 1u << 20 };
	CHECK_INT(table_read(fifo, &o, &t, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, fifo) && strstr(err.msg, "more than 1048576 bytes"), "%s",
		  err.msg);
	kill(pid, SIGKILL);
	waitpid(pid, NULL, 0);
	/* a motor file and a rig file through a FIFO stop at their own small bounds */
	pid = fork();
	if (pid == 0) {
		int fd = open(fifo, O_WRONLY);
		char block[4096];
		memset(block, ';', sizeof(block));
		for (;;)
			if (write(fd, block, sizeof(block)) < 0)
				_exit(0);
	}
	CHECK_INT(motor_read_eng(fifo, 0, &m, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, fifo) && strstr(err.msg, "more than 16777216 bytes"), "%s",
		  err.msg);
	kill(pid, SIGKILL);
	waitpid(pid, NULL, 0);
}

/* A curve every writer accepts (the .eng header rules of docs/export.md). */
static void good_motor(struct motor_curve *m, double *t, double *f)
{
	motor_curve_init(m);
	ad_strlcpy(m->name, "G80T", sizeof(m->name));
	ad_strlcpy(m->manufacturer, "AT", sizeof(m->manufacturer));
	ad_strlcpy(m->delays, "6-10-14-P", sizeof(m->delays));
	m->diameter_mm = 29;
	m->length_mm = 124;
	m->prop_mass_kg = 0.0625;
	m->total_mass_kg = 0.1185;
	t[0] = 0.1, t[1] = 1.0, t[2] = 1.5;
	f[0] = 100, f[1] = 80, f[2] = 0;
	m->n = 3;
	m->t_s = t;
	m->f_n = f;
}

/*
 * Every writer refuses what its reader would refuse: a name or a
 * manufacturer with a ';' (a comment starts there) or a blank (fields
 * split there) would come back as another name, or not at all. Shown
 * both ways: the file written by hand is refused by the reader, and the
 * writer refuses to write it.
 */
TEST(writers_refuse_what_readers_refuse)
{
	static const struct {
		const char *name, *mfr;
	} bad[] = {
		{ "G80;T", "AT" }, { "G 80T", "AT" }, { "G80T", "A T" }, { "G80T", "AT;x" },
		{ "G\tT", "AT" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(bad); i++) {
		struct motor_curve m, back;
		struct ad_error err = TEST_ERROR;
		double t[3], f[3];
		char text[256];
		const char *p = test_tmp_path("refused.eng");
		good_motor(&m, t, f);
		ad_strlcpy(m.name, bad[i].name, sizeof(m.name));
		ad_strlcpy(m.manufacturer, bad[i].mfr, sizeof(m.manufacturer));
		unlink(p);
		CHECK_INT(motor_write_eng(p, &m, &err), AD_ERR_ARG);
		CHECK_MSG(strstr(err.msg, bad[i].name[0] != 'G' || strcmp(bad[i].name, "G80T") ?
						  "--name" : "--manufacturer") != NULL, "%s", err.msg);
		CHECK(access(p, F_OK) != 0);
		/* the same header by hand does not read back as written */
		snprintf(text, sizeof(text), "%s 29 124 P 0.0625 0.1185 %s\n0.1 100\n1.5 0\n",
			 bad[i].name, bad[i].mfr);
		test_write_file(p, text);
		int rc = motor_read_eng(p, 0, &back, NULL, &err);
		CHECK_MSG(rc != 0 || strcmp(back.name, bad[i].name) || strcmp(back.manufacturer, bad[i].mfr),
			  "'%s' '%s' read back as written", bad[i].name, bad[i].mfr);
		if (rc == 0)
			motor_curve_free(&back);
	}
	/* delays the reader cannot take, numbers past the bounds, control characters */
	struct motor_curve m;
	struct ad_error err = TEST_ERROR;
	double t[3], f[3];
	good_motor(&m, t, f);
	ad_strlcpy(m.name, "G\x01T", sizeof(m.name));
	CHECK_INT(motor_write_eng(test_tmp_path("d.eng"), &m, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "a control character") != NULL);
	good_motor(&m, t, f);
	ad_strlcpy(m.delays, "6-X", sizeof(m.delays));
	CHECK_INT(motor_write_eng(test_tmp_path("d.eng"), &m, &err), AD_ERR_ARG);
	good_motor(&m, t, f);
	m.diameter_mm = 1e300;
	CHECK_INT(motor_write_eng(test_tmp_path("d.eng"), &m, &err), AD_ERR_ARG);
	good_motor(&m, t, f);
	ad_strlcpy(m.type, "rocket", sizeof(m.type));
	CHECK_INT(motor_write_rse(test_tmp_path("d.rse"), &m,
				  &(struct motor_stats){ 100, 1.4, 70, 100 }, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "single-use, reloadable or hybrid") != NULL);
	/* and the reader refuses an absurd number where it reads it */
	test_write_file(test_tmp_path("huge.eng"), "G80T 1e300 124 P 0.06 0.11 AT\n0.1 5\n1 0\n");
	struct motor_curve back;
	CHECK_INT(motor_read_eng(test_tmp_path("huge.eng"), 0, &back, NULL, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, ":1: header field 2") != NULL);
	test_write_file(test_tmp_path("huge.eng"), "G80T 29 124 P 0.06 0.11 AT\n0.1 1e300\n1 0\n");
	CHECK_INT(motor_read_eng(test_tmp_path("huge.eng"), 0, &back, NULL, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, ":2: expected a thrust") != NULL);
}

/* An output is never written through a symlink, never replaces a file unasked, never the input. */
TEST(outputs_refuse_clobbering_and_symlinks)
{
	struct motor_curve m;
	struct ad_error err = TEST_ERROR;
	double t[3], f[3];
	char out[256], victim[256], input[256], hard[256];
	struct stat st;

	good_motor(&m, t, f);
	snprintf(out, sizeof(out), "%s/out.eng", test_tmpdir());
	snprintf(victim, sizeof(victim), "%s/victim.txt", test_tmpdir());
	snprintf(input, sizeof(input), "%s/input.csv", test_tmpdir());
	snprintf(hard, sizeof(hard), "%s/hard.eng", test_tmpdir());
	unlink(out);
	test_write_file(victim, "precious\n");
	test_write_file(input, "time_s,thrust_n\n0,0\n1,5\n");
	/* an existing file: refused, kept; with force, replaced */
	CHECK_INT(motor_write_eng(out, &m, &err), 0);
	CHECK_INT(motor_write_eng(out, &m, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "exists: not replaced") != NULL);
	struct ad_out_opts force = { .flags = AD_OUT_FORCE };
	CHECK_INT(motor_write_eng_opts(out, &m, &force, &err), 0);
	/* a symlink at the target: refused; forced, the link (not its target) is replaced */
	unlink(out);
	CHECK_INT(symlink(victim, out), 0);
	CHECK_INT(motor_write_eng(out, &m, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "symbolic link") != NULL);
	CHECK_INT(motor_write_eng_opts(out, &m, &force, &err), 0);
	char *v = test_read_file(victim, NULL);
	CHECK_STR(v, "precious\n");
	free(v);
	CHECK_INT(lstat(out, &st), 0);
	CHECK(S_ISREG(st.st_mode));
	/* the input itself, through a symlink or a hard link: refused even with force */
	const char *inputs[] = { input };
	struct ad_out_opts in_force = { .flags = AD_OUT_FORCE, .inputs = inputs, .n_inputs = 1 };
	unlink(out);
	CHECK_INT(symlink(input, out), 0);
	CHECK_INT(motor_write_eng_opts(out, &m, &in_force, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "is the input") != NULL);
	unlink(hard);
	CHECK_INT(link(input, hard), 0);
	CHECK_INT(motor_write_eng_opts(hard, &m, &in_force, &err), AD_ERR_ARG);
	CHECK_INT(motor_write_eng_opts(input, &m, &in_force, &err), AD_ERR_ARG);
	v = test_read_file(input, NULL);
	CHECK_STR(v, "time_s,thrust_n\n0,0\n1,5\n");
	free(v);
	/* a device or a directory is never replaced */
	CHECK_INT(motor_write_eng_opts("/dev/null", &m, &force, &err), AD_ERR_ARG);
	CHECK_INT(motor_write_eng_opts(test_tmpdir(), &m, &force, &err), AD_ERR_ARG);
	CHECK_INT(stat("/dev/null", &st), 0);
	CHECK(S_ISCHR(st.st_mode));
}

/*
 * The run-file writer creates its final name directly (its rows go to
 * disk as they come), with O_EXCL | O_NOFOLLOW: it never truncates an
 * existing file and never writes through a link; overwrite replaces the
 * link itself.
 */
TEST(runfile_writer_never_follows_a_link)
{
	struct runfile_writer *w = NULL;
	struct ad_error err = TEST_ERROR;
	char out[256], victim[256];
	struct stat st;

	snprintf(out, sizeof(out), "%s/run-link.csv", test_tmpdir());
	snprintf(victim, sizeof(victim), "%s/run-victim.txt", test_tmpdir());
	test_write_file(victim, "precious\n");
	unlink(out);
	CHECK_INT(symlink(victim, out), 0);
	CHECK(runfile_create(out, 0, &w, &err) != 0);
	CHECK(w == NULL);
	CHECK_INT(runfile_create(out, 1, &w, &err), 0);
	if (w)
		runfile_abort(w);
	char *v = test_read_file(victim, NULL);
	CHECK_STR(v, "precious\n");
	free(v);
	CHECK_INT(lstat(out, &st), 0);
	CHECK(S_ISREG(st.st_mode));
	CHECK(runfile_create(test_tmpdir(), 1, &w, &err) != 0);
}

/*
 * Replay of hostile run files: a rate of 1e308 (it overflowed the
 * acquisition's pre-trigger ring size), zeros from a device, a raw count
 * past maxdata. The device layer opens them through the run-file reader,
 * which refuses each where it reads it.
 */
TEST(replay_refuses_hostile_run_files)
{
	static const struct {
		const char *text, *why;
	} cases[] = {
		{ "# aerodaq-run: 1\n# rate_hz: 1e308\n# channel.f.raw_column: f_raw\n"
		  "# channel.f.maxdata: 65535\n# channel.f.range_min: -10\n# channel.f.range_max: 10\n"
		  "time_s,f_raw\n0,1\n", ":2: rate_hz: expected a number 0.001 .. 1e+08" },
		{ "# aerodaq-run: 1\n# rate_hz: 1000\n# channel.f.raw_column: f_raw\n"
		  "# channel.f.maxdata: 99999999999\n# channel.f.range_min: -10\n"
		  "# channel.f.range_max: 10\ntime_s,f_raw\n0,1\n", ":4: channel.f.maxdata" },
		{ "# aerodaq-run: 1\n# rate_hz: 1000\n# channel.f.raw_column: f_raw\n"
		  "# channel.f.maxdata: 100\n# channel.f.range_min: -10\n# channel.f.range_max: 10\n"
		  "time_s,f_raw\n0,1\n0.001,101\n", ":9: raw count 101" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char uri[300];
		struct daq_device *dev = NULL;
		struct ad_error err = TEST_ERROR;
		const char *p = test_tmp_path("hostile-replay.csv");
		test_write_file(p, cases[i].text);
		snprintf(uri, sizeof(uri), "replay:%s", p);
		CHECK_INT(daq_open(uri, &dev, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, p) && strstr(err.msg, cases[i].why), "'%s' lacks '%s'",
			  err.msg, cases[i].why);
		CHECK(dev == NULL);
	}
	struct daq_device *dev = NULL;
	struct ad_error err = TEST_ERROR;
	CHECK(daq_open("replay:/dev/zero", &dev, &err) != 0);
	CHECK_MSG(strstr(err.msg, "/dev/zero:1: binary data") != NULL, "%s", err.msg);
}
