/*
 * store.h - the motor and vehicle database (issue 5): one SQLite file
 * holding measured and imported motors with their thrust curves, static
 * tests, vehicles, balance runs and flights, each with its provenance.
 * docs/schema.md describes every table and column; docs/database.md is
 * the how-to.
 *
 * Only analysis/store.c includes SQLite; everything else goes through
 * this header. A `struct store` is one connection (foreign keys on, WAL,
 * busy timeout). Every function that writes does so in one transaction:
 * it either completes or leaves the file as it was.
 *
 * Records are plain structs with fixed-size strings. A number that is
 * not known is NAN (never 0); a string that is not known is "". Ids are
 * SQLite rowids (> 0). Functions returning arrays malloc them; the
 * caller free()s the array (no member needs freeing).
 *
 * Errors: 0 or a negative enum ad_errcode with the detail in err:
 * AD_ERR_NOTFOUND (no such name), AD_ERR_AMBIGUOUS (the message lists
 * every candidate, "I65: ambiguous: AeroTech I65W, AeroTech HP-I65W"),
 * AD_ERR_FORMAT (a malformed import file, "PATH:LINE: expected ...";
 * a file refused by store_open: not an aerodaq database, corrupt, newer
 * schema), AD_ERR_DB (an SQLite failure), AD_ERR_RANGE (a value out of
 * its bounds), AD_ERR_ARG (e.g. a removal that would orphan records).
 */
#ifndef AN_STORE_H
#define AN_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "common/err.h"

struct motor_curve;
struct thrust_options;
struct thrust_result;

/* Current schema version (PRAGMA user_version and meta.schema_version). */
#define STORE_SCHEMA_VERSION 4
/* PRAGMA application_id of an aerodaq database: "ADAQ" in ASCII. */
#define STORE_APPLICATION_ID 0x41444151

struct store; /* opaque: one open connection */

/* ---- opening --------------------------------------------------------- */

/*
 * The database path a command uses when --db is not given: $AERODAQ_DB,
 * else $XDG_DATA_HOME/aerodaq/aerodaq.db, else
 * $HOME/.local/share/aerodaq/aerodaq.db. Writes it into buf.
 */
int store_default_path(char *buf, size_t size, struct ad_error *err);

/*
 * Opens path (NULL: store_default_path()), creating the file and its
 * directories on first use, and migrates an older schema forward in one
 * transaction. Refused without writing a byte (AD_ERR_FORMAT, the message
 * says why and "file left untouched"): a file that is not an SQLite database, an SQLite database of
 * another application, a corrupt aerodaq database, one with a newer
 * schema than STORE_SCHEMA_VERSION. A zero-length file counts as new.
 */
int store_open(const char *path, struct store **out, struct ad_error *err);
void store_close(struct store *st);
/* Path of the open file (owned by st). */
const char *store_path(const struct store *st);
/* Schema version of the open file (PRAGMA user_version), after migration. */
int store_schema_version(struct store *st);

/* ---- provenance ------------------------------------------------------ */

/*
 * Where a stored record came from. Every member may be NULL. The store
 * computes the SHA-256 of run_path itself (and fails with AD_ERR_IO if
 * the file cannot be read) and records the UTC time of the store.
 */
struct store_provenance {
	const char *run_path;	/* run file analysed, as given */
	const char *command;	/* the whole command line, "aerodaq thrust ..." */
	const char *options;	/* analysis options as JSON or text */
	const char *rig;	/* rig name (static tests, balance runs) */
};

/* ---- motors and curves ---------------------------------------------- */

/*
 * A motor. The stated values (total_impulse_ns ... isp_s) are the
 * published ones (certification, manufacturer, or entered by the user);
 * the values computed from each curve live in struct store_curve and are
 * never mixed into these.
 */
struct store_motor {
	int64_t id;
	char manufacturer[64];		/* "AeroTech" */
	char manufacturer_abbrev[32];	/* "AT" as in .eng headers; may be "" */
	char designation[64];		/* "I65W", "HP-I65W" */
	char common_name[32];		/* "I65" */
	char impulse_class[8];		/* "I" */
	double diameter_mm, length_mm;
	char delays[64];		/* "5-10-15", "P", "" unknown */
	double prop_mass_kg, total_mass_kg;
	char type[16];			/* "SU", "reload", "hybrid", "" */
	char source[16];		/* "measured", "cert", "mfr", "user" */
	char cert_org[64];		/* certifying body, "" */
	char case_info[64], prop_info[64];
	char tc_motor_id[32];		/* ThrustCurve.org motorId, "" */
	/* stated (published) values, NAN when not stated */
	double total_impulse_ns, burn_time_s, average_thrust_n, peak_thrust_n, isp_s;
	char note[256];
	char created_utc[32];
	/* filled by lookups and lists: the curves, and the values computed
	 * from the first one (curve_id 0 and NAN when there is none) */
	size_t n_curves;
	int64_t curve_id;
	double curve_total_impulse_ns, curve_burn_time_s, curve_average_thrust_n,
	       curve_peak_thrust_n;
	char curve_impulse_class[8];
};

/* One thrust curve of a motor, with the values computed from its points. */
struct store_curve {
	int64_t id, motor_id;
	char source[16];		/* "measured", "cert", "mfr", "user" */
	char format[16];		/* "RASP", "RockSim", "thrustcurve-db", "static-test" */
	char file_path[256];		/* import file or run file, "" */
	char file_sha256[65];		/* of that file, hex, "" */
	char points_sha256[65];		/* of the points (identity of the curve) */
	size_t n_points;
	/* computed from the points (reference/static-test.md definitions) */
	double total_impulse_ns, window_impulse_ns, burn_time_s,
	       average_thrust_n, peak_thrust_n;
	char impulse_class[8];
	char created_utc[32];
};

/*
 * Looks a motor up by name: its id as "#12", "MANUFACTURER DESIGNATION"
 * (full name or abbreviation, "AeroTech I65W", "AT I65W"), a designation
 * ("I65W"), a common name ("I65") or "MANUFACTURER COMMON-NAME"
 * ("AeroTech K550"), case-insensitive, tried in that order; the first
 * rule that matches decides. Several matches under that rule:
 * AD_ERR_AMBIGUOUS with the candidates in err, never a guess.
 */
int store_find_motor(struct store *st, const char *name, struct store_motor *out,
		     struct ad_error *err);
/* The motor with that id. */
int store_get_motor(struct store *st, int64_t id, struct store_motor *out,
		    struct ad_error *err);

struct store_motor_filter {
	const char *impulse_class;	/* "K" or NULL */
	const char *manufacturer;	/* full or abbreviation, or NULL */
	const char *source;		/* "cert", ... or NULL */
	double diameter_mm;		/* > 0: only this diameter */
};
/* Motors ordered by impulse class, then manufacturer and designation. */
int store_list_motors(struct store *st, const struct store_motor_filter *f,
		      struct store_motor **out, size_t *n, struct ad_error *err);

/* Curves of a motor, oldest first. */
int store_motor_curves(struct store *st, int64_t motor_id, struct store_curve **out,
		       size_t *n, struct ad_error *err);

/*
 * Fills a motor_curve (analysis/motor.h: header from the motor record,
 * points from the curve) ready for motor_write_eng/rse or the predictor.
 * curve_id 0 takes the motor's first curve. The caller frees with
 * motor_curve_free(). A motor without curves: AD_ERR_NOTFOUND.
 */
int store_load_curve(struct store *st, int64_t motor_id, int64_t curve_id,
		     struct motor_curve *out, struct ad_error *err);

/*
 * Adds a motor with no curve (stated values only, as from a data sheet).
 * Fails with AD_ERR_ARG if the same manufacturer + designation exists
 * (a motor's identity; its curves each have their own source). *id (may be NULL) gets the new id.
 */
int store_add_motor(struct store *st, const struct store_motor *m, int64_t *id,
		    struct ad_error *err);

/* ---- static tests ---------------------------------------------------- */

/* A stored static test (every number of struct thrust_result). */
struct store_static_test {
	int64_t id, motor_id, curve_id;
	char motor_name[128];		/* "MANUFACTURER DESIGNATION" */
	char rig[64];
	char run_path[256], run_sha256[65];
	char command[512], options[512];
	char created_utc[32];
	/* struct thrust_result, same names and units */
	double samples, rate_hz, tare_n, drift_n_per_s, total_impulse_ns,
	       window_impulse_ns, ignition_time_s, burnout_time_s, burn_time_s,
	       average_thrust_n, peak_thrust_n, peak_time_s, percent_of_class,
	       isp_s, impulse_uncertainty_ns, stand_frequency_hz, noise_rms_n;
	char impulse_class[8], designation[32];
};

/*
 * Stores a static test of the motor called motor_name (resolved as
 * store_find_motor; a name that matches nothing creates a motor with
 * source "measured", designation motor_name, header data from curve and
 * numbers from r): the curve (its points, as given: reduced or dense),
 * the result r, the options o (may be NULL) and the provenance p, in one
 * transaction. An ambiguous name is AD_ERR_AMBIGUOUS and stores nothing.
 * *test_id (may be NULL) receives the new static test's id.
 */
int store_add_static_test(struct store *st, const char *motor_name,
			  const struct motor_curve *curve,
			  const struct thrust_result *r,
			  const struct thrust_options *o,
			  const struct store_provenance *p,
			  int64_t *test_id, struct ad_error *err);

int store_list_static_tests(struct store *st, struct store_static_test **out,
			    size_t *n, struct ad_error *err);

/* ---- vehicles -------------------------------------------------------- */

/*
 * A vehicle. Positions are from the nose tip, m. K1 = C1 / (1/2 rho V^2)
 * (m^3) and K2 = C2 / (1/2 rho V) (m^4) are the speed-independent forms
 * of the corrective and damping moment coefficients (issue 4).
 */
struct store_vehicle {
	int64_t id;
	char name[64];
	char owner[64];
	double diameter_m, length_m, empty_mass_kg;	/* empty: without motor */
	double cg_m, cp_m;
	double cd;
	char cd_source[128];		/* "estimate", "flight fit (3 flights)", "tunnel" */
	double inertia_kgm2;		/* I_L, longitudinal moment of inertia about CG */
	double k1_m3, k2_m4;
	char stability_source[128];	/* where I_L, K1, K2 came from */
	double nozzle_cg_m;		/* nozzle exit distance aft of the CG */
	double ref_area_m2, ref_length_m;	/* NAN: from diameter */
	double mount_diameter_m, mount_length_m;
	double guide_length_m;		/* launch rod / rail length */
	char note[256];
	char created_utc[32], updated_utc[32];
	int64_t import_file_id;		/* records file it came from; 0: entered (read only) */
};

/* Sets every number to NAN and every string to "". */
void store_vehicle_init(struct store_vehicle *v);
void store_motor_init(struct store_motor *m);

/* By exact name (case-insensitive), or "#ID". */
int store_find_vehicle(struct store *st, const char *name, struct store_vehicle *out,
		       struct ad_error *err);
int store_list_vehicles(struct store *st, struct store_vehicle **out, size_t *n,
			struct ad_error *err);
/* Names must be unique: an existing name is AD_ERR_ARG. */
int store_add_vehicle(struct store *st, const struct store_vehicle *v, int64_t *id,
		      struct ad_error *err);
/* Writes every member of v over the record v->id (updated_utc is set). */
int store_update_vehicle(struct store *st, const struct store_vehicle *v,
			 struct ad_error *err);
/*
 * Stores a fitted drag coefficient on the vehicle, with how it was
 * obtained ("flight fit, 3 flights, rms 1.2 %"), in one transaction.
 */
int store_set_vehicle_cd(struct store *st, int64_t vehicle_id, double cd,
			 const char *cd_source, struct ad_error *err);

/*
 * Sets the member called key ("diameter_m", "cd", "note", ...; the list
 * is docs/schema.md's vehicle columns) from its text value, checking
 * type and bounds: AD_ERR_RANGE / AD_ERR_FORMAT / AD_ERR_NOTFOUND (no
 * such key) with the reason in err. The same table serves fixtures,
 * `db add-vehicle` and `db edit`. Also the imperial spellings
 * diameter_in, length_in, empty_mass_lb, empty_mass_oz (converted).
 */
int store_vehicle_set(struct store_vehicle *v, const char *key, const char *value,
		      struct ad_error *err);
/* Same for motors (stated values and header: "diameter_mm", "delays", ...). */
int store_motor_set(struct store_motor *m, const char *key, const char *value,
		    struct ad_error *err);

/* The same field tables by kind, for the commands and the records files. */
enum store_record_kind { STORE_REC_VEHICLE, STORE_REC_MOTOR, STORE_REC_FLIGHT };
/*
 * rec is a struct store_vehicle / store_motor / store_flight. *converted
 * (may be NULL) is set when the key was a non-SI spelling that was
 * converted (so the caller can keep the original in a note).
 */
int store_record_set(enum store_record_kind kind, void *rec, const char *key,
		     const char *value, int *converted, struct ad_error *err);
/* The i-th settable key of a kind and its help (units); NULL past the end. */
const char *store_record_key(enum store_record_kind kind, size_t i, const char **help);

/* ---- balance runs ---------------------------------------------------- */

/* Every number `aerodaq damping` reports for one run (its summary). */
struct store_balance_run {
	int64_t id, vehicle_id;
	double airspeed_mps, rho_kg_m3;
	double damped_frequency_hz, natural_frequency_hz, damping_rate_per_s,
	       damping_ratio, damping_ratio_stderr;
	double c1_nm_per_rad, c2_nms_per_rad, inertia_kgm2, k1_m3, k2_m4;
	double coulomb_friction_rad;
	double releases;
	/* the command's whole --json object (every release, every method); may be "" */
	const char *result_json;
	char run_path[256], run_sha256[65];
	char command[512];
	char created_utc[32];
};

/*
 * Stores a balance run of vehicle_name (an unknown name creates a vehicle
 * with only that name), and when update_vehicle is set, writes the run's
 * I_L, K1, K2 onto the vehicle with stability_source naming the run; one
 * transaction. b->result_json (may be NULL) is kept verbatim.
 */
int store_add_balance_run(struct store *st, const char *vehicle_name,
			  const struct store_balance_run *b,
			  const struct store_provenance *p, int update_vehicle,
			  int64_t *run_id, struct ad_error *err);
/* Runs of one vehicle (vehicle_id > 0) or all (0); result_json is NULL. */
int store_list_balance_runs(struct store *st, int64_t vehicle_id,
			    struct store_balance_run **out, size_t *n,
			    struct ad_error *err);

/* ---- flights --------------------------------------------------------- */

struct store_flight {
	int64_t id, vehicle_id;
	int64_t motor_id;		/* 0: motor known only by name */
	char vehicle_name[64];		/* filled by lookups */
	char motor_name[64];		/* as recorded ("Aerotech K550", "I65-15") */
	char date[32];			/* ISO 8601, as precise as known ("1991-08-19") */
	char site[64];
	double site_altitude_m, site_temperature_c;
	double delay_s;			/* ejection delay used */
	double liftoff_mass_kg;		/* as flown, with motor (NAN: vehicle + motor) */
	double diameter_m, length_m;	/* as flown (NAN: the vehicle's) */
	double apogee_m, apogee_error_pct;	/* tracking error, percent of apogee */
	char apogee_method[16];		/* "tracked", "altimeter", "" */
	char source[128];		/* "seed 000 (Aeronaut 4(2), 1992): FIREBALLS 001 table" */
	char note[256];			/* original values in their units */
	char created_utc[32];
	int64_t import_file_id;		/* records file it came from; 0: entered (read only) */
};

void store_flight_init(struct store_flight *f);
/*
 * Adds a flight. f->vehicle_id must exist; motor: f->motor_id, or 0 and
 * f->motor_name, which is linked when it resolves to exactly one motor
 * and kept as text otherwise. *id may be NULL.
 */
int store_add_flight(struct store *st, const struct store_flight *f, int64_t *id,
		     struct ad_error *err);
/* Flights of one vehicle (vehicle_id > 0) or all (0), by date. */
int store_list_flights(struct store *st, int64_t vehicle_id, struct store_flight **out,
		       size_t *n, struct ad_error *err);
/* Field setter as store_vehicle_set (apogee_ft, site_temperature_f, ... converted). */
int store_flight_set(struct store_flight *f, const char *key, const char *value,
		     struct ad_error *err);

/* ---- removing -------------------------------------------------------- */

/*
 * Remove a record. A motor goes with its curves; a motor with static
 * tests or flights, or a vehicle with flights or balance runs, is refused
 * (AD_ERR_ARG, the message says what depends on it). Flights, static
 * tests and balance runs are removed by id.
 */
int store_remove_motor(struct store *st, int64_t motor_id, struct ad_error *err);
int store_remove_vehicle(struct store *st, int64_t vehicle_id, struct ad_error *err);
int store_remove_flight(struct store *st, int64_t flight_id, struct ad_error *err);
int store_remove_static_test(struct store *st, int64_t test_id, struct ad_error *err);
int store_remove_balance_run(struct store *st, int64_t run_id, struct ad_error *err);
/* Writes every member of m over the record m->id. */
int store_update_motor(struct store *st, const struct store_motor *m,
		       struct ad_error *err);
int store_update_flight(struct store *st, const struct store_flight *f,
			struct ad_error *err);

/* ---- import ---------------------------------------------------------- */

struct store_import_result {
	size_t motors_added, curves_added, motors_skipped, curves_skipped;
	size_t vehicles_added, flights_added, flights_linked;
	int already_imported;	/* the same file (SHA-256) was imported before */
	char kind[32];		/* "RASP", "RockSim", "thrustcurve-db", "aerodaq-records" */
};

/*
 * Imports one file in one transaction: RASP .eng, RockSim .rse (every
 * motor in the file), the thrustcurve-db JSON array, or an aerodaq
 * records file (INI; fixtures/db/ files, docs/database.md). Re-importing
 * the same file adds nothing (file SHA-256, then motor identity:
 * manufacturer + designation, and curve identity: SHA-256 of the
 * points; a file's curve of a motor already stored becomes another
 * curve of that motor). A malformed file adds nothing and fails with
 * "PATH:LINE: ..." (AD_ERR_FORMAT). After the import, flights whose
 * motor was known only by name are linked if the name now resolves.
 */
int store_import(struct store *st, const char *path, struct store_import_result *res,
		 struct ad_error *err);
/*
 * Source recorded for motors and curves from .eng / .rse files
 * ("cert", "mfr", "user"; default "user"). NULL restores the default.
 */
int store_set_import_source(struct store *st, const char *source, struct ad_error *err);

/* ---- summary and helpers ------------------------------------------- */

struct store_counts {
	size_t motors, curves, points, static_tests, vehicles, balance_runs, flights,
	       import_files;
};
int store_count(struct store *st, struct store_counts *c, struct ad_error *err);

/* SQLite's PRAGMA integrity_check: 0 when "ok", else AD_ERR_DB with the first problem. */
int store_integrity_check(struct store *st, struct ad_error *err);

/* SHA-256 of a file as 64 lowercase hex digits (nettle). */
int store_sha256_file(const char *path, char hex[65], struct ad_error *err);

/*
 * Values computed from a curve's points (t_s[i], f_n[i], (0,0) implied
 * before the first point), by the definitions of reference/static-test.md:
 * whole-curve impulse, 5 %-of-peak burn window, window impulse / burn time.
 */
void store_curve_stats(const double *t_s, const double *f_n, size_t n,
		       struct store_curve *c);

/*
 * For tests of migrations: creates path with the schema exactly as it
 * was at version (1 .. STORE_SCHEMA_VERSION), then runs sql (may be
 * NULL: e.g. INSERTs of that version's rows, or a PRAGMA user_version to
 * fake a newer file). Never used by the commands.
 */
int store_create_at_version(const char *path, int version, const char *sql,
			    struct ad_error *err);

#endif
