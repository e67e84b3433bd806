"""Checks rotorfault's UFF58 reader and writer against an independent implementation, pyuff:

(a) pyuff writes a UFF58 file (ASCII, and binary 58b) of two accelerometer channels, one in g
    and one in m/s^2, and a tach pulse; `rotorfault convert` turns it into CSV, and the CSV is
    compared sample for sample with what pyuff reads back from its own file (times, the m/s^2
    channel in g, the tach), to the CSV's printed precision (1e-6 s, 1e-7 g, 1e-4);
(b) `rotorfault convert` writes a UFF58 file, ASCII and binary, from a CSV written here at full
    precision; pyuff reads it, and its names, units, times and values are compared sample for
    sample with the CSV: binary exactly, ASCII to 12 significant digits.

    python3 tests/python/check_uff58.py ./target/release/rotorfault

Run by .ci/run with the packages of tests/python/requirements.txt. Every check is counted and
the run goes on after a failure; each failure is printed, the last line is
`uff58: N passed, M failed`, and the exit code is 1 when M > 0.
"""

import csv
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pyuff

from checks import Checks

binary_path = pathlib.Path(sys.argv[1]).resolve()
G = 9.80665

TALLY = Checks("uff58")
check = TALLY.check
guarded = TALLY.guarded


def rotorfault(*args):
    """Runs the binary; a failure is a failed check (and an exception, to end the block)."""
    r = subprocess.run([str(binary_path), *map(str, args)], capture_output=True, text=True)
    if not check(f"rotorfault {' '.join(map(str, args))}", r.returncode == 0, r.stderr.strip()):
        raise RuntimeError(f"rotorfault exited {r.returncode}")
    return r.stdout


def worst(a, b, scale=None):
    """The largest difference of two sequences (relative to |a| when scale is 'rel'), and where."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return math.inf, -1
    d = np.abs(a - b)
    if scale == "rel":
        d = d / np.maximum(np.abs(a), 1e-300)
    i = int(np.argmax(d)) if len(d) else 0
    return (float(d[i]) if len(d) else 0.0), i


def close(name, a, b, tol, scale=None):
    err, i = worst(a, b, scale)
    return check(name, err <= tol, f"worst {err:.3g} at sample {i + 1} (tolerance {tol:g})")


# A record: 6 revolutions of a rotor at 27 rad/s sampled at 1,000 Hz (record 7's increment 1e-3
# is exact in pyuff's E13.5 field); 1/rev and 4/rev at the seats; a 5 V tach for 0.2 rad.
omega, rate = 27.0, 1000.0
n = int(6 * 2 * math.pi / omega * rate)
t = np.arange(n) / rate
theta = omega * t
copilot_g = 0.05 * np.cos(theta - math.radians(40)) + 0.01 * np.cos(4 * theta)
pilot_m_s2 = G * (0.03 * np.sin(theta) - 0.02 * np.cos(4 * theta + 1.0))
tach_v = np.where(np.mod(theta, 2 * math.pi) < 0.2, 5.0, 0.0)


def function(name, units, data, binary, data_type=12):
    """A dataset 58 as pyuff prepares it: a time response with an even abscissa in s."""
    return pyuff.prepare_58(
        binary=binary,
        id1=name,
        id2="pyuff check",
        func_type=1,
        rsp_node=1,
        rsp_dir=3,
        ref_node=0,
        ref_dir=0,
        abscissa_spacing=1,
        abscissa_spec_data_type=17,
        abscissa_axis_units_lab="s",
        ordinate_spec_data_type=data_type,
        ordinate_axis_units_lab=units,
        orddenom_spec_data_type=0,
        z_axis_spec_data_type=0,
        x=t,
        data=data,
    )


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {h: np.array([float(r[j]) for r in body]) for j, h in enumerate(header)}
    return header, cols


def by_name(sets):
    return {s["id1"].strip(): s for s in sets}


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)

    # (a) pyuff writes, rotorfault reads.
    for binary in (0, 1):
        kind = "58b" if binary else "ASCII"
        with guarded(f"(a) pyuff {kind} -> rotorfault convert -> CSV"):
            src = tmp / f"pyuff_{kind}.uff"
            # A fresh file, mode "add": pyuff's binary writer reopens the file in the mode given
            # for the data, and "overwrite" would truncate the header it has just written.
            pyuff.UFF(str(src)).write_sets(
                [
                    function("copilot_vertical", "g", copilot_g, binary),
                    function("pilot_vertical", "m/s^2", pilot_m_s2, binary),
                    function("tach", "V", tach_v, binary, data_type=0),
                ],
                mode="add",
            )
            back = by_name(pyuff.UFF(str(src)).read_sets())
            check(f"(a) {kind}: pyuff reads its own 3 datasets", len(back) == 3, str(list(back)))
            out = tmp / f"pyuff_{kind}.csv"
            summary = rotorfault("convert", src, out)
            check(f"(a) {kind}: convert names the channels", "copilot_vertical, pilot_vertical" in summary, summary)
            header, cols = read_csv(out)
            check(
                f"(a) {kind}: CSV columns",
                header == ["time_s", "copilot_vertical_g", "pilot_vertical_g", "tach"],
                str(header),
            )
            check(f"(a) {kind}: {n} samples", len(cols["time_s"]) == n, str(len(cols["time_s"])))
            # Against pyuff's reading of its own file (the file's values, to the CSV's digits).
            close(f"(a) {kind}: time_s", back["copilot_vertical"]["x"], cols["time_s"], 0.5e-6 + 1e-12)
            close(f"(a) {kind}: copilot_vertical (g)", back["copilot_vertical"]["data"], cols["copilot_vertical_g"], 0.5e-7 + 1e-12)
            close(
                f"(a) {kind}: pilot_vertical (m/s^2 read as g)",
                np.asarray(back["pilot_vertical"]["data"]) / G,
                cols["pilot_vertical_g"],
                0.5e-7 + 1e-12,
            )
            close(f"(a) {kind}: tach", back["tach"]["data"], cols["tach"], 0.5e-4 + 1e-12)
            # And against the record itself.
            close(f"(a) {kind}: copilot_vertical against the record", copilot_g, cols["copilot_vertical_g"], 0.5e-7 + 1e-11)

    # (b) rotorfault writes, pyuff reads.
    with guarded("(b) CSV -> rotorfault convert -> UFF58 -> pyuff"):
        rec = tmp / "record.csv"
        t2 = np.arange(n) / 1024.0  # record 7 holds 1/1024 s exactly
        with open(rec, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time_s", "copilot_vertical_g", "pilot_vertical_m_s2", "tach"])
            for row in zip(t2, copilot_g, pilot_m_s2, tach_v):
                w.writerow([repr(float(v)) for v in row])
        _, cols = read_csv(rec)
        for binary in (False, True):
            kind = "58b" if binary else "ASCII"
            out = tmp / f"ours_{kind}.uff"
            rotorfault("convert", rec, out, *(["--binary"] if binary else []))
            with guarded(f"(b) pyuff reads our {kind}"):
                sets = pyuff.UFF(str(out)).read_sets()
                sets = sets if isinstance(sets, list) else [sets]
                got = by_name(sets)
                check(
                    f"(b) {kind}: datasets named by ID line 1",
                    list(got) == ["copilot_vertical", "pilot_vertical", "tach"],
                    str(list(got)),
                )
                check(f"(b) {kind}: binary flag", all(s["binary"] == int(binary) for s in sets))
                for s in sets:
                    name = s["id1"].strip()
                    check(f"(b) {kind} {name}: time response, real double, even", (s["func_type"], s["ord_data_type"], s["abscissa_spacing"]) == (1, 4, 1))
                    check(f"(b) {kind} {name}: abscissa in s", s["abscissa_axis_units_lab"].strip() == "s")
                    close(f"(b) {kind} {name}: time", cols["time_s"], s["x"], 1e-12)
                # The m/s^2 column is written in g, as the CSV reader converts it (times 1/g).
                for name, want in [
                    ("copilot_vertical", cols["copilot_vertical_g"]),
                    ("pilot_vertical", cols["pilot_vertical_m_s2"] * (1.0 / G)),
                    ("tach", cols["tach"]),
                ]:
                    s = got[name]
                    if name != "tach":
                        check(f"(b) {kind} {name}: unit g", s["ordinate_axis_units_lab"].strip() == "g", s["ordinate_axis_units_lab"])
                        check(f"(b) {kind} {name}: acceleration", s["ordinate_spec_data_type"] == 12)
                    if binary:
                        close(f"(b) {kind} {name}: values exact", want, s["data"], 0.0)
                    else:
                        close(f"(b) {kind} {name}: values to 12 digits", want, s["data"], 5e-12, "rel")

TALLY.finish()
