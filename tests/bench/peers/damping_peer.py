#!/usr/bin/python3
"""damping_peer.py RUN.csv - the pandas + scipy script a user would write
instead of `aerodaq damping --json RUN.csv`: find the releases of a
free-decay record, fit a damped sinusoid to each with scipy's curve_fit,
and print the damping ratio zeta with its standard error and the natural
frequency, as JSON with aerodaq's key names, so that make bench can time
the two on one file and check that they agree (tests/bench/bench_peers.sh).

The reduction (aerodaq's, in docs/stability.md, detects releases and the
end of each decay more carefully, and block-averages before its fit):
  - read_csv of the time and angle columns ('#' lines are comments);
  - holds: stretches where |angle| > HOLD_THRESHOLD_DEG for longer than
    HOLD_MIN_S; the release is the last sample of a hold within
    RELEASE_TOL_DEG of the hold's median angle;
  - the decay: from the release to DECAY_MARGIN_S before the next hold
    begins (the operator's ramp into it), or to the end of the record;
  - the model of a free decay (Mandell, seed 001 eq 1-3),
    angle(t) = A exp(-D t) cos(w t + phi) + c, fitted by curve_fit (its
    default Levenberg-Marquardt, numerical Jacobian) from A = the hold,
    D = 1/s, w = the FFT peak, phi = 0, c = 0;
  - zeta = D / sqrt(D^2 + w^2), w_n = sqrt(D^2 + w^2), each release's
    standard error from curve_fit's covariance; over the releases the
    mean and the standard error of the mean (their scatter), as aerodaq
    reports them.

--phases adds the seconds spent in import, read_csv and the fits.
"""
import json
import math
import sys
import time

T_START = time.perf_counter()
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy.optimize import curve_fit  # noqa: E402

HOLD_THRESHOLD_DEG = 3.0   # the balance rig's release threshold (rigs/balance.rig)
HOLD_MIN_S = 0.5           # longer than any half cycle of a 2 Hz decay above it
RELEASE_TOL_DEG = 0.05     # five times the angle sensor's noise
DECAY_MARGIN_S = 1.0       # the ramp into the next hold takes 0.5 s


def decay(t, amp, d, w, phi, c):
    return amp * np.exp(-d * t) * np.cos(w * t + phi) + c


def holds(angle, rate_hz):
    """[start, end) of each stretch beyond the threshold longer than HOLD_MIN_S."""
    out = np.abs(angle) > HOLD_THRESHOLD_DEG
    starts = np.flatnonzero(~out[:-1] & out[1:]) + 1
    ends = np.flatnonzero(out[:-1] & ~out[1:]) + 1
    if out[0]:
        starts = np.r_[0, starts]
    if out[-1]:
        ends = np.r_[ends, len(angle)]
    return [(a, b) for a, b in zip(starts, ends) if (b - a) / rate_hz > HOLD_MIN_S]


def fit_release(t, angle, rel, end, level, rate_hz):
    tt = t[rel:end] - t[rel]
    y = angle[rel:end]
    spec = np.abs(np.fft.rfft(y - y.mean()))
    w0 = 2 * math.pi * np.fft.rfftfreq(len(y), 1.0 / rate_hz)[1 + np.argmax(spec[1:])]
    p, cov = curve_fit(decay, tt, y, p0=[level, 1.0, w0, 0.0, 0.0])
    d, w = p[1], p[2]
    wn = math.hypot(d, w)
    grad_z = np.array([0, w * w / wn ** 3, -d * w / wn ** 3, 0, 0])
    grad_wn = np.array([0, d / wn, w / wn, 0, 0])
    return {
        "release_time_s": float(t[rel]),
        "damping_ratio": d / wn,
        "damping_ratio_stderr": float(np.sqrt(grad_z @ cov @ grad_z)),
        "natural_frequency_hz": wn / (2 * math.pi),
        "natural_frequency_stderr_hz": float(np.sqrt(grad_wn @ cov @ grad_wn)) / (2 * math.pi),
        "damping_rate_per_s": float(d),
    }


def mean_stderr(v):
    v = np.asarray(v)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan


def main():
    args = [a for a in sys.argv[1:] if a != "--phases"]
    if len(args) != 1:
        sys.exit("usage: damping_peer.py [--phases] RUN.csv")
    t_import = time.perf_counter()
    df = pd.read_csv(args[0], comment="#", usecols=["time_s", "angle_deg"])
    t_read = time.perf_counter()
    t = df["time_s"].to_numpy()
    angle = df["angle_deg"].to_numpy()
    rate = 1.0 / np.median(np.diff(t[:min(len(t), 10001)]))
    runs = holds(angle, rate)
    releases = []
    for k, (a, b) in enumerate(runs):
        level = np.median(angle[a:b])
        rel = b - 1
        while rel > a and abs(angle[rel] - level) > RELEASE_TOL_DEG:
            rel -= 1
        end = runs[k + 1][0] - int(DECAY_MARGIN_S * rate) if k + 1 < len(runs) else len(angle)
        if end - rel < 32:
            continue
        releases.append(fit_release(t, angle, rel, end, level, rate))
    if not releases:
        sys.exit("damping_peer.py: %s: no release found" % args[0])
    z, z_se = mean_stderr([r["damping_ratio"] for r in releases])
    fn, fn_se = mean_stderr([r["natural_frequency_hz"] for r in releases])
    out = {
        "rate_hz": float(rate),
        "releases": releases,
        "summary": {"n_releases": len(releases), "damping_ratio": z,
                    "damping_ratio_stderr": z_se, "natural_frequency_hz": fn,
                    "natural_frequency_stderr_hz": fn_se},
    }
    if "--phases" in sys.argv:
        out["phases_s"] = {"import": t_import - T_START, "read_csv": t_read - t_import,
                           "fits": time.perf_counter() - t_read}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
