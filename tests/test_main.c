/* The runner linked into every unit-test binary (see tests/test.h). */
#include "tests/test.h"

#include <stdarg.h>
#include <stdlib.h>
#include <unistd.h>

#include "common/log.h"

#define MAX_TESTS 512

static const struct test_case *tests[MAX_TESTS];
static size_t n_tests;
static int current_failed;
static char current_skip[256];	/* non-empty: the running test was skipped, and why */
static char tmpdir[64];
static char fixture_path[4096];

void test_register(const struct test_case *tc)
{
	if (n_tests < MAX_TESTS)
		tests[n_tests++] = tc;
}

void test_fail(const char *file, int line, const char *fmt, ...)
{
	va_list ap;

	if (current_failed++ > 20)
		return;	/* one broken loop should not flood the log */
	fprintf(stdout, "  %s:%d: ", file, line);
	va_start(ap, fmt);
	vfprintf(stdout, fmt, ap);
	va_end(ap);
	fputc('\n', stdout);
}

/* Each test's own sink: counts its warnings, prints nothing. */
static struct ad_log current_log;

struct ad_log *test_log(void)
{
	return &current_log;
}

void test_skip(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(current_skip, sizeof(current_skip), fmt, ap);
	va_end(ap);
	if (!current_skip[0])
		snprintf(current_skip, sizeof(current_skip), "skipped");
}

int test_failed(void)
{
	return current_failed;
}

const char *test_tmpdir(void)
{
	if (!tmpdir[0]) {
		snprintf(tmpdir, sizeof(tmpdir), "/tmp/aerodaq-test-XXXXXX");
		if (!mkdtemp(tmpdir)) {
			perror("mkdtemp");
			exit(1);
		}
	}
	return tmpdir;
}

const char *test_fixture(const char *rel)
{
	const char *top = getenv("AERODAQ_SRCDIR");

	snprintf(fixture_path, sizeof(fixture_path), "%s/fixtures/%s",
		 top ? top : ".", rel);
	return fixture_path;
}

const char *test_tmp_path(const char *name)
{
	static char buf[8][4096];
	static unsigned k;

	k = (k + 1) % 8;
	snprintf(buf[k], sizeof(buf[k]), "%s/%s", test_tmpdir(), name);
	return buf[k];
}

void test_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");
	size_t n = strlen(text);

	if (!f || fwrite(text, 1, n, f) != n)
		test_fail(__FILE__, __LINE__, "cannot write %s", path);
	if (f)
		fclose(f);
}

char *test_read_file(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	long n;
	char *s;

	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	n = ftell(f);
	fseek(f, 0, SEEK_SET);
	s = n >= 0 ? calloc(1, (size_t)n + 1) : NULL;
	if (!s || fread(s, 1, (size_t)n, f) != (size_t)n) {
		free(s);
		s = NULL;
	} else if (len) {
		*len = (size_t)n;
	}
	fclose(f);
	return s;
}

static void remove_tmpdir(void)
{
	char cmd[128];

	if (tmpdir[0] && !getenv("AERODAQ_KEEP_TMP")) {
		snprintf(cmd, sizeof(cmd), "rm -rf '%s'", tmpdir);
		if (system(cmd) != 0)
			fprintf(stderr, "could not remove %s\n", tmpdir);
	}
}

int main(int argc, char **argv)
{
	size_t failed = 0;
	const char *only = argc > 1 ? argv[1] : NULL;

	atexit(remove_tmpdir);
	for (size_t i = 0; i < n_tests; i++) {
		if (only && strcmp(only, tests[i]->name) != 0)
			continue;
		current_failed = 0;
		current_skip[0] = '\0';
		current_log = (struct ad_log){ 0 };
		tests[i]->fn();
		if (current_skip[0] && !current_failed)
			printf("SKIP %s: %s\n", tests[i]->name, current_skip);
		else
			printf("%s %s\n", current_failed ? "FAIL" : "PASS", tests[i]->name);
		fflush(stdout);
		if (current_failed)
			failed++;
	}
	return failed ? 1 : 0;
}
