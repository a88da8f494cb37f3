/* Unit tests of analysis/plot.c: the script and data are written next to
 * the image; gnuplot runs when on PATH; without it the error says how to
 * install it. */
#include "tests/test.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/plot.h"
#include "common/err.h"

static int file_size(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 ? (int)st.st_size : -1;
}

static char *slurp(const char *path)
{
	FILE *f = fopen(path, "r");
	static char buf[8192];
	size_t n;
	if (!f)
		return NULL;
	n = fread(buf, 1, sizeof(buf) - 1, f);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

static int make_plot(const char *image, struct ad_error *err)
{
	struct plot *p;
	const char *d1, *d2;
	double rows[] = { 0, 0, 1, 1, 2, 4, 3, 9 };
	double pts[] = { 1.5, 2.25 };
	int rc = plot_new(image, &p, err);
	if (rc)
		return rc;
	CHECK_INT(plot_data(p, rows, 4, 2, &d1, err), 0);
	CHECK_INT(plot_data(p, pts, 1, 2, &d2, err), 0);
	plot_cmd(p, "set xlabel 'x'");
	plot_cmd(p, "plot '%s' using 1:2 with lines title 'y', '%s' with points", d1, d2);
	rc = plot_render(p, err);
	plot_free(p);
	return rc;
}

TEST(script_and_data_beside_image)
{
	char img[512], gp[512], dat[512], dat2[512];
	struct ad_error err = TEST_ERROR;
	const char *s;
	if (!plot_gnuplot_available()) {
		printf("  (gnuplot not installed: rendering not checked)\n");
		return;
	}
	snprintf(img, sizeof(img), "%s/curve.png", test_tmpdir());
	snprintf(gp, sizeof(gp), "%s/curve.gp", test_tmpdir());
	snprintf(dat, sizeof(dat), "%s/curve.dat", test_tmpdir());
	snprintf(dat2, sizeof(dat2), "%s/curve-2.dat", test_tmpdir());
	CHECK_INT(make_plot(img, &err), 0);
	CHECK_MSG(file_size(img) > 1000, "no PNG written: %s", err.msg);
	CHECK(file_size(dat) > 0);
	CHECK(file_size(dat2) > 0);
	s = slurp(gp);
	CHECK(s && strstr(s, "pngcairo"));
	CHECK(s && strstr(s, "set output 'curve.png'"));
	CHECK(s && strstr(s, "plot 'curve.dat'"));
	s = slurp(dat);
	CHECK(s && strstr(s, "\n3 9\n"));
}

TEST(svg_pdf_txt_terminals)
{
	const char *exts[] = { "svg", "pdf", "txt" };
	const char *terms[] = { "set terminal svg", "pdfcairo", "dumb" };
	for (size_t i = 0; i < 3; i++) {
		char img[512], gp[512];
		struct ad_error err = TEST_ERROR;
		const char *s;
		snprintf(img, sizeof(img), "%s/t%zu.%s", test_tmpdir(), i, exts[i]);
		snprintf(gp, sizeof(gp), "%s/t%zu.gp", test_tmpdir(), i);
		int rc = make_plot(img, &err);
		s = slurp(gp);
		CHECK(s && strstr(s, terms[i]));
		if (plot_gnuplot_available()) {
			CHECK_INT(rc, 0);
			CHECK(file_size(img) > 100);
		}
	}
}

TEST(unknown_extension_rejected)
{
	struct plot *p = (struct plot *)1;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(plot_new("curve.jpeg", &p, &err), AD_ERR_ARG);
	CHECK(p == NULL);
	CHECK(strstr(err.msg, ".png") != NULL);
	CHECK_INT(plot_new("noext", &p, &err), AD_ERR_ARG);
}

/* PATH pointing at an empty directory: no gnuplot. The script and the data
 * still appear and the message names the package. */
TEST(gnuplot_missing_message)
{
	char empty[512], img[512], gp[512], *old = getenv("PATH");
	char *saved = old ? strdup(old) : NULL;
	struct ad_error err = TEST_ERROR;
	snprintf(empty, sizeof(empty), "%s/emptybin", test_tmpdir());
	mkdir(empty, 0755);
	snprintf(img, sizeof(img), "%s/nognu.png", test_tmpdir());
	snprintf(gp, sizeof(gp), "%s/nognu.gp", test_tmpdir());
	setenv("PATH", empty, 1);
	CHECK_INT(plot_gnuplot_available(), 0);
	CHECK_INT(make_plot(img, &err), AD_ERR_EXTERNAL);
	CHECK(strstr(err.msg, "gnuplot not found; install it with: apt-get install gnuplot-nox") != NULL);
	CHECK(file_size(gp) > 0);
	CHECK(file_size(img) < 0);
	if (saved) {
		setenv("PATH", saved, 1);
		free(saved);
	}
}

/* A script gnuplot rejects: AD_ERR_EXTERNAL with gnuplot's own words. */
TEST(gnuplot_error_reported)
{
	struct plot *p;
	char img[512];
	struct ad_error err = TEST_ERROR;
	if (!plot_gnuplot_available())
		return;
	snprintf(img, sizeof(img), "%s/bad.png", test_tmpdir());
	CHECK_INT(plot_new(img, &p, &err), 0);
	plot_cmd(p, "plot 'no-such-file.dat' with lines");
	CHECK_INT(plot_render(p, &err), AD_ERR_EXTERNAL);
	CHECK(strstr(err.msg, "gnuplot failed") != NULL);
	CHECK(strstr(err.msg, "no-such-file") != NULL);
	plot_free(p);
}

/* The --plot value check says what plot_new would say, before any work. */
TEST(name_check_before_work)
{
	struct ad_error err = TEST_ERROR;
	CHECK_INT(plot_name_check("dir/curve.PNG", &err), 0);
	CHECK_INT(plot_name_check("a.svg", &err), 0);
	CHECK_INT(plot_name_check("curve.jpeg", &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, ".png, .svg, .pdf or .txt") != NULL);
	CHECK_INT(plot_name_check(".png", &err), AD_ERR_ARG);
	CHECK_INT(plot_name_check("dir.png/x", &err), AD_ERR_ARG);
	CHECK_INT(plot_name_check("", &err), AD_ERR_ARG);
}

/* A hostile title stays one string: gnuplot's own parser is the judge. */
TEST(quote_keeps_a_title_one_string)
{
	char q[64], img[512], pwned[512], *gp;
	struct plot *p;
	struct ad_error err = TEST_ERROR;
	CHECK(strcmp(plot_quote(q, sizeof(q), "it's"), "'it''s'") == 0);
	CHECK(strcmp(plot_quote(q, sizeof(q), "a\nb"), "'a b'") == 0);
	CHECK(strcmp(plot_quote(q, sizeof(q), ""), "''") == 0);
	/* truncated, still closed, never half a doubled quote */
	CHECK(strcmp(plot_quote(q, 6, "''''"), "''''") == 0);
	CHECK(strcmp(plot_quote(q, 5, "abcdef"), "'a'") == 0);
	if (!plot_gnuplot_available()) {
		test_skip("gnuplot not on PATH (scripts/deps.sh runtime)");
		return;
	}
	snprintf(img, sizeof(img), "%s/quoted.txt", test_tmpdir());
	CHECK_INT(plot_new(img, &p, &err), 0);
	plot_cmd(p, "set title %s", plot_quote(q, sizeof(q), "x'; system 'touch pwned'; '"));
	plot_cmd(p, "plot sin(x) notitle");
	CHECK_INT(plot_render(p, &err), 0);
	plot_free(p);
	gp = slurp(img);
	CHECK(gp && strstr(gp, "system 'touch pwned'") != NULL);
	snprintf(pwned, sizeof(pwned), "%s/pwned", test_tmpdir());	/* gnuplot runs there */
	CHECK(access(pwned, F_OK) != 0);
}
