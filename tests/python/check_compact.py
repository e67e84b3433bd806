"""Reads a dataset compacted by `rotorfault finalize --compact` (Hive partitions by fault kind)
with pyarrow, pandas, DuckDB and Polars, and checks that each reader sees the same rows as the
chunked dataset it was compacted from, and that a filter on the fault kind (and, for DuckDB,
on the speed) opens only the files that can hold matching rows.

    python3 tests/python/check_compact.py OUT/NAME OUT/NAME_COMPACTED

The pruning is checked twice: through each reader's own account (DuckDB's EXPLAIN ANALYZE
file count, pyarrow's fragments after the filter) and, for every reader, by replacing every
file outside the selected partition with garbage: a reader that opened one would fail.
"""

import pathlib
import re
import shutil
import sys
import tempfile

import duckdb
import pandas as pd
import polars as pl
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from checks import Checks, bag

chunked = pathlib.Path(sys.argv[1]) / "data"
compacted = pathlib.Path(sys.argv[2]) / "data"
TALLY = Checks("compacted")
check = TALLY.check
guarded = TALLY.guarded



def files_of(table):
    return sorted((compacted / table).glob("*/*.parquet"))


for table in ["cases", "harmonics"]:
    want_t = ds.dataset(chunked / table, format="parquet").to_table()
    columns = want_t.schema.names
    want = bag(want_t.to_pylist(), columns)
    files = files_of(table)
    check(f"{table}: compacted into partition directories", files and all(
        f.parent.name.startswith("fault_kind=") for f in files), files[:3])
    check(f"{table}: no chunk file left", not list((compacted / table).glob("*.parquet")))
    for f in files:
        check(f"{f.relative_to(compacted)}: the partition column is in the path only",
              "fault_kind" not in pq.read_schema(f).names)
    d = compacted / table
    readers = {
        "pyarrow dataset (hive)": lambda: ds.dataset(d, format="parquet",
                                                     partitioning="hive").to_table().to_pylist(),
        "pyarrow read_table": lambda: pq.read_table(d).to_pylist(),
        "pandas": lambda: pd.read_parquet(d).astype({"fault_kind": str}).to_dict("records"),
        "duckdb": lambda: duckdb.sql(
            f"SELECT * FROM read_parquet('{d}/**/*.parquet', hive_partitioning = true)").pl()
        .to_dicts(),
        "polars": lambda: pl.read_parquet(f"{d}/**/*.parquet", hive_partitioning=True).to_dicts(),
    }
    for name, read in readers.items():
        with guarded(f"{table}: {name} reads the compacted table"):
            got = read()
            # harmonics gain the partition column from the path; cases have it back.
            check(f"{table}: {name} sees the chunked dataset's rows", bag(got, columns) == want,
                  f"{len(got)} rows, {len(want)} expected")
            if table == "harmonics":
                kinds = {r["case_id"]: r["fault_kind"] for r in ds.dataset(
                    chunked / "cases", format="parquet").to_table().to_pylist()}
                wrong = [r for r in got if str(r["fault_kind"]) != kinds[r["case_id"]]]
                check(f"harmonics: {name} puts each row under its case's fault kind", not wrong,
                      wrong[:2])

# ---- Pruning. The selected kind sorts first, so a reader that takes the schema from the
# first file finds a good one.
kinds = sorted(p.name.split("=", 1)[1] for p in (compacted / "cases").iterdir())
kind = kinds[0]
part = f"fault_kind={kind}"
for table in ["cases", "harmonics"]:
    d = compacted / table
    inside = [f for f in files_of(table) if f.parent.name == part]
    with guarded(f"{table}: DuckDB opens only {part}"):
        plan = duckdb.sql(f"EXPLAIN ANALYZE SELECT count(*) FROM read_parquet('{d}/**/*.parquet', "
                          f"hive_partitioning = true) WHERE fault_kind = '{kind}'").fetchall()
        text = "\n".join(str(r[1]) for r in plan)
        m = re.search(r"Total Files Read:\s*(\d+)", text)
        check(f"{table}: DuckDB reads {len(inside)} file(s) for fault_kind = {kind}",
              m and int(m.group(1)) == len(inside), m.group(0) if m else text[-400:])
    with guarded(f"{table}: pyarrow's fragments after the filter"):
        frags = list(ds.dataset(d, format="parquet", partitioning="hive")
                     .get_fragments(filter=ds.field("fault_kind") == kind))
        check(f"{table}: pyarrow keeps the {len(inside)} file(s) of {part}",
              sorted(pathlib.Path(f.path) for f in frags) == sorted(inside),
              [f.path for f in frags])

# DuckDB prunes by speed within a partition on the row-group statistics (cases are sorted by
# speed in each partition): files whose speed range excludes the value are not read.
with guarded("cases: DuckDB skips files by speed"):
    d = compacted / "cases"
    speeds = sorted({r["speed_kt"] for r in pq.read_table(d).to_pylist() if r["speed_kt"] is not None})
    s = speeds[-1]
    def could_hold(f):
        # From the values (pyarrow 26 ignores the min/max parquet-rs writes for doubles).
        pf = pq.ParquetFile(f)
        for g in range(pf.num_row_groups):
            v = [x for x in pf.read_row_group(g, columns=["speed_kt"]).column(0).to_pylist()
                 if x is not None]
            if not v or min(v) <= s <= max(v):
                return True
        return False
    inside = [f for f in files_of("cases") if f.parent.name == part]
    expect = sum(could_hold(f) for f in inside)
    plan = duckdb.sql(f"EXPLAIN ANALYZE SELECT count(*) FROM read_parquet('{d}/**/*.parquet', "
                      f"hive_partitioning = true) WHERE fault_kind = '{kind}' AND speed_kt = {s}"
                      ).fetchall()
    text = "\n".join(str(r[1]) for r in plan)
    m = re.search(r"Row Groups Scanned:\s*(\d+)\s*/\s*(\d+)", text)
    check(f"cases: DuckDB scans only the row groups whose speed range holds {s} kt",
          m and int(m.group(1)) == expect and int(m.group(2)) >= int(m.group(1)),
          (m.group(0) if m else text[-400:], expect, len(inside)))

# pyarrow prunes row groups on the integer copy speed_dkt (it ignores the statistics
# parquet-rs writes for doubles, so speed_kt alone would not prune): the row groups it keeps
# for speed_dkt = 10 s are those whose speed range holds s, read from the values.
with guarded("cases: pyarrow skips row groups by speed_dkt"):
    d = compacted / "cases"
    frags = list(ds.dataset(d, format="parquet", partitioning="hive")
                 .get_fragments(filter=ds.field("fault_kind") == kind))
    want_groups, kept, kept_double = 0, 0, 0
    for f in frags:
        pf = pq.ParquetFile(f.path)
        for g in range(pf.num_row_groups):
            v = [x for x in pf.read_row_group(g, columns=["speed_kt"]).column(0).to_pylist()
                 if x is not None]
            want_groups += (not v) or min(v) <= s <= max(v)
        kept += len(f.subset(filter=ds.field("speed_dkt") == round(10 * s)).row_groups)
        kept_double += len(f.subset(filter=ds.field("speed_kt") == s).row_groups)
    total = sum(f.num_row_groups for f in frags)
    check(f"cases: pyarrow keeps {want_groups} of {total} row groups for speed_dkt = "
          f"{round(10 * s)} in {part}", kept == want_groups and want_groups < total,
          (kept, want_groups, total))
    print(f"pyarrow on {part}: speed_dkt keeps {kept} of {total} row groups, speed_kt "
          f"{kept_double} (it ignores the statistics of doubles parquet-rs writes)")
    rows = pq.read_table(d).to_pylist()
    check("cases: speed_dkt is speed_kt in tenths of a knot, severity_micro severity in "
          "millionths, null with them",
          all(r["speed_dkt"] == (None if r["speed_kt"] is None else round(10 * r["speed_kt"]))
              and r["severity_micro"] == (None if r["severity"] is None
                                          else round(1e6 * r["severity"])) for r in rows),
          rows[:1])

# Garbage in the data pages of the kind's files whose speed range excludes the value (their
# footers intact, so a reader still sees their statistics): a reader that prunes by speed never
# reads those pages; one that read them would fail on them. Each reader must answer the query
# on fault kind and speed with the rows of the intact files.
with guarded("cases: every reader prunes the files of other speeds (garbage in their pages)"):
    outside = [f for f in inside if not could_hold(f)]
    check(f"cases: {part} has files of other speeds than {s} kt to spoil",
          outside and len(outside) < len(inside), (len(outside), len(inside)))
    with tempfile.TemporaryDirectory() as tmp:
        spoilt = pathlib.Path(tmp) / "cases"
        shutil.copytree(compacted / "cases", spoilt)
        for f in outside:
            g = spoilt / f.relative_to(compacted / "cases")
            b = bytearray(g.read_bytes())
            footer = int.from_bytes(b[-8:-4], "little")
            b[4:len(b) - 8 - footer] = b"\xff" * (len(b) - 12 - footer)
            g.write_bytes(bytes(b))
        cols = ["case_id", "fault_name", "speed_kt", "severity"]
        want = bag([r for r in pq.read_table(compacted / "cases").to_pylist()
                    if r["fault_kind"] == kind and r["speed_kt"] == s], cols)
        dkt = round(10 * s)
        readers = {
            "DuckDB (speed_kt)": lambda: duckdb.sql(
                f"SELECT * FROM read_parquet('{spoilt}/**/*.parquet', hive_partitioning = true) "
                f"WHERE fault_kind = '{kind}' AND speed_kt = {s}").pl().to_dicts(),
            "Polars (speed_kt)": lambda: pl.scan_parquet(
                f"{spoilt}/**/*.parquet", hive_partitioning=True).filter(
                (pl.col("fault_kind") == kind) & (pl.col("speed_kt") == s)).collect().to_dicts(),
            "pyarrow (speed_dkt)": lambda: ds.dataset(
                spoilt, format="parquet", partitioning="hive").to_table(
                filter=(ds.field("fault_kind") == kind) & (ds.field("speed_dkt") == dkt)
            ).to_pylist(),
        }
        for name, read in readers.items():
            with guarded(f"cases: {name} answers fault kind and speed without the spoilt files"):
                got = bag(read(), cols)
                check(f"cases: {name} reads only the files of {kind} that hold {s} kt",
                      got == want and len(want) > 0, (len(got), len(want)))

# Garbage everywhere else: every reader must still answer the filtered query.
with tempfile.TemporaryDirectory() as tmp:
    spoilt = pathlib.Path(tmp) / "data"
    shutil.copytree(compacted, spoilt)
    for f in spoilt.glob("*/*/*.parquet"):
        if f.parent.name != part:
            f.write_bytes(b"not a parquet file")
    for table in ["cases", "harmonics"]:
        d = spoilt / table
        want = [r for r in ds.dataset(compacted / table, format="parquet", partitioning="hive")
                .to_table().to_pylist() if r["fault_kind"] == kind]
        cols = [c for c in want[0] if c != "fault_kind"] if want else []
        filtered = {
            "duckdb": lambda: duckdb.sql(
                f"SELECT * FROM read_parquet('{d}/**/*.parquet', hive_partitioning = true) "
                f"WHERE fault_kind = '{kind}'").pl().to_dicts(),
            "polars": lambda: pl.scan_parquet(f"{d}/**/*.parquet", hive_partitioning=True)
            .filter(pl.col("fault_kind") == kind).collect().to_dicts(),
            "pyarrow": lambda: ds.dataset(d, format="parquet", partitioning="hive")
            .to_table(filter=ds.field("fault_kind") == kind).to_pylist(),
            "pandas": lambda: pd.read_parquet(d, filters=[("fault_kind", "==", kind)])
            .to_dict("records"),
        }
        for name, read in filtered.items():
            with guarded(f"{table}: {name} never opens a file outside {part}"):
                got = read()
                check(f"{table}: {name} answers fault_kind = {kind} without the other partitions",
                      bag(got, cols) == bag(want, cols), f"{len(got)} rows, {len(want)} expected")

with guarded("dataset card: Hugging Face datasets loads every table of the compacted dataset"):
    import json
    import os
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("HF_DATASETS_CACHE", str(compacted.parent.parent / ".hf-cache-compacted"))
    import datasets
    datasets.disable_progress_bars()
    manifest = json.loads((compacted.parent / "manifest.json").read_text())
    for table, entry in manifest["tables"].items():
        d = datasets.load_dataset(str(compacted.parent), table, split="train")
        check(f"datasets: compacted config {table} has the manifest's rows",
              d.num_rows == entry["rows"], (d.num_rows, entry["rows"]))

print(f"compacted: {len(kinds)} partitions ({', '.join(kinds)}); pruning checked on {kind}")
TALLY.finish()
