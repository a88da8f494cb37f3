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
#include "common/util.h"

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
