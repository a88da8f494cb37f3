/*
 * oscill_fit.h - private to analysis/oscill*.c: the least-squares pieces
 * the decay analysis (oscill.c), the coefficients (oscill_coeff.c) and
 * the record tools (oscill_record.c) share.
 */
#ifndef ANALYSIS_OSCILL_FIT_H
#define ANALYSIS_OSCILL_FIT_H

#include <stddef.h>

static inline double oscill_sq(double v)
{
	return v * v;
}

/* qsort order of doubles, ascending. */
int oscill_cmp_double(const void *a, const void *b);

/*
 * Weighted straight-line fit y = a + b t. Returns the slope, its standard
 * error (from the weighted residual variance, n - 2 degrees of freedom)
 * and the intercept. w NULL: unit weights. -1 if degenerate.
 */
int oscill_linfit(const double *t, const double *y, const double *w, size_t n, double *a,
		  double *b, double *se_b, double *se_a, double *cov_ab);

/*
 * The sums of a least-squares parabola through x over u = -q..q samples
 * around i, with the abscissa in steps of du and the values taken
 * relative to x0: S_j = sum u^j (j = 0, 2, 4), and sum x, u x, u^2 x.
 */
struct oscill_quad_sums {
	double s0, s2, s4, sx, sux, su2x;
};
struct oscill_quad_sums oscill_quad_sums(const double *x, size_t i, size_t q, double du,
				        double x0);

#endif
