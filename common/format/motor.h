/*
 * motor.h - a motor's thrust curve and header data, and the RASP .eng /
 * RockSim .rse formats (reference/static-test.md has the rules that
 * OpenRocket, RockSim and ThrustCurve enforce).
 */
#ifndef FMT_MOTOR_H
#define FMT_MOTOR_H

#include <stddef.h>

#include "common/err.h"

struct motor_curve {
	/* header (RASP field order) */
	char name[64];		/* designation as written in the file, "F32" */
	char manufacturer[64];	/* abbreviation or name, "AT", "AeroTech" */
	double diameter_mm;
	double length_mm;
	char delays[64];	/* "5-10-15", "P", "0" */
	double prop_mass_kg;
	double total_mass_kg;
	/* thrust points, strictly increasing time, (0,0) implied */
	size_t n;
	double *t_s;
	double *f_n;
	/* .rse extras (0/NULL when not given): remaining propellant mass, cg */
	double *m_g;
	double *cg_mm;
	char comment[512];	/* lines joined with '\n' (.eng: without the ';') */
	char type[16];		/* .rse Type: "single-use", "reload", "hybrid"; "" unknown */
};

/*
 * Reading: .eng comment lines before a motor's header go to its comment;
 * a ';' later in a line starts a comment; tabs count as blanks; files
 * that are not UTF-8 are read as ISO-8859-1. A first point at t = 0 and a
 * missing final zero are accepted with a warning (ad_warn). Errors
 * (AD_ERR_FORMAT, "PATH:LINE: expected ..."): a header without exactly 7
 * fields, non-numeric or negative header numbers, propellant mass >
 * total mass, a data line without exactly two numbers, non-increasing
 * times, negative thrust, a motor without points. .rse: the <engine>
 * attributes code, dia, len, initWt, propWt are required (grams are
 * converted to kg); delays "1000" (any >= 90) read as "P"; a leading
 * explicit (0,0) point is dropped (it is implied in motor_curve).
 *
 * Both free the arrays; the struct itself is the caller's.
 */
void motor_curve_init(struct motor_curve *m);
void motor_curve_free(struct motor_curve *m);

/*
 * Reads a RASP .eng file (ISO-8859-1 tolerated). Only the first motor is
 * read unless index > 0 picks a later one; *count (may be NULL) receives
 * the number of motors in the file. Malformed input: AD_ERR_FORMAT with
 * "PATH:LINE: expected ..." in err.
 */
int motor_read_eng(const char *path, size_t index, struct motor_curve *out,
		   size_t *count, struct ad_error *err);
int motor_read_rse(const char *path, size_t index, struct motor_curve *out,
		   size_t *count, struct ad_error *err);
/* Either, by extension (.eng / .rse). */
int motor_read(const char *path, size_t index, struct motor_curve *out,
	       size_t *count, struct ad_error *err);

/*
 * Writes the curve as .eng / .rse obeying every rule of
 * reference/static-test.md (7-field header, no t = 0 point, strictly
 * increasing times, no exponent notation, last point zero). Header
 * fields that are missing (empty name/manufacturer/delays, mass or size
 * <= 0) are an error naming the option to give, never a placeholder.
 */
int motor_write_eng(const char *path, const struct motor_curve *m,
		    struct ad_error *err);
/* What a .rse header states about its curve (analysis/curve.h computes it). */
struct motor_stats {
	double total_impulse_ns;
	double burn_time_s;		/* 5 %-of-peak window */
	double average_thrust_n;	/* window impulse / burn time */
	double peak_thrust_n;
};
int motor_write_rse(const char *path, const struct motor_curve *m,
		    const struct motor_stats *st, struct ad_error *err);

/* Whole-curve impulse by the trapezoid rule from the implied (0,0), N s. */
double motor_total_impulse(const struct motor_curve *m);
/* Thrust at time t by linear interpolation (0 outside the curve). */
double motor_thrust_at(const struct motor_curve *m, double t_s);

#endif
