#!/usr/bin/env python3
"""Does the tracker see the fast stop of exp2-trigger-1 B? A check with a second
channel of the force sensor (docs/validation.md, "Where the remaining error
comes from").

The lateral force Fy, like the torque, follows from the skull's motion: mass
times the COM's acceleration plus the weight's component. Both are fitted per
experiment, in-sample, at 2 Hz (6th-order zero-phase Butterworth), on the same
tracker signals `rig motion` writes (a_tangential, sin and cos of phi,
d_tangential, and a constant), at the lag `rig identify` found. If the tracker
misread the stop, Fy's residual would peak there as the torque's does.

Usage (from the repository root, numpy, scipy and pandas installed):
    target/release/gyrodyn rig identify specs/single_gyro.yaml --data ../shared/thesis-data --output /tmp/fit.yaml
    python3 docs/analysis/lateral_force_check.py ../shared/thesis-data /tmp/fit.yaml
"""
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import pandas as pd
from scipy.signal import butter, filtfilt

data, fitted = sys.argv[1], sys.argv[2]
lags = dict(
    (k, float(v))
    for k, v in re.findall(r"([\w-]+): (-?[\d.]+)", re.search(r"\n  lags: \{(.*)\}", open(fitted).read()).group(1))
)
gyrodyn = os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "gyrodyn")


def seconds(stamp):
    h, m, s = stamp.split(":")
    return int(h) * 3600 + int(m) * 60 + float(s)


b, a = butter(6, 2 / (62.5 / 2))
print("experiment      signal  nRMSE_2hz  worst_1s_at  worst_1s_share  share_26.4-27.4s(tracker)")
for exp, lag in lags.items():
    with tempfile.TemporaryDirectory() as tmp:
        motion = os.path.join(tmp, "m.csv")
        subprocess.run([gyrodyn, "rig", "motion", "--data", data, "--experiment", exp, "--output", motion],
                       check=True, capture_output=True)
        m = pd.read_csv(motion)
    f = pd.concat([pd.read_csv(os.path.join(data, f"force-{exp}-raw-init.csv")),
                   pd.read_csv(os.path.join(data, f"force-{exp}-raw.csv"))])
    t = f.Time.map(seconds).values
    # The force clock is the tracker's plus the lag.
    tracker = m.time.values + lag
    at = {c: np.interp(t, tracker, m[c].values) for c in ["phi", "a_tangential", "d_tangential"]}
    x = np.column_stack([np.ones_like(t), at["a_tangential"], np.sin(at["phi"]), np.cos(at["phi"]), at["d_tangential"]])
    inside = (t > tracker[0] + 1) & (t < tracker[-1] - 1)
    for name, y in [("Fy", f.Fy.values), ("tau", -f.Mx.values)]:
        yf, xf = filtfilt(b, a, y), filtfilt(b, a, x, axis=0)
        c, *_ = np.linalg.lstsq(xf[inside], yf[inside], rcond=None)
        r = np.where(inside, yf - xf @ c, 0.0)
        total = np.sum(r**2)
        nrmse = np.sqrt(total / inside.sum()) / np.ptp(yf[inside])
        starts = np.arange(t[inside][0], t[inside][-1] - 1, 0.25)
        shares = [np.sum(r[(t >= s) & (t < s + 1)] ** 2) / total for s in starts]
        worst = int(np.argmax(shares))
        # The stop, 26.4-27.4 s on exp2-trigger-1's tracker clock; the same window elsewhere for comparison.
        stop = (t >= 26.4 + lag) & (t < 27.4 + lag)
        print(f"{exp:15} {name:6} {100 * nrmse:8.2f}%  {starts[worst]:10.2f}s  {100 * shares[worst]:13.0f}%"
              f"  {100 * np.sum(r[stop] ** 2) / total:10.1f}%")
