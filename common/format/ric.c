/*
 * ric.c - the openMotor 0.5 motor file writer (common/format/ric.h). The
 * layout is openMotor's own (uilib.fileIO.saveFile: block style, keys
 * sorted), so that the fixture motor comes out byte for byte as
 * fixtures/openmotor/example.ric.
 */
#include "common/format/ric.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/outfile.h"
#include "common/util.h"

int ric_float(double x, char *buf, size_t size)
{
	char tmp[48], *e;
	int digits;

	if (!isfinite(x) || size < 32)
		return -1;
	/* the shortest %g text that reads back as x: Python's repr() does the same */
	for (digits = 1; digits <= 17; digits++) {
		snprintf(tmp, sizeof(tmp), "%.*g", digits, x);
		if (strtod(tmp, NULL) == x)
			break;
	}
	/* repr() writes fixed notation from 1e-4 to 1e16, as %g does below its precision */
	{
		double ax = fabs(x);
		if (ax != 0 && ax >= 1e-4 && ax < 1e16 && strchr(tmp, 'e'))
			snprintf(tmp, sizeof(tmp), "%.*f", (int)fmax(0, digits - 1 - floor(log10(ax))), x);
	}
	e = strchr(tmp, 'e');
	if (e && !memchr(tmp, '.', (size_t)(e - tmp)))
		snprintf(buf, size, "%.*s.0%s", (int)(e - tmp), tmp, e);	/* 1e-05 -> 1.0e-05 */
	else if (!e && !strchr(tmp, '.'))
		snprintf(buf, size, "%s.0", tmp);				/* 1800 -> 1800.0 */
	else
		snprintf(buf, size, "%s", tmp);
	return 0;
}

/* openMotor's bounds of each value it reads (motorlib 0.5.0 properties). */
struct bound {
	const char *field;
	double v, lo, hi;
};

static int check_bounds(const struct ric_motor *m, struct ad_error *err)
{
	const struct bound b[] = {
		{ "propellant.density", m->density_kg_m3, 1, 10000 },
		{ "propellant.tabs[0].a", m->a, 1e-8, 2 },
		{ "propellant.tabs[0].n", m->n, -0.99, 0.99 },
		{ "propellant.tabs[0].minPressure", m->p_min_pa, 0, 7e7 },
		{ "propellant.tabs[0].maxPressure", m->p_max_pa, 0, 7e7 },
		{ "propellant.tabs[0].t", m->temperature_k, 1, 10000 },
		{ "propellant.tabs[0].m", m->molar_mass_g_mol, 1e-6, 100 },
		{ "propellant.tabs[0].k", m->gamma, 1 + 1e-6, 10 },
		{ "nozzle.throat", m->throat_m, 1e-6, 0.5 },
		{ "nozzle.exit", m->exit_m, 1e-6, 1 },
		{ "nozzle.efficiency", m->efficiency, 1e-6, 2 },
		{ "nozzle.divAngle", m->div_angle_deg, 0, 90 },
		{ "nozzle.convAngle", m->conv_angle_deg, 0, 90 },
		{ "nozzle.throatLength", m->throat_length_m, 0, 0.5 },
		{ "config.ambPressure", m->ambient_pa, 1e-4, 102000 },
		{ "config.timestep", m->timestep_s, 1e-4, 0.1 },
		{ "grains.diameter", m->grain.od_m, 1e-6, 1 },
		{ "grains.coreDiameter", m->grain.core_m, 1e-6, 1 },
		{ "grains.length", m->grain.length_m, 1e-6, 3 },
	};

	for (size_t i = 0; i < AD_ARRAY_SIZE(b); i++)
		if (!(b[i].v >= b[i].lo && b[i].v <= b[i].hi))
			return ad_error_set(err, AD_ERR_RANGE,
					    "the .ric's %s = %g is outside openMotor's bounds %g .. %g",
					    b[i].field, b[i].v, b[i].lo, b[i].hi);
	if (!(m->p_max_pa > m->p_min_pa))
		return ad_error_set(err, AD_ERR_RANGE, "the .ric's pressure range %g .. %g Pa is empty",
				    m->p_min_pa, m->p_max_pa);
	if (!(m->exit_m >= m->throat_m))
		return ad_error_set(err, AD_ERR_RANGE, "the .ric's nozzle: an exit diameter of %g m, smaller than its throat",
				    m->exit_m);
	if (m->grain.count < 1 || m->grain.count > GRAIN_MAX_COUNT)
		return ad_error_set(err, AD_ERR_RANGE, "the .ric's grain count %d", m->grain.count);
	return 0;
}

void ric_motor_init(struct ric_motor *m)
{
	memset(m, 0, sizeof(*m));
	m->efficiency = 1.0;
	m->div_angle_deg = RIC_DIV_ANGLE_DEG;
	m->conv_angle_deg = RIC_CONV_ANGLE_DEG;
	m->ambient_pa = 101325.0;
	m->timestep_s = RIC_TIMESTEP_S;
	m->p_max_pa = RIC_MAX_PRESSURE;
}

/* A name as a YAML single-quoted scalar: printable ASCII, ' doubled. */
static int quote_name(const char *name, char *buf, size_t size, struct ad_error *err)
{
	size_t o = 0;

	if (!name[0])
		return ad_error_set(err, AD_ERR_ARG, "the .ric's propellant needs a name");
	buf[o++] = '\'';
	for (const char *c = name; *c; c++) {
		if ((unsigned char)*c < 0x20 || (unsigned char)*c > 0x7e)
			return ad_error_set(err, AD_ERR_ARG,
					    "propellant name: printable ASCII only (no control or 8-bit characters)");
		if (o + 4 >= size)
			return ad_error_set(err, AD_ERR_ARG, "propellant name too long");
		if (*c == '\'')
			buf[o++] = '\'';
		buf[o++] = *c;
	}
	buf[o++] = '\'';
	buf[o] = '\0';
	return 0;
}

static const char *inhibited_word(enum grain_inhibited i)
{
	return i == GRAIN_INHIBITED_BOTH ? "Both" : i == GRAIN_INHIBITED_ONE ? "Top" : "Neither";
}

/* The document, as saveFile writes it. */
static int write_body(FILE *f, const struct ric_motor *m, const char *qname)
{
	char v[24][48];
	const double nums[] = {
		m->ambient_pa, RIC_BURNOUT_THRUST_THRES, RIC_BURNOUT_WEB_THRES, RIC_MAX_MASS_FLUX,
		RIC_MAX_PRESSURE, RIC_MIN_PORT_THROAT, m->timestep_s,		/* 0 .. 6 */
		m->grain.core_m, m->grain.od_m, m->grain.length_m,		/* 7 .. 9 */
		m->conv_angle_deg, m->div_angle_deg, m->efficiency, 0.0, m->exit_m, 0.0,
		m->throat_m, m->throat_length_m,				/* 10 .. 17 */
		m->density_kg_m3, m->a, m->gamma, m->molar_mass_g_mol, m->p_max_pa,
		m->p_min_pa,							/* 18 .. 23 */
	};

	for (size_t i = 0; i < AD_ARRAY_SIZE(nums); i++)
		if (ric_float(nums[i], v[i], sizeof(v[i])) != 0)
			return -1;
	fprintf(f, "data:\n  config:\n    ambPressure: %s\n    burnoutThrustThres: %s\n"
		   "    burnoutWebThres: %s\n    mapDim: %d\n    maxMassFlux: %s\n"
		   "    maxPressure: %s\n    minPortThroat: %s\n    timestep: %s\n  grains:\n",
		v[0], v[1], v[2], RIC_MAP_DIM, v[3], v[4], v[5], v[6]);
	for (int g = 0; g < m->grain.count; g++)
		fprintf(f, "  - properties:\n      coreDiameter: %s\n      diameter: %s\n"
			   "      inhibitedEnds: %s\n      length: %s\n    type: BATES\n",
			v[7], v[8], inhibited_word(m->grain.inhibited), v[9]);
	fprintf(f, "  nozzle:\n    convAngle: %s\n    divAngle: %s\n    efficiency: %s\n"
		   "    erosionCoeff: %s\n    exit: %s\n    slagCoeff: %s\n    throat: %s\n"
		   "    throatLength: %s\n",
		v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17]);
	{
		char n[48], t[48];
		if (ric_float(m->n, n, sizeof(n)) || ric_float(m->temperature_k, t, sizeof(t)))
			return -1;
		fprintf(f, "  propellant:\n    density: %s\n    name: %s\n    tabs:\n    - a: %s\n"
			   "      k: %s\n      m: %s\n      maxPressure: %s\n      minPressure: %s\n"
			   "      n: %s\n      t: %s\n",
			v[18], qname, v[19], v[20], v[21], v[22], v[23], n, t);
	}
	fputs("type: !!python/object/apply:builtins.getattr\n"
	      "- !!python/name:uilib.fileIO.fileTypes ''\n- MOTOR\n"
	      "version: !!python/tuple\n- 0\n- 5\n- 0\n", f);
	return ferror(f) ? -1 : 0;
}

int ric_write(const char *path, const struct ric_motor *m, const struct ad_out_opts *opts,
	      struct ad_error *err)
{
	char qname[300];
	struct ad_out o;
	int rc;

	if ((rc = check_bounds(m, err)) < 0 || (rc = quote_name(m->propellant_name, qname,
								sizeof(qname), err)) < 0)
		return rc;
	/* a temporary file beside path, renamed onto it (common/outfile.h) */
	if ((rc = ad_out_open(&o, path, opts, err)) < 0)
		return rc;
	if (write_body(o.fp, m, qname) != 0) {
		ad_out_abort(&o);
		return ad_error_set(err, AD_ERR_IO, "%s: write failed", path);
	}
	return ad_out_commit(&o, err);
}
