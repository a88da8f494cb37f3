/*
 * bench_store.c - the store's budgets (docs/database.md): import of the whole
 * thrustcurve-db JSON <= 2 s, a lookup by name <= 1 ms, listing 10 000
 * motors <= 0.2 s. Each figure is printed with a baseline measured in
 * the same run: parsing the same JSON with cJSON alone, a lookup by
 * primary key, and the SQL-free cost of one list element copy.
 *
 * The thrustcurve-db JSON is build/thrustcurve-db/package/thrustcurve-db.json
 * (make thrustcurve-db) or $AERODAQ_TCDB; without it a generated file of
 * the same size (1125 motors, 22 samples each) is used and so labelled.
 * Exits 1 when a budget is exceeded.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/db/store.h"
#include "common/util.h"

#define IMPORT_BUDGET_S 2.0
#define LOOKUP_BUDGET_S 1e-3
#define LIST_BUDGET_S 0.2
#define LIST_MOTORS 10000

static char tmpdir[] = "/tmp/aerodaq-bench-XXXXXX";

/*
 * CPU time of this process, s. The machine the suite runs on is shared
 * (make -j2 among several jobs), so wall time is printed beside it but
 * the budgets are checked on CPU time: that is what the store costs.
 */
static double cpu_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void die(const char *what, const struct ad_error *err)
{
	fprintf(stderr, "bench_store: %s: %s\n", what, err ? err->msg : "");
	exit(1);
}

/* A file in the thrustcurve-db schema: n motors, p samples each. */
static void gen_json(const char *path, int n, int p, int with_samples)
{
	FILE *f = fopen(path, "w");

	if (!f)
		die("cannot write the generated JSON", NULL);
	fputs("[\n", f);
	for (int i = 0; i < n; i++) {
		fprintf(f,
			"{\"manufacturer\": \"Maker %d\", \"manufacturerAbbrev\": \"M%d\","
			" \"designation\": \"X%05dW\", \"commonName\": \"%c%d\","
			" \"impulseClass\": \"%c\", \"diameter\": %d, \"length\": %d,"
			" \"delays\": \"6,10,14\", \"propWeightG\": 900, \"totalWeightG\": 1500,"
			" \"avgThrustN\": %d, \"totImpulseNs\": 1600, \"burnTimeS\": 4,"
			" \"certOrg\": \"Tripoli Rocketry Association, Inc.\", \"type\": \"reload\"",
			i % 40, i % 40, i, 'A' + i % 14, 10 + i % 900, 'A' + i % 14,
			i % 2 ? 54 : 38, 100 + i % 700, 10 + i % 900);
		if (with_samples) {
			fputs(", \"samples\": [", f);
			for (int k = 1; k <= p; k++)
				fprintf(f, "[%.4f, %.3f]%s", k * 4.0 / p,
					k == p ? 0 : 400 + 50 * sin(k + i), k < p ? ", " : "");
			fputc(']', f);
		}
		fprintf(f, "}%s\n", i < n - 1 ? "," : "");
	}
	fputs("]\n", f);
	fclose(f);
}

static double parse_only_s(const char *path)
{
	FILE *f = fopen(path, "rb");
	double t0, t1;	/* CPU time, as the import's */
	long n;
	char *buf;
	cJSON *j;

	if (!f)
		die(path, NULL);
	t0 = cpu_s();
	fseek(f, 0, SEEK_END);
	n = ftell(f);
	fseek(f, 0, SEEK_SET);
	buf = malloc((size_t)n + 1);
	if (fread(buf, 1, (size_t)n, f) != (size_t)n)
		die("read", NULL);
	fclose(f);
	j = cJSON_ParseWithLength(buf, (size_t)n);
	t1 = cpu_s();
	cJSON_Delete(j);
	free(buf);
	return t1 - t0;
}

struct clk {
	double wall, cpu;
};

static struct clk clk_now(void)
{
	struct clk c = { ad_now_s(), cpu_s() };
	return c;
}

static struct clk clk_since(struct clk a, double per)
{
	struct clk b = clk_now();
	struct clk d = { (b.wall - a.wall) / per, (b.cpu - a.cpu) / per };
	return d;
}

int main(void)
{
	char json[512], db[512], db2[512], gen[512];
	const char *tcdb = getenv("AERODAQ_TCDB");
	const char *src = getenv("AERODAQ_SRCDIR");
	struct store_import_result r;
	struct store_motor m, *list;
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct store *st;
	struct clk t0, t_import, t_lookup, t_byid, t_list;
	double t_parse;
	int real = 0, fails = 0;
	size_t n;
	const int lookups = 2000;

	if (!mkdtemp(tmpdir))
		die("mkdtemp", NULL);
	snprintf(db, sizeof db, "%s/bench.db", tmpdir);
	snprintf(db2, sizeof db2, "%s/list.db", tmpdir);
	snprintf(gen, sizeof gen, "%s/gen.json", tmpdir);
	if (!tcdb || access(tcdb, R_OK) != 0) {
		snprintf(json, sizeof json, "%s/build/thrustcurve-db/package/thrustcurve-db.json",
			 src ? src : ".");
		tcdb = json;
	}
	if (access(tcdb, R_OK) == 0) {
		real = 1;
	} else {
		gen_json(gen, 1125, 22, 1);
		tcdb = gen;
	}
	printf("bench_store: budgets checked on CPU time (wall time in brackets; the machine is shared)\n");

	/* 1. import of the whole JSON, one transaction */
	if (store_open(db, &st, &err) < 0)
		die("open", &err);
	t_parse = parse_only_s(tcdb);
	t0 = clk_now();
	if (store_import(st, tcdb, NULL, &r, &err) < 0)
		die("import", &err);
	t_import = clk_since(t0, 1);
	printf("import %s (%zu motors, %zu curves): %.3f s (%.3f s wall), budget %.1f s; "
	       "cJSON parse alone %.3f s, ratio %.1f\n",
	       real ? "thrustcurve-db JSON" : "generated JSON of the same size (no thrustcurve-db)",
	       r.motors_added, r.curves_added, t_import.cpu, t_import.wall, IMPORT_BUDGET_S, t_parse,
	       t_import.cpu / t_parse);
	fails += t_import.cpu > IMPORT_BUDGET_S;

	/* 2. lookups by name (manufacturer + designation) vs by id */
	if (store_list_motors(st, NULL, &list, &n, &err) < 0 || n == 0)
		die("list", &err);
	t0 = clk_now();
	for (int i = 0; i < lookups; i++) {
		char name[160];
		const struct store_motor *x = &list[(size_t)i * 7919 % n];
		snprintf(name, sizeof name, "%s %s", x->manufacturer, x->designation);
		if (store_find_motor(st, name, &m, &err) < 0 || m.id != x->id)
			die("lookup", &err);
	}
	t_lookup = clk_since(t0, lookups);
	t0 = clk_now();
	for (int i = 0; i < lookups; i++)
		if (store_get_motor(st, list[(size_t)i * 7919 % n].id, &m, &err) < 0)
			die("get", &err);
	t_byid = clk_since(t0, lookups);
	printf("lookup by name: %.1f us (%.1f us wall), budget %.0f us; by id %.1f us, ratio %.1f\n",
	       t_lookup.cpu * 1e6, t_lookup.wall * 1e6, LOOKUP_BUDGET_S * 1e6, t_byid.cpu * 1e6,
	       t_lookup.cpu / t_byid.cpu);
	fails += t_lookup.cpu > LOOKUP_BUDGET_S;
	free(list);
	store_close(st);

	/* 3. listing 10 000 motors */
	gen_json(gen, LIST_MOTORS, 0, 0);
	if (store_open(db2, &st, &err) < 0 || store_import(st, gen, NULL, &r, &err) < 0)
		die("list database", &err);
	t0 = clk_now();
	if (store_list_motors(st, NULL, &list, &n, &err) < 0)
		die("list", &err);
	t_list = clk_since(t0, 1);
	{
		/* baseline: copying the same records in memory and reading each */
		double tb = cpu_s();
		struct store_motor *copy = malloc(n * sizeof *copy);
		volatile size_t sum = 0;
		memcpy(copy, list, n * sizeof *copy);
		for (size_t i = 0; i < n; i++)
			sum += strlen(copy[i].designation) + strlen(copy[i].manufacturer);
		tb = cpu_s() - tb;
		printf("list %zu motors: %.4f s (%.4f s wall), budget %.1f s; memcpy of the result "
		       "%.5f s, ratio %.0f\n",
		       n, t_list.cpu, t_list.wall, LIST_BUDGET_S, tb,
		       t_list.cpu / (tb > 0 ? tb : 1e-9));
		free(copy);
	}
	fails += t_list.cpu > LIST_BUDGET_S || n != LIST_MOTORS;
	free(list);
	store_close(st);

	unlink(gen);
	{
		char cmd[600];
		snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
		if (system(cmd) != 0)
			fprintf(stderr, "bench_store: could not remove %s\n", tmpdir);
	}
	if (fails)
		printf("bench_store: %d budget(s) exceeded\n", fails);
	return fails ? 1 : 0;
}
