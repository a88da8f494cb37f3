#!/usr/bin/python3
"""om_fire.py - a static fire simulated by openMotor 0.5, written as the CSV
a test stand's own logger might produce (time_s,thrust_n,chamber_pa at a
uniform rate, with a quiet stretch before ignition and after burnout and
optional seeded Gaussian noise); openMotor's own figures go to stdout as JSON.

usage: om_fire.py -o OUT.csv --rate-hz HZ (motor options | --ric FILE.ric)
                  [--pressure absolute|gauge] [--pre-s S] [--post-s S]
                  [--noise-thrust-n SD] [--noise-pressure-pa SD] [--seed N] [--force]
"""

import argparse
import json
import sys

sys.dont_write_bytecode = True   # no __pycache__ in the source tree
import omlib  # noqa: E402

DEFAULT_PRE_S = 0.2
DEFAULT_POST_S = 0.3


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog='om_fire.py',
        usage='om_fire.py -o OUT.csv --rate-hz HZ (motor options | --ric FILE.ric) '
              '[--pressure absolute|gauge] [--noise-thrust-n SD] [--noise-pressure-pa SD] '
              '[--seed N] [--force]',
        description='Simulates a BATES motor with openMotor and writes the firing as a '
                    'logger CSV (time_s,thrust_n,chamber_pa); prints openMotor\'s figures '
                    'as JSON.')
    p.add_argument('-o', '--output', required=True, metavar='OUT.csv')
    p.add_argument('--rate-hz', type=omlib.positive, required=True, help='sample rate of the CSV')
    p.add_argument('--pressure', choices=('absolute', 'gauge'), default='absolute',
                   help="chamber_pa as absolute pressure (openMotor's own) or gauge "
                        "(absolute - ambient); default absolute")
    p.add_argument('--pre-s', type=omlib.nonneg, default=DEFAULT_PRE_S,
                   help='recording before ignition (default %g s)' % DEFAULT_PRE_S)
    p.add_argument('--post-s', type=omlib.nonneg, default=DEFAULT_POST_S,
                   help='recording after burnout (default %g s)' % DEFAULT_POST_S)
    p.add_argument('--noise-thrust-n', type=omlib.nonneg, default=0.0, metavar='SD')
    p.add_argument('--noise-pressure-pa', type=omlib.nonneg, default=0.0, metavar='SD')
    p.add_argument('--seed', type=int, default=1, help='noise seed (default 1)')
    p.add_argument('--force', action='store_true', help='replace OUT.csv if it exists')
    omlib.add_motor_args(p, ric_alternative=True)
    args = p.parse_args(argv)
    omlib.check_motor_args(p, args)
    return args


def resample(result, args, ambient_pa):
    """The firing on a uniform grid: t = k / rate, ignition (openMotor's t = 0)
    at pre_s, linear interpolation between openMotor's samples. Outside the
    burn the thrust is 0 and the chamber at ambient; inside, the absolute
    pressure is floored at ambient (openMotor's last sample is the burnout
    step with P = 0, which a real chamber never reads)."""
    import numpy as np
    t_om = np.array(result.channels['time'].getData())
    f_om = np.array(result.channels['force'].getData())
    p_om = np.array(result.channels['pressure'].getData())
    duration = args.pre_s + t_om[-1] + args.post_s
    count = int(round(duration * args.rate_hz)) + 1
    t = np.arange(count) / args.rate_hz
    tr = t - args.pre_s
    inside = (tr >= 0) & (tr <= t_om[-1])
    force = np.where(inside, np.interp(tr, t_om, f_om), 0.0)
    pres = np.where(inside, np.maximum(np.interp(tr, t_om, p_om), ambient_pa), ambient_pa)
    if args.pressure == 'gauge':
        pres = pres - ambient_pa
    rng = np.random.default_rng(args.seed)
    if args.noise_thrust_n > 0:
        force = force + rng.normal(0.0, args.noise_thrust_n, count)
    if args.noise_pressure_pa > 0:
        pres = pres + rng.normal(0.0, args.noise_pressure_pa, count)
    return t, force, pres


def write_csv(path, t, force, pres, replace):
    """Six decimals of time, 4 of thrust (0.1 mN), 1 of pressure (0.1 Pa)."""
    lines = ['time_s,thrust_n,chamber_pa']
    lines += ['%.6f,%.4f,%.1f' % row for row in zip(t, force, pres)]
    text = '\n'.join(lines) + '\n'

    def write(tmp):
        with open(tmp, 'w') as out:
            out.write(text)
    omlib.write_atomic(path, write, replace)


def fire(args):
    """Simulates, writes the CSV and returns the JSON summary (a dict)."""
    motormod, defaults = omlib.import_openmotor(with_uilib=bool(args.ric))
    if args.ric:
        data = omlib.load_ric(args.ric)
    else:
        data = omlib.motor_dict(args, defaults)
    motor = omlib.build_motor(motormod, data)
    problems = omlib.field_problems(data, motor)
    if problems and not args.ric:
        raise omlib.InputError('openMotor did not take: ' + '; '.join(problems))
    result, nwarn = omlib.simulate(motor)
    ambient_pa = motor.config.getProperty('ambPressure')
    t, force, pres = resample(result, args, ambient_pa)
    write_csv(args.output, t, force, pres, args.force)
    out = omlib.summary(motor, result, nwarn)
    out.update({
        'csv': args.output,
        'csv_rows': len(t),
        'csv_rate_hz': args.rate_hz,
        'csv_pressure': args.pressure,
        'csv_ignition_s': args.pre_s,
        'csv_burnout_s': args.pre_s + result.getBurnTime(),
        'noise_thrust_n': args.noise_thrust_n,
        'noise_pressure_pa': args.noise_pressure_pa,
        'seed': args.seed,
        'field_problems': problems,
    })
    return out


def main(argv):
    args = parse_args(argv)
    try:
        out = fire(args)
    except omlib.InputError as exc:
        omlib.die(str(exc), 2)
    except OSError as exc:
        omlib.die('%s: %s' % (args.output, exc.strerror or exc), 1)
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write('\n')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
