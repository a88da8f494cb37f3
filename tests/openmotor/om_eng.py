#!/usr/bin/python3
"""om_eng.py - exports a motor simulated by openMotor 0.5 as a RASP .eng
with openMotor's own exporter (uilib.converters.engExporter.EngExporter,
the code behind its File > Export > ENG menu), headless.

usage: om_eng.py -o OUT.eng (motor options | --ric FILE.ric) [--designation D]
                 [--manufacturer M] [--diameter-mm D] [--length-mm L]
                 [--hardware-mass-kg KG] [--force]

Prints JSON: the header line written, the designation, and openMotor's
impulse, burn time and propellant mass of the simulation.
"""

import argparse
import json
import sys

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402

DEFAULT_MANUFACTURER = 'openMotor'


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog='om_eng.py',
        usage='om_eng.py -o OUT.eng (motor options | --ric FILE.ric) [--designation D] '
              '[--manufacturer M] [--diameter-mm D] [--length-mm L] [--hardware-mass-kg KG] '
              '[--force]',
        description="Writes openMotor's own .eng export of a simulated motor.")
    p.add_argument('-o', '--output', required=True, metavar='OUT.eng')
    p.add_argument('--designation',
                   help="the header's designation (default: what openMotor's export dialog "
                        "pre-fills, SimulationResult.getDesignation(), e.g. 'I491')")
    p.add_argument('--manufacturer', default=DEFAULT_MANUFACTURER,
                   help='the header\'s manufacturer (default %s)' % DEFAULT_MANUFACTURER)
    p.add_argument('--diameter-mm', type=omlib.positive,
                   help='motor diameter in the header (default: the grain OD)')
    p.add_argument('--length-mm', type=omlib.positive,
                   help='motor length in the header (default: the total grain length)')
    p.add_argument('--hardware-mass-kg', type=omlib.nonneg, default=0.0,
                   help='added to the propellant mass for the total mass (default 0)')
    p.add_argument('--force', action='store_true', help='replace OUT.eng if it exists')
    omlib.add_motor_args(p, ric_alternative=True)
    args = p.parse_args(argv)
    omlib.check_motor_args(p, args)
    # A blank or spaced field would shift the header's seven fields.
    for name in ('designation', 'manufacturer'):
        value = getattr(args, name)
        if value is not None and (not value.strip() or len(value.split()) != 1):
            p.error("--%s '%s' must be one word (the .eng header is split on spaces)"
                    % (name, value))
    return args


class _Manager:
    """What EngExporter needs of openMotor's application: the result."""
    def __init__(self, sim_result):
        self.simRes = sim_result


def export(args):
    motormod, defaults = omlib.import_openmotor(with_uilib=True)
    # EngExporter builds its Qt dialog in its constructor, and the dialog asks
    # the QApplication for openMotor's window icon.
    from PyQt5.QtGui import QIcon
    from PyQt5.QtWidgets import QApplication
    app = QApplication.instance() or QApplication([sys.argv[0]])
    app.icon = QIcon()
    with omlib.quiet_stdout():
        from uilib.converters.engExporter import EngExporter
    data = omlib.load_ric(args.ric) if args.ric else omlib.motor_dict(args, defaults)
    motor = omlib.build_motor(motormod, data)
    problems = omlib.field_problems(data, motor)
    if problems and not args.ric:
        raise omlib.InputError('openMotor did not take: ' + '; '.join(problems))
    result, nwarn = omlib.simulate(motor)
    full = omlib.summary(motor, result, nwarn)
    grains = motor.grains
    config = {
        'designation': args.designation or result.getDesignation(),
        'manufacturer': args.manufacturer,
        'diameter': (args.diameter_mm / 1000 if args.diameter_mm
                     else max(g.getProperty('diameter') for g in grains)),
        'length': (args.length_mm / 1000 if args.length_mm
                   else sum(g.getProperty('length') for g in grains)),
        'hardwareMass': args.hardware_mass_kg,
        'append': 'Overwrite',
    }
    exporter = EngExporter(_Manager(result))
    omlib.write_atomic(args.output, lambda tmp: exporter.doConversion(tmp, config), args.force)
    with open(args.output) as eng:
        header = eng.readline().rstrip('\n')
        points = sum(1 for line in eng if line.strip() and not line.startswith(';'))
    return {
        'eng': args.output,
        'header': header,
        'designation': config['designation'],
        'points': points,
        'total_impulse_ns': full['total_impulse_ns'],
        'burn_time_s': full['burn_time_s'],
        'average_thrust_n': full['average_thrust_n'],
        'peak_thrust_n': full['peak_thrust_n'],
        'propellant_mass_kg': full['propellant_mass_kg'],
        'full_designation': full['full_designation'],
        'field_problems': problems,
    }


def main(argv):
    args = parse_args(argv)
    try:
        out = export(args)
    except omlib.InputError as exc:
        omlib.die(str(exc), 2)
    except OSError as exc:
        omlib.die('%s: %s' % (args.output, exc.strerror or exc), 1)
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write('\n')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
