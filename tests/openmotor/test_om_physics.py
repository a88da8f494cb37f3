#!/usr/bin/python3
"""test_om_physics.py - checks openMotor 0.5 against the closed forms of the
quasi-steady chamber (Sutton & Biblarz, Rocket Propulsion Elements, ch. 3
and 12; R. Nakka's solid rocket theory pages) and checks the fixtures in
fixtures/openmotor/ against openMotor, printing the accuracy figures the C
analysis can expect. Lines "PASS name" / "FAIL name: why" (tests/run's
format); figures as indented "  name: ..." lines.

usage: test_om_physics.py [--fixtures DIR] [--no-regenerate] [TEST ...]
"""

import argparse
import contextlib
import csv
import io
import json
import math
import os
import sys
import tempfile

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402
import om_make_fixtures as fx

G0_MPS2 = 9.80665               # standard gravity (ISO 80000-3)
# Tolerances, each the measured figure with a margin (README.md lists both).
TOL_SAME_FORMULA = 1e-9         # openMotor vs the same closed form at the same regression
TOL_EXACT_ODE_1MS = 5e-5        # P(t) of openMotor (1 ms step) vs the exact P(t)
TOL_CSTAR = 5e-3                # A_t int P dt / m_p vs ideal c*
TOL_CF = 1e-6                   # F / (P A_t) vs the closed-form C_F with openMotor's losses
TOL_EFFICIENCY = 1e-12          # efficiency scales F only
TOL_IMPULSE_CSV = 2e-3          # impulse / int P dt of a 1 kHz CSV vs openMotor's own
TOL_A_REL = 0.03                # burn-rate law recovered from the fixtures (issue's targets)
TOL_N_ABS = 0.02
STEADY_FRACTION = 0.5           # points of the inversion: gauge P above this fraction of peak
WINDOW_FRACTION = 0.1           # burn window of a CSV: gauge P above this fraction of peak
ODE_POINTS = 200001             # quadrature points of the exact regression solution

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_FIXTURES = os.path.normpath(os.path.join(HERE, '..', '..', 'fixtures', 'openmotor'))


# ---- helpers -------------------------------------------------------------

def motor_args(throat_mm=fx.REFERENCE_THROAT_MM, extra=()):
    p = argparse.ArgumentParser()
    omlib.add_motor_args(p)
    return p.parse_args(fx.motor_argv(throat_mm) + list(extra))


def run(throat_mm=fx.REFERENCE_THROAT_MM, extra=()):
    """(motor, result) of openMotor for the fixture motor."""
    motormod, defaults = omlib.import_openmotor(with_uilib=True)
    data = omlib.motor_dict(motor_args(throat_mm, extra), defaults)
    motor = omlib.build_motor(motormod, data)
    assert not omlib.field_problems(data, motor)
    result, _ = omlib.simulate(motor)
    return motor, result


def bates_area_m2(x, grain):
    """Burning area of the grain set after regression x (reference/chamber.md,
    BATES): A_b = pi d L + e (pi/4)(D^2 - d^2) per grain."""
    e = omlib.OPEN_ENDS[omlib.INHIBITED[grain['inhibited']]]
    d = grain['core_m'] + 2 * x
    length = grain['length_m'] - e * x
    if d >= grain['od_m'] or length <= 0:
        return 0.0
    return grain['count'] * (math.pi * d * length + e * math.pi / 4 * (grain['od_m'] ** 2 - d * d))


def web_m(grain):
    e = omlib.OPEN_ENDS[omlib.INHIBITED[grain['inhibited']]]
    w = (grain['od_m'] - grain['core_m']) / 2
    return min(w, grain['length_m'] / e) if e else w


def quasi_steady_pa(kn, p, cstar):
    """P = (Kn a rho c*)^(1/(1-n)) (Sutton & Biblarz eq. 12-8 rearranged; Nakka)."""
    return (kn * p['a'] * p['density'] * cstar) ** (1 / (1 - p['n']))


def exact_solution(grain, throat_m, p, cstar):
    """The exact quasi-steady burn: t(x) = int_0^x dx' / (a P(x')^n) on a fine
    grid (trapezoid), returned as (x grid, t grid, P grid)."""
    import numpy as np
    a_t = math.pi / 4 * throat_m ** 2
    w = web_m(grain)
    x = np.linspace(0, w * (1 - 1e-9), ODE_POINTS)
    pres = np.array([quasi_steady_pa(bates_area_m2(xi, grain) / a_t, p, cstar) for xi in x])
    rate = p['a'] * pres ** p['n']
    inv = 1 / rate
    t = np.concatenate(([0.0], np.cumsum((x[1:] - x[:-1]) * (inv[1:] + inv[:-1]) / 2)))
    return x, t, pres


def exit_pressure_ratio(area_ratio, gamma):
    """p2/p1 on the supersonic branch for A_2/A_t = area_ratio (Sutton &
    Biblarz eq. 3-25), by bisection (independent of openMotor's fsolve)."""
    def at_over_a2(pr):
        return (((gamma + 1) / 2) ** (1 / (gamma - 1)) * pr ** (1 / gamma)
                * math.sqrt((gamma + 1) / (gamma - 1) * (1 - pr ** ((gamma - 1) / gamma))))
    lo, hi = 1e-12, (2 / (gamma + 1)) ** (gamma / (gamma - 1))   # 0 .. critical ratio
    for _ in range(200):
        mid = (lo + hi) / 2
        if at_over_a2(mid) < 1 / area_ratio:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def thrust_coefficient(p1, p3, area_ratio, gamma):
    """Ideal C_F (Sutton & Biblarz eq. 3-30) with the pressure term."""
    pr = exit_pressure_ratio(area_ratio, gamma)
    mom = math.sqrt(2 * gamma ** 2 / (gamma - 1) * (2 / (gamma + 1)) ** ((gamma + 1) / (gamma - 1))
                    * (1 - pr ** ((gamma - 1) / gamma)))
    return mom + (pr * p1 - p3) / p1 * area_ratio


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    assert rows[0] == ['time_s', 'thrust_n', 'chamber_pa'], '%s: header %s' % (path, rows[0])
    cols = list(zip(*[[float(v) for v in r] for r in rows[1:]]))
    return list(cols[0]), list(cols[1]), list(cols[2])


def burn_window(gauge):
    peak = max(gauge)
    idx = [i for i, v in enumerate(gauge) if v > WINDOW_FRACTION * peak]
    return idx[0], idx[-1]


def least_squares(xs, ys):
    """y = c0 + c1 x with the standard errors of c0, c1."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    c1 = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    c0 = my - c1 * mx
    s2 = sum((y - c0 - c1 * x) ** 2 for x, y in zip(xs, ys)) / (n - 2)
    return c0, c1, math.sqrt(s2 * (1 / n + mx * mx / sxx)), math.sqrt(s2 / sxx)


class Skip(Exception):
    """A test that did not run (reported as SKIP, neither PASS nor FAIL)."""


def rel(a, b):
    return (a - b) / b


# ---- tests ---------------------------------------------------------------

def test_pressure_closed_form(ctx):
    """openMotor's P and Kn at an instant are P = (Kn a rho c*)^(1/(1-n)) with
    Kn from the BATES area at openMotor's own regression, for 2, 1 and 0
    burning ends."""
    p = fx.PROPELLANT
    cstar = omlib.ideal_cstar_mps(p['t'], p['m'], p['k'])
    a_t = math.pi / 4 * (fx.REFERENCE_THROAT_MM / 1000) ** 2
    figures = []
    for ends in ('none', 'one', 'both'):
        spec = fx.GRAIN + ',inhibited=' + ends
        grain = omlib.grain_spec(spec)
        motor, result = run(extra=['--grain', spec])
        pres = result.channels['pressure'].getData()
        kn = result.channels['kn'].getData()
        reg = result.channels['regression'].getData()
        worst_p = worst_kn = 0.0
        for frac in (0.0, 0.05, 0.25, 0.5, 0.75, 0.95):
            i = int(frac * (len(pres) - 2))
            kn_cf = bates_area_m2(reg[i][0], grain) / a_t
            worst_kn = max(worst_kn, abs(rel(kn[i], kn_cf)))
            worst_p = max(worst_p, abs(rel(pres[i], quasi_steady_pa(kn_cf, p, cstar))))
        assert worst_p < TOL_SAME_FORMULA and worst_kn < TOL_SAME_FORMULA, (ends, worst_p, worst_kn)
        figures.append('inhibited=%s: max |dP/P| %.2e, max |dKn/Kn| %.2e at 0..95 %% of the burn '
                       '(Kn %.1f..%.1f)' % (ends, worst_p, worst_kn, kn[0], max(kn)))
    return figures


def _vs_exact(timestep_s):
    import numpy as np
    motor, result = run(extra=['--timestep-s', repr(timestep_s)])
    p, grain = fx.PROPELLANT, omlib.grain_spec(fx.GRAIN)
    cstar = omlib.ideal_cstar_mps(p['t'], p['m'], p['k'])
    x, t, pres = exact_solution(grain, fx.REFERENCE_THROAT_MM / 1000, p, cstar)
    t_om = np.array(result.channels['time'].getData())
    p_om = np.array(result.channels['pressure'].getData())
    inside = (t_om >= 0.05 * t[-1]) & (t_om <= 0.95 * t[-1])
    p_exact = np.interp(t_om[inside], t, pres)
    worst = float(np.max(np.abs(p_om[inside] / p_exact - 1)))
    # openMotor ends a grain when its web left falls to burnoutWebThres.
    thres = motor.config.getProperty('burnoutWebThres')
    t_thres = float(np.interp(web_m(grain) - thres, x, t))
    return worst, result, float(t[-1]), t_thres


def test_pressure_vs_exact_solution(ctx):
    """openMotor's explicit time step against the exact regression x(t)."""
    worst, res, t_web, t_thres = _vs_exact(omlib.DEFAULT_TIMESTEP_S)
    worst30, res30, _, _ = _vs_exact(0.03)
    tb, tb30 = res.getBurnTime(), res30.getBurnTime()
    d_imp30 = rel(res30.getImpulse(), res.getImpulse())
    assert worst < TOL_EXACT_ODE_1MS, worst
    assert t_thres <= tb <= t_thres + 2 * omlib.DEFAULT_TIMESTEP_S, (tb, t_thres)
    return ['timestep 1 ms: max |dP/P| %.2e over 5..95 %% of the burn' % worst,
            'burn time %.4f s; exact: whole web %.4f s, web less openMotor\'s burnout '
            'threshold %.4f s' % (tb, t_web, t_thres),
            'timestep 30 ms (openMotor\'s default): max |dP/P| %.2e; burn time %.3f s; '
            'impulse %+.3f %% of the 1 ms run' % (worst30, tb30, 100 * d_imp30)]


def test_cstar_from_trace(ctx):
    """c* = A_t int P dt / m_p of openMotor's trace vs the ideal c* (Sutton
    eq. 3-32); openMotor's nozzle efficiency does not enter c*."""
    figures = []
    for throat in fx.THROATS_MM:
        motor, result = run(throat)
        s = omlib.summary(motor, result, 0)
        d_trap = rel(s['cstar_from_trace_mps'], s['cstar_ideal_mps'])
        d_left = rel(s['cstar_from_left_sum_mps'], s['cstar_ideal_mps'])
        assert abs(d_trap) < TOL_CSTAR and abs(d_left) < TOL_CSTAR, (throat, d_trap, d_left)
        assert s['cstar_openmotor_mps'] == s['cstar_ideal_mps'] or \
            abs(rel(s['cstar_openmotor_mps'], s['cstar_ideal_mps'])) < 1e-12
        figures.append('throat %g mm: c* trapezoid %+.3f %%, left sum %+.3f %% of ideal %.2f m/s'
                       % (throat, 100 * d_trap, 100 * d_left, s['cstar_ideal_mps']))
    return figures


def test_efficiency_scales_thrust_only(ctx):
    _, r1 = run()
    _, r2 = run(extra=['--efficiency', '0.85'])
    p1, p2 = r1.channels['pressure'].getData(), r2.channels['pressure'].getData()
    assert p1 == p2, 'pressure trace changed with the efficiency'
    ratio = r2.getImpulse() / r1.getImpulse()
    assert abs(ratio - 0.85) < TOL_EFFICIENCY, ratio
    return ['efficiency 0.85: same pressure trace, impulse ratio %.12f' % ratio]


def test_thrust_coefficient_closed_form(ctx):
    """F / (P A_t) at an instant = efficiency * (1 + cos a)/2 * throat loss *
    (0.99 C_F,ideal + 0.01), C_F,ideal from eq. 3-30 with p2 from eq. 3-25."""
    motor, result = run()
    p = fx.PROPELLANT
    throat_m, exit_m = fx.REFERENCE_THROAT_MM / 1000, fx.EXIT_MM / 1000
    a_t = math.pi / 4 * throat_m ** 2
    eps = (exit_m / throat_m) ** 2
    losses = (omlib.DEFAULT_EFFICIENCY * (1 + math.cos(math.radians(omlib.DEFAULT_DIV_ANGLE_DEG))) / 2
              * 0.99)   # throat loss 0.99 - 0.0333 L/D with L = 0
    pres, force = result.channels['pressure'].getData(), result.channels['force'].getData()
    worst = 0.0
    for frac in (0.05, 0.25, 0.5, 0.75, 0.95):
        i = max(1, int(frac * (len(pres) - 2)))
        cf = losses * (0.99 * thrust_coefficient(pres[i], omlib.DEFAULT_AMBIENT_PA, eps, p['k'])
                       + 0.01)
        worst = max(worst, abs(rel(force[i] / (pres[i] * a_t), cf)))
    assert worst < TOL_CF, worst
    s = omlib.summary(motor, result, 0)
    d_whole = rel(s['thrust_coefficient_from_trace'], s['thrust_coefficient_adjusted'])
    return ['max |dC_F/C_F| %.2e at 5..95 %% of the burn' % worst,
            'whole firing: int F dt / (A_t int P dt) = %.5f, openMotor\'s C_F at the average '
            'pressure %.5f (%+.3f %%)' % (s['thrust_coefficient_from_trace'],
                                          s['thrust_coefficient_adjusted'], 100 * d_whole)]


def test_fixture_csv_vs_openmotor(ctx):
    """What the 1 kHz CSV keeps of openMotor's own figures (clean firing)."""
    man = ctx['manifest']
    entry = [f for f in man['firings'] if f['pressure'] == 'absolute'][0]
    t, force, pres = read_csv(os.path.join(ctx['fixtures'], entry['file']))
    om = entry['openmotor']
    amb = entry['ambient_pa']
    i0, i1 = burn_window([v - amb for v in pres])
    imp = omlib.trapezoid(t, force)
    pint = omlib.trapezoid(t[i0:i1 + 1], pres[i0:i1 + 1])
    d_imp, d_p = rel(imp, om['total_impulse_ns']), rel(pint, om['pressure_impulse_pa_s'])
    assert abs(d_imp) < TOL_IMPULSE_CSV and abs(d_p) < TOL_IMPULSE_CSV, (d_imp, d_p)
    a_t = math.pi / 4 * (entry['throat_mm'] / 1000) ** 2
    cstar = a_t * pint / entry['propellant_mass_kg']
    d_c = rel(cstar, man['propellant']['cstar_ideal_mps'])
    assert abs(d_c) < TOL_CSTAR, d_c
    assert abs(t[i0] - entry['ignition_s']) < 1.5 / entry['rate_hz'], (t[i0], entry['ignition_s'])
    return ['%s: impulse (trapezoid) %+.3f %%, int P dt over the window %+.3f %% of openMotor\'s;'
            ' c* %+.3f %% of ideal' % (entry['file'], 100 * d_imp, 100 * d_p, 100 * d_c)]


def test_burn_rate_recovered_from_fixtures(ctx):
    """The mass-flow method of reference/chamber.md on the campaign CSVs
    recovers openMotor's a and n (a Python sketch of what the C code will do)."""
    man = ctx['manifest']
    grain = omlib.grain_spec(man['grain']['spec'])
    rho = man['propellant']['density_kg_m3']
    lnp, lnr, lnpg, single = [], [], [], []
    figures = []
    for entry in man['firings']:
        if entry['pressure'] != 'gauge':
            continue
        t, _, gauge = read_csv(os.path.join(ctx['fixtures'], entry['file']))
        amb = entry['ambient_pa']
        i0, i1 = burn_window(gauge)
        pabs = [g + amb for g in gauge]
        a_t = math.pi / 4 * (entry['throat_mm'] / 1000) ** 2
        cstar = a_t * omlib.trapezoid(t[i0:i1 + 1], pabs[i0:i1 + 1]) / entry['propellant_mass_kg']
        peak = max(gauge)
        x = 0.0
        for i in range(i0, i1):
            rate = pabs[i] * a_t / cstar / (rho * bates_area_m2(x, grain))
            if gauge[i] > STEADY_FRACTION * peak:
                lnp.append(math.log(pabs[i]))
                lnpg.append(math.log(gauge[i]))
                lnr.append(math.log(rate))
            x += rate * (t[i + 1] - t[i])
        t_web = t[i1] - t[i0]
        p_mean = sum(pabs[i0:i1 + 1]) / (i1 - i0 + 1)
        single.append((math.log(p_mean), math.log(web_m(grain) / t_web)))
        figures.append('%s: c* %.2f m/s (%+.2f %% of ideal), regressed %.3f of the web'
                       % (entry['file'], cstar, 100 * rel(cstar, man['propellant']['cstar_ideal_mps']),
                          x / web_m(grain)))
    c0, n_fit, se0, se_n = least_squares(lnp, lnr)
    a_true, n_true = man['propellant']['a'], man['propellant']['n']
    p_mid = math.exp((min(lnp) + max(lnp)) / 2)
    r_fit, r_true = math.exp(c0) * p_mid ** n_fit, a_true * p_mid ** n_true
    d_r = rel(r_fit, r_true)
    _, n_gauge, _, _ = least_squares(lnpg, lnr)
    s0, s_n, _, _ = least_squares([s[0] for s in single], [s[1] for s in single])
    d_rs = rel(math.exp(s0) * p_mid ** s_n, r_true)
    assert abs(d_r) < TOL_A_REL and abs(n_fit - n_true) < TOL_N_ABS, (d_r, n_fit)
    figures += ['mass-flow fit over %d points, P %.2f..%.2f MPa: n = %.4f +- %.4f (true %.3f), '
                'a = %.4e (true %.4e), r at %.2f MPa %+.3f %% of true'
                % (len(lnp), math.exp(min(lnp)) / 1e6, math.exp(max(lnp)) / 1e6, n_fit, se_n,
                   n_true, math.exp(c0), a_true, p_mid / 1e6, 100 * d_r),
                'single-point (web / window, mean P) over the %d firings: n = %.4f, r at mid '
                '%+.2f %% of true' % (len(single), s_n, 100 * d_rs),
                'the same fit against gauge instead of absolute pressure: n = %.4f' % n_gauge]
    return figures


def test_eng_fixture(ctx):
    man = ctx['manifest']
    path = os.path.join(ctx['fixtures'], man['eng']['file'])
    with open(path) as f:
        lines = f.read().split('\n')
    header = lines[0].split()
    assert len(header) == 7 and header[3] == 'P', header
    assert header[0] == man['ric']['om_ric_sim']['designation'], header[0]
    pts = [tuple(map(float, l.split())) for l in lines[1:] if l.strip() and not l.startswith(';')]
    assert pts[0] == (0.0, 0.01), pts[0]
    assert pts[-1][1] == 0.0 and lines[-3:] == [';', ';', ''], lines[-3:]
    imp = omlib.trapezoid([p[0] for p in pts], [p[1] for p in pts])
    d = rel(imp, man['eng']['total_impulse_ns'])
    assert abs(d) < TOL_IMPULSE_CSV, d
    return ['header "%s"; %d points; trapezoid impulse %+.3f %% of openMotor\'s'
            % (lines[0], len(pts), 100 * d)]


MINIMAL_RIC = """\
# hand-written: what a .ric writer must produce for openMotor 0.5
version: !!python/tuple [0, 5, 0]
type: !!python/object/apply:builtins.getattr [!!python/name:uilib.fileIO.fileTypes '', MOTOR]
data:
  nozzle: {throat: 9.0e-03, exit: 2.2e-02, efficiency: 1.0, divAngle: 15.0, convAngle: 45.0,
           throatLength: 0.0, slagCoeff: 0.0, erosionCoeff: 0.0}
  propellant:
    name: "Nakka - KNSU"
    density: 1800.0
    tabs:
    - {minPressure: 0.0, maxPressure: 1.03425e+07, a: 1.0073115141607291e-04, n: 0.319,
       t: 1720.0, m: 41.98, k: 1.133}
  grains:
  - type: BATES
    properties: {diameter: 0.044, length: 0.072, coreDiameter: 0.018, inhibitedEnds: Neither}
  - type: BATES
    properties: {diameter: 0.044, length: 0.072, coreDiameter: 0.018, inhibitedEnds: Neither}
  config: {maxPressure: 1.03425e+07, maxMassFlux: 1406.4697609001405, minPortThroat: 2.0,
           burnoutWebThres: 2.5400050800101604e-05, burnoutThrustThres: 0.1, timestep: 1.0e-03,
           ambPressure: 101325.0, mapDim: 750}
"""

# (description, edit of MINIMAL_RIC, expected: 'error' or a field problem's text)
RIC_PITFALLS = (
    ('version as a list', ('!!python/tuple [0, 5, 0]', '[0, 5, 0]'), 'error'),
    ('version 0.4.0 (migrated, needs igniterPressure)', ('[0, 5, 0]', '[0, 4, 0]'), 'error'),
    ('exponent without a dot', ('timestep: 1.0e-03', 'timestep: 1e-03'), 'error'),
    ('exponent without a sign', ('exit: 2.2e-02', 'exit: 22.0e3'), 'error'),
    ('type as a plain string', ("!!python/object/apply:builtins.getattr "
                                "[!!python/name:uilib.fileIO.fileTypes '', MOTOR]", 'MOTOR'),
     'error'),
    ('a missing key', ('    density: 1800.0\n', ''), 'propellant.density: missing'),
    ('a misspelt key', ('coreDiameter: 0.018, inhibitedEnds: Neither}\n  config',
                        'coreDiam: 0.018, inhibitedEnds: Neither}\n  config'),
     'grains[1].properties.coreDiam: unknown'),
    ('a value out of range', ('efficiency: 1.0', 'efficiency: 2.5'), 'nozzle.efficiency: 2.5 refused'),
    ('an unknown inhibitedEnds', ('inhibitedEnds: Neither}\n  config', 'inhibitedEnds: none}\n  config'),
     'grains[1].properties.inhibitedEnds'),
)


def c_style_yaml(obj):
    """The data as a C writer with printf("%.17e") and double-quoted strings
    would emit it, in flow style."""
    if isinstance(obj, dict):
        return '{' + ', '.join('%s: %s' % (k, c_style_yaml(v)) for k, v in obj.items()) + '}'
    if isinstance(obj, list):
        return '[' + ', '.join(c_style_yaml(v) for v in obj) + ']'
    if isinstance(obj, (int, float)) and not isinstance(obj, bool):
        return '%.17e' % obj
    return json.dumps(obj)


def test_handwritten_ric(ctx):
    """A minimal hand-written YAML text is what saveFile writes, to openMotor;
    and the ways a hand-written writer goes wrong are caught."""
    import om_ric_sim
    fixtures = ctx['fixtures']
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, 'hand.ric')
        with open(path, 'w') as f:
            f.write(MINIMAL_RIC)
        motormod = sys.modules['motorlib.motor']
        hand = omlib.load_ric(path)
        saved = omlib.load_ric(os.path.join(fixtures, 'example.ric'))
        saved['propellant']['name'] = hand['propellant']['name']
        assert hand == saved, 'hand-written data differs from saveFile\'s'
        a = om_ric_sim.simulate_file(path, strict=True)
        b = ctx['manifest']['ric']['om_ric_sim']
        assert a['total_impulse_ns'] == b['total_impulse_ns'], (a, b)
        with open(path, 'w') as f:
            f.write("version: !!python/tuple [0, 5, 0]\n"
                    "type: !!python/object/apply:builtins.getattr "
                    "[!!python/name:uilib.fileIO.fileTypes '', MOTOR]\n"
                    "data: %s\n" % c_style_yaml(saved))
        c_style = omlib.load_ric(path)
        assert c_style == saved, 'the %.17e text differs from saveFile\'s data'
        assert not omlib.field_problems(c_style, omlib.build_motor(motormod, c_style))
        caught = []
        for what, (old, new), expect in RIC_PITFALLS:
            assert old in MINIMAL_RIC, what
            with open(path, 'w') as f:
                f.write(MINIMAL_RIC.replace(old, new, 1))
            try:
                data = omlib.load_ric(path)
                got = '; '.join(omlib.field_problems(data, omlib.build_motor(motormod, data)))
            except omlib.InputError as exc:
                got = 'error: %s' % exc
            ok = got.startswith('error') if expect == 'error' else expect in got
            assert ok, '%s: got %r' % (what, got)
            caught.append('%s -> %s' % (what, got[:90]))
    return ['hand-written minimal text == saveFile\'s data; same impulse %.4f N s'
            % a['total_impulse_ns'],
            'one flow-style line with every number as %.17e and strings double-quoted: '
            'the same data, no field problems'] + caught


def test_fixtures_reproducible(ctx):
    """om_make_fixtures.py regenerates the committed fixtures byte for byte."""
    if not ctx['regenerate']:
        raise Skip('--no-regenerate')
    with tempfile.TemporaryDirectory() as tmp:
        with contextlib.redirect_stdout(io.StringIO()):
            assert fx.main([tmp]) == 0
        names = sorted(os.listdir(tmp))
        committed = sorted(n for n in os.listdir(ctx['fixtures']) if not n.startswith('.'))
        assert names == committed, (names, committed)
        for name in names:
            with open(os.path.join(tmp, name), 'rb') as a, \
                    open(os.path.join(ctx['fixtures'], name), 'rb') as b:
                assert a.read() == b.read(), '%s differs from the committed fixture' % name
    return ['%d files identical' % len(names)]


TESTS = [v for k, v in list(globals().items()) if k.startswith('test_')]


def main(argv):
    p = argparse.ArgumentParser(prog='test_om_physics.py',
                                usage='test_om_physics.py [--fixtures DIR] [--no-regenerate] '
                                      '[TEST ...]')
    p.add_argument('--fixtures', default=DEFAULT_FIXTURES)
    p.add_argument('--no-regenerate', action='store_true')
    p.add_argument('only', nargs='*', metavar='TEST')
    args = p.parse_args(argv)
    names = [t.__name__[len('test_'):] for t in TESTS]
    unknown = [o for o in args.only if o not in names]
    if unknown:
        p.error('unknown test %s (tests: %s)' % (', '.join(unknown), ', '.join(names)))
    omlib.import_openmotor(with_uilib=True)
    manifest_path = os.path.join(args.fixtures, 'manifest.json')
    try:
        with open(manifest_path) as f:
            manifest = json.load(f)
    except (OSError, ValueError) as exc:
        omlib.die('%s: %s' % (manifest_path, exc), 2)
    ctx = {'fixtures': args.fixtures, 'manifest': manifest, 'regenerate': not args.no_regenerate}
    failed = 0
    for test in TESTS:
        name = test.__name__[len('test_'):]
        if args.only and name not in args.only:
            continue
        try:
            figures = test(ctx)
        except Skip as exc:
            print('SKIP %s: %s' % (name, exc))
            continue
        except AssertionError as exc:
            print('FAIL %s: %s' % (name, exc))
            failed += 1
            continue
        for line in figures:
            print('  %s: %s' % (name, line))
        print('PASS %s' % name)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
