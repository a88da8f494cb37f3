#!/usr/bin/python3
"""om_write_ric.py - writes an openMotor 0.5 motor file (.ric) of a BATES
motor with openMotor's own writer (uilib.fileIO.saveFile of
Motor.getDict()), from the same motor options as om_fire.py.

usage: om_write_ric.py -o OUT.ric (motor options) [--force]
"""

import argparse
import sys

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402


def main(argv):
    p = argparse.ArgumentParser(prog='om_write_ric.py',
                                usage='om_write_ric.py -o OUT.ric (motor options) [--force]',
                                description="Writes a .ric with openMotor's own saveFile.")
    p.add_argument('-o', '--output', required=True, metavar='OUT.ric')
    p.add_argument('--force', action='store_true', help='replace OUT.ric if it exists')
    omlib.add_motor_args(p)
    args = p.parse_args(argv)
    omlib.check_motor_args(p, args)
    motormod, defaults = omlib.import_openmotor(with_uilib=True)
    fileio = sys.modules['uilib.fileIO']
    try:
        data = omlib.motor_dict(args, defaults)
        motor = omlib.build_motor(motormod, data)
        problems = omlib.field_problems(data, motor)
        if problems:
            raise omlib.InputError('openMotor did not take: ' + '; '.join(problems))
        # The same checks openMotor runs before a simulation (geometry, tabs).
        omlib.simulate(motor)

        def write(tmp):
            with omlib.quiet_stdout():
                fileio.saveFile(tmp, motor.getDict(), fileio.fileTypes.MOTOR)
        omlib.write_atomic(args.output, write, args.force)
    except omlib.InputError as exc:
        omlib.die(str(exc), 2)
    except OSError as exc:
        omlib.die('%s: %s' % (args.output, exc.strerror or exc), 1)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
