/*
 * test.h - the unit-test helper (redis' ~40-line habit, libgpiod's
 * registration by macro). A test file is tests/unit/test_NAME.c:
 *
 *   #include "tests/test.h"
 *   TEST(rectangle_impulse) { CHECK_NEAR(impulse, 100.0, 1e-12); }
 *
 * Each test file becomes one binary (linked with tests/test_main.c) that
 * prints "PASS name" / "FAIL name: why" per test and exits non-zero on
 * any failure; tests/run collects the lines of every binary and script.
 */
#ifndef AD_TEST_H
#define AD_TEST_H

#include <math.h>
#include <stdio.h>
#include <string.h>

struct test_case {
	const char *name;
	void (*fn)(void);
};

void test_register(const struct test_case *tc);
/* Marks the running test failed with a message (file:line prefixed). */
void test_fail(const char *file, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
int test_failed(void);
/*
 * The running test's log sink (common/log.h): prints nothing, counts the
 * warnings (test_log()->warnings); reset before each test. Error objects
 * handed to the library carry it: struct ad_error err = TEST_ERROR;
 */
struct ad_log *test_log(void);
#define TEST_ERROR AD_ERROR_INIT(test_log())
/*
 * Marks the running test skipped (it prints "SKIP name: why", not PASS):
 * for a test whose independent truth is absent here (a package, a data
 * set). Return from the test right after calling it.
 */
void test_skip(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A scratch directory for this binary, removed at exit: "/tmp/aerodaq-test-XXXX". */
const char *test_tmpdir(void);
/* Path of a file under the source tree's fixtures/ ("motors/x.eng"). */
const char *test_fixture(const char *rel);
/* test_tmpdir()/name; eight rotating buffers, so a few may be live at once. */
const char *test_tmp_path(const char *name);
/* Writes text to path (fails the test if it cannot). */
void test_write_file(const char *path, const char *text);
/* The whole file, malloc'd and NUL-terminated (caller frees); *len (may be NULL) its size; NULL if unreadable. */
char *test_read_file(const char *path, size_t *len);

#define TEST(tname)                                                        \
	static void test_##tname(void);                                    \
	static const struct test_case tc_##tname = { #tname, test_##tname }; \
	__attribute__((constructor)) static void reg_##tname(void)         \
	{                                                                   \
		test_register(&tc_##tname);                                 \
	}                                                                   \
	static void test_##tname(void)

#define CHECK(cond)                                                        \
	do {                                                               \
		if (!(cond))                                               \
			test_fail(__FILE__, __LINE__, "CHECK(%s)", #cond); \
	} while (0)

#define CHECK_MSG(cond, ...)                                               \
	do {                                                               \
		if (!(cond))                                               \
			test_fail(__FILE__, __LINE__, __VA_ARGS__);        \
	} while (0)

/* |got - want| <= tol (absolute). */
#define CHECK_NEAR(got, want, tol)                                         \
	do {                                                               \
		double g_ = (got), w_ = (want), t_ = (tol);                \
		if (!(fabs(g_ - w_) <= t_))                                \
			test_fail(__FILE__, __LINE__,                      \
				  "%s = %.12g, want %.12g +- %.3g", #got,  \
				  g_, w_, t_);                             \
	} while (0)

/* |got - want| <= rel * |want| (relative). */
#define CHECK_REL(got, want, rel)                                          \
	do {                                                               \
		double g_ = (got), w_ = (want), r_ = (rel);                \
		if (!(fabs(g_ - w_) <= r_ * fabs(w_)))                     \
			test_fail(__FILE__, __LINE__,                      \
				  "%s = %.12g, want %.12g (rel %.3g, off %.3g)", \
				  #got, g_, w_, r_,                        \
				  w_ != 0 ? fabs(g_ - w_) / fabs(w_) : g_); \
	} while (0)

#define CHECK_INT(got, want)                                               \
	do {                                                               \
		long long g_ = (long long)(got), w_ = (long long)(want);   \
		if (g_ != w_)                                              \
			test_fail(__FILE__, __LINE__, "%s = %lld, want %lld", \
				  #got, g_, w_);                           \
	} while (0)

#define CHECK_STR(got, want)                                               \
	do {                                                               \
		const char *g_ = (got), *w_ = (want);                      \
		if (!g_ || strcmp(g_, w_) != 0)                            \
			test_fail(__FILE__, __LINE__, "%s = \"%s\", want \"%s\"", \
				  #got, g_ ? g_ : "(null)", w_);           \
	} while (0)

#endif
