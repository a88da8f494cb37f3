#!/usr/bin/python3
"""om_ric_sim.py - loads an openMotor motor file (.ric) with openMotor's own
loader (uilib.fileIO.loadFile) and simulates it; prints JSON
{total_impulse_ns, burn_time_s, peak_pressure_pa, average_pressure_pa,
propellant_mass_kg, peak_kn, ...}.

usage: om_ric_sim.py [--strict] FILE.ric

"field_problems" lists what openMotor silently did not take from the file
(unknown keys, missing keys, values outside a property's range: openMotor
then keeps the property's minimum or old value). --strict makes any such
problem an error (exit 2), which is what a test of a .ric writer wants.
Exit status: 0 ok, 1 openMotor missing, 2 bad file or refused motor.
"""

import argparse
import json
import sys

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402


def simulate_file(path, strict):
    """Loads and simulates path; returns the JSON dict. Raises omlib.InputError."""
    motormod, _ = omlib.import_openmotor(with_uilib=True)
    data = omlib.load_ric(path)
    if not isinstance(data, dict):
        raise omlib.InputError('%s: data is not a mapping' % path)
    motor = omlib.build_motor(motormod, data)
    problems = omlib.field_problems(data, motor)
    if problems and strict:
        raise omlib.InputError('openMotor did not take: %s' % '; '.join(problems))
    result, nwarn = omlib.simulate(motor)
    full = omlib.summary(motor, result, nwarn)
    out = {key: full[key] for key in ('total_impulse_ns', 'burn_time_s', 'peak_pressure_pa',
                                      'average_pressure_pa', 'propellant_mass_kg')}
    out['peak_kn'] = full['kn_peak']
    for key in ('kn_initial', 'average_thrust_n', 'peak_thrust_n', 'designation',
                'cstar_ideal_mps', 'timestep_s', 'alerts'):
        out[key] = full[key]
    out['field_problems'] = problems
    return out


def main(argv):
    p = argparse.ArgumentParser(prog='om_ric_sim.py', usage='om_ric_sim.py [--strict] FILE.ric',
                                description='Loads and simulates an openMotor .ric file.')
    p.add_argument('ric', metavar='FILE.ric')
    p.add_argument('--strict', action='store_true',
                   help='fail (exit 2) if openMotor ignored or refused any field')
    args = p.parse_args(argv)
    try:
        out = simulate_file(args.ric, args.strict)
    except omlib.InputError as exc:
        msg = str(exc)
        omlib.die(msg if msg.startswith(args.ric + ':') else '%s: %s' % (args.ric, msg), 2)
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write('\n')
    return 0

if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
