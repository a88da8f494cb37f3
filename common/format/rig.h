/*
 * rig.h - rig files (rigs/NAME.rig, INI): the device, rate, channels with
 * their calibration, trigger and stop rules, igniter wiring. Every key
 * comes from one table in common/format/rig.c (type, bounds, default, help) that
 * validates and documents it (`aerodaq help rig`, docs/rigfile.md); an
 * unknown key or a bad value is an error naming file:line.
 *
 *   [rig]
 *   name = 50 kgf model-motor stand
 *   device = sim:stand?motor=fixtures/motors/AeroTech_F32.eng
 *   rate_hz = 5000
 *   pretrigger_s = 1
 *   trigger = command            ; command | threshold
 *   trigger_threshold = 5        ; in the trigger channel's unit
 *   tail_s = 1
 *   max_duration_s = 30
 *
 *   [channel thrust]
 *   quantity = force
 *   unit = N
 *   subdevice = 0
 *   channel = 0
 *   range = 0
 *   aref = ground
 *   cal_slope = 98.07            ; N per V (or cal_poly = c0 c1 c2 ...)
 *   cal_offset = 0
 *   cal_date = 2026-12-01
 *   cal_uncertainty = 0.05       ; standard uncertainty of the slope, N/V
 */
#ifndef DAQ_RIG_H
#define DAQ_RIG_H

#include <stdio.h>

#include "common/err.h"

#define RIG_MAX_CHANNELS 16
#define RIG_MAX_POLY 6

/*
 * The wiring of a signal on the board, in the rig file's own terms (the
 * device layer translates it into its requests: daq/wiring.h). The values
 * of enum rig_aref are comedi's AREF_GROUND .. AREF_OTHER order.
 */
enum rig_aref { RIG_AREF_GROUND = 0, RIG_AREF_COMMON, RIG_AREF_DIFF, RIG_AREF_OTHER };

/* An analog input: subdevice -1 is the backend's streaming AI subdevice. */
struct rig_address {
	int subdevice, channel, range;
	enum rig_aref aref;
};

/* The output the igniter relay hangs on: a DIO line or an AO channel. */
struct rig_output {
	int subdevice;		/* -1: the backend's first DIO (or AO) subdevice */
	int channel;
	int analog;		/* 0: digital line, 1: analog output */
	double on_value;	/* AO volts when on (analog only) */
	int range;		/* AO range index (analog only) */
};

enum rig_trigger { RIG_TRIGGER_COMMAND, RIG_TRIGGER_THRESHOLD, RIG_TRIGGER_NONE };

struct rig_channel {
	char name[32];		/* section name: [channel NAME] */
	char quantity[32];	/* force, pressure, angle, temperature, voltage, ... */
	char unit[16];		/* N, Pa, deg, degC, V, ... */
	int subdevice, channel, range;
	enum rig_aref aref;
	/* physical = sum_i cal_poly[i] * v^i, v in the device's range units */
	unsigned cal_order;
	double cal_poly[RIG_MAX_POLY];
	char cal_date[32];
	double cal_uncertainty;	/* standard uncertainty of the slope (unit per V); 0 unknown */
	int role;		/* enum rig_role: what the analysis takes the channel for */
	int pressure_reference;	/* enum rig_pressure_reference (pressure channels) */
	int line;		/* line of the section header */
};

/* [channel] role: chamber = the motor's chamber pressure (docs/custom-motors.md). */
enum rig_role { RIG_ROLE_NONE = 0, RIG_ROLE_CHAMBER };
/* [channel] pressure_reference: a gauge transducer reads P - ambient. */
enum rig_pressure_reference { RIG_PRESSURE_GAUGE = 0, RIG_PRESSURE_ABSOLUTE };

/* [motor]: the motor on the stand, for the chamber analysis. */
struct rig_motor {
	int present;
	double throat_mm;	/* nozzle throat diameter; 0: unknown */
	double exit_mm;		/* nozzle exit diameter; 0: unknown */
	char grain[96];		/* "bates:OD,CORE,LENGTH,COUNT[,inhibited=...]"; "": unknown */
	double prop_mass_kg;	/* 0: unknown */
	int line;
};

struct rig_igniter {
	int present;		/* an [igniter] section exists */
	struct rig_output output;
	char output_device[1024];	/* URI of the output's device; "": [rig] device */
	int continuity_present;
	struct rig_address continuity;	/* AI channel sensing the igniter */
	double continuity_min, continuity_max;	/* acceptable reading, V */
	double arm_timeout_s, countdown_s, pulse_s;
	int line;
};

/* [balance]: the wind-tunnel yaw/damping balance (issue 4). */
struct rig_balance {
	int present;			/* a [balance] section exists */
	double inertia_kgm2;		/* I_L of model + balance; 0: unknown */
	char angle_channel[32];		/* channel names; "" when absent */
	char pitot_channel[32];
	char temperature_channel[32];
	double release_threshold_deg;	/* angle change that counts as a release */
	double ref_area_m2;		/* 0: unknown */
	double ref_length_m;		/* 0: unknown */
	int line;
};

struct rig {
	char path[512];
	char name[128];
	char device[1024];	/* device URI */
	double rate_hz;
	double pretrigger_s;
	enum rig_trigger trigger;
	char trigger_channel[32];	/* default: the first force channel */
	double trigger_threshold;
	double tail_s;
	double max_duration_s;
	int vertical;		/* vertical stand (motor weight on the cell) */
	double ambient_pa;	/* the site's ambient pressure; 0: unknown */
	size_t n_channels;
	struct rig_channel channels[RIG_MAX_CHANNELS];
	struct rig_igniter igniter;
	struct rig_balance balance;
	struct rig_motor motor;
};

/* Parses path into *out. Errors: "PATH:LINE: ..." in err, AD_ERR_FORMAT. */
int rig_load(const char *path, struct rig *out, struct ad_error *err);
/* Index of the channel named name, or -1. */
int rig_find_channel(const struct rig *r, const char *name);
/* Index of the first channel with this quantity, or -1. */
int rig_find_quantity(const struct rig *r, const char *quantity);
/* Index of the channel with this role (enum rig_role), or -1. */
int rig_find_role(const struct rig *r, int role);
/* "none", "chamber"; "gauge", "absolute": the rig file's (and run file's) words. */
const char *rig_role_name(int role);
const char *rig_pressure_reference_name(int ref);
/* "ground", "common", "diff", "other": the rig file's (and run file's) words. */
const char *rig_aref_name(enum rig_aref a);
/* Physical value from range units (volts) with the channel's calibration. */
double rig_channel_to_physical(const struct rig_channel *ch, double v);
/* Writes the key table as documentation (text or markdown). */
void rig_print_keys(FILE *out, int markdown);
/*
 * Rewrites the calibration keys (cal_slope/cal_offset/cal_poly, cal_date,
 * cal_uncertainty) of channel `name` in the rig file at path, keeping
 * every other line as it was (comments, order, blank lines). Atomic:
 * written to a temporary file and renamed.
 */
int rig_update_calibration(const char *path, const char *name,
			   const struct rig_channel *cal, struct ad_error *err);

#endif
