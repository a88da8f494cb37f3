/*
 * bench_damping.c - accuracy of the three estimators against the exact
 * finite-record Cramer-Rao bound (reference/dynamic-stability.md), the
 * table in docs/stability.md: the reference case f = 2 Hz, zeta = 0.07,
 * fs = 200 Hz, 5 s records released from 10 deg at rest, white noise at
 * 20..60 dB (SNR0 = A^2 / (2 sigma^2)), 200 trials per level, fixed seed.
 * Prints a markdown table: bias and rms error of D and w over the bound.
 *
 * Then the speed of the analysis itself on a 1 M-sample record in memory
 * (10 kHz, 10 releases; release detection and the three estimators per
 * release), against a bare pass over the same array: the file reading is
 * timed separately by bench_damping.sh.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/oscill.h"

#define PI 3.14159265358979323846
#define TRIALS 200

static uint64_t st = 20261212;

static double urand(void)
{
	uint64_t z = (st += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	z ^= z >> 31;
	return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double grand(void)
{
	return sqrt(-2.0 * log(urand())) * cos(2.0 * PI * urand());
}

/* diag(F^-1) for (A, D, w, phi, c), F = J^T J / sigma^2 (reference). */
static void crb(double A, double D, double w, double ph, size_t n, double fs, double sigma,
		double *sd_D, double *sd_w)
{
	double F[5][10] = { { 0 } };
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs, e = exp(-D * t), s = sin(w * t + ph), c = cos(w * t + ph);
		double j[5] = { e * s, -A * t * e * s, A * t * e * c, A * e * c, 1 };
		for (int r = 0; r < 5; r++)
			for (int k = 0; k < 5; k++)
				F[r][k] += j[r] * j[k] / (sigma * sigma);
	}
	for (int r = 0; r < 5; r++)
		F[r][5 + r] = 1;
	for (int col = 0; col < 5; col++) {
		double p = F[col][col];
		for (int k = 0; k < 10; k++)
			F[col][k] /= p;
		for (int r = 0; r < 5; r++)
			if (r != col) {
				double f = F[r][col];
				for (int k = 0; k < 10; k++)
					F[r][k] -= f * F[col][k];
			}
	}
	*sd_D = sqrt(F[1][6]);
	*sd_w = sqrt(F[2][7]);
}

int main(void)
{
	const double snrs[] = { 20, 30, 40, 50, 60 };
	double fs = 200, zeta = 0.07, wd = 2 * PI * 2.0, wn = wd / sqrt(1 - zeta * zeta);
	double D = zeta * wn, A = 10 * PI / 180 * wn / wd, ph = atan2(wd, D);
	size_t n = 1000;
	double *x = malloc(n * sizeof(*x));

	printf("| SNR0 | CRB(D) | NLS D bias | NLS D rms/CRB | NLS w rms/CRB | logdec D bias | "
	       "logdec D rms/CRB | logdec w rms/CRB | FFT w bias | FFT w rms/CRB |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|\n");
	for (size_t s = 0; s < sizeof(snrs) / sizeof(snrs[0]); s++) {
		double sigma = A / sqrt(2 * pow(10, snrs[s] / 10)), cD, cw;
		double nb = 0, n2 = 0, nw2 = 0, lb = 0, l2 = 0, lw2 = 0, fb = 0, f2 = 0;
		int ok = 0, okl = 0;
		crb(A, D, wd, ph, n, fs, sigma, &cD, &cw);
		for (int t = 0; t < TRIALS; t++) {
			struct oscill_result r;
			struct ad_error err = AD_ERROR_INIT(NULL);
			for (size_t i = 0; i < n; i++) {
				double tt = (double)i / fs;
				x[i] = A * exp(-D * tt) * sin(wd * tt + ph) + sigma * grand();
			}
			if (oscill_analyse(x, n, fs, NULL, &r, &err) == 0) {
				double eD = r.damping_per_s - D, ew = r.omega_d_rad_s - wd;
				double ef = 2 * PI * r.fft.freq_hz - wd;
				nb += eD;
				n2 += eD * eD;
				nw2 += ew * ew;
				fb += ef;
				f2 += ef * ef;
				ok++;
				if (r.logdec.valid) {
					double el = r.logdec.damping_per_s - D, elw = 2 * PI * r.logdec.freq_hz - wd;
					lb += el;
					l2 += el * el;
					lw2 += elw * elw;
					okl++;
				}
			}
			oscill_result_free(&r);
		}
		printf("| %.0f dB | %.3f %% | %+.3f %% | %.2f | %.2f | %+.2f %% | %.1f | %.1f | %+.3f %% | %.1f |\n",
		       snrs[s], 100 * cD / D, 100 * nb / ok / D, sqrt(n2 / ok) / cD, sqrt(nw2 / ok) / cw,
		       100 * lb / okl / D, sqrt(l2 / okl) / cD, sqrt(lw2 / okl) / cw, 100 * fb / ok / wd,
		       sqrt(f2 / ok) / cw);
		if (ok < TRIALS)
			printf("(%d of %d NLS fits failed)\n", TRIALS - ok, TRIALS);
	}
	free(x);
	{
		size_t N = 1000000, nrel = 0;
		double rate = 10000, *y = malloc(N * sizeof(*y)), t0, t1, t2, sum = 0;
		struct oscill_release *rel = NULL;
		struct timespec a, b, c;
		int fails = 0;
		for (size_t i = 0; i < N; i++) {
			double tt = fmod((double)i / rate, 10.0), sgn = ((size_t)(i / rate / 10.0) & 1) ? -1 : 1;
			double th = 10 * PI / 180;
			if (tt < 0.5)
				y[i] = sgn * th * tt / 0.5;
			else if (tt < 2.0)
				y[i] = sgn * th;
			else {
				double u = tt - 2.0;
				y[i] = sgn * th * exp(-D * u) * (cos(wd * u) + D / wd * sin(wd * u));
			}
			y[i] += 1e-4 * grand();
		}
		clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
		for (size_t i = 0; i < N; i++)
			sum += y[i];
		clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
		oscill_find_releases(y, N, rate, NULL, &rel, &nrel, NULL);
		for (size_t k = 0; k < nrel; k++) {
			struct oscill_result r;
			struct ad_error err = AD_ERROR_INIT(NULL);
			if (oscill_analyse(y + rel[k].release, rel[k].end - rel[k].release, rate, NULL, &r,
					   &err) < 0)
				fails++;
			oscill_result_free(&r);
		}
		clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c);
		t0 = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
		t1 = (double)(c.tv_sec - b.tv_sec) + 1e-9 * (double)(c.tv_nsec - b.tv_nsec);
		t2 = t1 / (t0 > 0 ? t0 : 1e-9);
		printf("\nanalysis of 1 M samples in memory: %zu releases (%d failed) in %.4f s "
		       "(CPU time; a bare pass over the array: %.4f s, ratio %.0f; checksum %.3g)\n",
		       nrel, fails, t1, t0, t2, sum);
		free(rel);
		free(y);
	}
	return 0;
}
