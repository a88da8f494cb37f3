/*
 * store_chamber.h - the database's side of custom motors (docs/schema.md):
 * a static test's chamber figures and the motor it was (throat, grain,
 * propellant mass, the pressure column), so that `aerodaq burnrate
 * test:ID` can take it up again; and the propellants, each a burn-rate
 * law fitted from tests (a, n, their errors, the pressure range, the
 * density, the sources and tests it came from). Records like those of
 * store_records.h, above the core (store_core.h).
 */
#ifndef AN_STORE_CHAMBER_H
#define AN_STORE_CHAMBER_H

#include <stddef.h>
#include <stdint.h>

#include "analysis/db/store_records.h"
#include "common/err.h"

/* A static test's chamber figures and motor; a figure not known is NAN. */
struct store_test_chamber {
	int64_t test_id;
	char pressure_column[64];
	char pressure_reference[16];	/* "gauge" | "absolute" */
	double ambient_pa;
	double throat_mm, exit_mm;
	char grain[96];			/* common/grain.h's form; "" unknown */
	double prop_mass_kg;
	double peak_pressure_pa, average_pressure_pa, pressure_impulse_pa_s, action_time_s;
	double cstar_mps, thrust_coefficient, kn_initial, kn_peak;
	/* from the static test (store_get_test_chamber) */
	char run_path[1024];
	char run_sha256[65];
	char motor_name[200];
};

/* Every figure NAN, every text empty. */
void store_test_chamber_init(struct store_test_chamber *c);

/*
 * store_add_static_test and the chamber row of the same test (c may be
 * NULL: none), in one transaction (c->test_id is ignored; *test_id gets
 * the new test's id).
 */
int store_add_chamber_test(struct store *st, const char *motor_name,
			   const struct motor_curve *curve, const struct thrust_result *r,
			   const struct store_provenance *p, const struct store_test_chamber *c,
			   int64_t *test_id, struct ad_error *err);

/*
 * The chamber row of test #id with the test's run file and motor.
 * AD_ERR_NOTFOUND naming the id when there is no such test, or the test
 * has no chamber figures (stored without a pressure channel).
 */
int store_get_test_chamber(struct store *st, int64_t id, struct store_test_chamber *out,
			   struct ad_error *err);

#define STORE_PROPELLANT_MAX_TESTS 64

struct store_propellant {
	int64_t id;
	char name[128];
	double a, n;			/* r = a P^n, m/s and Pa */
	double a_stderr, n_stderr, cov_ln_a_n;
	double p_min_pa, p_max_pa;
	double density_kg_m3, cstar_mps;
	char sources[4096];		/* the fit's sources as given, one a line */
	char command[2048];
	char created_utc[40];
	size_t n_tests;
	int64_t test_ids[STORE_PROPELLANT_MAX_TESTS];	/* the stored tests among them */
};

/*
 * Stores p under p->name (letters, digits, blanks and - _ . + ( ) /, 1 ..
 * 127 characters). An existing propellant of that name (case-insensitive)
 * is replaced when replace is set, else AD_ERR_ARG "propellant 'X' exists
 * (#id)". AD_ERR_RANGE for a non-finite or out-of-range law. *id (may be
 * NULL) gets its id.
 */
int store_put_propellant(struct store *st, const struct store_propellant *p, int replace,
			 int64_t *id, struct ad_error *err);
/* The propellant named so; AD_ERR_NOTFOUND. */
int store_find_propellant(struct store *st, const char *name, struct store_propellant *out,
			  struct ad_error *err);

#endif
