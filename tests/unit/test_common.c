/* Unit tests of common/: strict parsing, units, errors. */
#include "tests/test.h"

#include "common/err.h"
#include "common/util.h"

TEST(parse_double_strict)
{
	double v = 0;
	CHECK_INT(ad_parse_double(" 1.5 ", &v), 0);
	CHECK_NEAR(v, 1.5, 0);
	CHECK_INT(ad_parse_double("1.5x", &v), AD_ERR_FORMAT);
	CHECK_INT(ad_parse_double("", &v), AD_ERR_FORMAT);
	CHECK_INT(ad_parse_double("nan", &v), AD_ERR_FORMAT);
	CHECK_INT(ad_parse_double("1e999", &v), AD_ERR_FORMAT);
}

TEST(force_units)
{
	double f = 0;
	CHECK_INT(ad_force_unit_factor("lbf", &f), 0);
	/* 1 lbf = 0.45359237 kg x 9.80665 m/s^2 exactly */
	CHECK_REL(f, 0.45359237 * 9.80665, 1e-15);
	CHECK_INT(ad_force_unit_factor("kgf", &f), 0);
	CHECK_NEAR(f, 9.80665, 0);
	CHECK_INT(ad_force_unit_factor("furlong", &f), AD_ERR_ARG);
}

TEST(error_object)
{
	struct ad_error e = TEST_ERROR;
	CHECK_INT(ad_error_set(&e, AD_ERR_FORMAT, "x.csv:%d: bad", 3), AD_ERR_FORMAT);
	ad_error_prefix(&e, "reading");
	CHECK_STR(e.msg, "reading: x.csv:3: bad");
	CHECK_INT(ad_exit_status(AD_ERR_FORMAT), 2);
	CHECK_INT(ad_exit_status(AD_ERR_IO), 1);
}
