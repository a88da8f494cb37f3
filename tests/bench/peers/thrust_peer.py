#!/usr/bin/python3
"""thrust_peer.py RUN.csv - the pandas + numpy script a user would write
instead of `aerodaq thrust --json RUN.csv`: the same reduction, printed as
the same JSON keys, so that make bench can time the two on one file and
check that they agree (tests/bench/bench_peers.sh).

The reduction (docs/analysis.md describes aerodaq's, which is more careful:
a robust tare, spike-proof crossings, a ringing detector that rejects hum):
  - read_csv of the time and force columns (the run file's '#' lines are
    comments);
  - tare: the mean force before the trigger (t < 0 in a run file);
  - burn window: from the first to the last sample above 5 % of the peak
    (the certifiers' rule, reference/static-test.md), its ends
    interpolated linearly to the threshold;
  - impulse: numpy's trapezoid over the window (window_impulse_ns) and
    over the whole thrust, from the last zero before the window to the
    first zero after it (total_impulse_ns); average = window impulse /
    burn time; peak and its time;
  - ringing: the FFT (Hann window, zero-padded 8x, parabola through the
    log of the top three bins) of the first RING_SEGMENT_S after
    ignition, where the stand rings, less its rolling median over
    RING_MEDIAN_S (which follows the thrust's ramps and leaves the
    oscillation); the highest peak above RING_FMIN_HZ.

--phases adds the seconds spent in import, read_csv and the arithmetic.
"""
import json
import sys
import time

T_START = time.perf_counter()
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

BURN_FRACTION = 0.05     # 5 % of peak: ignition and burnout
RING_SEGMENT_S = 0.25    # the stand rings for ~10 time constants after ignition
RING_MEDIAN_S = 0.07     # rolling median: longer than a period above RING_FMIN_HZ
RING_FMIN_HZ = 15.0
RING_PAD = 8


def crossing(t, f, i, level):
    """Time where the segment (i-1, i) crosses level."""
    return t[i - 1] + (level - f[i - 1]) / (f[i] - f[i - 1]) * (t[i] - t[i - 1])


def ringing_hz(f, i0, rate_hz):
    n = int(RING_SEGMENT_S * rate_hz)
    w = int(RING_MEDIAN_S * rate_hz) | 1
    a = max(0, i0 - w)
    x = pd.Series(f[a:i0 + n + w])
    base = x.rolling(w, center=True, min_periods=1).median().to_numpy()
    res = (x.to_numpy() - base)[i0 - a:i0 - a + n]
    nfft = 1 << int(np.ceil(np.log2(len(res) * RING_PAD)))
    spec = np.abs(np.fft.rfft(res * np.hanning(len(res)), nfft))
    freq = np.fft.rfftfreq(nfft, 1.0 / rate_hz)
    band = np.flatnonzero((freq > RING_FMIN_HZ) & (freq < 0.45 * rate_hz))
    k = band[np.argmax(spec[band])]
    la, lb, lc = np.log(spec[k - 1:k + 2])
    return (k + 0.5 * (la - lc) / (la - 2 * lb + lc)) * rate_hz / nfft


def main():
    args = [a for a in sys.argv[1:] if a != "--phases"]
    if len(args) != 1:
        sys.exit("usage: thrust_peer.py [--phases] RUN.csv")
    t_import = time.perf_counter()
    df = pd.read_csv(args[0], comment="#", usecols=["time_s", "thrust_n"])
    t_read = time.perf_counter()
    t = df["time_s"].to_numpy()
    f = df["thrust_n"].to_numpy()
    tare = f[t < 0].mean()
    f = f - tare
    ipk = int(np.argmax(f))
    peak = f[ipk]
    thr = BURN_FRACTION * peak
    above = np.flatnonzero(f > thr)
    i0, i1 = above[0], above[-1]
    ign = crossing(t, f, i0, thr) if i0 > 0 else t[0]
    bo = crossing(t, f, i1 + 1, thr) if i1 + 1 < len(f) else t[-1]
    # the window: the interpolated ends plus the samples between them
    tw = np.concatenate(([ign], t[i0:i1 + 1], [bo]))
    fw = np.concatenate(([thr], f[i0:i1 + 1], [thr]))
    window_impulse = np.trapz(fw, tw)
    zeros_before = np.flatnonzero(f[:i0] <= 0)
    zeros_after = np.flatnonzero(f[i1:] <= 0)
    s = zeros_before[-1] if len(zeros_before) else 0
    e = i1 + zeros_after[0] if len(zeros_after) else len(f) - 1
    total_impulse = np.trapz(f[s:e + 1], t[s:e + 1])
    rate = 1.0 / np.median(np.diff(t[:min(len(t), 10001)]))
    out = {
        "total_impulse_ns": total_impulse,
        "window_impulse_ns": window_impulse,
        "burn_time_s": bo - ign,
        "ignition_time_s": ign,
        "burnout_time_s": bo,
        "average_thrust_n": window_impulse / (bo - ign),
        "peak_thrust_n": peak,
        "peak_time_s": t[ipk],
        "stand_frequency_hz": ringing_hz(f, i0, rate),
        "tare_n": tare,
        "samples": len(f),
        "rate_hz": rate,
    }
    if "--phases" in sys.argv:
        t_end = time.perf_counter()
        out["phases_s"] = {"import": t_import - T_START, "read_csv": t_read - t_import,
                           "reduction": t_end - t_read}
    print(json.dumps({k: (float(v) if isinstance(v, np.floating) else
                          int(v) if isinstance(v, np.integer) else v)
                      for k, v in out.items()}))


if __name__ == "__main__":
    main()
