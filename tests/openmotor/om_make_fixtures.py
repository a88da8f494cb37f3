#!/usr/bin/python3
"""om_make_fixtures.py - regenerates fixtures/openmotor/ with openMotor 0.5:
a burn-rate campaign (one propellant, one BATES grain set, four throats) as
logger CSVs, a clean absolute-pressure firing, openMotor's own .ric and .eng
of the middle motor, and manifest.json describing every file.

usage: om_make_fixtures.py [--force] [OUTDIR]   (default: fixtures/openmotor)
"""

import argparse
import json
import os
import sys

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402
import om_eng
import om_fire
import om_ric_sim
import om_write_ric

# openMotor's built-in 'Nakka - KNSU' (uilib/defaults.py KNSU_PROPS), one tab.
PROPELLANT = {'name': 'Nakka - KNSU', 'a': 0.00010073115141607291, 'n': 0.319,
              'density': 1800.0, 't': 1720.0, 'm': 41.98, 'k': 1.133,
              'p_min_pa': 0.0, 'p_max_pa': 10342500.0}
# Two near-neutral BATES grains (L ~ (3 OD + core) / 2) of a 54 mm motor.
GRAIN = 'bates:44,18,72,2'
EXIT_MM = 22.0
THROATS_MM = (8.0, 9.0, 10.0, 11.0)
REFERENCE_THROAT_MM = 9.0
RATE_HZ = 1000.0
# A load cell and a 1000 psi transducer of a hobby stand, roughly.
NOISE_THRUST_N = 1.0
NOISE_PRESSURE_PA = 10000.0

FIRING_KEYS = ('total_impulse_ns', 'burn_time_s', 'average_thrust_n', 'peak_thrust_n',
               'peak_pressure_pa', 'average_pressure_pa', 'initial_pressure_pa',
               'kn_initial', 'kn_peak', 'port_throat_ratio', 'pressure_impulse_pa_s',
               'cstar_from_trace_mps', 'thrust_coefficient_from_trace',
               'thrust_coefficient_adjusted', 'isp_s', 'designation', 'alerts')


def motor_argv(throat_mm):
    p = PROPELLANT
    return ['--a', repr(p['a']), '--n', repr(p['n']), '--density', repr(p['density']),
            '--t', repr(p['t']), '--m', repr(p['m']), '--k', repr(p['k']),
            '--p-min-pa', repr(p['p_min_pa']), '--p-max-pa', repr(p['p_max_pa']),
            '--propellant-name', p['name'], '--grain', GRAIN,
            '--throat-mm', repr(throat_mm), '--exit-mm', repr(EXIT_MM)]


def firing(outdir, name, throat_mm, pressure, noise, seed, force):
    path = os.path.join(outdir, name)
    argv = ['-o', path, '--rate-hz', repr(RATE_HZ), '--pressure', pressure,
            '--seed', str(seed)] + motor_argv(throat_mm)
    if noise:
        argv += ['--noise-thrust-n', repr(NOISE_THRUST_N),
                 '--noise-pressure-pa', repr(NOISE_PRESSURE_PA)]
    if force:
        argv.append('--force')
    out = om_fire.fire(om_fire.parse_args(argv))
    entry = {'file': name, 'throat_mm': throat_mm, 'exit_mm': EXIT_MM, 'grain': GRAIN,
             'propellant_mass_kg': out['propellant_mass_kg'],
             'a': PROPELLANT['a'], 'n': PROPELLANT['n'], 'density_kg_m3': PROPELLANT['density'],
             'rate_hz': RATE_HZ, 'rows': out['csv_rows'], 'pressure': pressure,
             'ambient_pa': out['ambient_pa'], 'ignition_s': out['csv_ignition_s'],
             'burnout_s': out['csv_burnout_s'],
             'noise_thrust_n': out['noise_thrust_n'],
             'noise_pressure_pa': out['noise_pressure_pa'], 'seed': seed}
    entry['openmotor'] = {key: out[key] for key in FIRING_KEYS}
    return entry, out


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(prog='om_make_fixtures.py',
                                usage='om_make_fixtures.py [--force] [OUTDIR]')
    p.add_argument('outdir', nargs='?',
                   default=os.path.join(here, '..', '..', 'fixtures', 'openmotor'))
    p.add_argument('--force', action='store_true', help='replace existing files')
    args = p.parse_args(argv)
    if not os.path.isdir(args.outdir):
        p.error('%s is not a directory' % args.outdir)
    firings = []
    try:
        for seed, throat in enumerate(THROATS_MM, start=1):
            entry, _ = firing(args.outdir, 'knsu_t%02d_gauge.csv' % throat, throat,
                                  'gauge', True, seed, args.force)
            firings.append(entry)
        entry, clean = firing(args.outdir, 'knsu_t%02d_clean.csv' % REFERENCE_THROAT_MM,
                              REFERENCE_THROAT_MM, 'absolute', False, 0, args.force)
        firings.append(entry)
        ric = os.path.join(args.outdir, 'example.ric')
        wargv = ['-o', ric] + motor_argv(REFERENCE_THROAT_MM) + (['--force'] if args.force else [])
        if om_write_ric.main(wargv) != 0:
            return 1
        ric_sim = om_ric_sim.simulate_file(ric, strict=True)
        eng = os.path.join(args.outdir, 'example.eng')
        eargv = ['-o', eng, '--ric', ric] + (['--force'] if args.force else [])
        eng_out = om_eng.export(om_eng.parse_args(eargv))
    except omlib.InputError as exc:
        omlib.die(str(exc), 2)
    grain = omlib.grain_spec(GRAIN)
    manifest = {
        'description': 'Static fires simulated by openMotor 0.5 (its quasi-steady model: no '
                       'ignition transient, abrupt burnout) of one propellant through four '
                       'throats, written as a logger would: time_s,thrust_n,chamber_pa at a '
                       'uniform rate, quiet before ignition and after burnout.',
        'generator': 'tests/openmotor/om_make_fixtures.py (see tests/openmotor/README.md)',
        'openmotor': '0.5.0 (Debian package openmotor 0.5.0-2), timestep %g s'
                     % clean['timestep_s'],
        'propellant': {'name': PROPELLANT['name'], 'a': PROPELLANT['a'], 'n': PROPELLANT['n'],
                       'units': 'r = a P^n, r in m/s, P absolute in Pa',
                       'density_kg_m3': PROPELLANT['density'], 't_k': PROPELLANT['t'],
                       'm_g_mol': PROPELLANT['m'], 'k': PROPELLANT['k'],
                       'pressure_range_pa': [PROPELLANT['p_min_pa'], PROPELLANT['p_max_pa']],
                       'cstar_ideal_mps': clean['cstar_ideal_mps']},
        'grain': {'spec': GRAIN, 'od_mm': grain['od_m'] * 1000, 'core_mm': grain['core_m'] * 1000,
                  'length_mm': grain['length_m'] * 1000, 'count': grain['count'],
                  'inhibited': grain['inhibited'],
                  'web_mm': (grain['od_m'] - grain['core_m']) / 2 * 1000},
        'nozzle': {'exit_mm': EXIT_MM, 'efficiency': omlib.DEFAULT_EFFICIENCY,
                   'div_angle_deg': omlib.DEFAULT_DIV_ANGLE_DEG, 'throat_length_mm': 0.0,
                   'thrust_coefficient_factors': clean['thrust_coefficient_factors']},
        'firings': firings,
        'ric': {'file': 'example.ric', 'throat_mm': REFERENCE_THROAT_MM, 'om_ric_sim': ric_sim},
        'eng': {'file': 'example.eng', 'from': 'example.ric', 'header': eng_out['header'],
                'points': eng_out['points'], 'total_impulse_ns': eng_out['total_impulse_ns'],
                'burn_time_s': eng_out['burn_time_s'],
                'same_motor_as': 'knsu_t%02d_clean.csv' % REFERENCE_THROAT_MM},
    }
    path = os.path.join(args.outdir, 'manifest.json')

    def write(tmp):
        with open(tmp, 'w') as out:
            json.dump(manifest, out, indent=1)
            out.write('\n')
    try:
        omlib.write_atomic(path, write, args.force)
    except omlib.InputError as exc:
        omlib.die(str(exc), 2)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
