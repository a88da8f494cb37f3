"""omlib.py - what the om_*.py scripts share: running openMotor 0.5's motorlib
headless (the Debian package openmotor, under /usr/bin/python3), building a
BATES motor from command-line parameters, checking that openMotor took every
value it was given, and the closed forms the scripts print beside openMotor's
own figures.

openMotor: https://github.com/reilleya/openMotor (0.5.0). Its pitfalls that
this module works around are described in tests/openmotor/README.md.
"""

import argparse
import contextlib
import io
import math
import os
import shutil
import sys
import tempfile
import warnings

# Universal gas constant, J/(kmol K) (CODATA 2018: 8.314462618 J/(mol K)).
# openMotor's motorlib/constants.py uses the same value, so a molar mass in
# g/mol (= kg/kmol) gives R in J/(kg K).
GAS_CONSTANT_J_KMOL_K = 8314.462618

# openMotor's grain ends: our count of uninhibited ends -> its enum.
# 'one' is 'Top' (the forward end); 'Bottom' burns the same way and differs
# only in where openMotor reports the mass flux.
INHIBITED = {'none': 'Neither', 'one': 'Top', 'both': 'Both'}
OPEN_ENDS = {'Neither': 2, 'Top': 1, 'Bottom': 1, 'Both': 0}

# Defaults of the nozzle losses (openMotor's new-motor defaults are all 0,
# which its own checks reject for the efficiency).
DEFAULT_EFFICIENCY = 1.0
DEFAULT_DIV_ANGLE_DEG = 15.0
DEFAULT_CONV_ANGLE_DEG = 45.0
DEFAULT_TIMESTEP_S = 0.001
DEFAULT_AMBIENT_PA = 101325.0

_headless_dir = None


class InputError(Exception):
    """A parameter or file openMotor cannot take (exit status 2)."""


def die(msg, status=2):
    """Prints 'PROG: msg' on stderr and exits (2: bad input, 1: failure)."""
    print('%s: %s' % (os.path.basename(sys.argv[0]), msg), file=sys.stderr)
    sys.exit(status)


def setup_headless():
    """Prepares the process for openMotor's modules: Qt without a display,
    and a private temporary directory for the files uilib writes on import
    (uilib/logger.py appends to $XDG_CACHE_HOME/openMotor/log/openMotor.log)
    and matplotlib's cache, so nothing is written into the user's home."""
    global _headless_dir
    if _headless_dir is not None:
        return
    os.environ.setdefault('QT_QPA_PLATFORM', 'offscreen')
    _headless_dir = tempfile.mkdtemp(prefix='aerodaq-om-')
    import atexit
    atexit.register(shutil.rmtree, _headless_dir, True)
    for var in ('XDG_CACHE_HOME', 'XDG_DATA_HOME', 'XDG_CONFIG_HOME', 'MPLCONFIGDIR'):
        os.environ[var] = _headless_dir
    os.environ.setdefault('XDG_RUNTIME_DIR', _headless_dir)


def import_openmotor(with_uilib=False):
    """Imports motorlib (and uilib, whose logger prints to stdout and replaces
    sys.excepthook with one that exits 1: both undone here). Exits 1 with a
    hint when the package is missing or the interpreter is not Debian's."""
    setup_headless()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import motorlib.motor  # noqa: F401
            import uilib.defaults  # noqa: F401
            if with_uilib:
                import uilib.fileIO  # noqa: F401
    except ImportError as exc:
        die('cannot import openMotor (%s) with %s: install the Debian package '
            'openmotor (scripts/deps.sh openmotor) and run with /usr/bin/python3'
            % (exc, sys.executable), 1)
    finally:
        sys.excepthook = sys.__excepthook__
    return sys.modules['motorlib.motor'], sys.modules['uilib.defaults']


@contextlib.contextmanager
def quiet_stdout():
    """uilib's logger prints every log line to stdout; keep stdout for JSON."""
    with contextlib.redirect_stdout(io.StringIO()):
        yield


def positive(text):
    """argparse type: a finite float > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("'%s' is not a number" % text)
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError("'%s' must be a number > 0" % text)
    return v


def nonneg(text):
    """argparse type: a finite float >= 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("'%s' is not a number" % text)
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError("'%s' must be a number >= 0" % text)
    return v


def exponent(text):
    """argparse type: a burn-rate exponent, -1 < n < 1 (P = (...)^(1/(1-n)))."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("'%s' is not a number" % text)
    if not -1 < v < 1:
        raise argparse.ArgumentTypeError("n = '%s' must lie in (-1, 1)" % text)
    return v


def grain_spec(text):
    """argparse type for --grain bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none|one|both]
    (the syntax of aerodaq's own --grain). Returns a dict in metres."""
    what = ("expected bates:OD_MM,CORE_MM,LENGTH_MM,COUNT[,inhibited=none|one|both], got '%s'"
            % text)
    if not text.startswith('bates:'):
        raise argparse.ArgumentTypeError(what)
    parts = text[len('bates:'):].split(',')
    inhibited = 'none'
    if len(parts) == 5 and parts[4].startswith('inhibited='):
        inhibited = parts.pop()[len('inhibited='):]
    if len(parts) != 4 or inhibited not in INHIBITED:
        raise argparse.ArgumentTypeError(what)
    try:
        od, core, length = (float(p) for p in parts[:3])
        count = int(parts[3])
    except ValueError:
        raise argparse.ArgumentTypeError(what)
    if not (all(math.isfinite(v) and v > 0 for v in (od, core, length)) and count >= 1):
        raise argparse.ArgumentTypeError('%s: sizes must be > 0 and COUNT >= 1' % what)
    if core >= od:
        raise argparse.ArgumentTypeError("core %g mm must be smaller than OD %g mm in '%s'"
                                         % (core, od, text))
    return {'od_m': od / 1000, 'core_m': core / 1000, 'length_m': length / 1000,
            'count': count, 'inhibited': inhibited}


def add_motor_args(parser, ric_alternative=False):
    """The motor parameters every script takes (all SI except the mm of the
    geometry, as on aerodaq's command line)."""
    g = parser.add_argument_group('propellant (one openMotor tab)')
    g.add_argument('--a', type=positive, metavar='A',
                   help="burn-rate coefficient a of r = a P^n, r in m/s, P in Pa "
                        "(openMotor's tab 'a', unit m/(s*Pa^n))")
    g.add_argument('--n', type=exponent, metavar='N', help='burn-rate exponent n')
    g.add_argument('--density', type=positive, metavar='KG_M3', help='propellant density, kg/m^3')
    g.add_argument('--t', type=positive, metavar='K', help='chamber (combustion) temperature, K')
    g.add_argument('--m', type=positive, metavar='G_MOL', help='exhaust molar mass, g/mol')
    g.add_argument('--k', type=positive, metavar='GAMMA', help='ratio of specific heats')
    g.add_argument('--p-min-pa', type=nonneg, default=0.0, metavar='PA',
                   help="the tab's lower pressure limit (default 0)")
    g.add_argument('--p-max-pa', type=positive, default=7e7, metavar='PA',
                   help="the tab's upper pressure limit (default 7e7, openMotor's largest)")
    g.add_argument('--propellant-name', default='aerodaq test propellant', metavar='NAME')
    g = parser.add_argument_group('motor')
    g.add_argument('--grain', type=grain_spec, metavar='bates:OD,CORE,LEN,COUNT[,inhibited=..]',
                   help='BATES grains, mm; inhibited ends: none (default), one, both')
    g.add_argument('--throat-mm', type=positive, metavar='D', help='nozzle throat diameter, mm')
    g.add_argument('--exit-mm', type=positive, metavar='D', help='nozzle exit diameter, mm')
    g.add_argument('--efficiency', type=positive, default=DEFAULT_EFFICIENCY,
                   help="openMotor's nozzle efficiency (a factor on C_F only; default %g)"
                        % DEFAULT_EFFICIENCY)
    g.add_argument('--div-angle-deg', type=nonneg, default=DEFAULT_DIV_ANGLE_DEG,
                   help='divergence half angle (default %g)' % DEFAULT_DIV_ANGLE_DEG)
    g.add_argument('--conv-angle-deg', type=nonneg, default=DEFAULT_CONV_ANGLE_DEG,
                   help='convergence half angle (default %g; no effect on the results)'
                        % DEFAULT_CONV_ANGLE_DEG)
    g.add_argument('--throat-length-mm', type=nonneg, default=0.0,
                   help='throat length (default 0; its loss is 0.99 - 0.0333 L/D)')
    g = parser.add_argument_group('simulation')
    g.add_argument('--timestep-s', type=positive, default=DEFAULT_TIMESTEP_S,
                   help="openMotor's time step (default %g; openMotor's own default is 0.03)"
                        % DEFAULT_TIMESTEP_S)
    g.add_argument('--ambient-pa', type=positive, default=DEFAULT_AMBIENT_PA,
                   help='ambient pressure (default %g)' % DEFAULT_AMBIENT_PA)
    if ric_alternative:
        parser.add_argument('--ric', metavar='FILE.ric',
                            help='take the motor from an openMotor file instead of the options')


REQUIRED_MOTOR = ('a', 'n', 'density', 't', 'm', 'k', 'grain', 'throat_mm', 'exit_mm')
MOTOR_OPTIONS = REQUIRED_MOTOR + ('p_min_pa', 'p_max_pa', 'propellant_name', 'efficiency',
                                  'div_angle_deg', 'conv_angle_deg', 'throat_length_mm',
                                  'timestep_s', 'ambient_pa')


def check_motor_args(parser, args):
    """Usage errors (exit 2) for missing motor options."""
    if getattr(args, 'ric', None):
        given = ['--' + name.replace('_', '-') for name in MOTOR_OPTIONS
                 if getattr(args, name) != parser.get_default(name)]
        if given:
            parser.error('--ric and %s exclude each other' % ', '.join(given))
        return
    missing = ['--' + name.replace('_', '-') for name in REQUIRED_MOTOR
               if getattr(args, name) is None]
    if missing:
        parser.error('missing %s' % ', '.join(missing))
    if args.exit_mm < args.throat_mm:
        parser.error('--exit-mm %g is smaller than --throat-mm %g' % (args.exit_mm, args.throat_mm))
    if args.p_max_pa <= args.p_min_pa:
        parser.error('--p-max-pa must exceed --p-min-pa')


def motor_dict(args, defaults):
    """openMotor's motor dictionary (Motor.getDict()'s layout) from the
    parsed options; defaults is uilib.defaults (its config preferences)."""
    config = {}
    for key, value in defaults.DEFAULT_PREFERENCES['general'].items():
        if key != 'igniterPressure':    # only kept by openMotor for migrating 0.4 files
            config[key] = value
    config['timestep'] = args.timestep_s
    config['ambPressure'] = args.ambient_pa
    g = args.grain
    grain = {'type': 'BATES',
             'properties': {'diameter': g['od_m'], 'length': g['length_m'],
                            'coreDiameter': g['core_m'],
                            'inhibitedEnds': INHIBITED[g['inhibited']]}}
    return {
        'nozzle': {'throat': args.throat_mm / 1000, 'exit': args.exit_mm / 1000,
                   'efficiency': args.efficiency, 'divAngle': args.div_angle_deg,
                   'convAngle': args.conv_angle_deg,
                   'throatLength': args.throat_length_mm / 1000,
                   'slagCoeff': 0.0, 'erosionCoeff': 0.0},
        'propellant': {'name': args.propellant_name, 'density': args.density,
                       'tabs': [{'minPressure': args.p_min_pa, 'maxPressure': args.p_max_pa,
                                 'a': args.a, 'n': args.n, 't': args.t, 'm': args.m,
                                 'k': args.k}]},
        'grains': [{'type': grain['type'], 'properties': dict(grain['properties'])}
                   for _ in range(g['count'])],
        'config': config,
    }


def _bounds(collection, key):
    prop = collection.props.get(key)
    if prop is None:
        return ''
    if hasattr(prop, 'min'):
        return ' (openMotor accepts %g..%g)' % (prop.min, prop.max)
    if hasattr(prop, 'values'):
        return ' (openMotor accepts %s)' % ', '.join(prop.values)
    return ''


def _compare(where, given, taken, collection, problems):
    """Adds to problems every key of given that openMotor dropped (unknown),
    left out (missing: openMotor then keeps its property's minimum) or
    refused (out of range: openMotor silently keeps the old value)."""
    for key in given:
        if key not in taken:
            problems.append('%s.%s: unknown to openMotor, ignored' % (where, key))
    for key, value in taken.items():
        if key not in given:
            problems.append('%s.%s: missing, openMotor uses %r' % (where, key, value))
        elif key == 'tabs':
            if not isinstance(given[key], list) or len(given[key]) != len(value):
                problems.append('%s.tabs: not a list openMotor could read' % where)
                continue
            tab_props = collection.props['tabs'].tabs
            for i, (gt, tt) in enumerate(zip(given[key], value)):
                if not isinstance(gt, dict):
                    problems.append('%s.tabs[%d]: not a mapping' % (where, i))
                    continue
                _compare('%s.tabs[%d]' % (where, i), gt, tt, tab_props[i], problems)
        else:
            g = given[key]
            same = g == value
            if isinstance(value, float) and isinstance(g, (int, float)) and not isinstance(g, bool):
                same = float(g) == value
            if not same:
                problems.append('%s.%s: %r refused, openMotor uses %r%s'
                                % (where, key, g, value, _bounds(collection, key)))


def field_problems(given, motor):
    """What openMotor silently did not take from the dictionary given
    (its PropertyCollection.setProperties ignores unknown keys and values
    outside a property's range). Empty when the motor is exactly the dict."""
    problems = []
    if not isinstance(given, dict):
        return ['data: not a mapping']
    taken = motor.getDict()
    for section, coll in (('nozzle', motor.nozzle), ('config', motor.config)):
        if not isinstance(given.get(section), dict):
            problems.append('%s: missing or not a mapping' % section)
        else:
            _compare(section, given[section], taken[section], coll, problems)
    if not isinstance(given.get('propellant'), dict):
        problems.append('propellant: missing or not a mapping')
    elif motor.propellant is not None:
        _compare('propellant', given['propellant'], taken['propellant'], motor.propellant,
                 problems)
    grains = given.get('grains')
    if not isinstance(grains, list) or len(grains) != len(motor.grains):
        problems.append('grains: missing or not a list')
    else:
        for i, (gg, grain) in enumerate(zip(grains, motor.grains)):
            props = gg.get('properties') if isinstance(gg, dict) else None
            if not isinstance(props, dict):
                problems.append('grains[%d].properties: missing' % i)
            else:
                _compare('grains[%d].properties' % i, props, taken['grains'][i]['properties'],
                         grain, problems)
    for key in given:
        if key not in taken:
            problems.append('%s: unknown to openMotor, ignored' % key)
    return problems


def build_motor(motormod, data):
    """Motor(data), turning the exceptions openMotor raises for malformed
    dictionaries (KeyError for a missing section or unknown grain type,
    TypeError/ValueError for wrong kinds) into InputError."""
    try:
        return motormod.Motor(data)
    except KeyError as exc:
        raise InputError('openMotor cannot build the motor: missing or unknown %s' % exc)
    except (TypeError, ValueError, AttributeError) as exc:
        raise InputError('openMotor cannot build the motor: %s' % exc)


def simulate(motor):
    """Runs openMotor's simulation. Returns (result, numeric_warnings): the
    RuntimeWarnings numpy/scipy raise are counted, not printed (openMotor
    solves the nozzle exit pressure with fsolve at every step, including the
    burnout step where the chamber pressure is 0 and fsolve cannot converge).
    Raises InputError with openMotor's own messages if it refuses the motor."""
    from motorlib.simResult import SimAlertLevel
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always', RuntimeWarning)
        result = motor.runSimulation()
    errors = result.getAlertsByLevel(SimAlertLevel.ERROR)
    if errors or not result.success:
        raise InputError('openMotor refuses the motor: %s'
                         % '; '.join('%s: %s' % (a.location, a.description) for a in errors))
    return result, len(caught)


def alerts(result):
    """openMotor's warnings and messages, as text."""
    return ['%s (%s)' % (a.description, a.location) for a in result.alerts]


def ideal_cstar_mps(t_k, m_g_mol, gamma):
    """c* = sqrt(gamma R T) / (gamma sqrt((2/(gamma+1))^((gamma+1)/(gamma-1))))
    (Sutton & Biblarz, Rocket Propulsion Elements, eq. 3-32), R = R_u / M."""
    r_j_kg_k = GAS_CONSTANT_J_KMOL_K / m_g_mol
    gam = (2 / (gamma + 1)) ** ((gamma + 1) / (gamma - 1))
    return math.sqrt(gamma * r_j_kg_k * t_k) / (gamma * math.sqrt(gam))


def trapezoid(t, y):
    """Integral of y over t by the trapezoid rule."""
    return sum((t[i + 1] - t[i]) * (y[i + 1] + y[i]) / 2 for i in range(len(t) - 1))


def summary(motor, result, numeric_warnings):
    """openMotor's own figures of a simulation (the names of its
    SimulationResult methods in the comments) and the closed forms beside them."""
    import motorlib.geometry as geometry
    tab = motor.propellant.getProperty('tabs')[0]
    time_s = result.channels['time'].getData()
    pres = result.channels['pressure'].getData()
    throat_m = motor.nozzle.getProperty('throat')
    throat_area = geometry.circleArea(throat_m)
    mass_kg = result.getPropellantMass()
    p_integral = trapezoid(time_s, pres)
    p_left_sum = sum(pres[i] * (time_s[i + 1] - time_s[i]) for i in range(len(time_s) - 1))
    nozzle = motor.nozzle
    return {
        'openmotor_version': '0.5.0',
        'total_impulse_ns': result.getImpulse(),
        'burn_time_s': result.getBurnTime(),
        'average_thrust_n': result.getAverageForce(),
        'peak_thrust_n': result.channels['force'].getMax(),
        'peak_pressure_pa': result.getMaxPressure(),
        'average_pressure_pa': result.getAveragePressure(),
        'initial_pressure_pa': pres[0],
        'pressure': 'absolute (quasi-steady ideal chamber pressure)',
        'propellant_mass_kg': mass_kg,
        'isp_s': result.getISP(),
        'designation': result.getDesignation(),
        'full_designation': result.getFullDesignation(),
        'kn_initial': result.getInitialKN(),
        'kn_peak': result.getPeakKN(),
        'kn_definition': 'burning area of the grains with web left / throat area',
        'port_throat_ratio': result.getPortRatio(),
        'port_throat_definition': "aft grain's port area at zero regression / "
                                  "throat area (nozzle 'throat' diameter)",
        'min_port_throat': motor.config.getProperty('minPortThroat'),
        'throat_area_m2': throat_area,
        'cstar_openmotor_mps': motor.propellant.getCStar(result.getAveragePressure()),
        'cstar_ideal_mps': ideal_cstar_mps(tab['t'], tab['m'], tab['k']),
        'pressure_impulse_pa_s': p_integral,
        'pressure_impulse_left_sum_pa_s': p_left_sum,
        'cstar_from_trace_mps': throat_area * p_integral / mass_kg,
        'cstar_from_left_sum_mps': throat_area * p_left_sum / mass_kg,
        'thrust_coefficient_ideal': result.getIdealThrustCoefficient(),
        'thrust_coefficient_adjusted': result.getAdjustedThrustCoefficient(),
        'thrust_coefficient_from_trace': result.getImpulse() / (throat_area * p_integral),
        'thrust_coefficient_factors': {
            'efficiency': nozzle.getProperty('efficiency'),
            'divergence': nozzle.getDivergenceLosses(),
            'throat': nozzle.getThroatLosses(),
            'skin': nozzle.getSkinLosses(),
            'formula': 'C_F = efficiency * divergence * throat * (skin * C_F,ideal + 1 - skin)',
        },
        'timestep_s': motor.config.getProperty('timestep'),
        'ambient_pa': motor.config.getProperty('ambPressure'),
        'samples': len(time_s),
        'alerts': alerts(result),
        'numeric_warnings': numeric_warnings,
    }


def write_atomic(path, write, force):
    """Writes path through a temporary file in the same directory renamed over
    it; refuses an existing path without force. write(tmp_path) fills it."""
    if os.path.lexists(path) and not force:
        raise InputError("%s exists (use --force to replace it)" % path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix='.' + os.path.basename(path) + '.', dir=folder)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def load_ric(path):
    """The data dict of an openMotor motor file via uilib.fileIO.loadFile,
    with its errors as InputError naming the file."""
    import yaml
    fileio = sys.modules['uilib.fileIO']
    if not os.path.isfile(path):
        raise InputError('%s: no such file' % path)
    try:
        with quiet_stdout():
            return fileio.loadFile(path, fileio.fileTypes.MOTOR)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = ':%d' % (mark.line + 1) if mark is not None else ''
        raise InputError('%s%s: not an openMotor file: %s' % (path, line, exc.problem or exc))
    except yaml.YAMLError as exc:
        raise InputError('%s: not an openMotor file: %s' % (path, exc))
    except UnicodeDecodeError as exc:
        raise InputError('%s: not a text file: %s' % (path, exc))
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise InputError('%s: openMotor cannot load it: %s' % (path, exc))
