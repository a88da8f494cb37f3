/*
 * motor.h - a motor's thrust curve and header data, and the RASP .eng /
 * RockSim .rse formats (docs/export.md has the rules that OpenRocket,
 * RockSim and ThrustCurve enforce). motor.c: the curve and the .eng
 * reader; motor_rse.c: the .rse reader; motor_write.c: both writers.
 */
#ifndef FMT_MOTOR_H
#define FMT_MOTOR_H

#include <stddef.h>

#include "common/err.h"
#include "common/outfile.h"

/*
 * What a number in a motor file may be (checked where read, and by the
 * writers): no motor is 10 m across or 100 m long, weighs 100 t, burns
 * three hours or pushes 100 MN (a Saturn V F-1 engine: 6.8 MN).
 */
#define MOTOR_MAX_DIAMETER_MM 1e4
#define MOTOR_MAX_LENGTH_MM 1e5
#define MOTOR_MAX_MASS_KG 1e5
#define MOTOR_MAX_TIME_S 1e4
#define MOTOR_MAX_THRUST_N 1e8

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
	/*
	 * .rse Type, as OpenRocket names them: "single-use", "reloadable",
	 * "hybrid"; "" unknown. The reader also takes RockSim's older "reload"
	 * and ThrustCurve's "SU"; the writer takes those and writes the three.
	 */
	char type[16];
};

/* Every motor of a file, in file order. */
struct motor_list {
	size_t n;
	struct motor_curve *m;
};

/*
 * Reading .eng (OpenRocket's RASP loader is the model, reference in
 * docs/export.md): comment lines (';') before a motor's header go to its
 * comment; the header is the first line that is not a comment, whatever
 * it starts with (Cesaroni's "129G79-13A", "1/2A6", openMotor's
 * "244H95"); a ';' line ends a motor's data, and the next line that is
 * not a comment is the next motor's header (a 7-field line whose first
 * field is not a number starts one too); a ';' later in a line starts a
 * comment; tabs count as blanks; files that are not UTF-8 are read as
 * ISO-8859-1. Delays split on '-' or ',', each a whole number or P
 * ("6-10-14-P"); other delay text is kept with a warning. A first point
 * at t = 0 and a missing final zero are accepted with a warning (ad_warn).
 * Errors (AD_ERR_FORMAT, "PATH:LINE: expected ..."): a header without
 * exactly 7 fields, non-numeric, negative or implausible header numbers
 * (the MOTOR_MAX_ bounds), propellant mass > total mass, a data line
 * without exactly two numbers, non-increasing times, negative thrust, a
 * motor without points.
 *
 * Reading .rse: XML read by expat (entities, encodings and malformed
 * input as an XML reader must; an entity declaration is refused), the
 * file's declared encoding or, undeclared, UTF-8 or else ISO-8859-1; the
 * <engine> attributes code, dia, len, initWt, propWt are required (grams
 * are converted to kg); delays "1000" (any >= 90) read as P, also inside
 * a list ("6,10,1000" -> "6-10-P"); a leading explicit (0,0) point is
 * dropped (it is implied in motor_curve).
 *
 * The readers free the arrays; the struct itself is the caller's.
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
 * Every motor of a .eng or .rse file (by extension) in one pass: what an
 * import needs (reading motor i with motor_read parses the whole file).
 * On error out is empty.
 */
int motor_read_all(const char *path, struct motor_list *out, struct ad_error *err);
/* The same for a known format, whatever the file is called. */
int motor_read_eng_all(const char *path, struct motor_list *out, struct ad_error *err);
int motor_read_rse_all(const char *path, struct motor_list *out, struct ad_error *err);
void motor_list_free(struct motor_list *l);

/*
 * Writes the curve as .eng / .rse obeying every rule of
 * docs/export.md (7-field header, no t = 0 point, strictly increasing
 * times, no exponent notation, no zero thrust before the last point, last
 * point zero). Header fields that are missing (empty name/manufacturer/
 * delays, mass or size <= 0) are an error naming the option to give,
 * never a placeholder; what the reader would refuse or read back
 * differently (a name or manufacturer with a blank, a ';' or a control
 * character, delays that are not "N-N-...-P", numbers past the MOTOR_MAX_
 * bounds) is refused. Times and thrusts are written with the fewest
 * decimals (at most 9) that read back as the same double, so a curve
 * written and read back has the same points and the same impulse.
 *
 * The file is written through common/outfile.h: an existing file or a
 * symlink at path is refused (opts->flags AD_OUT_FORCE replaces it), and
 * so is an output that is one of opts->inputs. motor_write_eng is
 * motor_write_eng_opts with opts NULL.
 */
int motor_write_eng(const char *path, const struct motor_curve *m,
		    struct ad_error *err);
int motor_write_eng_opts(const char *path, const struct motor_curve *m,
			 const struct ad_out_opts *opts, struct ad_error *err);
/* What a .rse header states about its curve (analysis/curve.h computes it). */
struct motor_stats {
	double total_impulse_ns;
	double burn_time_s;		/* 5 %-of-peak window */
	double average_thrust_n;	/* window impulse / burn time */
	double peak_thrust_n;
};
int motor_write_rse(const char *path, const struct motor_curve *m,
		    const struct motor_stats *st, struct ad_error *err);
int motor_write_rse_opts(const char *path, const struct motor_curve *m,
			 const struct motor_stats *st, const struct ad_out_opts *opts,
			 struct ad_error *err);

/* Whole-curve impulse by the trapezoid rule from the implied (0,0), N s. */
double motor_total_impulse(const struct motor_curve *m);
/* Thrust at time t by linear interpolation (0 outside the curve). */
double motor_thrust_at(const struct motor_curve *m, double t_s);

#endif
