/*
 * series.c - one time series out of a run file or a foreign table, in SI
 * units (daq/series.h has the rules; docs/runfile.md "Foreign files").
 * The columns are chosen from the header and metadata before any row is
 * parsed (table_read's select callback), so only two columns of a large
 * file are converted.
 */
#include "common/format/series.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_statistics_double.h>

#include "common/util.h"

struct pick {
	const struct series_opts *o;
	const char *quantity;
	int tcol, vcol;
	double t_factor, v_factor;	/* to seconds and SI */
	char unit_seen[16];
};

/* Splits a column name into base and unit: "thrust_n", "Force (N)", "t[ms]". */
static void name_unit(const char *name, char *base, size_t bsize, char *unit,
		      size_t usize)
{
	size_t n = strlen(name);
	const char *open;

	unit[0] = '\0';
	ad_strlcpy(base, name, bsize);
	if (n >= 3 && (name[n - 1] == ')' || name[n - 1] == ']')) {
		char close = name[n - 1], opench = close == ')' ? '(' : '[';
		open = strrchr(name, opench);
		if (open) {
			size_t ul = (size_t)(name + n - 1 - (open + 1));
			if (ul < usize) {
				memcpy(unit, open + 1, ul);
				unit[ul] = '\0';
				char *tu = ad_strtrim(unit);
				memmove(unit, tu, strlen(tu) + 1);
			}
			size_t bl = (size_t)(open - name);
			if (bl < bsize) {
				memcpy(base, name, bl);
				base[bl] = '\0';
				char *tb = ad_strtrim(base);
				memmove(base, tb, strlen(tb) + 1);
			}
			return;
		}
	}
	open = strrchr(name, '_');
	if (open && open[1]) {
		ad_strlcpy(unit, open + 1, usize);
		size_t bl = (size_t)(open - name);
		if (bl < bsize) {
			memcpy(base, name, bl);
			base[bl] = '\0';
		}
	}
}

static int is_time_unit(const char *u, double *f)
{
	char low[16];
	size_t i;
	for (i = 0; u[i] && i + 1 < sizeof(low); i++)
		low[i] = (char)tolower((unsigned char)u[i]);
	low[i] = '\0';
	return u[0] && ad_time_unit_factor(low, f) == 0;
}

static int value_unit_factor(const char *quantity, const char *u, double *f)
{
	if (!u || !u[0])
		return -1;
	if (strcmp(quantity, "force") == 0)
		return ad_force_unit_factor(u, f) == 0 ? 0 : -1;
	if (strcmp(quantity, "angle") == 0) {
		if (strcasecmp(u, "rad") == 0) {
			*f = 1.0;
			return 0;
		}
		if (strcasecmp(u, "deg") == 0) {
			*f = AD_PI / 180.0;
			return 0;
		}
		return -1;
	}
	*f = 1.0;	/* other quantities are taken in their own unit */
	return 0;
}

static const char *unit_option(const char *quantity)
{
	if (strcmp(quantity, "force") == 0)
		return "--force-unit N|kN|lbf|kgf|gf";
	if (strcmp(quantity, "angle") == 0)
		return "--angle-unit deg|rad";
	return "the unit option";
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

static const char *chan_meta(const struct ad_table *t, const char *name, const char *key)
{
	char k[160];
	snprintf(k, sizeof(k), "channel.%s.%s", name, key);
	return table_meta(t, k);
}

static int choose(const struct ad_table *t, unsigned char *want, void *user,
		  struct ad_error *err)
{
	static const char *const time_names[] = { "time", "t", "timestamp", "elapsed", NULL };
	static const char *const force_names[] = { "thrust", "force", "load", NULL };
	static const char *const angle_names[] = { "angle", "yaw", "theta", NULL };
	struct pick *pk = user;
	const struct series_opts *o = pk->o;
	const char *q = pk->quantity, *vunit = NULL;
	char base[128], unit[32], list[512];
	double f;

	column_list(t, list, sizeof(list));
	/* ---- time column ---- */
	pk->tcol = -1;
	if (o->time_col) {
		pk->tcol = table_column(t, o->time_col);
		if (pk->tcol < 0)
			return ad_error_set(err, AD_ERR_NOTFOUND,
					    "%s: no time column '%s' (columns: %s)", t->path,
					    o->time_col, list);
	} else if (t->has_header) {
		for (size_t c = 0; c < t->n_cols && pk->tcol < 0; c++) {
			name_unit(t->col_names[c], base, sizeof(base), unit, sizeof(unit));
			if (is_named(base, time_names) || is_named(t->col_names[c], time_names))
				pk->tcol = (int)c;
		}
	}
	if (pk->tcol < 0)
		pk->tcol = 0;

	/* ---- value column ---- */
	pk->vcol = -1;
	if (o->value_col) {
		pk->vcol = table_column(t, o->value_col);
		if (pk->vcol < 0)
			return ad_error_set(err, AD_ERR_NOTFOUND,
					    "%s: no %s column '%s' (columns: %s)", t->path, q,
					    o->value_col, list);
	}
	if (t->is_runfile) {
		/* the channel metadata: the first channel of this quantity */
		for (size_t i = 0; i < t->n_meta; i++) {
			const char *k = t->meta_keys[i], *dot;
			char name[64];
			size_t len;
			if (strncmp(k, "channel.", 8) != 0 || !(dot = strrchr(k, '.')) ||
			    strcmp(dot, ".quantity") != 0)
				continue;
			len = (size_t)(dot - (k + 8));
			if (len == 0 || len >= sizeof(name))
				continue;
			memcpy(name, k + 8, len);
			name[len] = '\0';
			const char *col = chan_meta(t, name, "column");
			if (pk->vcol >= 0) {
				/* an explicit column: take its unit if it is a channel's */
				if (col && table_column(t, col) == pk->vcol) {
					vunit = chan_meta(t, name, "unit");
					break;
				}
				continue;
			}
			if (strcmp(t->meta_values[i], q) != 0)
				continue;
			if (!col || table_column(t, col) < 0)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s: channel '%s' has no value column (channel.%s.column)",
						    t->path, name, name);
			pk->vcol = table_column(t, col);
			vunit = chan_meta(t, name, "unit");
			break;
		}
	}
	if (pk->vcol < 0 && t->has_header) {
		const char *const *names = strcmp(q, "angle") == 0 ? angle_names : force_names;
		for (size_t c = 0; c < t->n_cols && pk->vcol < 0; c++) {
			if ((int)c == pk->tcol)
				continue;
			name_unit(t->col_names[c], base, sizeof(base), unit, sizeof(unit));
			if (strcmp(q, "force") == 0 || strcmp(q, "angle") == 0) {
				if (unit[0] && value_unit_factor(q, unit, &f) == 0 &&
				    !is_time_unit(unit, &f))
					pk->vcol = (int)c;
			}
			if (is_named(base, names) || is_named(t->col_names[c], names))
				pk->vcol = (int)c;
		}
		if (pk->vcol < 0 && t->n_cols == 2)
			pk->vcol = pk->tcol == 0 ? 1 : 0;
		if (pk->vcol < 0)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: cannot tell which column holds the %s (columns: %s); choose one by name or 1-based index",
					    t->path, q, list);
	}
	if (pk->vcol < 0) {
		if (t->n_cols < 2)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: only one column; need a time and a %s column",
					    t->path, q);
		pk->vcol = pk->tcol == 0 ? 1 : 0;
	}
	if (pk->vcol == pk->tcol)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: the time and the %s column are the same ('%s')", t->path,
				    q, t->col_names[pk->tcol]);

	/* ---- units ---- */
	int need_t = 0, need_v = 0;
	if (o->time_unit) {
		if (ad_time_unit_factor(o->time_unit, &pk->t_factor) != 0)
			return ad_error_set(err, AD_ERR_ARG,
					    "--time-unit: expected s, ms or us, got '%s'",
					    o->time_unit);
	} else {
		name_unit(t->col_names[pk->tcol], base, sizeof(base), unit, sizeof(unit));
		if (!t->has_header || !is_time_unit(unit, &pk->t_factor))
			need_t = 1;
	}
	if (o->value_unit) {
		if (value_unit_factor(q, o->value_unit, &pk->v_factor) != 0)
			return ad_error_set(err, AD_ERR_ARG, "%s: unknown %s unit '%s' (%s)",
					    strcmp(q, "angle") == 0 ? "--angle-unit" : "--force-unit",
					    q, o->value_unit, unit_option(q));
		ad_strlcpy(pk->unit_seen, o->value_unit, sizeof(pk->unit_seen));
	} else if (vunit) {
		if (value_unit_factor(q, vunit, &pk->v_factor) != 0)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: column '%s' has unit '%s', not a %s unit",
					    t->path, t->col_names[pk->vcol], vunit, q);
		ad_strlcpy(pk->unit_seen, vunit, sizeof(pk->unit_seen));
	} else {
		name_unit(t->col_names[pk->vcol], base, sizeof(base), unit, sizeof(unit));
		if (!t->has_header || value_unit_factor(q, unit, &pk->v_factor) != 0 ||
		    (strcmp(q, "force") != 0 && strcmp(q, "angle") != 0 && !unit[0]))
			need_v = 1;
		else
			ad_strlcpy(pk->unit_seen, unit, sizeof(pk->unit_seen));
	}
	if (need_t || need_v) {
		const char *why = t->has_header ? "cannot tell the unit of" : "no header line, so no unit for";
		if (need_t && need_v)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: %s the time column '%s' and the %s column '%s': give --time-unit s|ms|us and %s",
					    t->path, why, t->col_names[pk->tcol], q,
					    t->col_names[pk->vcol], unit_option(q));
		if (need_t)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: %s the time column '%s': give --time-unit s|ms|us",
					    t->path, why, t->col_names[pk->tcol]);
		return ad_error_set(err, AD_ERR_ARG, "%s: %s the %s column '%s': give %s",
				    t->path, why, q, t->col_names[pk->vcol], unit_option(q));
	}
	want[pk->tcol] = 1;
	want[pk->vcol] = 1;
	for (size_t i = 0; i < o->n_extra_columns; i++) {
		int c = table_column(t, o->extra_columns[i]);
		if (c >= 0)
			want[c] = 1;
	}
	return 0;
}

int series_load(const char *path, const struct series_opts *o, struct series *out,
		struct ad_error *err)
{
	static const struct series_opts none;
	struct pick pk = { 0 };
	struct table_read_opts topts = { 0 };
	struct ad_table *t = NULL;
	const char *rate;
	int rc;

	memset(out, 0, sizeof(*out));
	pk.o = o ? o : &none;
	pk.quantity = pk.o->quantity ? pk.o->quantity : "force";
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
	{
		double *tc = t->cols[pk.tcol], *vc = t->cols[pk.vcol];
		const double tf = pk.t_factor, vf = pk.v_factor;
		/* checked on the file's numbers, so the message quotes them */
		for (size_t i = 1; i < t->n_rows; i++)
			if (!(tc[i] > tc[i - 1])) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: %s time %.9g in column '%s' (previous row: %.9g); times must strictly increase",
						  path, table_row_line(t, i),
						  tc[i] == tc[i - 1] ? "duplicate" : "decreasing",
						  tc[i], t->col_names[pk.tcol], tc[i - 1]);
				goto fail;
			}
		if (tf != 1.0)
			for (size_t i = 0; i < t->n_rows; i++)
				tc[i] *= tf;
		if (vf != 1.0)
			for (size_t i = 0; i < t->n_rows; i++)
				vc[i] *= vf;
		out->n = t->n_rows;
		out->t_s = tc;
		out->v = vc;
	}
	rate = t->is_runfile ? table_meta(t, "rate_hz") : NULL;
	if (!rate || ad_parse_double(rate, &out->rate_hz) != 0 || !(out->rate_hz > 0)) {
		/* 1 / median sample interval: robust to a few gaps */
		size_t n = t->n_rows - 1;
		double *dt = malloc(n * sizeof(double));
		if (!dt) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto fail;
		}
		for (size_t i = 0; i < n; i++)
			dt[i] = out->t_s[i + 1] - out->t_s[i];
		out->rate_hz = 1.0 / gsl_stats_median(dt, 1, n);
		free(dt);
	}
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
