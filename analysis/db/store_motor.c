/*
 * store_motor.c - motors and their thrust curves (store_records.h): the
 * lookup by name, listing, adding and editing, and each curve with the
 * numbers analysis/curve.h computes from its points.
 */
#include "analysis/db/store_records_int.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nettle/sha2.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "common/util.h"

/* Candidates a lookup lists when a name is ambiguous. */
#define MAX_CANDIDATES 32

#define MC(type, flags, name, expr, member) \
	STORE_COL(type, flags, name, expr, store_motor, member)

static const struct store_col motor_cols[] = {
	MC(STORE_INT, STORE_COL_RO, "id", NULL, id),
	MC(STORE_TEXT, 0, "manufacturer", NULL, manufacturer),
	MC(STORE_TEXT, 0, "manufacturer_abbrev", NULL, manufacturer_abbrev),
	MC(STORE_TEXT, 0, "designation", NULL, designation),
	MC(STORE_TEXT, 0, "common_name", NULL, common_name),
	MC(STORE_TEXT, 0, "impulse_class", NULL, impulse_class),
	MC(STORE_REAL, 0, "diameter_mm", NULL, diameter_mm),
	MC(STORE_REAL, 0, "length_mm", NULL, length_mm),
	MC(STORE_TEXT, 0, "delays", NULL, delays),
	MC(STORE_REAL, 0, "prop_mass_kg", NULL, prop_mass_kg),
	MC(STORE_REAL, 0, "total_mass_kg", NULL, total_mass_kg),
	MC(STORE_TEXT, 0, "type", NULL, type),
	MC(STORE_TEXT, 0, "source", NULL, source),
	MC(STORE_TEXT, 0, "cert_org", NULL, cert_org),
	MC(STORE_TEXT, 0, "case_info", NULL, case_info),
	MC(STORE_TEXT, 0, "prop_info", NULL, prop_info),
	MC(STORE_TEXT, 0, "tc_motor_id", NULL, tc_motor_id),
	MC(STORE_REAL, 0, "stated_total_impulse_ns", NULL, total_impulse_ns),
	MC(STORE_REAL, 0, "stated_burn_time_s", NULL, burn_time_s),
	MC(STORE_REAL, 0, "stated_average_thrust_n", NULL, average_thrust_n),
	MC(STORE_REAL, 0, "stated_peak_thrust_n", NULL, peak_thrust_n),
	MC(STORE_REAL, 0, "stated_isp_s", NULL, isp_s),
	MC(STORE_TEXT, 0, "note", NULL, note),
	MC(STORE_TEXT, STORE_COL_CREATED, "created_utc", NULL, created_utc),
	MC(STORE_ID, STORE_COL_NOUPDATE, "import_file_id", NULL, import_file_id),
	/* the curves, and the numbers of the first one */
	MC(STORE_SIZE, STORE_COL_RO, "n_curves",
	   "(SELECT count(*) FROM thrust_curves c WHERE c.motor_id = m.id)", n_curves),
	MC(STORE_ID, STORE_COL_RO, "curve_id", "fc.id", curve_id),
	MC(STORE_REAL, STORE_COL_RO, "", "fc.total_impulse_ns", curve_total_impulse_ns),
	MC(STORE_REAL, STORE_COL_RO, "", "fc.burn_time_s", curve_burn_time_s),
	MC(STORE_REAL, STORE_COL_RO, "", "fc.average_thrust_n", curve_average_thrust_n),
	MC(STORE_REAL, STORE_COL_RO, "", "fc.peak_thrust_n", curve_peak_thrust_n),
	MC(STORE_TEXT, STORE_COL_RO, "", "fc.impulse_class", curve_impulse_class),
};

static void motor_init(void *rec)
{
	store_motor_init(rec);
}

const struct store_table store_motor_table = {
	"motors", "m",
	"motors m LEFT JOIN thrust_curves fc ON fc.id ="
	" (SELECT min(c2.id) FROM thrust_curves c2 WHERE c2.motor_id = m.id)",
	"motor", motor_cols, AD_ARRAY_SIZE(motor_cols), sizeof(struct store_motor), motor_init,
};

#define CC(type, flags, name, member) STORE_COL(type, flags, name, NULL, store_curve, member)

static const struct store_col curve_cols[] = {
	CC(STORE_INT, STORE_COL_RO, "id", id),
	CC(STORE_ID, 0, "motor_id", motor_id),
	CC(STORE_TEXT, 0, "source", source),
	CC(STORE_TEXT, 0, "format", format),
	CC(STORE_TEXT, 0, "file_path", file_path),
	CC(STORE_TEXT, 0, "file_sha256", file_sha256),
	CC(STORE_ID, 0, "import_file_id", import_file_id),
	CC(STORE_TEXT, 0, "points_sha256", points_sha256),
	CC(STORE_SIZE, 0, "n_points", n_points),
	CC(STORE_REAL, 0, "total_impulse_ns", total_impulse_ns),
	CC(STORE_REAL, 0, "window_impulse_ns", window_impulse_ns),
	CC(STORE_REAL, 0, "burn_time_s", burn_time_s),
	CC(STORE_REAL, 0, "average_thrust_n", average_thrust_n),
	CC(STORE_REAL, 0, "peak_thrust_n", peak_thrust_n),
	CC(STORE_TEXT, 0, "impulse_class", impulse_class),
	CC(STORE_TEXT, STORE_COL_CREATED, "created_utc", created_utc),
};

const struct store_table store_curve_table = {
	"thrust_curves", "c", NULL, "curve", curve_cols, AD_ARRAY_SIZE(curve_cols),
	sizeof(struct store_curve), NULL,
};

void store_motor_init(struct store_motor *m)
{
	memset(m, 0, sizeof *m);
	m->diameter_mm = m->length_mm = m->prop_mass_kg = m->total_mass_kg = NAN;
	m->total_impulse_ns = m->burn_time_s = m->average_thrust_n = NAN;
	m->peak_thrust_n = m->isp_s = NAN;
	m->curve_total_impulse_ns = m->curve_burn_time_s = NAN;
	m->curve_average_thrust_n = m->curve_peak_thrust_n = NAN;
}

int store_get_motor(struct store *st, int64_t id, struct store_motor *out,
		    struct ad_error *err)
{
	return store_row_get(st, &store_motor_table, id, out, err);
}

/* ---- lookup by name ------------------------------------------------- */

/*
 * Runs one lookup rule (a where clause over m with up to two text
 * parameters) and adds its matches that are not in found yet (keeping at
 * most MAX_CANDIDATES). Returns the new count, or an error.
 */
static int motor_rule(struct store *st, const char *where, const char *a, const char *b,
		      struct store_motor *found, int nfound, struct ad_error *err)
{
	struct store_arg args[2] = { STORE_ARG_T(a), STORE_ARG_T(b) };
	struct store_motor *rows;
	size_t n;
	int rc = store_row_list(st, &store_motor_table, where, NULL, args, b ? 2 : 1,
				(void **)&rows, &n, err);

	if (rc < 0)
		return rc;
	for (size_t i = 0; i < n; i++) {
		int dup = 0;
		for (int k = 0; k < nfound && k < MAX_CANDIDATES; k++)
			dup |= found[k].id == rows[i].id;
		if (dup)
			continue;
		if (nfound < MAX_CANDIDATES)
			found[nfound] = rows[i];
		nfound++;	/* counted even when not kept */
	}
	free(rows);
	return nfound;
}

/*
 * "MANUFACTURER NAME" rules: every split of the name at a blank is
 * tried (manufacturers have blanks: "Cesaroni Technology"), with the
 * .eng abbreviations ("AT") mapped to the full name.
 */
static int motor_rule_split(struct store *st, const char *name, const char *col,
			    struct store_motor *found, int nfound, struct ad_error *err)
{
	char where[512], mfr[128];

	snprintf(where, sizeof where,
		 "m.%s = ?2 AND (m.manufacturer = ?1 OR m.manufacturer_abbrev = ?1"
		 " OR replace(m.manufacturer, ' ', '') = replace(?1, ' ', ''))",
		 col);
	for (const char *sp = strchr(name, ' '); sp; sp = strchr(sp + 1, ' ')) {
		size_t len = (size_t)(sp - name);
		const char *alias;
		if (len >= sizeof mfr)
			break;
		memcpy(mfr, name, len);
		mfr[len] = '\0';
		ad_strtrim(mfr);
		alias = store_manufacturer_alias(mfr);
		nfound = motor_rule(st, where, alias ? alias : mfr, sp + 1, found, nfound, err);
		if (nfound < 0)
			return nfound;
	}
	return nfound;
}

static int ambiguous(const char *name, const struct store_motor *c, int n,
		     struct ad_error *err)
{
	char list[900] = "";
	size_t len = 0;

	for (int i = 0; i < n && i < MAX_CANDIDATES && len < sizeof list - 1; i++) {
		int w = snprintf(list + len, sizeof list - len, "%s%s %s (#%lld, %s)",
				 i ? ", " : "", c[i].manufacturer, c[i].designation,
				 (long long)c[i].id, c[i].source);
		if (w < 0)
			break;
		len += (size_t)w;
	}
	return ad_error_set(err, AD_ERR_AMBIGUOUS,
			    "motor '%s' is ambiguous: %d motors match: %s%s; give the manufacturer "
			    "and designation or #ID",
			    name, n, list, n > MAX_CANDIDATES ? ", ..." : "");
}

/*
 * "#ID". A motor stored under that very designation before names could
 * not begin with '#' makes it ambiguous: say so rather than pick one.
 */
static int motor_by_id(struct store *st, const char *name, struct store_motor *out,
		       struct ad_error *err)
{
	struct store_arg a = STORE_ARG_T(name);
	struct store_motor named;
	long id;
	int rc;

	if (ad_parse_long(name + 1, &id) < 0 || id <= 0)
		return ad_error_set(err, AD_ERR_ARG, "motor '%s': expected #ID", name);
	rc = store_row_find(st, &store_motor_table, "m.designation = ?1", &a, 1, &named, err);
	if (rc < 0)
		return rc;
	if (rc == 1 && named.id != id)
		return ad_error_set(err, AD_ERR_AMBIGUOUS,
				    "motor '%s' is ambiguous: the id of motor #%ld and the designation of motor #%lld "
				    "(%s %s, stored before names could not begin with '#'); rename "
				    "that one with aerodaq db edit motor '#%lld' designation=...",
				    name, id, (long long)named.id, named.manufacturer,
				    named.designation, (long long)named.id);
	return store_get_motor(st, id, out, err);
}

/* The rules in order of specificity: the first with matches decides. */
static int motor_rules(struct store *st, const char *q, struct store_motor *found,
		       struct ad_error *err)
{
	int n = motor_rule_split(st, q, "designation", found, 0, err);

	if (n == 0)
		n = motor_rule(st, "m.designation = ?1", q, NULL, found, 0, err);
	if (n == 0)
		n = motor_rule(st, "m.common_name = ?1", q, NULL, found, 0, err);
	if (n == 0)
		n = motor_rule_split(st, q, "common_name", found, 0, err);
	return n;
}

int store_find_motor(struct store *st, const char *name, struct store_motor *out,
		     struct ad_error *err)
{
	struct store_motor *found;
	char trimmed[160], stripped[160], *dash;
	int n, rc;

	if (!name || ad_strlcpy(trimmed, name, sizeof trimmed) >= sizeof trimmed)
		return ad_error_set(err, AD_ERR_ARG, "motor name missing or too long");
	{
		char *t = ad_strtrim(trimmed);
		memmove(trimmed, t, strlen(t) + 1);
	}
	if (!*trimmed)
		return ad_error_set(err, AD_ERR_ARG, "empty motor name");
	if (trimmed[0] == '#')
		return motor_by_id(st, trimmed, out, err);
	if (!(found = calloc(MAX_CANDIDATES, sizeof *found)))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	n = motor_rules(st, trimmed, found, err);
	/* "I65-15", "USR L1000-25": a designation with its delay */
	ad_strlcpy(stripped, trimmed, sizeof stripped);
	dash = strrchr(stripped, '-');
	if (n == 0 && dash && dash != stripped && dash[1] &&
	    strspn(dash + 1, "0123456789P") == strlen(dash + 1)) {
		*dash = '\0';
		n = motor_rules(st, stripped, found, err);
	}
	if (n < 0)
		rc = n;
	else if (n == 0)
		rc = ad_error_set(err, AD_ERR_NOTFOUND,
				  "no motor '%s' in %s (try: aerodaq db list motors)", trimmed,
				  store_path(st));
	else if (n > 1)
		rc = ambiguous(trimmed, found, n, err);
	else
		*out = found[0], rc = 0;
	free(found);
	return rc;
}

int store_list_motors(struct store *st, const struct store_motor_filter *f,
		      struct store_motor **out, size_t *n, struct ad_error *err)
{
	/* Class order: "1/8A" < "1/4A" < "1/2A" < "A" < "B" ... < "O" < "P" ...; unknown last. */
	static const char order[] =
		"CASE m.impulse_class WHEN '1/8A' THEN -3 WHEN '1/4A' THEN -2"
		" WHEN '1/2A' THEN -1 WHEN '' THEN 1000 ELSE unicode(m.impulse_class) - 65 END,"
		" m.manufacturer, m.designation, m.id";
	struct store_arg args[4];
	char where[256] = "";
	size_t na = 0, len = 0;
	const char *alias = f && f->manufacturer ? store_manufacturer_alias(f->manufacturer) : NULL;

	/* Only the conditions given, so that each can use its index. */
	if (f && f->impulse_class) {
		args[na++] = (struct store_arg)STORE_ARG_T(f->impulse_class);
		len += (size_t)snprintf(where + len, sizeof where - len,
					"m.impulse_class = ?%zu COLLATE NOCASE", na);
	}
	if (f && f->manufacturer) {
		args[na++] = (struct store_arg)STORE_ARG_T(alias ? alias : f->manufacturer);
		len += (size_t)snprintf(where + len, sizeof where - len,
					"%s(m.manufacturer = ?%zu OR m.manufacturer_abbrev = ?%zu)",
					len ? " AND " : "", na, na);
	}
	if (f && f->source) {
		args[na++] = (struct store_arg)STORE_ARG_T(f->source);
		len += (size_t)snprintf(where + len, sizeof where - len, "%sm.source = ?%zu",
					len ? " AND " : "", na);
	}
	if (f && f->diameter_mm > 0) {
		args[na++] = (struct store_arg)STORE_ARG_R(f->diameter_mm);
		len += (size_t)snprintf(where + len, sizeof where - len, "%sm.diameter_mm = ?%zu",
					len ? " AND " : "", na);
	}
	return store_row_list(st, &store_motor_table, na ? where : NULL, order, args, na,
			      (void **)out, n, err);
}

/* ---- adding and editing --------------------------------------------- */

static int insert_motor(struct store *st, const struct store_motor *m, int64_t file_id,
			int64_t *id, struct ad_error *err)
{
	struct store_motor row = *m;
	int rc;

	row.import_file_id = file_id;
	if ((rc = store_record_validate(STORE_REC_MOTOR, &row, err)) < 0)
		return rc;
	rc = store_row_insert(st, &store_motor_table, &row, id, err);
	if (rc == AD_ERR_ARG)
		rc = ad_error_set(err, AD_ERR_ARG, "motor %s %s already exists", m->manufacturer,
				  m->designation);
	return rc;
}

int store_add_motor(struct store *st, const struct store_motor *m, int64_t *id,
		    struct ad_error *err)
{
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = insert_motor(st, m, 0, id, err);
	return store_tx_end(st, rc, err);
}

int store_update_motor(struct store *st, const struct store_motor *m,
		       struct ad_error *err)
{
	int rc = store_record_validate(STORE_REC_MOTOR, m, err);

	if (rc < 0 || (rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_row_update(st, &store_motor_table, m, m->id, err);
	if (rc == AD_ERR_ARG)
		rc = ad_error_set(err, AD_ERR_ARG, "motor %s %s already exists", m->manufacturer,
				  m->designation);
	return store_tx_end(st, rc, err);
}

/* ---- curves ---------------------------------------------------------- */

int store_motor_curves(struct store *st, int64_t motor_id, struct store_curve **out,
		       size_t *n, struct ad_error *err)
{
	struct store_arg a = STORE_ARG_I(motor_id);

	return store_row_list(st, &store_curve_table, "c.motor_id = ?1", NULL, &a, 1,
			      (void **)out, n, err);
}

int store_curve_check(const struct motor_curve *c, struct ad_error *err)
{
	size_t after_zero = 0;
	double peak = 0;

	for (size_t i = 0; i < c->n; i++) {
		if (!isfinite(c->t_s[i]) || !isfinite(c->f_n[i]))
			return ad_error_set(err, AD_ERR_RANGE, "point %zu is not a finite number", i + 1);
		if (c->t_s[i] < 0)
			return ad_error_set(err, AD_ERR_RANGE, "point %zu: time %g s < 0", i + 1,
					    c->t_s[i]);
		if (i > 0 && !(c->t_s[i] > c->t_s[i - 1]))
			return ad_error_set(err, AD_ERR_RANGE,
					    "point %zu: time %g s after %g s (times must strictly "
					    "increase)",
					    i + 1, c->t_s[i], c->t_s[i - 1]);
		if (c->f_n[i] < 0)
			return ad_error_set(err, AD_ERR_RANGE, "point %zu: thrust %g N < 0", i + 1,
					    c->f_n[i]);
		after_zero += c->t_s[i] > 0;
		if (c->f_n[i] > peak)
			peak = c->f_n[i];
	}
	if (after_zero < 2)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%zu point%s after t = 0: a thrust curve needs at least 2",
				    after_zero, after_zero == 1 ? "" : "s");
	if (!(peak > 0))
		return ad_error_set(err, AD_ERR_RANGE, "no thrust: every point is 0 N");
	return 0;
}

int store_curve_numbers(const struct motor_curve *c, struct store_curve *out,
			struct ad_error *err)
{
	struct curve_stats cs;
	int rc = curve_stats_motor(c, &cs, err);

	out->total_impulse_ns = out->window_impulse_ns = out->burn_time_s = NAN;
	out->average_thrust_n = out->peak_thrust_n = NAN;
	out->impulse_class[0] = '\0';
	if (rc < 0)
		return rc;
	out->total_impulse_ns = cs.total_impulse_ns;
	out->window_impulse_ns = cs.w.window_impulse_ns;
	out->burn_time_s = cs.burn_time_s;
	out->average_thrust_n = cs.average_thrust_n;
	out->peak_thrust_n = cs.peak_thrust_n;
	ad_strlcpy(out->impulse_class, cs.impulse_class, sizeof out->impulse_class);
	return 0;
}

/* Identity of a curve: SHA-256 of its points as "%.9g %.9g\n" lines. */
static void points_sha256(const struct motor_curve *c, char hex[65])
{
	struct sha256_ctx ctx;
	uint8_t d[SHA256_DIGEST_SIZE];
	char line[80];

	sha256_init(&ctx);
	for (size_t i = 0; i < c->n; i++) {
		int n = snprintf(line, sizeof line, "%.9g %.9g\n", c->t_s[i], c->f_n[i]);
		sha256_update(&ctx, (size_t)n, (const uint8_t *)line);
	}
	sha256_digest(&ctx, sizeof d, d);
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		snprintf(hex + 2 * i, 3, "%02x", d[i]);
}

static int insert_points(struct store *st, int64_t curve_id, const struct motor_curve *c,
			 struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, "INSERT INTO thrust_points (curve_id, idx, time_s, thrust_n,"
				   " mass_g, cg_mm) VALUES (?1, ?2, ?3, ?4, ?5, ?6)", &s, err);

	if (rc < 0)
		return rc;
	for (size_t i = 0; rc == 0 && i < c->n; i++) {
		store_reset(s);
		store_bind_int(s, 1, curve_id);
		store_bind_int(s, 2, (int64_t)i);
		store_bind_real(s, 3, c->t_s[i]);
		store_bind_real(s, 4, c->f_n[i]);
		store_bind_real(s, 5, c->m_g ? c->m_g[i] : NAN);
		store_bind_real(s, 6, c->cg_mm ? c->cg_mm[i] : NAN);
		rc = store_step(st, s, "add thrust point", err);
	}
	store_release(st, s);
	return rc;
}

/* Curve c of motor_id with its points; *curve_id gets the id. */
static int insert_curve(struct store *st, int64_t motor_id, const struct motor_curve *c,
			const struct store_curve *meta, int64_t *curve_id, struct ad_error *err)
{
	struct store_curve row = *meta;
	int rc;

	if ((rc = store_curve_check(c, err)) < 0 || (rc = store_curve_numbers(c, &row, err)) < 0) {
		ad_error_prefix(err, "%s: thrust curve", meta->file_path[0] ? meta->file_path
									   : "curve");
		return rc;
	}
	row.motor_id = motor_id;
	row.n_points = c->n;
	if ((rc = store_row_insert(st, &store_curve_table, &row, curve_id, err)) < 0)
		return rc;
	return insert_points(st, *curve_id, c, err);
}

static int find_id(struct store *st, const char *sql, const struct store_arg *args, int n,
		   int64_t *id, struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, sql, &s, err);

	if (rc < 0)
		return rc;
	for (int i = 0; i < n; i++) {
		if (args[i].type == STORE_ARG_TEXT)
			store_bind_text(s, i + 1, args[i].text);
		else
			store_bind_int(s, i + 1, args[i].i);
	}
	rc = store_step(st, s, "lookup", err);
	*id = rc == 1 ? store_col_int(s, 0) : 0;
	store_release(st, s);
	return rc < 0 ? rc : 0;
}

int store_put_motor(struct store *st, const struct store_motor *m,
		    const struct motor_curve *c, const char *format,
		    const char *file_path, const char *file_sha256,
		    int64_t import_file_id, struct store_put_counts *counts,
		    int64_t *motor_id, int64_t *curve_id, struct ad_error *err)
{
	struct store_arg who[2] = { STORE_ARG_T(m->manufacturer), STORE_ARG_T(m->designation) };
	struct store_arg pts[2];
	struct store_curve meta;
	int64_t mid = 0, cid = 0;
	int rc = find_id(st, "SELECT id FROM motors WHERE manufacturer = ?1 AND designation = ?2",
			 who, 2, &mid, err), added = 0;

	if (rc < 0)
		return rc;
	if (mid == 0) {
		if ((rc = insert_motor(st, m, import_file_id, &mid, err)) < 0)
			return rc;
		added = 1;
	}
	if (counts && added)
		counts->motors_added++;
	else if (counts)
		counts->motors_existing++;
	if (c && c->n > 0) {
		memset(&meta, 0, sizeof meta);
		points_sha256(c, meta.points_sha256);
		pts[0] = (struct store_arg)STORE_ARG_I(mid);
		pts[1] = (struct store_arg)STORE_ARG_T(meta.points_sha256);
		rc = find_id(st, "SELECT id FROM thrust_curves WHERE motor_id = ?1 AND points_sha256 = ?2",
			     pts, 2, &cid, err);
		if (rc == 0 && cid == 0) {
			ad_strlcpy(meta.source, m->source, sizeof meta.source);
			ad_strlcpy(meta.format, format ? format : "", sizeof meta.format);
			ad_strlcpy(meta.file_path, file_path ? file_path : "", sizeof meta.file_path);
			ad_strlcpy(meta.file_sha256, file_sha256 ? file_sha256 : "",
				   sizeof meta.file_sha256);
			meta.import_file_id = import_file_id;
			rc = insert_curve(st, mid, c, &meta, &cid, err);
			if (rc == 0 && counts)
				counts->curves_added++;
		} else if (rc == 0 && counts) {
			counts->curves_existing++;
		}
	}
	if (motor_id)
		*motor_id = mid;
	if (curve_id)
		*curve_id = cid;
	return rc;
}

/* ---- a curve for the formats and the predictor ---------------------- */

/* .eng wants one word: the abbreviation, a known one, or the name without blanks. */
static void eng_manufacturer(const struct store_motor *m, char *out, size_t size)
{
	const char *known = store_manufacturer_abbrev(m->manufacturer);
	size_t k = 0;

	if (m->manufacturer_abbrev[0] && !strchr(m->manufacturer_abbrev, ' ')) {
		ad_strlcpy(out, m->manufacturer_abbrev, size);
		return;
	}
	if (known) {
		ad_strlcpy(out, known, size);
		return;
	}
	for (const char *p = m->manufacturer; *p && k + 1 < size; p++)
		if (*p != ' ')
			out[k++] = *p;
	out[k] = '\0';
}

static void curve_header(struct store *st, const struct store_motor *m, struct motor_curve *out)
{
	ad_strlcpy(out->name, m->designation, sizeof out->name);
	eng_manufacturer(m, out->manufacturer, sizeof out->manufacturer);
	out->diameter_mm = isfinite(m->diameter_mm) ? m->diameter_mm : 0;
	out->length_mm = isfinite(m->length_mm) ? m->length_mm : 0;
	ad_strlcpy(out->delays, m->delays, sizeof out->delays);
	out->prop_mass_kg = isfinite(m->prop_mass_kg) ? m->prop_mass_kg : 0;
	out->total_mass_kg = isfinite(m->total_mass_kg) ? m->total_mass_kg : 0;
	snprintf(out->comment, sizeof out->comment, "%s %s (%s%s%s), from aerodaq database %s",
		 m->manufacturer, m->designation, m->source, m->cert_org[0] ? ", " : "",
		 m->cert_org, store_path(st));
}

/* Appends one point; the arrays grow by doubling. */
static int push_point(struct motor_curve *c, size_t *cap, double t, double f, double mg,
		      double cg)
{
	if (c->n == *cap) {
		size_t nc = *cap ? 2 * *cap : 64;
		double *a[4] = { c->t_s, c->f_n, c->m_g, c->cg_mm };
		for (int k = 0; k < 4; k++) {
			double *p = realloc(a[k], nc * sizeof *p);
			if (!p)
				return AD_ERR_NOMEM;
			a[k] = p;
			if (k == 0) c->t_s = p;
			if (k == 1) c->f_n = p;
			if (k == 2) c->m_g = p;
			if (k == 3) c->cg_mm = p;
		}
		*cap = nc;
	}
	c->t_s[c->n] = t;
	c->f_n[c->n] = f;
	c->m_g[c->n] = mg;
	c->cg_mm[c->n] = cg;
	c->n++;
	return 0;
}

static int load_points(struct store *st, int64_t motor_id, int64_t curve_id,
		       struct motor_curve *out, struct ad_error *err)
{
	struct store_stmt *s;
	size_t cap = 0;
	int rc = store_prepare(st, "SELECT p.time_s, p.thrust_n, p.mass_g, p.cg_mm FROM thrust_points p"
				   " JOIN thrust_curves c ON c.id = p.curve_id"
				   " WHERE p.curve_id = ?1 AND c.motor_id = ?2 ORDER BY p.idx", &s, err);
	int any_extra = 0;

	if (rc < 0)
		return rc;
	store_bind_int(s, 1, curve_id);
	store_bind_int(s, 2, motor_id);
	while ((rc = store_step(st, s, "thrust points", err)) == 1) {
		double mg = store_col_real(s, 2), cg = store_col_real(s, 3);
		if (push_point(out, &cap, store_col_real(s, 0), store_col_real(s, 1), mg, cg) < 0) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			break;
		}
		any_extra |= isfinite(mg) || isfinite(cg);
	}
	store_release(st, s);
	if (rc == 0 && !any_extra) {
		free(out->m_g);
		free(out->cg_mm);
		out->m_g = out->cg_mm = NULL;
	}
	return rc;
}

int store_load_curve(struct store *st, int64_t motor_id, int64_t curve_id,
		     struct motor_curve *out, struct ad_error *err)
{
	struct store_motor m;
	int rc;

	motor_curve_init(out);
	if ((rc = store_get_motor(st, motor_id, &m, err)) < 0)
		return rc;
	if (curve_id <= 0)
		curve_id = m.curve_id;
	if (curve_id <= 0)
		return ad_error_set(err, AD_ERR_NOTFOUND, "motor %s %s has no thrust curve",
				    m.manufacturer, m.designation);
	curve_header(st, &m, out);
	rc = load_points(st, motor_id, curve_id, out, err);
	if (rc == 0 && out->n == 0)
		rc = ad_error_set(err, AD_ERR_NOTFOUND, "motor #%lld has no curve #%lld",
				  (long long)motor_id, (long long)curve_id);
	if (rc < 0) {
		motor_curve_free(out);
		motor_curve_init(out);
	}
	return rc;
}

/* ---- "did you mean" ------------------------------------------------- */

/* Case-insensitive Levenshtein distance of a and b (each < 256 bytes). */
static size_t edit_distance(const char *a, const char *b)
{
	size_t la = strlen(a), lb = strlen(b), row[256], prev, cur;

	if (la > 255 || lb > 255)
		return (size_t)-1;
	for (size_t j = 0; j <= lb; j++)
		row[j] = j;
	for (size_t i = 1; i <= la; i++) {
		prev = row[0];
		row[0] = i;
		for (size_t j = 1; j <= lb; j++) {
			size_t sub = prev + (tolower((unsigned char)a[i - 1]) !=
					     tolower((unsigned char)b[j - 1]));
			cur = row[j];
			row[j] = sub;
			if (row[j - 1] + 1 < row[j])
				row[j] = row[j - 1] + 1;
			if (cur + 1 < row[j])
				row[j] = cur + 1;
			prev = cur;
		}
	}
	return row[lb];
}

int store_suggest_motor(struct store *st, const char *name, char *buf, size_t size,
			struct ad_error *err)
{
	struct store_stmt *s;
	size_t best = (size_t)-1, len = strlen(name);
	size_t limit = len / STORE_SUGGEST_CHARS_PER_EDIT > STORE_SUGGEST_EDITS
			       ? len / STORE_SUGGEST_CHARS_PER_EDIT
			       : STORE_SUGGEST_EDITS;
	int rc = store_prepare(st, "SELECT manufacturer, manufacturer_abbrev, designation, common_name"
				   " FROM motors", &s, err);

	if (rc < 0)
		return rc;
	buf[0] = '\0';
	while ((rc = store_step(st, s, "motors", err)) == 1) {
		char mfr[64], abbrev[32], des[64], common[32], names[5][160];
		const char *known;
		store_col_text(s, 0, mfr, sizeof mfr);
		store_col_text(s, 1, abbrev, sizeof abbrev);
		store_col_text(s, 2, des, sizeof des);
		store_col_text(s, 3, common, sizeof common);
		known = store_manufacturer_abbrev(mfr);
		snprintf(names[0], sizeof names[0], "%s %s", mfr, des);
		snprintf(names[1], sizeof names[1], "%s %s", abbrev[0] ? abbrev : mfr, des);
		snprintf(names[2], sizeof names[2], "%s %s", known ? known : mfr, des);
		snprintf(names[3], sizeof names[3], "%s", des);
		snprintf(names[4], sizeof names[4], "%s", common);
		for (int k = 0; k < 5; k++) {
			size_t d = edit_distance(name, names[k]);
			if (d < best && names[k][0]) {
				best = d;
				snprintf(buf, size, "%s", names[0]);
			}
		}
	}
	store_release(st, s);
	if (rc < 0)
		return rc;
	if (best > limit) {
		buf[0] = '\0';
		return 0;
	}
	return 1;
}
