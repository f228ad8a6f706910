#!/usr/bin/env python3
"""Recompute `gyrodyn rig validate`'s table from its `--series` files, independently of gyrodyn.

    gyrodyn rig validate specs/single_gyro.yaml --data ../shared/thesis-data \\
        --table loo.csv --series series
    python3 scripts/check_validate_series.py loo.csv series [--order 6 --cutoff 2]

For every experiment and set it recomputes, with numpy and scipy only, nrmse_raw (RMSE / (max - min
of the measured torque) over the samples the series marks with the set), nrmse_2hz (both raw columns
through scipy's zero-phase Butterworth, `sosfiltfilt`, then the same; order 6 at 2 Hz unless the
params file's `rig.pipeline.eval_filter` set others: pass them) and max_error_nm, and
compares them with the table; it also checks the series' own 2 Hz columns against scipy's filter and
that the prediction's offset makes the mean error over the offset window zero. Exit code 1 when a
number differs by more than the table's rounding (5e-7) or the filter by more than 1e-9.
"""

import argparse
import csv
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt


def nrmse(pred, meas):
    return np.sqrt(np.mean((pred - meas) ** 2)) / np.ptp(meas)


def sample_interval(t):
    """The stamps' span over their count of intervals, a step of 1.75 intervals or more counting as
    several (missing rows), from the median step: the definition gyrodyn documents for its rates."""
    steps = np.diff(t)
    dt = np.median(steps)
    for _ in range(20):
        nxt = steps.sum() / np.maximum(1.0, np.floor(steps / dt + 0.25)).sum()
        if nxt == dt:
            break
        dt = nxt
    return dt


def main(table_path, series_dir, order, cutoff):
    table = {(r["experiment"], r["set"]): r for r in csv.DictReader(open(table_path))}
    worst_metric = worst_filter = worst_bias = 0.0
    for exp in sorted({e for e, _ in table}):
        rows = list(csv.DictReader(open(Path(series_dir) / f"{exp}.csv")))
        col = lambda k: np.array([float(r[k]) for r in rows])
        t, m, p = col("time_s"), col("measured_nm"), col("predicted_nm")
        sos = butter(order, cutoff, fs=1.0 / sample_interval(t), output="sos")
        m2, p2 = sosfiltfilt(sos, m), sosfiltfilt(sos, p)
        worst_filter = max(
            worst_filter,
            np.abs(m2 - col("measured_2hz_nm")).max(),
            np.abs(p2 - col("predicted_2hz_nm")).max(),
        )
        static = np.array([r["static"] == "1" for r in rows])
        worst_bias = max(worst_bias, abs(np.mean(m[static] - p[static])))
        for s in "AB":
            k = np.array([r["set"] == s for r in rows])
            ours = (nrmse(p[k], m[k]), nrmse(p2[k], m2[k]), np.abs(p[k] - m[k]).max())
            row = table[(exp, s)]
            theirs = (float(row["nrmse_raw"]), float(row["nrmse_2hz"]), float(row["max_error_nm"]))
            diff = max(abs(a - b) for a, b in zip(ours, theirs))
            worst_metric = max(worst_metric, diff)
            print(f"{exp:16} {s}  {k.sum():5} samples  raw {ours[0]:.6f}  2 Hz {ours[1]:.6f}  "
                  f"max {ours[2]:.6f}  largest difference {diff:.1e}")
    print(f"largest difference from the table {worst_metric:.1e} (its rounding: 5e-7); "
          f"2 Hz columns against scipy {worst_filter:.1e}; mean error over the offset windows {worst_bias:.1e}")
    return 0 if worst_metric <= 5.1e-7 and worst_filter <= 1e-9 and worst_bias <= 1e-9 else 1


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table", help="the table `rig validate --table` wrote")
    ap.add_argument("series", help="the directory `rig validate --series` wrote")
    ap.add_argument("--order", type=int, default=6, help="the metric filter's order (default 6)")
    ap.add_argument("--cutoff", type=float, default=2.0, help="the metric filter's cutoff in Hz (default 2)")
    a = ap.parse_args()
    raise SystemExit(main(a.table, a.series, a.order, a.cutoff))
