"""Writes the raw-record fixtures of tests/data/ the way Python users write them, with each
library's defaults: pandas.DataFrame.to_parquet (pyarrow engine, Snappy), pyarrow.parquet
.write_table (Snappy) and pyarrow.csv.write_csv (header names quoted).

    python3 tests/python/make_raw_fixtures.py tests/data

The record: 7 revolutions (6 tach edges, 5 whole revolutions) of a rotor turning at 27 rad/s sampled at 256 Hz; copilot_vertical_g
is 0.05 g cos(theta - 40 deg) + 0.01 g cos(2 theta) in the shaft angle theta; tach is 5 V for
the first 0.2 rad of each revolution (theta = 0 at its rising edge), 0 V otherwise.
tests/diagnose.rs reads the three files and checks those numbers.
"""

import math
import pathlib
import sys

import pandas as pd
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

out = pathlib.Path(sys.argv[1])
omega, rate, revs = 27.0, 256.0, 7
t, acc, tach = [], [], []
i = 0
while True:
    ti = i / rate
    theta = omega * ti
    if theta >= 2 * math.pi * revs:
        break
    psi = theta % (2 * math.pi)
    t.append(ti)
    acc.append(0.05 * math.cos(theta - math.radians(40)) + 0.01 * math.cos(2 * theta))
    tach.append(5.0 if psi < 0.2 else 0.0)
    i += 1
table = pa.table({"time_s": t, "copilot_vertical_g": acc, "tach": tach})
pd.DataFrame(table.to_pydict()).to_parquet(out / "raw_pandas.parquet")
pq.write_table(table, out / "raw_pyarrow.parquet")
pacsv.write_csv(table, out / "raw_pyarrow.csv")
