/*
 * cmd_chamber.c - the chamber analysis' shared command code
 * (analysis/cmd/cmd_chamber.h; docs/custom-motors.md).
 */
#include "analysis/cmd/cmd_chamber.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "analysis/cmd/cli.h"
#include "common/units.h"
#include "common/util.h"

int chamber_cli_parse_grain(const char *value, void *target, char *expected, size_t size)
{
	struct chamber_cli *c = (struct chamber_cli *)((char *)target - offsetof(struct chamber_cli, has_grain));
	char why[200];

	if (grain_parse(value, &c->grain, why, sizeof(why)) != 0) {
		snprintf(expected, size, "%s (%s)", GRAIN_SPEC_FORM, why);
		return -1;
	}
	c->has_grain = 1;
	return 0;
}

int chamber_cli_parse_unit(const char *value, void *target, char *expected, size_t size)
{
	char list[128];

	snprintf(expected, size, "a pressure unit: %s",
		 ad_unit_list(AD_Q_PRESSURE, ", ", list, sizeof(list)));
	if (!ad_unit_find(value, AD_Q_PRESSURE))
		return -1;
	*(const char **)target = value;
	return 0;
}

/* The probe's reading of the header: it stops table_read before any row. */
struct probe {
	const char *column_opt;
	struct chamber_source *src;
	int stopped;
};

/* A metadata value as a number > 0, else 0. */
static double meta_num(const struct ad_table *t, const char *key)
{
	const char *v = table_meta(t, key);
	double d;

	return v && ad_parse_double(v, &d) == 0 && d > 0 && isfinite(d) ? d : 0.0;
}

/* The run file's channel with role = chamber, or NULL. */
static const struct runfile_channel *chamber_channel(const struct ad_table *t)
{
	for (size_t i = 0; i < t->n_channels; i++)
		if ((t->channels[i].have & RUNFILE_HAVE_ROLE) &&
		    strcmp(t->channels[i].role, "chamber") == 0)
			return &t->channels[i];
	return NULL;
}

/* What the channel's description says of the transducer (common/format/runfile.h). */
static void channel_facts(const struct runfile_channel *ch, struct chamber_source *s)
{
	enum chamber_reference ref;

	if (ch->have & RUNFILE_HAVE_UNIT)
		ad_strlcpy(s->unit, ch->unit, sizeof(s->unit));
	if ((ch->have & RUNFILE_HAVE_PRESSURE_REFERENCE) &&
	    chamber_reference_parse(ch->pressure_reference, &ref) == 0)
		s->reference = (int)ref;
	if (!s->column[0] && (ch->have & RUNFILE_HAVE_COLUMN))
		ad_strlcpy(s->column, ch->column, sizeof(s->column));
}

static int probe_select(const struct ad_table *t, unsigned char *want, void *user,
			struct ad_error *err)
{
	struct probe *pr = user;
	struct chamber_source *s = pr->src;
	const struct runfile_channel *ch;

	(void)want;
	s->is_runfile = t->is_runfile;
	if (pr->column_opt) {
		int c = table_column(t, pr->column_opt);
		if (c < 0) {
			char list[512] = "";
			size_t len = 0;
			for (size_t k = 0; k < t->n_cols && len < sizeof(list) - 40; k++)
				len += (size_t)snprintf(list + len, sizeof(list) - len, "%s%s", k ? ", " : "",
							t->col_names[k]);
			return ad_error_set(err, AD_ERR_NOTFOUND, "%s: no pressure column '%s' (columns: %s)",
					    t->path, pr->column_opt, list);
		}
		ad_strlcpy(s->column, t->col_names[c], sizeof(s->column));
		s->found = 1;
		if (t->is_runfile && (ch = runfile_channel_of_column(t, s->column)))
			channel_facts(ch, s);
	} else if (t->is_runfile && (ch = chamber_channel(t))) {
		channel_facts(ch, s);
		s->found = s->column[0] != '\0';
	}
	/* the run keys, checked by the reader against the key table (runfile_meta.c) */
	if (t->is_runfile) {
		const char *g = table_meta(t, "motor.grain");
		s->ambient_pa = meta_num(t, "ambient_pa");
		s->meta.throat_mm = meta_num(t, "motor.throat_mm");
		s->meta.exit_mm = meta_num(t, "motor.exit_mm");
		s->meta.prop_mass_kg = meta_num(t, "motor.prop_mass_kg");
		if (g) {
			char why[200];
			ad_strlcpy(s->meta_grain, g, sizeof(s->meta_grain));
			s->meta.has_grain = grain_parse(g, &s->meta.grain, why, sizeof(why)) == 0;
		}
	}
	pr->stopped = 1;
	return AD_ERR_AGAIN;	/* the header is all the probe needs */
}

int chamber_cli_probe(const char *path, const char *column_opt, struct chamber_source *src,
		      struct ad_error *err)
{
	struct probe pr = { column_opt, src, 0 };
	struct table_read_opts to = { 0 };
	struct ad_table *t = NULL;
	int rc;

	memset(src, 0, sizeof(*src));
	src->reference = -1;
	to.select = probe_select;
	to.select_user = &pr;
	rc = table_read(path, &to, &t, err);
	table_free(t);
	if (rc == AD_ERR_AGAIN && pr.stopped) {
		ad_error_clear(err);
		return 0;
	}
	return rc < 0 ? rc : 0;
}

/* The pressure unit a column name carries: "chamber_pa" -> Pa, "pc_psi" -> psi, "P (bar)". */
static const struct ad_unit *unit_of_name(const char *col)
{
	const struct ad_unit *u = NULL;
	char base[64];

	ad_unit_split_column(col, base, sizeof(base), &u);
	return u && u->quantity == AD_Q_PRESSURE ? u : NULL;
}

int chamber_cli_pressure_pa(const struct ad_table *t, const struct chamber_source *src,
			    const char *unit_opt, double **p_pa, struct ad_error *err)
{
	int c = table_column(t, src->column);
	const struct ad_unit *u;
	char list[128];

	*p_pa = NULL;
	if (c < 0 || !t->cols[c])
		return ad_error_set(err, AD_ERR_NOTFOUND, "%s: the pressure column '%s' was not loaded",
				    t->path, src->column);
	u = unit_opt ? ad_unit_find(unit_opt, AD_Q_PRESSURE)
		     : src->unit[0] ? ad_unit_find(src->unit, AD_Q_PRESSURE) : unit_of_name(src->column);
	if (!u)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: cannot tell the unit of the pressure column '%s'%s%s%s: give "
				    "--pressure-unit %s",
				    t->path, src->column, src->unit[0] ? " (its channel says '" : "",
				    src->unit, src->unit[0] ? "')" : "",
				    ad_unit_list(AD_Q_PRESSURE, "|", list, sizeof(list)));
	if (!(*p_pa = malloc(t->n_rows * sizeof(double))))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < t->n_rows; i++) {
		(*p_pa)[i] = ad_unit_to_si(u, t->cols[c][i]);
		if (!isfinite((*p_pa)[i])) {
			free(*p_pa);
			*p_pa = NULL;
			return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: pressure '%s' is not a finite number",
					    t->path, table_row_line(t, i), src->column);
		}
	}
	return 0;
}

/* The first of q, o, m that is > 0. */
static double pick(const struct chamber_cli *q, const struct chamber_cli *o,
		   const struct chamber_cli *m, size_t off)
{
	const struct chamber_cli *s[3] = { q, o, m };

	for (int i = 0; i < 3; i++)
		if (s[i] && *(const double *)((const char *)s[i] + off) > 0)
			return *(const double *)((const char *)s[i] + off);
	return 0.0;
}

void chamber_cli_merge(const struct chamber_cli *q, const struct chamber_cli *o,
		       const struct chamber_source *src, struct chamber_options *out,
		       double *exit_mm, double *density_kg_m3)
{
	const struct chamber_cli *m = &src->meta;
	const char *ref = q && q->pressure_reference ? q->pressure_reference
						     : o ? o->pressure_reference : NULL;
	enum chamber_reference r;

	chamber_options_default(out);
	if (ref && chamber_reference_parse(ref, &r) == 0)
		out->reference = r;
	else if (src->reference >= 0)
		out->reference = (enum chamber_reference)src->reference;
	out->throat_m = pick(q, o, m, offsetof(struct chamber_cli, throat_mm)) / 1000.0;
	out->prop_mass_kg = pick(q, o, m, offsetof(struct chamber_cli, prop_mass_kg));
	out->ambient_pa = pick(q, o, NULL, offsetof(struct chamber_cli, ambient_pa));
	if (!(out->ambient_pa > 0))
		out->ambient_pa = src->ambient_pa;
	if (q && q->has_grain)
		out->grain = q->grain, out->has_grain = 1;
	else if (o && o->has_grain)
		out->grain = o->grain, out->has_grain = 1;
	else if (m->has_grain)
		out->grain = m->grain, out->has_grain = 1;
	if (exit_mm)
		*exit_mm = pick(q, o, m, offsetof(struct chamber_cli, exit_mm));
	if (density_kg_m3)
		*density_kg_m3 = pick(q, o, NULL, offsetof(struct chamber_cli, density_kg_m3));
}

void chamber_cli_json(cJSON *o, const struct chamber_result *r)
{
	cJSON *c;

	if (!r) {
		cJSON_AddNullToObject(o, "chamber");
		return;
	}
	c = cJSON_AddObjectToObject(o, "chamber");
	cli_json_num(c, "peak_pressure_pa", r->peak_pressure_pa);
	cli_json_num(c, "average_pressure_pa", r->average_pressure_pa);
	cli_json_num(c, "pressure_impulse_pa_s", r->pressure_impulse_pa_s);
	cli_json_num(c, "action_time_s", r->action_time_s);
	cli_json_num(c, "cstar_mps", r->cstar_mps);
	cli_json_num(c, "thrust_coefficient", r->thrust_coefficient);
	cli_json_num(c, "kn_initial", r->kn_initial);
	cli_json_num(c, "kn_peak", r->kn_peak);
	/* additions */
	cli_json_num(c, "isp_s", r->isp_s);
	cli_json_str(c, "pressure_reference", chamber_reference_name(r->reference));
	cli_json_num(c, "ambient_pa", r->ambient_pa);
	cli_json_str(c, "ambient_source", chamber_ambient_source_name(r->ambient_source));
	cli_json_num(c, "tare_pa", r->tare_pa);
	cli_json_num(c, "noise_rms_pa", r->noise_rms_pa);
	cli_json_num(c, "peak_time_s", r->peak_time_s);
	cli_json_num(c, "action_start_s", r->action_start_s);
	cli_json_num(c, "action_end_s", r->action_end_s);
	cli_json_num(c, "pressure_impulse_uncertainty_pa_s", r->pressure_impulse_u_pa_s);
	cli_json_num(c, "throat_area_m2", r->throat_area_m2);
}
