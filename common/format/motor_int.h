/*
 * motor_int.h - what the motor-file readers and writers share
 * (motor.c, motor_rse.c, motor_write.c); not for other modules.
 */
#ifndef FMT_MOTOR_INT_H
#define FMT_MOTOR_INT_H

#include <stddef.h>

#include "common/err.h"
#include "common/format/motor.h"

/* The largest file read into memory (a motor file is a few kB; a catalogue a few MB). */
#define MOTOR_FILE_MAX ((size_t)16 << 20)
/* RockSim writes delays="1000" for plugged; OpenRocket reads any delay >= 90 s as plugged. */
#define RSE_PLUGGED_DELAY 1000
#define RSE_PLUGGED_MIN 90
/* OpenRocket's RASP loader drops a delay of 99 s or more ("100" in old files). */
#define ENG_DELAY_MAX 99

/* Growable point arrays. */
struct motor_pts {
	double *t, *f, *m, *cg;
	size_t n, cap;
};

int motor_pts_push(struct motor_pts *p, double t, double f, double m, double cg);
void motor_pts_free(struct motor_pts *p);
/* Moves the points into m (with or without the .rse arrays); p is left empty. */
void motor_pts_give(struct motor_pts *p, struct motor_curve *m, int with_mass);

/* Appends *m to l (moved: m is left initialised); AD_ERR_NOMEM. */
int motor_list_push(struct motor_list *l, struct motor_curve *m);

/*
 * Delays: RASP "5-10-15", "0", "P", "6-10-14-P". strict (the writers):
 * '-' separated whole numbers below ENG_DELAY_MAX or P. Otherwise (the
 * readers, as OpenRocket): '-' or ',' separated, "plugged" too, "None".
 */
int motor_delays_valid(const char *d, int strict);
/* RockSim "6,10,1000" -> RASP "6-10-P"; RASP "6-10-P" -> RockSim "6,10,1000". */
void motor_delays_from_rse(const char *v, char *out, size_t size);
void motor_delays_to_rse(const char *d, char *out, size_t size);
/* "single-use", "reloadable", "hybrid" for those and "SU", "reload"; NULL otherwise. */
const char *motor_type_name(const char *t);

/* 1 when v is a finite number in [0, max]. */
static inline int motor_in_range(double v, double max)
{
	return v >= 0 && v <= max;
}

#endif
