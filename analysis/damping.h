/*
 * damping.h - a balance record reduced to the model's dynamic-stability
 * numbers (what `aerodaq damping` prints; the formulas in
 * docs/stability.md, the estimators in analysis/oscill.h): each release
 * found in the record is fitted, its C1, C2, damping ratio, natural
 * frequency, K1, K2, Cm_alpha, Cm_q + Cm_alphadot and Coulomb friction
 * computed, and the releases summarised as mean +- standard error, with
 * Mandell's responses and OpenRocket's damping band. A wind-off tare (a
 * record with a spring) or a coast-down (a spin-down) is subtracted.
 *
 * Pure: the records are arrays the caller read (run file or foreign
 * table); nothing here reads files or prints. Warnings (a tare release
 * that cannot be used) go to the error object's log.
 */
#ifndef AN_DAMPING_H
#define AN_DAMPING_H

#include <stddef.h>

#include "analysis/oscill.h"
#include "common/err.h"
#include "common/units.h"

/* Specific gas constant of dry air, J/(kg K) (ISO 2533:1975 / ICAO 1993). */
#define DAMPING_R_AIR_J_KGK 287.05287
/* ISA sea level: 15 degC, 101325 Pa (ISO 2533) when nothing was measured. */
#define DAMPING_ISA_TEMP_K 288.15
#define DAMPING_ISA_PRESSURE_PA 101325.0
#define DAMPING_KELVIN_AT_0C AD_ZERO_C_K	/* the unit table's (common/units.h) */
/* A hold must be this far from rest when neither rig nor option says. */
#define DAMPING_DEFAULT_THRESHOLD_DEG 3.0
/* The shortest hold that counts as one (oscill_find_releases' default). */
#define DAMPING_DEFAULT_MIN_HOLD_S 0.3
/* Fewer samples than this are too short for a decay analysis. */
#define DAMPING_MIN_SAMPLES 32
/* A step further than this fraction from the mean step is not uniform sampling. */
#define DAMPING_UNIFORM_TOL 0.02
/* Dry friction is significant above this many standard errors of Delta. */
#define DAMPING_COULOMB_SIGMA 3.0

/* One balance record: the angle (rad) against time, uniformly sampled. */
struct damping_record {
	const char *name;		/* for messages: the file */
	const double *t_s, *angle_rad;	/* n samples; not owned */
	size_t n;
	double rate_hz;
	double min_rad, max_rad;	/* the angle's range */
	const double *raw;		/* the angle's raw ADC counts, or NULL; not owned */
	double maxdata;			/* the converter's end of range for raw */
	struct oscill_release *rel;	/* owned (damping_record_free) */
	size_t n_rel;
};

/*
 * Takes the arrays (not copied) and checks them: at least
 * DAMPING_MIN_SAMPLES samples (AD_ERR_ARG), uniform steps (AD_ERR_FORMAT
 * naming the step). Sets rate_hz and the range; no releases yet.
 */
int damping_record_init(struct damping_record *r, const char *name, const double *t_s,
			const double *angle_rad, size_t n, struct ad_error *err);
/*
 * The releases of r (oscill_find_releases): holds at least threshold_deg
 * from rest lasting min_hold_s (0: the default). None is not an error
 * here: r->n_rel = 0, and the caller says what to try.
 */
int damping_find_releases(struct damping_record *r, double threshold_deg, double min_hold_s,
			  struct ad_error *err);
void damping_record_free(struct damping_record *r);

struct damping_options {
	double inertia_kgm2;		/* <= 0: unknown (no C1, C2, K1, K2) */
	double inertia_stderr_kgm2;
	double airspeed_mps;		/* < 0: from the pitot column */
	double rho_kg_m3;		/* <= 0: p / (R T) */
	double pressure_pa;		/* static pressure for that density */
	double ref_area_m2, ref_length_m;	/* <= 0: no Cm_alpha, Cm_q */
	int fit_drift;			/* a linear drift in the fit as well as the offset */
};

/* The record's pitot and temperature columns (NULL: not recorded). */
struct damping_air {
	const double *pitot_pa;		/* dynamic pressure q */
	const double *temperature;	/* degC, or K with temperature_kelvin */
	int temperature_kelvin;
};

/* What one estimator said, for the report. */
struct damping_method_stats {
	double freq_hz, freq_stderr_hz;
	double damping_per_s, damping_stderr_per_s;	/* NAN for fft */
};

/* The numbers of a release, and of the summary; NAN where not known. */
struct damping_values {
	double damped_freq_hz, damped_freq_stderr_hz;
	double natural_freq_hz, natural_freq_stderr_hz;
	double damping_per_s, damping_stderr_per_s;
	double zeta, zeta_stderr;
	double c1, c1_stderr, c2, c2_stderr;	/* N m/rad, N m s/rad; NAN without I_L */
	double inertia_kgm2, airspeed_mps, rho_kg_m3;
	double k1, k1_stderr, k2, k2_stderr;	/* m^3, m^4; NAN without V, rho */
	double cm_alpha, cm_alpha_stderr, cm_q_sum, cm_q_sum_stderr;
	double coulomb_rad, coulomb_stderr_rad, coulomb_damping_per_s;
	struct damping_method_stats fft, logdec, nls;
};

struct damping_release {
	size_t index;		/* 1-based */
	double release_time_s, end_time_s, hold_angle_deg;
	int ok;
	char error[1100];	/* why not, when !ok */
	struct oscill_result fit;
	struct damping_values v;
};

/* A wind-off record with a spring: its stiffness and damping, subtracted. */
struct damping_tare {
	double omega_n2, omega_n2_stderr, damping_per_s, damping_stderr;
	size_t n_releases;
};

/* A wind-off spin-down: the bearing's viscous and Coulomb terms. */
struct damping_coast {
	struct oscill_coast fit;
	double c_mech_nms, m_f_nm;	/* I_L times the fitted rates (NAN without I_L) */
};

struct damping_report {
	double rate_hz;
	size_t n_releases, n_ok;
	struct damping_release *releases;
	struct damping_values summary;
	enum oscill_band band;
	int has_responses;
	struct oscill_responses responses;
	int any_inconsistent;
	int any_coulomb;	/* some release has Delta > DAMPING_COULOMB_SIGMA sigma */
	int has_tare, has_coast;
	struct damping_tare tare;
	struct damping_coast coast;
};

/*
 * Fits release k of r into d (index, times, hold angle, fit) and checks
 * it: a raw count at the converter's end (AD_ERR_RANGE, "clipped
 * sensor"), a flat extremum (oscill_check_clipping). The error names the
 * record and the release.
 */
int damping_fit_release(const struct damping_record *r, size_t k, const struct damping_options *o,
			struct damping_release *d, struct ad_error *err);

/*
 * The tare record's w_n^2 and D: the mean over its usable releases (a
 * release that fails is warned about and left out), or one release's own
 * propagated errors. AD_ERR_ARG when no release is usable.
 */
int damping_tare_of(const struct damping_record *r, const struct damping_options *o,
		    struct damping_tare *out, struct ad_error *err);

/* The coast-down's fit (oscill_coast_down) and, with I_L, its moments. */
int damping_coast_of(const struct damping_record *r, double inertia_kgm2,
		     struct damping_coast *out, struct ad_error *err);

/*
 * Every release of r (damping_find_releases first), the summary, band and
 * responses; tare and coast may be NULL. A release that fails keeps its
 * error in rep->releases[k].error; AD_ERR_NUMERIC when none could be
 * analysed. rep is filled in either case (damping_report_free).
 */
int damping_analyse(const struct damping_record *r, const struct damping_air *air,
		    const struct damping_options *o, const struct damping_tare *tare,
		    const struct damping_coast *coast, struct damping_report *rep,
		    struct ad_error *err);
void damping_report_free(struct damping_report *rep);

/*
 * Dry friction shows as a Feeny-Liang Delta above DAMPING_COULOMB_SIGMA of
 * its standard errors; the viscous-model D is then inflated and the
 * Feeny-Liang D is the one to use.
 */
int damping_coulomb_significant(const struct oscill_result *f);

/*
 * The plot of release k: n rows of (time after release s, angle, fit,
 * envelope c + A e^{-Dt}, residual), angles in degrees; *rows malloc'd.
 */
int damping_fit_rows(const struct damping_record *r, const struct damping_release *d, size_t k,
		     double **rows, size_t *n, struct ad_error *err);

#endif
