/*
 * predict_check.h - private to analysis/predict*.c: the check of the
 * inputs every flight model shares.
 */
#ifndef ANALYSIS_PREDICT_CHECK_H
#define ANALYSIS_PREDICT_CHECK_H

#include "analysis/predict.h"
#include "common/err.h"

/*
 * Checks the inputs shared by every model; need_motor_avg: thrust and
 * burn time must be given (not for a thrust curve). Fills the average
 * boost, burnout and launch masses and k. Errors (AD_ERR_RANGE) name the
 * input and its unit.
 */
int predict_check_input(const struct predict_input *in, int need_motor_avg,
			double *m_avg, double *m_b, double *m0, double *k,
			struct ad_error *err);

#endif
