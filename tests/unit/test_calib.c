/* Unit tests of analysis/calib.c: the least-squares line against exact
 * lines and the textbook formulas for its uncertainty (Taylor, An
 * Introduction to Error Analysis, eqs. 8.10-8.17, computed here by hand),
 * and the two point formats with their errors. */
#include "tests/test.h"

#include "analysis/calib.h"
#include "common/err.h"
#include "common/util.h"

TEST(exact_line_recovered)
{
	/* a cell reading 10 mV per kg with a 1.2 mV offset, fitted in N */
	struct calib_point p[4];
	struct calib_fit f;
	struct ad_error err = TEST_ERROR;
	for (int i = 0; i < 4; i++) {
		p[i].mass_kg = i * 0.5;
		p[i].volts = 0.0012 + 0.010 * p[i].mass_kg;
	}
	CHECK_INT(calib_fit_line(p, 4, 1.0, &f, &err), 0);
	CHECK_REL(f.slope, AD_G0 / 0.010, 1e-12);
	CHECK_NEAR(f.offset, -0.0012 * AD_G0 / 0.010, 1e-9);
	CHECK_NEAR(f.u_slope, 0, 1e-9);
	for (int i = 0; i < 4; i++)
		CHECK_NEAR(f.resid[i], 0, 1e-12);
	/* the same in kgf: slope in kgf per V is the kg per V */
	CHECK_INT(calib_fit_line(p, 4, AD_G0, &f, &err), 0);
	CHECK_REL(f.slope, 100.0, 1e-12);
}

TEST(uncertainty_is_taylor_8_17)
{
	struct calib_point p[5] = { { 0, 0.001, 0 }, { 1, 0.1015, 0 }, { 2, 0.1998, 0 },
				    { 3, 0.3021, 0 }, { 4, 0.3994, 0 } };
	double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 5, delta, a, b, ss = 0, sigma;
	struct calib_fit f;
	struct ad_error err = TEST_ERROR;
	for (int i = 0; i < 5; i++) {
		double x = p[i].volts, y = p[i].mass_kg * AD_G0;
		sx += x;
		sy += y;
		sxx += x * x;
		sxy += x * y;
	}
	delta = n * sxx - sx * sx;
	a = (sxx * sy - sx * sxy) / delta;	/* eq. 8.10 */
	b = (n * sxy - sx * sy) / delta;
	for (int i = 0; i < 5; i++) {
		double r = p[i].mass_kg * AD_G0 - a - b * p[i].volts;
		ss += r * r;
	}
	sigma = sqrt(ss / (n - 2));	/* eq. 8.15 */
	CHECK_INT(calib_fit_line(p, 5, 1.0, &f, &err), 0);
	CHECK_REL(f.slope, b, 1e-10);
	CHECK_REL(f.offset, a, 1e-8);
	CHECK_REL(f.s_resid, sigma, 1e-8);
	CHECK_REL(f.u_slope, sigma * sqrt(n / delta), 1e-8);	/* eq. 8.17 */
	CHECK_REL(f.u_offset, sigma * sqrt(sxx / delta), 1e-8);
}

TEST(degenerate_points_refused)
{
	struct calib_point p[3] = { { 0, 0.1, 0 }, { 1, 0.1, 0 }, { 2, 0.1, 0 } };
	struct calib_fit f;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(calib_fit_line(p, 3, 1.0, &f, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "same") != NULL);
	CHECK_INT(calib_fit_line(p, 1, 1.0, &f, &err), AD_ERR_ARG);
	/* two points: a line, but no scatter to judge it by */
	p[1].volts = 0.2;
	CHECK_INT(calib_fit_line(p, 2, 1.0, &f, &err), 0);
	CHECK_NEAR(f.u_slope, 0, 0);
}

TEST(point_list)
{
	struct calib_point p[CALIB_MAX_POINTS];
	size_t n;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(calib_points_parse("0:0.0012, 1:0.2134,2.5:0.5", p, &n, &err), 0);
	CHECK_INT(n, 3);
	CHECK_NEAR(p[2].mass_kg, 2.5, 0);
	CHECK_NEAR(p[1].volts, 0.2134, 0);
	CHECK_INT(calib_points_parse("0:0,1", p, &n, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "MASS_KG:VOLTS") != NULL);
	CHECK_INT(calib_points_parse("0:0,x:1", p, &n, &err), AD_ERR_ARG);
	CHECK_INT(calib_points_parse("-1:0", p, &n, &err), AD_ERR_RANGE);
}

TEST(point_file_with_comments_and_line_numbers)
{
	const char *path = test_tmp_path("points.txt");
	struct calib_point p[CALIB_MAX_POINTS];
	size_t n;
	struct ad_error err = TEST_ERROR;
	test_write_file(path, "# mass  volts\n0 0.001\n\n1.0:0.101  # one kg\n2,0.2\n");
	CHECK_INT(calib_points_read(path, p, &n, &err), 0);
	CHECK_INT(n, 3);
	CHECK_NEAR(p[1].volts, 0.101, 0);
	test_write_file(path, "0 0.001\n1 one\n");
	CHECK_INT(calib_points_read(path, p, &n, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "points.txt:2:") != NULL);
	CHECK_INT(calib_points_read(test_tmp_path("none.txt"), p, &n, &err), AD_ERR_IO);
}
