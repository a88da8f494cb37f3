/*
 * ric.h - openMotor 0.5 motor files (.ric): what `aerodaq burnrate --ric`
 * writes, a motor openMotor opens and simulates (tests/openmotor/README.md
 * gives the format field by field, as openMotor's uilib.fileIO.saveFile
 * writes it).
 *
 * The file is YAML read by PyYAML's full loader: `data` (config, grains,
 * nozzle, propellant with one tab), `type` (the enum fileTypes.MOTOR as a
 * python/object/apply tag) and `version` (the tuple 0.5.0). Every key
 * openMotor reads is written (a missing one would silently take its
 * minimum); numbers are YAML 1.1 floats (a '.' and a signed exponent, never
 * C's "1e-05", which PyYAML reads as a string); the only user text, the
 * propellant's name, goes into a single-quoted scalar, never into a tag.
 */
#ifndef AD_RIC_H
#define AD_RIC_H

#include "common/err.h"
#include "common/grain.h"

/* openMotor's default simulation settings (uilib.defaults, 0.5.0). */
#define RIC_BURNOUT_THRUST_THRES 0.1		/* % of the peak */
#define RIC_BURNOUT_WEB_THRES 2.5400050800101604e-05	/* m (0.001 in) */
#define RIC_MAP_DIM 750
#define RIC_MAX_MASS_FLUX 1406.4697609001405	/* kg/(m^2 s) (2 lb/(in^2 s)) */
#define RIC_MAX_PRESSURE 10342500.0		/* Pa (1500 psi) */
#define RIC_MIN_PORT_THROAT 2.0
/* The time step aerodaq chooses: openMotor's 30 ms default loses up to
 * r dt / web of the impulse at burnout (tests/openmotor/README.md). */
#define RIC_TIMESTEP_S 0.001
/* A nozzle's defaults where aerodaq knows nothing better (openMotor's GUI). */
#define RIC_DIV_ANGLE_DEG 15.0
#define RIC_CONV_ANGLE_DEG 45.0

struct ric_motor {
	char propellant_name[128];
	double density_kg_m3;
	double a, n;			/* one tab: r = a P^n, m/s and Pa */
	double p_min_pa, p_max_pa;	/* its range (0 .. 7e7) */
	double temperature_k;		/* t */
	double molar_mass_g_mol;	/* m */
	double gamma;			/* k */
	struct grain_bates grain;	/* written as count grains, forward first */
	double throat_m, exit_m;
	double efficiency;		/* openMotor's nozzle efficiency, (0, 2] */
	double div_angle_deg, conv_angle_deg, throat_length_m;
	double ambient_pa;
	double timestep_s;
};

/* Fills the defaults above (nozzle angles, efficiency 1, time step, standard atmosphere). */
void ric_motor_init(struct ric_motor *m);

/*
 * Writes m to path through common/outfile.h: a temporary file beside it,
 * renamed onto path; an existing path (or a symlink there) is refused
 * unless opts->flags has AD_OUT_FORCE, and an output that is one of
 * opts->inputs is refused always (AD_ERR_ARG naming path); opts may be
 * NULL. Every value is checked against openMotor's bounds first
 * (AD_ERR_RANGE naming the field and the bounds); a name with control
 * characters or quotes that YAML would need escaped beyond '' is refused
 * (AD_ERR_ARG).
 */
struct ad_out_opts;
int ric_write(const char *path, const struct ric_motor *m, const struct ad_out_opts *opts,
	      struct ad_error *err);

/*
 * A double as a YAML 1.1 float PyYAML reads back as exactly x: the
 * shortest round-trip digits, a '.' before any exponent ("1.0e-05",
 * "10342500.0", "0.044"). -1 for a non-finite x.
 */
int ric_float(double x, char *buf, size_t size);

#endif
