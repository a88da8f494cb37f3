/*
 * cmd_chamber.h - what `aerodaq thrust` and `aerodaq burnrate` share for
 * the chamber analysis (STYLE.md §8: shared command code in one small
 * file): the motor options, the chamber channel of a record (by role in a
 * run file, or by name), its pressure in pascals, the values merged in
 * their order (a source's own query, then the options, then the run
 * file's metadata), and the JSON "chamber" object.
 */
#ifndef AD_CMD_CHAMBER_H
#define AD_CMD_CHAMBER_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "analysis/chamber.h"
#include "common/err.h"
#include "common/format/runfile.h"
#include "common/grain.h"

/* The motor as options (or a source's query) give it; 0 / "" / NULL: not given. */
struct chamber_cli {
	double throat_mm, exit_mm, prop_mass_kg, ambient_pa, density_kg_m3;
	int has_grain;
	struct grain_bates grain;
	const char *pressure_column;	/* name or 1-based index */
	const char *pressure_unit;	/* Pa, kPa, MPa, bar, psi ... */
	const char *pressure_reference;	/* gauge | absolute */
};

/*
 * The option rows of struct chamber_cli for a command whose struct T holds
 * one named `field` (prop-mass-kg is the command's own: thrust has it).
 */
#define CHAMBER_CLI_OPTS(T, field)                                                            \
	{ .name = "pressure-column", .type = CLI_STRING,                                      \
	  .off = offsetof(T, field.pressure_column), .arg = "COL",                            \
	  .help = "the chamber-pressure column (default: a run file's role = chamber channel)" }, \
	{ .name = "pressure-unit", .type = CLI_CUSTOM, .parse = chamber_cli_parse_unit,        \
	  .off = offsetof(T, field.pressure_unit), .arg = "UNIT",                              \
	  .help = "its unit in a foreign file: Pa, kPa, MPa, bar, psi (default: the header's)" }, \
	{ .name = "pressure-reference", .type = CLI_CHOICE, .choices = "gauge|absolute",       \
	  .off = offsetof(T, field.pressure_reference), .arg = "gauge|absolute",               \
	  .help = "what the transducer reads (default: the run file's, else gauge)" },        \
	{ .name = "ambient-pa", .type = CLI_NUMBER, .unit = "Pa", .min = 1e3, .max = 2e5,       \
	  .off = offsetof(T, field.ambient_pa), .arg = "PA",                                   \
	  .help = "the site's ambient pressure (default: the rig's ambient_pa)" },            \
	{ .name = "throat-mm", .type = CLI_NUMBER, .unit = "mm", .min = 0.1, .max = 500,        \
	  .off = offsetof(T, field.throat_mm), .arg = "MM",                                    \
	  .help = "nozzle throat diameter (default: the rig's [motor])" },                     \
	{ .name = "exit-mm", .type = CLI_NUMBER, .unit = "mm", .min = 0.1, .max = 2000,         \
	  .off = offsetof(T, field.exit_mm), .arg = "MM",                                      \
	  .help = "nozzle exit diameter (default: the rig's [motor])" },                       \
	{ .name = "grain", .type = CLI_CUSTOM, .parse = chamber_cli_parse_grain,               \
	  .off = offsetof(T, field.has_grain), .arg = "bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none|one|both]", \
	  .help = "the BATES grains (default: the rig's [motor])" }

/* CLI_CUSTOM parsers: --grain (target: a chamber_cli's has_grain), --pressure-unit. */
int chamber_cli_parse_grain(const char *value, void *target, char *expected, size_t size);
int chamber_cli_parse_unit(const char *value, void *target, char *expected, size_t size);

/* A record's chamber channel and what its run file says of the motor. */
struct chamber_source {
	int found;		/* a pressure column was named or has role = chamber */
	int is_runfile;
	char column[64];	/* the column's name */
	char unit[16];		/* "" unknown */
	int reference;		/* enum chamber_reference, -1 unknown */
	double ambient_pa;	/* 0 unknown */
	struct chamber_cli meta;	/* motor.* of the run file (0 unknown) */
	char meta_grain[96];
};

/*
 * Reads path's header (and a run file's metadata) only: the column named
 * column_opt, else the run file's channel with role = chamber. Not found
 * is not an error (src->found = 0) unless column_opt was given
 * (AD_ERR_NOTFOUND naming the columns).
 */
int chamber_cli_probe(const char *path, const char *column_opt, struct chamber_source *src,
		      struct ad_error *err);

/*
 * The pressure column of a loaded table in Pa (malloc'd n values): the
 * unit from unit_opt, the run file's channel, or the column name's suffix
 * ("chamber_pa", "pc_psi"); AD_ERR_ARG naming the column when none is
 * known, AD_ERR_FORMAT for a non-finite value (with its line).
 */
int chamber_cli_pressure_pa(const struct ad_table *t, const struct chamber_source *src,
			    const char *unit_opt, double **p_pa, struct ad_error *err);

/*
 * The analysis options of a record: each value from q (a source's query;
 * may be NULL), else from o (the options), else from the run file (src).
 * Returns a grain text for messages in grain_text.
 */
void chamber_cli_merge(const struct chamber_cli *q, const struct chamber_cli *o,
		       const struct chamber_source *src, struct chamber_options *out,
		       double *exit_mm, double *density_kg_m3);

/* "chamber": { peak_pressure_pa, ... } into o; r NULL: "chamber": null. */
void chamber_cli_json(cJSON *o, const struct chamber_result *r);

#endif
