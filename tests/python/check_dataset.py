"""Reads a rotorfault dataset with pyarrow, DuckDB, Polars and pandas, and runs every query of
the README (between the `queries:begin` and `queries:end` markers) against it.

    python3 tests/python/check_dataset.py OUT/NAME

Run by .ci/run on the smoke campaign. Exits non-zero on the first failure.
"""

import pathlib
import re
import sys

import duckdb
import pyarrow.dataset as ds
import pyarrow.parquet as pq

root = pathlib.Path(sys.argv[1])
data = root / "data"
repo = pathlib.Path(__file__).resolve().parents[2]

# pyarrow: the directory reads as a dataset, with the documented footer metadata.
cases = ds.dataset(data / "cases", format="parquet").to_table()
harm = ds.dataset(data / "harmonics", format="parquet").to_table()
assert cases.num_rows > 0 and harm.num_rows > 0
first = sorted((data / "cases").glob("*.parquet"))[0]
meta = pq.read_metadata(first).metadata
for key in [b"rotorfault.schema_version", b"rotorfault.campaign", b"rotorfault.campaign_hash",
            b"rotorfault.crate_version", b"rotorfault.conventions", b"rotorfault.units"]:
    assert key in meta, key
assert pq.read_metadata(first).row_group(0).column(0).compression == "ZSTD"
print(f"pyarrow: {cases.num_rows} cases, {harm.num_rows} harmonic rows, metadata ok")

# DuckDB: the join of the issue, 1/rev longitudinal hub force by fault and severity.
rows = duckdb.sql(f"""
    SELECT c.fault_name, c.severity, c.severity_unit, c.speed_kt, h.magnitude AS fx_1rev_lb
    FROM '{data}/cases/*.parquet' c
    JOIN '{data}/harmonics/*.parquet' h USING (case_id)
    WHERE h.source = 'hub' AND h.component = 'fx' AND h.harmonic = 1
    ORDER BY c.fault_name, c.severity, c.speed_kt
""").fetchall()
assert len(rows) == cases.num_rows, (len(rows), cases.num_rows)
base = [r for r in rows if r[0] == "baseline"]
wet = [r for r in rows if r[0] == "moisture"]
# Identical blades transmit no 1/rev hub force; a wet blade does (seed 000: about 2400 lb).
assert all(r[4] < 1.0 for r in base), base
assert all(r[4] > 500.0 for r in wet), wet
kv = duckdb.sql(f"SELECT key FROM parquet_kv_metadata('{first}')").fetchall()
assert any(k[0] == b"rotorfault.campaign_hash" for k in kv), kv
print(f"duckdb: {len(rows)} rows of 1/rev Fx by fault and severity")

# The README's queries, against this dataset.
readme = (repo / "README.md").read_text()
block = readme.split("<!-- queries:begin -->")[1].split("<!-- queries:end -->")[0]
shown = "out/ganguli1995_forward"
count = 0
for lang, code in re.findall(r"```(sql|python)\n(.*?)```", block, re.S):
    code = code.replace(shown, str(root))
    if lang == "sql":
        result = duckdb.sql(code).fetchall()
        assert result, code
    else:
        scope = {}
        exec(compile(code, f"README.md query {count + 1}", "exec"), scope)
    count += 1
assert count >= 4, count
print(f"README: {count} queries ran")
# pyarrow metadata, DuckDB join, DuckDB metadata, and each README query.
print(f"dataset: {3 + count} passed, 0 failed")
