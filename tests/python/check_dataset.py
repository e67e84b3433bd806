"""Reads a rotorfault dataset with pyarrow, DuckDB, Polars and pandas, runs every query of the
README (between the `queries:begin` and `queries:end` markers) against it, and compares each
query's result with the same numbers computed independently: plain Python over the files as
pyarrow.parquet reads them one by one (joins by case_id, filters, baselines by condition_id,
magnitudes from cos and sin).

    python3 tests/python/check_dataset.py OUT/NAME

Run by .ci/run on the smoke campaign, with the packages of tests/python/requirements.txt. Every
check is counted and the run goes on after a failure; each failure is printed with its detail,
the last line is `dataset: N passed, M failed`, and the exit code is 1 when M > 0.
"""

import contextlib
import hashlib
import io
import json
import math
import pathlib
import re
import sys

import duckdb
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from checks import Checks, norm

root = pathlib.Path(sys.argv[1])
data = root / "data"
repo = pathlib.Path(__file__).resolve().parents[2]

TALLY = Checks("dataset")
check = TALLY.check
guarded = TALLY.guarded




def rounded_tol(x):
    """Tolerance of a value the query rounds to 0.1: half a step and the float error."""
    return 0.05 + 1e-9 * max(1.0, abs(x))


def exact_tol(x):
    """Tolerance of a value the query does not round (a mean taken in another order)."""
    return 1e-9 * max(1.0, abs(x))


def angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def is_sorted_by(rows):
    """Whether rows (tuples of the sort columns) are ascending, with nulls first or last."""
    def key(row, nulls_first):
        null = (0 if nulls_first else 2, 0)
        return tuple(null if v is None else (1, v) for v in map(norm, row))

    return any(all(a <= b for a, b in zip(ks, ks[1:]))
               for ks in ([key(r, nf) for r in rows] for nf in (True, False)))


def match_rows(label, actual, expected, nkey, close):
    """Checks that `actual` and `expected` hold the same rows: the first `nkey` fields equal,
    the rest close (close(i, got, want) for value field i). One check per expected row, one for
    rows the query returned that nothing explains."""
    left = [tuple(norm(v) for v in r) for r in actual]
    for want in expected:
        want = tuple(norm(v) for v in want)
        same_key = [i for i, got in enumerate(left) if got[:nkey] == want[:nkey]]
        hit = next((i for i in same_key
                    if all(close(j, left[i][nkey + j], want[nkey + j])
                           for j in range(len(want) - nkey))), None)
        if check(f"{label} row {want[:nkey]}", hit is not None,
                 f"expected {want}, the query has {[left[i] for i in same_key] or 'no such row'}"):
            left.pop(hit)
    check(f"{label}: no rows beyond the independent result", not left, f"extra rows {left[:5]}")


def value_close(got, want, tol):
    if got is None or want is None:
        return got is None and want is None
    return abs(got - want) <= tol(want)


# ---- pyarrow: the directory reads as a dataset, with the documented footer metadata.
cases_ds = ds.dataset(data / "cases", format="parquet").to_table()
harm_ds = ds.dataset(data / "harmonics", format="parquet").to_table()
check("pyarrow: cases has rows", cases_ds.num_rows > 0, cases_ds.num_rows)
check("pyarrow: harmonics has rows", harm_ds.num_rows > 0, harm_ds.num_rows)
case_files = sorted((data / "cases").glob("*.parquet"))
harm_files = sorted((data / "harmonics").glob("*.parquet"))
first = case_files[0]
meta = pq.read_metadata(first).metadata or {}
for key in [b"rotorfault.schema_version", b"rotorfault.campaign", b"rotorfault.campaign_hash",
            b"rotorfault.crate_version", b"rotorfault.conventions", b"rotorfault.columns"]:
    check(f"pyarrow: footer key {key.decode()}", key in meta, sorted(meta))
check("pyarrow: schema version 2", meta.get(b"rotorfault.schema_version") == b"2",
      meta.get(b"rotorfault.schema_version"))
# Schema hygiene: signed integers only, dictionary strings, lists, and every field described
# in its metadata and in the versioned footer key.
schema = pq.read_schema(first)
unsigned = [f.name for f in schema if pa.types.is_unsigned_integer(f.type)]
check("pyarrow: no unsigned integer column (Spark and Trino have none)", not unsigned, unsigned)
check("pyarrow: fault_kind and status are dictionary strings",
      all(pa.types.is_dictionary(schema.field(n).type) for n in ["fault_kind", "status"]),
      [str(schema.field(n).type) for n in ["fault_kind", "status"]])
check("pyarrow: fault_blades is a list of int32",
      schema.field("fault_blades").type == pa.list_(pa.field("item", pa.int32(), nullable=False)),
      schema.field("fault_blades").type)
faults_type = schema.field("faults").type
check("pyarrow: faults is a list of structs",
      pa.types.is_list(faults_type) and pa.types.is_struct(faults_type.value_type)
      and [f.name for f in faults_type.value_type]
      == ["blade", "kind", "severity", "unit", "station", "station_unit"], faults_type)
undocumented = [f.name for f in schema if not (f.metadata or {}).get(b"description")]
check("pyarrow: every field has a description in its metadata", not undocumented, undocumented)
footer_cols = json.loads(meta.get(b"rotorfault.columns", b"{}"))
check("pyarrow: rotorfault.columns lists every field with its unit and description",
      footer_cols.get("schema_version") == "2"
      and [c["name"] for c in footer_cols.get("columns", [])] == schema.names
      and all(c["unit"] == (schema.field(c["name"]).metadata or {}).get(b"unit", b"").decode()
              and c["description"] == schema.field(c["name"]).metadata[b"description"].decode()
              for c in footer_cols.get("columns", [])),
      footer_cols.get("schema_version"))
compression = pq.read_metadata(first).row_group(0).column(0).compression
check("pyarrow: ZSTD compression", compression == "ZSTD", compression)
print(f"pyarrow: {cases_ds.num_rows} cases, {harm_ds.num_rows} harmonic rows")

# ---- The second reader: each file by itself with pyarrow.parquet, as plain Python rows.
per_file = [pq.read_table(f) for f in case_files]
cases = pa.concat_tables(per_file).to_pylist()
harm = pa.concat_tables([pq.read_table(f) for f in harm_files]).to_pylist()
check("second reader: the same cases as the dataset reader", len(cases) == cases_ds.num_rows,
      (len(cases), cases_ds.num_rows))
check("second reader: the same harmonic rows as the dataset reader",
      len(harm) == harm_ds.num_rows, (len(harm), harm_ds.num_rows))
plan_cases = int(meta.get(b"rotorfault.plan_cases", b"-1"))
check("cases: one row per planned case (footer rotorfault.plan_cases)",
      len(cases) == plan_cases, (len(cases), plan_cases))
for f, t in zip(case_files, per_file):
    m = pq.read_metadata(f).metadata or {}
    n = int(m.get(b"rotorfault.chunk_cases", b"-1"))
    check(f"cases: {f.name} holds rotorfault.chunk_cases rows", t.num_rows == n, (t.num_rows, n))
# The library's own account of what it wrote (manifest.json, written by run and finalize).
manifest_path = root / "manifest.json"
if check("manifest.json exists", manifest_path.exists(), manifest_path):
    manifest = json.loads(manifest_path.read_text())
    statuses = {}
    for c in cases:
        statuses[c["status"]] = statuses.get(c["status"], 0) + 1
    check("manifest: status_counts are the cases' statuses",
          manifest.get("status_counts") == statuses, (manifest.get("status_counts"), statuses))
    derived_rows = {t: sum(pq.read_metadata(f).num_rows for f in (data / t).glob("*.parquet"))
                    for t in ["deltas", "features"]}
    for table, rows_read in [("cases", len(cases)), ("harmonics", len(harm))] + sorted(derived_rows.items()):
        entry = manifest.get("tables", {}).get(table, {})
        check(f"manifest: {table} rows", entry.get("rows") == rows_read,
              (entry.get("rows"), rows_read))
        files = sorted(f["path"] for f in entry.get("files", []))
        on_disk = sorted(str(f.relative_to(root)) for f in (data / table).glob("*.parquet"))
        check(f"manifest: {table} files", files == on_disk, (files, on_disk))
        for f in entry.get("files", []):
            path = root / f["path"]
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            check(f"manifest: {f['path']} SHA-256 (as hashlib computes it)",
                  f.get("sha256") == digest, (f.get("sha256"), digest))
            # Every page's CRC-32, checked by pyarrow (as the Parquet format defines it).
            try:
                n = pq.ParquetFile(path, page_checksum_verification=True).read().num_rows
                check(f"{f['path']}: pyarrow verifies its page checksums", n == f["rows"],
                      (n, f["rows"]))
            except Exception as e:  # noqa: BLE001 - any failure is the finding
                check(f"{f['path']}: pyarrow verifies its page checksums", False, repr(e))
# The checksums are there: a flipped bit inside a page of the first harmonics file is an error
# for pyarrow's verifying reader.
first = sorted((data / "harmonics").glob("*.parquet"))[0]
col = pq.read_metadata(first).row_group(0).column(
    pq.read_schema(first).get_field_index("cos"))
start = col.dictionary_page_offset or col.data_page_offset
damaged = bytearray(first.read_bytes())
damaged[start + col.total_compressed_size * 3 // 4] ^= 0x10
try:
    pq.ParquetFile(pa.BufferReader(bytes(damaged)), page_checksum_verification=True).read()
    check("pyarrow finds a flipped bit in a page by its CRC", False, first)
except OSError as e:
    check("pyarrow finds a flipped bit in a page by its CRC", "CRC" in str(e) or "checksum" in str(e).lower(), repr(e))
by_id = {c["case_id"]: c for c in cases}
check("cases: case_id unique", len(by_id) == len(cases), (len(by_id), len(cases)))
converged = {c["case_id"] for c in cases if c["status"] == "converged"}
harm_ids = {h["case_id"] for h in harm}
check("harmonics: rows for the converged cases only", harm_ids == converged,
      f"converged without rows {sorted(converged - harm_ids)[:5]}, "
      f"rows without a converged case {sorted(harm_ids - converged)[:5]}")
bad = [h for h in harm if h["harmonic"] > 0 and h["source"] != "track"
       and (abs(h["magnitude"] - math.hypot(h["cos"], h["sin"])) > exact_tol(h["magnitude"])
            or (h["magnitude"] > 1e-9
                and angle_diff(h["phase_deg"], math.degrees(math.atan2(h["sin"], h["cos"])))
                > 1e-6))]
check("harmonics: magnitude = hypot(cos, sin), phase = atan2(sin, cos)", not bad, bad[:3])


def harmonic_rows(source, component, harmonic, blade=None):
    """{case_id: [rows]} of one source, component and harmonic (and blade)."""
    out = {}
    for h in harm:
        if (h["source"] == source and h["component"] == component and h["harmonic"] == harmonic
                and (blade is None or h["blade"] == blade)):
            out.setdefault(h["case_id"], []).append(h)
    return out


def one_per_case(label, rows):
    """Checks every converged case has exactly one row; returns {case_id: row}."""
    many = {k: len(v) for k, v in rows.items() if len(v) != 1}
    check(f"{label}: one row per converged case", set(rows) == converged and not many,
          f"{len(rows)} cases with rows of {len(converged)} converged, repeated {many}")
    return {k: v[0] for k, v in rows.items()}


hub_fx1 = one_per_case("hub fx 1/rev", harmonic_rows("hub", "fx", 1))
hub_fz1 = one_per_case("hub fz 1/rev", harmonic_rows("hub", "fz", 1))

# ---- DuckDB: the join of the issue, 1/rev longitudinal hub force by fault and severity.
with guarded("duckdb: the 1/rev Fx join runs"):
    rows = duckdb.sql(f"""
        SELECT c.fault_name, c.severity, c.severity_unit, c.speed_kt, h.magnitude AS fx_1rev_lb,
               c.dissimilarity
        FROM '{data}/cases/*.parquet' c
        JOIN '{data}/harmonics/*.parquet' h USING (case_id)
        WHERE h.source = 'hub' AND h.component = 'fx' AND h.harmonic = 1
        ORDER BY c.fault_name, c.severity, c.speed_kt
    """).fetchall()
    check("duckdb: one 1/rev Fx row per converged case", len(rows) == len(converged),
          (len(rows), len(converged)))
    check("duckdb: every case converged", len(converged) == len(cases),
          sorted(c["status"] for c in cases if c["status"] != "converged"))
    # Identical blades transmit no 1/rev hub force; a wet blade does (seed 000: about 2400 lb).
    # (A baseline of a dissimilar rotor, `dissimilarity` not empty, has a 1/rev of its own.)
    base = [r for r in rows if r[0] == "baseline" and not r[5]]
    wet = [r for r in rows if r[0] == "moisture"]
    if base or not any(c["dissimilarity"] for c in cases):
        check("physics: a baseline of identical blades has no 1/rev Fx (< 1 lb)",
              base and all(r[4] < 1.0 for r in base), base)
    check("physics: a wet blade has a 1/rev Fx (> 500 lb)", wet and all(r[4] > 500.0 for r in wet),
          wet)
    kv = duckdb.sql(f"SELECT key FROM parquet_kv_metadata('{first}')").fetchall()
    check("duckdb: footer key rotorfault.campaign_hash",
          any(k[0] == b"rotorfault.campaign_hash" for k in kv), kv)
    print(f"duckdb: {len(rows)} rows of 1/rev Fx by fault and severity")


# ---- The list and struct columns, as DuckDB unnests them, against the scalar columns.
with guarded("duckdb: faults unnest to one row per seeded fault"):
    per_fault = duckdb.sql(f"""
        SELECT case_id, f.blade, f.kind, f.severity, f.unit
        FROM (SELECT case_id, unnest(faults) AS f FROM '{data}/cases/*.parquet')
    """).fetchall()
    check("duckdb: one unnested fault per counted fault",
          len(per_fault) == sum(c["fault_count"] for c in cases),
          (len(per_fault), sum(c["fault_count"] for c in cases)))
    first_fault = {}
    for r in per_fault:
        first_fault.setdefault(r[0], r)
    singles = [c for c in cases if c["fault_count"] == 1]
    check("duckdb: a single fault's struct is its blade, kind, severity and unit columns",
          singles and all(first_fault[c["case_id"]][1:] == (c["fault_blade"], c["fault_kind"],
                                                           c["severity"], c["severity_unit"])
                          for c in singles),
          [(first_fault.get(c["case_id"]), c["fault_blade"], c["fault_kind"]) for c in singles][:3])
    on_2 = duckdb.sql(f"""SELECT count(*) FROM '{data}/cases/*.parquet'
                          WHERE list_contains(fault_blades, 2)""").fetchall()[0][0]
    check("duckdb: list_contains(fault_blades, 2) counts the cases with a fault on blade 2",
          on_2 == sum(2 in c["fault_blades"] for c in cases), on_2)


# ---- The derived tables finalize writes, against plain Python over the per-file rows.
def ident(s):
    """A name as a column-name part (schemas/features.md): lower-case ASCII letters and digits,
    anything else `_`."""
    return "".join(ch.lower() if ch.isascii() and ch.isalnum() else "_" for ch in s)


def feature_names(h, shared):
    """{part: column} of one harmonics row, by the naming rule of schemas/features.md."""
    blade = f"_b{h['blade']}" if h["blade"] is not None else ""
    p = f"{ident(h['source'])}_{ident(h['component'])}{blade}_{h['harmonic']}p"
    u = ident(h["unit"])
    if h["harmonic"] == 0:
        return {"cos": f"{p}_{u}"}
    return {"cos": f"{p}_cos_{u}", "sin": f"{p}_sin_{u}", "magnitude": f"{p}_mag_{u}",
            "phase_deg": f"{p}_phase_deg_{u}" if shared else f"{p}_phase_deg"}


def hkey(h):
    return (h["source"], h["component"], h["blade"], h["harmonic"], h["unit"])


first_baseline = {}
for c in sorted(cases, key=lambda c: c["case_index"]):
    if c["fault_kind"] == "none":
        first_baseline.setdefault(c["condition_id"], c["case_id"])
harm_of = {}
for h in harm:
    harm_of.setdefault(h["case_id"], {})[hkey(h)] = h
want_deltas = {}
for c in cases:
    b = first_baseline.get(c["condition_id"])
    if c["fault_kind"] == "none" or b is None:
        continue
    for k, h in harm_of.get(c["case_id"], {}).items():
        hb = harm_of.get(b, {}).get(k)
        if hb is not None:
            want_deltas[(c["case_id"],) + k] = (b, h["cos"] - hb["cos"], h["sin"] - hb["sin"])


def check_deltas(label, got_rows):
    """Checks rows of the deltas table (dicts) against the per-file computation."""
    got = {(r["case_id"], r["source"], r["component"], r["blade"], r["harmonic"], r["unit"]): r
           for r in got_rows}
    check(f"{label}: one row per faulted case and quantity its baseline has",
          len(got) == len(got_rows) and set(got) == set(want_deltas),
          f"{len(got_rows)} rows, {len(got)} keys, {len(want_deltas)} expected; "
          f"missing {sorted(set(want_deltas) - set(got))[:3]}, extra {sorted(set(got) - set(want_deltas))[:3]}")
    bad = []
    for k, (b, dc, ds_) in want_deltas.items():
        r = got.get(k)
        if r is None:
            continue
        m = math.hypot(dc, ds_)
        ok = (r["baseline_case_id"] == b and value_close(r["cos"], dc, exact_tol)
              and value_close(r["sin"], ds_, exact_tol) and value_close(r["magnitude"], m, exact_tol)
              and (m < 1e-9 or angle_diff(r["phase_deg"], math.degrees(math.atan2(ds_, dc))) < 1e-6))
        c = by_id[k[0]]
        ok = ok and (r["fault_name"], r["fault_kind"], norm(r["fault_blade"]), norm(r["severity"])) == \
            (c["fault_name"], c["fault_kind"], norm(c["fault_blade"]), norm(c["severity"]))
        if not ok:
            bad.append((k, r, (b, dc, ds_)))
    check(f"{label}: values are the faulted case's minus its baseline's", not bad, bad[:2])
    return len(got_rows)


manifest_tables = json.loads(manifest_path.read_text()).get("tables", {}) if manifest_path.exists() else {}
for table in ["deltas", "features"]:
    check(f"manifest: lists the derived table {table}", table in manifest_tables, sorted(manifest_tables))
with guarded("derived: the deltas table"):
    deltas_t = pq.read_table(data / "deltas")
    print(f"deltas: {check_deltas('deltas table (pyarrow)', deltas_t.to_pylist())} rows checked")
with guarded("derived: the features table"):
    feat = pq.read_table(data / "features")
    rows = feat.to_pylist()
    check("features: one row per case, in case_index order",
          [r["case_id"] for r in rows] == [c["case_id"] for c in sorted(cases, key=lambda c: c["case_index"])],
          len(rows))
    units_of = {}
    for h in harm:
        units_of.setdefault((h["source"], h["component"], h["blade"], h["harmonic"]), set()).add(h["unit"])
    want_cols, want_cells, col_unit = {}, {}, {}
    for h in harm:
        shared = len(units_of[(h["source"], h["component"], h["blade"], h["harmonic"])]) > 1
        for part, name in feature_names(h, shared).items():
            want_cols[name] = True
            want_cells[(h["case_id"], name)] = h[part]
            col_unit[name] = "deg" if part == "phase_deg" else h["unit"]
    labels = ["case_id", "case_index", "condition_id", "baseline_case_id", "fault_name",
              "fault_kind", "fault_blade", "fault_blades", "fault_count", "severity",
              "severity_unit", "draw", "rotor", "speed_kt", "mu", "weight_lb", "ct_over_sigma",
              "altitude_ft", "density_kg_m3", "status"]
    names = feat.schema.names
    check("features: the label columns, then one column per quantity, harmonic and part",
          names[:len(labels)] == labels and set(names[len(labels):]) == set(want_cols)
          and len(names) == len(labels) + len(want_cols),
          f"labels {names[:len(labels)]}; missing {sorted(set(want_cols) - set(names))[:4]}, "
          f"extra {sorted(set(names[len(labels):]) - set(want_cols))[:4]}")
    bad = []
    for r in rows:
        c = by_id[r["case_id"]]
        for k in labels:
            want = first_baseline.get(c["condition_id"]) if k == "baseline_case_id" and \
                c["fault_kind"] != "none" else (None if k == "baseline_case_id" else c[k])
            if norm(r[k]) != norm(want):
                bad.append((r["case_id"], k, r[k], want))
        for name in want_cols:
            if name in r and not value_close(norm(r[name]), want_cells.get((r["case_id"], name)), exact_tol):
                bad.append((r["case_id"], name, r[name], want_cells.get((r["case_id"], name))))
    check("features: every cell is the case's label or its harmonics row's value (null without one)",
          not bad, bad[:3])
    wrong_units = [(n, feat.schema.field(n).metadata) for n in want_cols if n in names
                   and (feat.schema.field(n).metadata or {}).get(b"unit", b"").decode() != col_unit[n]]
    check("features: each column's unit in its field metadata", not wrong_units, wrong_units[:3])
    print(f"features: {len(rows)} rows x {len(names)} columns checked")
    # Polars and DuckDB read the same table.
    check("features: Polars reads the same shape", pl.read_parquet(data / "features" / "*.parquet").shape
          == (len(rows), len(names)))
    check("deltas: DuckDB counts the same rows",
          duckdb.sql(f"SELECT count(*) FROM '{data}/deltas/*.parquet'").fetchall()[0][0] == deltas_t.num_rows)
with guarded("dataset card: Hugging Face datasets loads every table by name"):
    import os
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("HF_DATASETS_CACHE", str(root.parent / ".hf-cache"))
    import datasets
    datasets.disable_progress_bars()
    for table, entry in manifest_tables.items():
        d = datasets.load_dataset(str(root), table, split="train")
        check(f"datasets: config {table} has the manifest's rows", d.num_rows == entry["rows"],
              (d.num_rows, entry["rows"]))
    d = datasets.load_dataset(str(root), "features", split="train")
    check("datasets: features columns as pyarrow reads them", d.column_names == feat.schema.names)
    check("datasets: features values as pyarrow reads them",
          d.data.table.column("hub_fz_1p_mag_lb").to_pylist() == feat.column("hub_fz_1p_mag_lb").to_pylist())


# ---- The README's queries, each against an independent computation.
def check_query_1(n, code):
    """1/rev Fx magnitude and phase of each converged case, ordered by fault and severity."""
    rel = duckdb.sql(code)
    cols = ["fault_name", "severity", "severity_unit", "mu", "fx_1rev_lb", "phase_deg"]
    check(f"query {n}: columns", rel.columns == cols, rel.columns)
    got = rel.fetchall()
    label = f"query {n} (1/rev Fx by fault)"
    check(f"{label}: one row per converged case", len(got) == len(converged),
          (len(got), len(converged)))
    check(f"{label}: ordered by fault_name, severity", is_sorted_by([r[:2] for r in got]),
          [r[:2] for r in got])
    want = []
    for cid in converged:
        c, h = by_id[cid], hub_fx1.get(cid)
        if h is None:
            continue
        want.append((c["fault_name"], c["severity"], c["severity_unit"], c["mu"],
                     math.hypot(h["cos"], h["sin"]),
                     math.degrees(math.atan2(h["sin"], h["cos"]))))
    match_rows(label, got, want, 4,
               lambda j, g, w: value_close(g, w, rounded_tol) if j == 0
               else (g is not None and angle_diff(g, w) <= rounded_tol(w)))
    return len(got)


def check_query_2(n, code):
    """|change of the 1/rev Fz vector| of each faulted case from its condition's baseline."""
    rel = duckdb.sql(code)
    cols = ["fault_name", "severity", "fault_blades", "dfz_1rev_lb"]
    check(f"query {n}: columns", rel.columns == cols, rel.columns)
    got = rel.fetchall()
    label = f"query {n} (1/rev Fz change from the baseline)"
    baselines = {}
    for c in cases:
        if c["fault_kind"] == "none":
            baselines.setdefault(c["condition_id"], []).append(c["case_id"])
    faulted = [c for c in cases if c["fault_kind"] != "none"]
    orphans = [c["case_id"] for c in faulted if len(baselines.get(c["condition_id"], [])) != 1]
    check("cases: every faulted case has one baseline with its condition_id", not orphans,
          orphans[:5])
    # The dataset implies one row per faulted case that converged beside a converged baseline.
    implied = [c for c in faulted if c["case_id"] in converged
               and any(b in converged for b in baselines.get(c["condition_id"], []))]
    check(f"{label}: one row per converged faulted case", len(got) == len(implied),
          (len(got), len(implied)))
    check(f"{label}: ordered by the change, largest first",
          all(a[3] >= b[3] for a, b in zip(got, got[1:])), [r[3] for r in got])
    want = []
    for d in faulted:
        for b in baselines.get(d["condition_id"], []):
            if d["case_id"] in hub_fz1 and b in hub_fz1:
                hd, hb = hub_fz1[d["case_id"]], hub_fz1[b]
                want.append((d["fault_name"], d["severity"], d["fault_blades"],
                             math.hypot(hd["cos"] - hb["cos"], hd["sin"] - hb["sin"])))
    match_rows(label, got, want, 3, lambda j, g, w: value_close(g, w, rounded_tol))
    return len(got)


def check_query_3(n, scope):
    """Polars: mean 1/rev hub magnitude per fault, severity and component."""
    df = scope.get("fx1")
    if not check(f"query {n}: binds a Polars DataFrame fx1", isinstance(df, pl.DataFrame),
                 type(df)):
        return 0
    cols = ["fault_name", "severity", "component", "magnitude_1rev"]
    check(f"query {n}: columns", df.columns == cols, df.columns)
    got = df.select(cols).rows()
    label = f"query {n} (Polars mean 1/rev hub magnitude)"
    groups = {}
    for h in harm:
        if h["source"] == "hub" and h["harmonic"] == 1:
            c = by_id[h["case_id"]]
            groups.setdefault((c["fault_name"], c["severity"], h["component"]), []).append(
                math.hypot(h["cos"], h["sin"]))
    # The dataset implies one row per fault and severity that converged, times the six components.
    pairs = {(by_id[cid]["fault_name"], by_id[cid]["severity"]) for cid in converged}
    check(f"{label}: six components per converged fault and severity",
          len(got) == 6 * len(pairs), (len(got), 6 * len(pairs)))
    check(f"{label}: ordered by fault_name, severity, component",
          is_sorted_by([r[:3] for r in got]), [r[:3] for r in got])
    want = [k + (math.fsum(v) / len(v),) for k, v in groups.items()]
    match_rows(label, got, want, 3, lambda j, g, w: value_close(g, w, exact_tol))
    return len(got)


def check_query_4(n, scope):
    """pandas: one wide row per case, blade 1 tip harmonic magnitudes beside its fault."""
    df = scope.get("features")
    if not check(f"query {n}: binds a pandas DataFrame features", isinstance(df, pd.DataFrame),
                 type(df)):
        return 0
    label = f"query {n} (pandas wide tip features)"
    tips = {}
    for h in harm:
        if h["source"] == "tip" and h["blade"] == 1:
            tips.setdefault(h["case_id"], {}).setdefault(
                f"tip_{h['component']}_{h['harmonic']}p_mag", []).append(
                math.hypot(h["cos"], h["sin"]) if h["harmonic"] > 0 else abs(h["cos"]))
    names = sorted({k for t in tips.values() for k in t})
    repeated = [(cid, k) for cid, t in tips.items() for k, v in t.items() if len(v) != 1]
    check("harmonics: one blade 1 tip row per case, component and harmonic", not repeated,
          repeated[:5])
    full = [cid for cid in converged if set(tips.get(cid, {})) != set(names)]
    check("harmonics: every converged case has every blade 1 tip harmonic", not full, full[:5])
    fields = ["fault_kind", "fault_blade", "severity"]
    check(f"{label}: columns", list(df.columns[:3]) == fields and sorted(df.columns[3:]) == names,
          list(df.columns))
    check(f"{label}: one row per case (the dataset's cases)",
          len(df) == len(cases) and set(df.index) == set(by_id), (len(df), len(cases)))
    if not df.index.is_unique:
        check(f"{label}: case_id unique", False, df.index[df.index.duplicated()].tolist()[:5])
        return len(df)
    for cid, c in by_id.items():
        if cid not in df.index:
            continue  # counted above
        row = df.loc[cid]
        bad = []
        for f in fields:
            g, w = (norm(row[f]) if f in df.columns else "missing"), c[f]
            exact = isinstance(w, str) or w is None or g is None
            if g == "missing" or not (g == w if exact else abs(g - w) <= exact_tol(w)):
                bad.append((f, g, w))
        for k in names:
            g = norm(row[k]) if k in df.columns else "missing"
            w = tips.get(cid, {}).get(k, [None])[0]
            if g == "missing" or not value_close(g, w, exact_tol):
                bad.append((k, g, w))
        check(f"{label} row {cid} ({c['fault_name']})", not bad, f"(column, query, expected) {bad}")
    return len(df)


def check_query_5(n, code):
    """The deltas table computed in SQL: the same rows as the per-file computation, and as the
    table finalize wrote."""
    rel = duckdb.sql(code)
    cols = [c for c in pq.read_schema(next((data / "deltas").glob("*.parquet"))).names]
    check(f"query {n}: the deltas table's columns", rel.columns == cols, (rel.columns, cols))
    got = [dict(zip(rel.columns, r)) for r in rel.fetchall()]
    check_deltas(f"query {n} (deltas in SQL)", got)
    table = {(r["case_id"], r["source"], r["component"], r["blade"], r["harmonic"], r["unit"]): r
             for r in pq.read_table(data / "deltas").to_pylist()}
    differ = [r for r in got if any(
        not value_close(norm(r[k]), norm(table.get((r["case_id"], r["source"], r["component"],
                                                     r["blade"], r["harmonic"], r["unit"]), {}).get(k)),
                        exact_tol) if isinstance(r[k], float) else
        r[k] != table.get((r["case_id"], r["source"], r["component"], r["blade"], r["harmonic"],
                           r["unit"]), {}).get(k)
        for k in cols if k != "phase_deg")]
    check(f"query {n}: equals the deltas table finalize wrote", not differ and len(got) == len(table),
          (len(got), len(table), differ[:2]))
    return len(got)


# Position in the README's queries block -> (language, check). A new query needs its own check.
CHECKS = [("sql", check_query_1), ("sql", check_query_2),
          ("python", check_query_3), ("python", check_query_4), ("sql", check_query_5)]

readme = (repo / "README.md").read_text()
block = readme.split("<!-- queries:begin -->")[1].split("<!-- queries:end -->")[0]
shown = "out/ganguli1995_forward"
queries = re.findall(r"```(\w+)\n(.*?)```", block, re.S)
check("README: the queries block has the checked number of queries", len(queries) == len(CHECKS),
      f"{len(queries)} queries, {len(CHECKS)} checks")
for n, (lang, code) in enumerate(queries, start=1):
    if not check(f"README query {n} has an independent check", n <= len(CHECKS),
                 f"query {n} has no independent check ({lang}: {code.splitlines()[0]!r})"):
        continue
    want_lang, fn = CHECKS[n - 1]
    if not check(f"README query {n} is {want_lang}", lang == want_lang, lang):
        continue
    check(f"README query {n} reads {shown}", shown in code, code)
    code = code.replace(shown, str(root))
    with guarded(f"README query {n} runs and is checked"):
        if lang == "sql":
            rows_checked = fn(n, code)
        else:
            scope = {}
            shown_out = io.StringIO()
            with contextlib.redirect_stdout(shown_out):
                exec(compile(code, f"README.md query {n}", "exec"), scope)
            check(f"README query {n} prints its result", shown_out.getvalue().strip())
            rows_checked = fn(n, scope)
        print(f"README query {n} ({lang}): {rows_checked} rows compared")

TALLY.finish()
