/*
 * series.c - one time series out of a run file or a foreign table, in SI
 * units (common/format/series.h has the rules; docs/runfile.md "Foreign
 * files"). The columns are chosen from the header and metadata before any
 * row is parsed (table_read's select callback), so only two columns of a
 * large file are converted. Units come from the one unit table
 * (common/units.h), which also knows the header words loggers write
 * ("millis", "grams", "lbs").
 */
#include "common/format/series.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_statistics_double.h>

#include "common/units.h"
#include "common/util.h"

struct pick {
	const struct series_opts *o;
	const char *quantity;
	enum ad_quantity q;	/* AD_Q_ANY: a quantity the unit table does not know */
	int tcol, vcol;
	const char *vunit;	/* the run-file channel's unit of vcol, or NULL */
	double t_factor, v_factor;	/* to seconds and SI */
	char list[512];		/* the column names, for messages */
};

/* A unit that measures a value of the pick's quantity: its factor to SI. */
static int value_factor(const struct pick *pk, const struct ad_unit *u, double *f)
{
	if (!u)
		return -1;
	if (pk->q == AD_Q_FORCE)
		return ad_unit_force_factor(u, f) == 0 ? 0 : -1;
	if (pk->q == AD_Q_ANGLE && u->quantity == AD_Q_ANGLE) {
		*f = u->factor;
		return 0;
	}
	return -1;
}

/* The same for a unit given by name (an option, a run file's channel unit). */
static int value_unit_factor(const struct pick *pk, const char *name, double *f)
{
	if (!name || !name[0])
		return -1;
	if (pk->q != AD_Q_FORCE && pk->q != AD_Q_ANGLE) {
		*f = 1.0;
		return 0;
	}
	return value_factor(pk, ad_unit_find(name, pk->q == AD_Q_FORCE ? AD_Q_ANY : pk->q), f);
}

/* "--force-unit N|kN|lbf|kgf|gf" for messages. */
static const char *unit_option(const struct pick *pk, char *buf, size_t size)
{
	char list[128];

	if (pk->q == AD_Q_FORCE || pk->q == AD_Q_ANGLE)
		snprintf(buf, size, "--%s-unit %s", pk->quantity,
			 ad_unit_list(pk->q, "|", list, sizeof(list)));
	else
		snprintf(buf, size, "the unit option");
	return buf;
}

static int is_named(const char *base, const char *const *names)
{
	for (size_t i = 0; names[i]; i++)
		if (strcasecmp(base, names[i]) == 0)
			return 1;
	return 0;
}

static void column_list(const struct ad_table *t, char *buf, size_t size)
{
	size_t len = 0;
	buf[0] = '\0';
	for (size_t c = 0; c < t->n_cols && len + 40 < size; c++)
		len += (size_t)snprintf(buf + len, size - len, "%s%s", c ? ", " : "",
					t->col_names[c]);
}

/* The unit a column header names, and its base name. */
static const struct ad_unit *header_unit(const struct ad_table *t, int c, char *base,
					 size_t bsize)
{
	const struct ad_unit *u;
	return ad_unit_split_column(t->col_names[c], base, bsize, &u);
}

/* Time column: the option; else a time name ("time", "t") or a time unit ("millis", "t_us"). */
static int pick_time_column(const struct ad_table *t, struct pick *pk, struct ad_error *err)
{
	static const char *const time_names[] = { "time", "t", "timestamp", "elapsed", NULL };
	char base[128];

	pk->tcol = -1;
	if (pk->o->time_col) {
		pk->tcol = table_column(t, pk->o->time_col);
		if (pk->tcol < 0)
			return ad_error_set(err, AD_ERR_NOTFOUND,
					    "%s: no time column '%s' (columns: %s)", t->path,
					    pk->o->time_col, pk->list);
		return 0;
	}
	for (size_t c = 0; t->has_header && c < t->n_cols && pk->tcol < 0; c++) {
		const struct ad_unit *u = header_unit(t, (int)c, base, sizeof(base));
		if (is_named(base, time_names) || is_named(t->col_names[c], time_names) ||
		    (u && u->quantity == AD_Q_TIME && !base[0]))
			pk->tcol = (int)c;
	}
	if (pk->tcol < 0)
		pk->tcol = 0;
	return 0;
}

/*
 * In a run file: the explicit column's channel (for its unit), else the
 * first channel of the quantity. 0, or an error.
 */
static int pick_runfile_channel(const struct ad_table *t, struct pick *pk, struct ad_error *err)
{
	const struct runfile_channel *ch;

	if (pk->vcol >= 0) {
		for (size_t i = 0; i < t->n_channels; i++) {
			ch = &t->channels[i];
			if ((ch->have & RUNFILE_HAVE_COLUMN) && (ch->have & RUNFILE_HAVE_UNIT) &&
			    table_column(t, ch->column) == pk->vcol) {
				pk->vunit = ch->unit;
				break;
			}
		}
		return 0;
	}
	if (!(ch = runfile_channel_of_quantity(t, pk->quantity)))
		return 0;
	if (!(ch->have & RUNFILE_HAVE_COLUMN) || table_column(t, ch->column) < 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel '%s' has no value column (channel.%s.column)",
				    t->path, ch->name, ch->name);
	pk->vcol = table_column(t, ch->column);
	if (ch->have & RUNFILE_HAVE_UNIT)
		pk->vunit = ch->unit;
	return 0;
}

/* In a foreign file: a column whose unit measures the quantity, or a known name. */
static int pick_header_column(const struct ad_table *t, struct pick *pk, struct ad_error *err)
{
	static const char *const force_names[] = { "thrust", "force", "load", "weight", NULL };
	static const char *const angle_names[] = { "angle", "yaw", "theta", NULL };
	const char *const *names = pk->q == AD_Q_ANGLE ? angle_names : force_names;
	char base[128];
	double f;

	for (size_t c = 0; c < t->n_cols && pk->vcol < 0; c++) {
		if ((int)c == pk->tcol)
			continue;
		const struct ad_unit *u = header_unit(t, (int)c, base, sizeof(base));
		if ((pk->q == AD_Q_FORCE || pk->q == AD_Q_ANGLE) && u &&
		    u->quantity != AD_Q_TIME && value_factor(pk, u, &f) == 0)
			pk->vcol = (int)c;
		if (is_named(base, names) || is_named(t->col_names[c], names))
			pk->vcol = (int)c;
	}
	if (pk->vcol < 0 && t->n_cols == 2)
		pk->vcol = pk->tcol == 0 ? 1 : 0;
	if (pk->vcol < 0)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: cannot tell which column holds the %s (columns: %s); choose one by name or 1-based index",
				    t->path, pk->quantity, pk->list);
	return 0;
}

static int pick_value_column(const struct ad_table *t, struct pick *pk, struct ad_error *err)
{
	int rc;

	pk->vcol = -1;
	pk->vunit = NULL;
	if (pk->o->value_col) {
		pk->vcol = table_column(t, pk->o->value_col);
		if (pk->vcol < 0)
			return ad_error_set(err, AD_ERR_NOTFOUND,
					    "%s: no %s column '%s' (columns: %s)", t->path,
					    pk->quantity, pk->o->value_col, pk->list);
	}
	if (t->is_runfile && (rc = pick_runfile_channel(t, pk, err)))
		return rc;
	if (pk->vcol < 0 && t->has_header && (rc = pick_header_column(t, pk, err)))
		return rc;
	if (pk->vcol < 0) {
		if (t->n_cols < 2)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: only one column; need a time and a %s column",
					    t->path, pk->quantity);
		pk->vcol = pk->tcol == 0 ? 1 : 0;
	}
	if (pk->vcol == pk->tcol)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: the time and the %s column are the same ('%s')", t->path,
				    pk->quantity, t->col_names[pk->tcol]);
	return 0;
}

/* The message when a unit cannot be known: which option to give. */
static int need_units(const struct ad_table *t, const struct pick *pk, int need_t, int need_v,
		      struct ad_error *err)
{
	const char *why = t->has_header ? "cannot tell the unit of" : "no header line, so no unit for";
	char list[128], opt[160];

	ad_unit_list(AD_Q_TIME, "|", list, sizeof(list));
	unit_option(pk, opt, sizeof(opt));
	if (need_t && need_v)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the time column '%s' and the %s column '%s': give --time-unit %s and %s",
				    t->path, why, t->col_names[pk->tcol], pk->quantity,
				    t->col_names[pk->vcol], list, opt);
	if (need_t)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the time column '%s': give --time-unit %s", t->path, why,
				    t->col_names[pk->tcol], list);
	return ad_error_set(err, AD_ERR_ARG, "%s: %s the %s column '%s': give %s", t->path, why,
			    pk->quantity, t->col_names[pk->vcol], opt);
}

/* Units: the options, else the run file's channel unit, else the header's. */
static int pick_units(const struct ad_table *t, struct pick *pk, struct ad_error *err)
{
	const struct series_opts *o = pk->o;
	const struct ad_unit *u;
	char base[128], list[128], opt[160];
	int need_t = 0, need_v = 0;

	if (o->time_unit) {
		if (!(u = ad_unit_find(o->time_unit, AD_Q_TIME)))
			return ad_error_set(err, AD_ERR_ARG, "--time-unit: expected %s, got '%s'",
					    ad_unit_list(AD_Q_TIME, ", ", list, sizeof(list)),
					    o->time_unit);
		pk->t_factor = u->factor;
	} else {
		u = header_unit(t, pk->tcol, base, sizeof(base));
		if (!t->has_header || !u || u->quantity != AD_Q_TIME)
			need_t = 1;
		else
			pk->t_factor = u->factor;
	}
	if (o->value_unit) {
		if (value_unit_factor(pk, o->value_unit, &pk->v_factor) != 0)
			return ad_error_set(err, AD_ERR_ARG, "%s: unknown %s unit '%s' (%s)",
					    pk->q == AD_Q_ANGLE ? "--angle-unit" : "--force-unit",
					    pk->quantity, o->value_unit,
					    unit_option(pk, opt, sizeof(opt)));
	} else if (pk->vunit) {
		if (value_unit_factor(pk, pk->vunit, &pk->v_factor) != 0)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: column '%s' has unit '%s', not a %s unit", t->path,
					    t->col_names[pk->vcol], pk->vunit, pk->quantity);
	} else {
		u = header_unit(t, pk->vcol, base, sizeof(base));
		if (!t->has_header)
			need_v = 1;
		else if (pk->q == AD_Q_FORCE || pk->q == AD_Q_ANGLE)
			need_v = value_factor(pk, u, &pk->v_factor) != 0;
		else
			pk->v_factor = 1.0;	/* taken in its own unit */
	}
	if (need_t || need_v)
		return need_units(t, pk, need_t, need_v, err);
	return 0;
}

static int choose(const struct ad_table *t, unsigned char *want, void *user,
		  struct ad_error *err)
{
	struct pick *pk = user;
	int rc;

	column_list(t, pk->list, sizeof(pk->list));
	if ((rc = pick_time_column(t, pk, err)) || (rc = pick_value_column(t, pk, err)) ||
	    (rc = pick_units(t, pk, err)))
		return rc;
	want[pk->tcol] = 1;
	want[pk->vcol] = 1;
	for (size_t i = 0; i < pk->o->n_extra_columns; i++) {
		int c = table_column(t, pk->o->extra_columns[i]);
		if (c >= 0)
			want[c] = 1;
	}
	return 0;
}

/* Times strictly increase (checked on the file's numbers, so the message quotes them). */
static int check_times(const char *path, const struct ad_table *t, const double *tc, int tcol,
		       struct ad_error *err)
{
	for (size_t i = 1; i < t->n_rows; i++)
		if (!(tc[i] > tc[i - 1]))
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s:%zu: %s time %.9g in column '%s' (previous row: %.9g); times must strictly increase",
					    path, table_row_line(t, i),
					    tc[i] == tc[i - 1] ? "duplicate" : "decreasing", tc[i],
					    t->col_names[tcol], tc[i - 1]);
	return 0;
}

/* 1 / median sample interval: robust to a few gaps. */
static int median_rate(const struct series *s, double *rate_hz, struct ad_error *err)
{
	size_t n = s->n - 1;
	double *dt = malloc(n * sizeof(double));

	if (!dt)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < n; i++)
		dt[i] = s->t_s[i + 1] - s->t_s[i];
	*rate_hz = 1.0 / gsl_stats_median(dt, 1, n);
	free(dt);
	return 0;
}

int series_load(const char *path, const struct series_opts *o, struct series *out,
		struct ad_error *err)
{
	static const struct series_opts none;
	struct pick pk = { 0 };
	struct table_read_opts topts = { 0 };
	struct ad_table *t = NULL;
	int rc;

	memset(out, 0, sizeof(*out));
	pk.o = o ? o : &none;
	pk.quantity = pk.o->quantity ? pk.o->quantity : "force";
	pk.q = ad_quantity_from_name(pk.quantity);
	topts.select = choose;
	topts.select_user = &pk;
	if ((rc = table_read(path, &topts, &t, err)))
		return rc;
	if (t->n_rows < 2) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s: only %zu data row; a time series needs at least 2",
				  path, t->n_rows);
		goto fail;
	}
	double *tc = t->cols[pk.tcol], *vc = t->cols[pk.vcol];
	if ((rc = check_times(path, t, tc, pk.tcol, err)))
		goto fail;
	if (pk.t_factor != 1.0)
		for (size_t i = 0; i < t->n_rows; i++)
			tc[i] *= pk.t_factor;
	if (pk.v_factor != 1.0)
		for (size_t i = 0; i < t->n_rows; i++)
			vc[i] *= pk.v_factor;
	out->n = t->n_rows;
	out->t_s = tc;
	out->v = vc;
	/* a run file's rate_hz was range-checked by the reader */
	out->rate_hz = t->is_runfile ? t->rate_hz : 0;
	if (!(out->rate_hz > 0) && (rc = median_rate(out, &out->rate_hz, err)))
		goto fail;
	ad_strlcpy(out->value_column, t->col_names[pk.vcol], sizeof(out->value_column));
	out->table = t;
	return 0;
fail:
	memset(out, 0, sizeof(*out));
	table_free(t);
	return rc;
}

void series_free(struct series *s)
{
	if (!s)
		return;
	table_free(s->table);	/* t_s and v are two of its columns */
	memset(s, 0, sizeof(*s));
}
