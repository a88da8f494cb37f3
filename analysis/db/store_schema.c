/*
 * store_schema.c - the schema's only definition: the migrations, in
 * order. docs/schema.md describes what they create.
 */
#include "analysis/db/store_sql.h"

/*
 * store_migrations[v - 1] takes a database from version v - 1 to v. A new
 * database runs them all in order, so the path an old file takes is the
 * path every file took. Never edit a released step: add one.
 */
const char *const store_migrations[STORE_SCHEMA_VERSION] = {
	/* 1: motors, curves, vehicles, flights, import files */
	"CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL) STRICT;"
	"CREATE TABLE import_files ("
	" id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE,"
	" kind TEXT NOT NULL, imported_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE motors ("
	" id INTEGER PRIMARY KEY,"
	" manufacturer TEXT NOT NULL COLLATE NOCASE,"
	" manufacturer_abbrev TEXT NOT NULL DEFAULT '' COLLATE NOCASE,"
	" designation TEXT NOT NULL COLLATE NOCASE,"
	" common_name TEXT NOT NULL DEFAULT '' COLLATE NOCASE,"
	" impulse_class TEXT NOT NULL DEFAULT '',"
	" diameter_mm REAL, length_mm REAL, delays TEXT NOT NULL DEFAULT '',"
	" prop_mass_kg REAL, total_mass_kg REAL,"
	" type TEXT NOT NULL DEFAULT '' CHECK (type IN ('', 'SU', 'reload', 'hybrid')),"
	" source TEXT NOT NULL CHECK (source IN ('measured', 'cert', 'mfr', 'user')),"
	" cert_org TEXT NOT NULL DEFAULT '', case_info TEXT NOT NULL DEFAULT '',"
	" prop_info TEXT NOT NULL DEFAULT '', tc_motor_id TEXT NOT NULL DEFAULT '',"
	" stated_total_impulse_ns REAL, stated_burn_time_s REAL,"
	" stated_average_thrust_n REAL, stated_peak_thrust_n REAL, stated_isp_s REAL,"
	" note TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" created_utc TEXT NOT NULL,"
	" UNIQUE (manufacturer, designation)) STRICT;"
	"CREATE INDEX motors_designation ON motors(designation);"
	"CREATE INDEX motors_common_name ON motors(common_name);"
	"CREATE TABLE thrust_curves ("
	" id INTEGER PRIMARY KEY,"
	" motor_id INTEGER NOT NULL REFERENCES motors(id) ON DELETE CASCADE,"
	" source TEXT NOT NULL, format TEXT NOT NULL,"
	" file_path TEXT NOT NULL DEFAULT '', file_sha256 TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" points_sha256 TEXT NOT NULL, n_points INTEGER NOT NULL,"
	" total_impulse_ns REAL, window_impulse_ns REAL, burn_time_s REAL,"
	" average_thrust_n REAL, peak_thrust_n REAL, impulse_class TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL,"
	" UNIQUE (motor_id, points_sha256)) STRICT;"
	"CREATE TABLE thrust_points ("
	" curve_id INTEGER NOT NULL REFERENCES thrust_curves(id) ON DELETE CASCADE,"
	" idx INTEGER NOT NULL, time_s REAL NOT NULL, thrust_n REAL NOT NULL,"
	" PRIMARY KEY (curve_id, idx)) STRICT, WITHOUT ROWID;"
	"CREATE TABLE vehicles ("
	" id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE COLLATE NOCASE,"
	" owner TEXT NOT NULL DEFAULT '',"
	" diameter_m REAL, length_m REAL, empty_mass_kg REAL, cg_m REAL, cp_m REAL,"
	" cd REAL, cd_source TEXT NOT NULL DEFAULT '',"
	" note TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL, updated_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE flights ("
	" id INTEGER PRIMARY KEY,"
	" vehicle_id INTEGER NOT NULL REFERENCES vehicles(id),"
	" motor_id INTEGER REFERENCES motors(id),"
	" motor_name TEXT NOT NULL DEFAULT '',"
	" date TEXT NOT NULL DEFAULT '', site TEXT NOT NULL DEFAULT '',"
	" site_altitude_m REAL, site_temperature_c REAL, delay_s REAL,"
	" liftoff_mass_kg REAL, apogee_m REAL, apogee_error_pct REAL,"
	" apogee_method TEXT NOT NULL DEFAULT '', source TEXT NOT NULL DEFAULT '',"
	" note TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX flights_vehicle ON flights(vehicle_id);"
	"CREATE INDEX flights_motor ON flights(motor_id);",

	/* 2: static tests, balance runs; the dynamic-stability and
	 * as-flown columns; .rse mass and CG per thrust point */
	"CREATE TABLE static_tests ("
	" id INTEGER PRIMARY KEY,"
	" motor_id INTEGER NOT NULL REFERENCES motors(id),"
	" curve_id INTEGER NOT NULL REFERENCES thrust_curves(id),"
	" rig TEXT NOT NULL DEFAULT '', run_path TEXT NOT NULL DEFAULT '',"
	" run_sha256 TEXT NOT NULL DEFAULT '', command TEXT NOT NULL DEFAULT '',"
	" options TEXT NOT NULL DEFAULT '',"
	" samples INTEGER, rate_hz REAL, tare_n REAL, drift_n_per_s REAL,"
	" total_impulse_ns REAL, window_impulse_ns REAL, ignition_time_s REAL,"
	" burnout_time_s REAL, burn_time_s REAL, average_thrust_n REAL,"
	" peak_thrust_n REAL, peak_time_s REAL, impulse_class TEXT NOT NULL DEFAULT '',"
	" percent_of_class REAL, designation TEXT NOT NULL DEFAULT '', isp_s REAL,"
	" impulse_uncertainty_ns REAL, stand_frequency_hz REAL, noise_rms_n REAL,"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX static_tests_motor ON static_tests(motor_id);"
	"CREATE INDEX static_tests_curve ON static_tests(curve_id);"
	"CREATE TABLE balance_runs ("
	" id INTEGER PRIMARY KEY,"
	" vehicle_id INTEGER NOT NULL REFERENCES vehicles(id),"
	" rig TEXT NOT NULL DEFAULT '', run_path TEXT NOT NULL DEFAULT '',"
	" run_sha256 TEXT NOT NULL DEFAULT '', command TEXT NOT NULL DEFAULT '',"
	" options TEXT NOT NULL DEFAULT '',"
	" airspeed_mps REAL, rho_kg_m3 REAL, damped_frequency_hz REAL,"
	" natural_frequency_hz REAL, damping_rate_per_s REAL, damping_ratio REAL,"
	" damping_ratio_stderr REAL, c1_nm_per_rad REAL, c2_nms_per_rad REAL,"
	" inertia_kgm2 REAL, k1_m3 REAL, k2_m4 REAL, coulomb_friction_rad REAL,"
	" releases INTEGER, result_json TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX balance_runs_vehicle ON balance_runs(vehicle_id);"
	"ALTER TABLE vehicles ADD COLUMN inertia_kgm2 REAL;"
	"ALTER TABLE vehicles ADD COLUMN k1_m3 REAL;"
	"ALTER TABLE vehicles ADD COLUMN k2_m4 REAL;"
	"ALTER TABLE vehicles ADD COLUMN stability_source TEXT NOT NULL DEFAULT '';"
	"ALTER TABLE vehicles ADD COLUMN nozzle_cg_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN ref_area_m2 REAL;"
	"ALTER TABLE vehicles ADD COLUMN ref_length_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN mount_diameter_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN mount_length_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN guide_length_m REAL;"
	"ALTER TABLE flights ADD COLUMN diameter_m REAL;"
	"ALTER TABLE flights ADD COLUMN length_m REAL;"
	"ALTER TABLE thrust_points ADD COLUMN mass_g REAL;"
	"ALTER TABLE thrust_points ADD COLUMN cg_mm REAL;",

	/* 3: vehicles know the records file they came from, like the rest */
	"ALTER TABLE vehicles ADD COLUMN import_file_id INTEGER REFERENCES import_files(id);",

	/* 4: an import commits in batches and is complete only after its
	 * last one (an interrupted import is resumed by importing the file
	 * again); indexes that make filtered listings cost the rows they
	 * return, not the table; a static test's stand compensation and
	 * whether its record held the whole burn */
	"ALTER TABLE import_files ADD COLUMN complete INTEGER NOT NULL DEFAULT 1"
	" CHECK (complete IN (0, 1));"
	"CREATE INDEX motors_class ON motors(impulse_class COLLATE NOCASE);"
	"CREATE INDEX motors_source ON motors(source);"
	"CREATE INDEX motors_abbrev ON motors(manufacturer_abbrev);"
	"CREATE INDEX import_files_incomplete ON import_files(complete) WHERE complete = 0;"
	"CREATE INDEX static_tests_run ON static_tests(run_sha256);"
	"ALTER TABLE static_tests ADD COLUMN peak_raw_n REAL;"
	"ALTER TABLE static_tests ADD COLUMN comp_source TEXT NOT NULL DEFAULT '';"
	"ALTER TABLE static_tests ADD COLUMN comp_frequency_hz REAL;"
	"ALTER TABLE static_tests ADD COLUMN comp_damping_ratio REAL;"
	"ALTER TABLE static_tests ADD COLUMN comp_lowpass_hz REAL;"
	"ALTER TABLE static_tests ADD COLUMN complete INTEGER;"
	"ALTER TABLE static_tests ADD COLUMN end_reason TEXT NOT NULL DEFAULT '';",

	/* 5: custom motors (store_chamber.c): a static test's chamber
	 * figures and the motor it was, for burnrate test:ID; propellants,
	 * each a burn-rate law fitted from tests, with the tests it came from */
	"CREATE TABLE static_test_chambers ("
	" test_id INTEGER PRIMARY KEY REFERENCES static_tests(id) ON DELETE CASCADE,"
	" pressure_column TEXT NOT NULL DEFAULT '',"
	" pressure_reference TEXT NOT NULL CHECK (pressure_reference IN ('gauge', 'absolute')),"
	" ambient_pa REAL, throat_mm REAL, exit_mm REAL, grain TEXT NOT NULL DEFAULT '',"
	" prop_mass_kg REAL, peak_pressure_pa REAL, average_pressure_pa REAL,"
	" pressure_impulse_pa_s REAL, action_time_s REAL, cstar_mps REAL,"
	" thrust_coefficient REAL, kn_initial REAL, kn_peak REAL) STRICT;"
	"CREATE TABLE propellants ("
	" id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE COLLATE NOCASE,"
	" a REAL NOT NULL CHECK (a > 0), n REAL NOT NULL CHECK (n > -1 AND n < 1),"
	" a_stderr REAL, n_stderr REAL, cov_ln_a_n REAL,"
	" p_min_pa REAL NOT NULL, p_max_pa REAL NOT NULL CHECK (p_max_pa >= p_min_pa),"
	" density_kg_m3 REAL, cstar_mps REAL, sources TEXT NOT NULL DEFAULT '',"
	" command TEXT NOT NULL DEFAULT '', created_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE propellant_tests ("
	" propellant_id INTEGER NOT NULL REFERENCES propellants(id) ON DELETE CASCADE,"
	" test_id INTEGER NOT NULL REFERENCES static_tests(id) ON DELETE CASCADE,"
	" PRIMARY KEY (propellant_id, test_id)) STRICT, WITHOUT ROWID;"
	"CREATE INDEX propellant_tests_test ON propellant_tests(test_id);",
};
