"""The binary against a real S3-compatible server (moto's, on loopback): a run killed mid-way
(SIGKILL after its first chunk's upload) and resumed from another machine (another cache dir,
so another local copy) leaves in the bucket the rows of a local run; the smoke campaign run
into the bucket holds the local run's files, verifies, compacts in place, verifies again from
a copy that still holds the replaced chunk files, and reads back from the bucket, chunked and
compacted, in DuckDB (httpfs), pyarrow and Polars with the local run's rows; a filter on the
fault kind opens only that partition's objects; `evaluate --calibrate` on the bucket uploads its
calibration, which another machine's `evaluate` then reads; a bucket that does not exist is a
clean error, not a panic.

    python3 tests/python/check_s3.py BIN OUT/smoke

BIN is the rotorfault binary and OUT/smoke an unsharded local run of campaigns/smoke.toml.
Needs the packages of tests/python/requirements-s3.txt (DuckDB 1.5.5 with its httpfs wheel).
The last line is `s3: N passed, M failed`, and the exit code is 1 when M > 0.
"""

import atexit
import hashlib
import json
import os
import pathlib
import re
import socket
import subprocess
import sys
import tempfile
import time
import types
import urllib.error
import urllib.request

import boto3
import duckdb
import duckdb_extension_httpfs
import polars as pl
import pyarrow.dataset as ds
import pyarrow.fs as pafs

from checks import Checks, bag

REPO = pathlib.Path(__file__).resolve().parents[2]
CAMPAIGN = "campaigns/smoke.toml"
# The killed run: 1005 cases in 16 chunks, seconds on one thread (smoke's 10 take 0.1 s, too
# short to be killed between two chunks).
KILLED = "campaigns/bench_forward_1000.toml"
BUCKET, KEY, SECRET, REGION = "rotorfault-ci", "testing", "testing", "us-east-1"
CHUNK = re.compile(r"data/cases/part-[^/]*\.parquet")  # a run's cases part, not a staging file
HTTPFS = (pathlib.Path(duckdb_extension_httpfs.__file__).parent / "extensions"
          / f"v{duckdb.__version__}" / "httpfs.duckdb_extension")
READERS = ["DuckDB", "pyarrow", "Polars"]
TALLY = Checks("s3")
check = TALLY.check
guarded = TALLY.guarded



def start_moto(log):
    """moto's server on a free loopback port, once it answers; stopped at exit in any case."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "moto.server", "-H", "127.0.0.1", "-p",
                             str(port)], stdout=log, stderr=subprocess.STDOUT)
    atexit.register(stop, proc)
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2).close()
            return proc, port
        except urllib.error.HTTPError:
            return proc, port  # an error status is an answer
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"moto's server did not answer (exit {proc.poll()})")
            time.sleep(0.1)


def stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def connect(port):
    """A boto3 client and each reader's handle on the server."""
    endpoint = f"http://127.0.0.1:{port}"
    con = duckdb.connect(config={"autoinstall_known_extensions": False,
                                 "autoload_known_extensions": False})
    con.execute(f"LOAD '{HTTPFS}'")
    con.execute(f"CREATE SECRET moto (TYPE s3, KEY_ID '{KEY}', SECRET '{SECRET}', REGION "
                f"'{REGION}', ENDPOINT '127.0.0.1:{port}', URL_STYLE 'path', USE_SSL false)")
    return types.SimpleNamespace(
        endpoint=endpoint, duckdb=con,
        s3=boto3.client("s3", endpoint_url=endpoint, aws_access_key_id=KEY,
                        aws_secret_access_key=SECRET, region_name=REGION),
        fs=pafs.S3FileSystem(endpoint_override=f"127.0.0.1:{port}", scheme="http",
                             access_key=KEY, secret_key=SECRET, region=REGION),
        polars={"aws_access_key_id": KEY, "aws_secret_access_key": SECRET,
                "aws_region": REGION, "aws_endpoint_url": endpoint, "aws_allow_http": "true"})


def keys(s3, prefix):
    """The keys under BUCKET/prefix, without the prefix."""
    pages = s3.get_paginator("list_objects_v2").paginate(Bucket=BUCKET, Prefix=prefix)
    return sorted(o["Key"][len(prefix):] for p in pages for o in p.get("Contents", []))


def visible(key):
    """Not hidden (a lock, a staging file) nor under a hidden directory."""
    return not any(p.startswith(".") for p in pathlib.PurePosixPath(key).parts)


def read(reader, h, d, hive, kind=None):
    """The rows (dicts) of the table BUCKET/d: its files, or with `hive` its fault_kind=*
    directories; with `kind`, only fault_kind = kind."""
    glob = f"s3://{BUCKET}/{d}/{'**/' if hive else ''}*.parquet"
    if reader == "DuckDB":
        where = f" WHERE fault_kind = '{kind}'" if kind else ""
        rel = h.duckdb.sql(f"SELECT * FROM read_parquet('{glob}', hive_partitioning = "
                           f"{str(hive).lower()}){where}")
        return [dict(zip(rel.columns, r)) for r in rel.fetchall()]
    if reader == "pyarrow":
        data = ds.dataset(f"{BUCKET}/{d}", filesystem=h.fs, format="parquet",
                          partitioning="hive" if hive else None)
        return data.to_table(filter=ds.field("fault_kind") == kind if kind else None).to_pylist()
    lf = pl.scan_parquet(glob, storage_options=h.polars, hive_partitioning=hive)
    return (lf.filter(pl.col("fault_kind") == kind) if kind else lf).collect().to_dicts()


def local_tables(local):
    """Each table of the local dataset as pyarrow reads it: its rows, the columns compared (all
    but the wall times, which differ from run to run), and each case's fault kind."""
    tables = {t: ds.dataset(local / "data" / t, format="parquet").to_table()
              for t in ["cases", "harmonics"]}
    kinds = {r["case_id"]: r["fault_kind"] for r in tables["cases"].to_pylist()}
    return {t: (v.to_pylist(), [c for c in v.schema.names if "wall_time" not in c])
            for t, v in tables.items()}, kinds


def same_rows(h, local, prefix, hive, label=""):
    """Each reader gives the local dataset's rows for each table of s3://BUCKET/prefix."""
    tables, kinds = local_tables(local)
    for table, (want, cols) in tables.items():
        for reader in READERS:
            name = (f"{label + ': ' if label else ''}{table}: {reader}{' (hive)' if hive else ''}"
                     f" reads s3://{BUCKET}/{prefix}")
            with guarded(name):
                got = read(reader, h, f"{prefix}/data/{table}", hive)
                check(f"{name}: the local dataset's rows", bag(got, cols) == bag(want, cols),
                      f"{len(got)} rows, {len(want)} expected")
                if hive:
                    wrong = [r for r in got if str(r["fault_kind"]) != kinds[r["case_id"]]]
                    check(f"{name}: fault_kind from the path is the case's", not wrong, wrong[:2])


def manifest_matches(h, prefix, label):
    """manifest.json in the bucket lists exactly its data objects, with their sizes and SHA-256
    (what finalize --verify checks, recomputed here from the objects)."""
    m = json.loads(h.s3.get_object(Bucket=BUCKET, Key=f"{prefix}/manifest.json")["Body"].read())
    listed = {f["path"]: f for t in m["tables"].values() for f in t["files"]}
    data = [k for k in keys(h.s3, f"{prefix}/") if k.startswith("data/") and visible(k)]
    check(f"{label}: manifest.json lists exactly the data objects", sorted(listed) == data,
          f"unlisted {sorted(set(data) - set(listed))[:4]}, "
          f"gone {sorted(set(listed) - set(data))[:4]}")
    bad = []
    for k in set(data) & set(listed):
        body = h.s3.get_object(Bucket=BUCKET, Key=f"{prefix}/{k}")["Body"].read()
        if [len(body), hashlib.sha256(body).hexdigest()] != [listed[k][f] for f in
                                                              ("bytes", "sha256")]:
            bad.append(k)
    check(f"{label}: each object has the size and SHA-256 of manifest.json", not bad, bad[:4])


def pruning(h, local, prefix):
    """A filter on fault_kind opens only that partition's objects: DuckDB's and pyarrow's own
    account, then every reader on a copy whose other objects are garbage (as check_compact.py)."""
    files = {t: [k for k in keys(h.s3, f"{prefix}/data/{t}/") if k.endswith(".parquet")]
             for t in ["cases", "harmonics"]}
    kinds = sorted({k.split("/")[0].split("=", 1)[1] for k in files["cases"] if "=" in k})
    if not check("7. the bucket's cases are in fault_kind=* partitions", kinds, files["cases"]):
        return
    kind, part = kinds[0], f"fault_kind={kinds[0]}"  # sorts first: the schema comes from it
    for table, names in files.items():
        d = f"{prefix}/data/{table}"
        inside = sorted(f"{BUCKET}/{d}/{k}" for k in names if k.startswith(part + "/"))
        with guarded(f"{table}: DuckDB on S3 opens only {part}"):
            plan = h.duckdb.sql(f"EXPLAIN ANALYZE SELECT count(*) FROM read_parquet('s3://"
                                f"{BUCKET}/{d}/**/*.parquet', hive_partitioning = true) "
                                f"WHERE fault_kind = '{kind}'").fetchall()
            text = "\n".join(str(r[1]) for r in plan)
            m = re.search(r"Total Files Read:\s*(\d+)", text)
            check(f"{table}: DuckDB reads {len(inside)} of {len(names)} objects for {part}",
                  inside and m and int(m.group(1)) == len(inside), m.group(0) if m else text[-400:])
        with guarded(f"{table}: pyarrow's fragments on S3 after the filter"):
            got = sorted(f.path for f in ds.dataset(
                f"{BUCKET}/{d}", filesystem=h.fs, format="parquet", partitioning="hive")
                .get_fragments(filter=ds.field("fault_kind") == kind))
            check(f"{table}: pyarrow keeps the {len(inside)} object(s) of {part}",
                  got == inside, got)
        for k in names:  # the copy: the partition's objects, garbage for the others
            dst = {"Bucket": BUCKET, "Key": f"spoilt/{d}/{k}"}
            if k.startswith(part + "/"):
                h.s3.copy_object(**dst, CopySource={"Bucket": BUCKET, "Key": f"{d}/{k}"})
            else:
                h.s3.put_object(**dst, Body=b"not a parquet file")
    tables, case_kinds = local_tables(local)
    for table, (rows, cols) in tables.items():
        want = [r for r in rows if case_kinds[r["case_id"]] == kind]
        for reader in READERS:
            with guarded(f"{table}: {reader} never opens an object outside {part}"):
                got = read(reader, h, f"spoilt/{prefix}/data/{table}", True, kind)
                check(f"{table}: {reader} answers fault_kind = {kind} without the other "
                      "partitions' objects", bag(got, cols) == bag(want, cols),
                      f"{len(got)} rows, {len(want)} expected")


def steps(tmp, bin_path, local, port):
    runs, prefix = f"s3://{BUCKET}/runs", "runs/smoke"
    url = f"{runs}/smoke"
    h = connect(port)
    with guarded("1. a bucket on moto's server"):
        h.s3.create_bucket(Bucket=BUCKET)
        check("1. the bucket exists", BUCKET in [b["Name"] for b in h.s3.list_buckets()["Buckets"]])
    env = {k: v for k, v in os.environ.items() if not k.startswith("AWS_")}
    env.update(AWS_ACCESS_KEY_ID=KEY, AWS_SECRET_ACCESS_KEY=SECRET, AWS_REGION=REGION,
               AWS_ENDPOINT_URL=h.endpoint, AWS_ALLOW_HTTP="true", NO_PROXY="127.0.0.1")

    def rf(machine, *args, wait=True):
        """BIN on a machine: its own cache dir (its mirror of the bucket)."""
        e = dict(env, ROTORFAULT_CACHE_DIR=str(tmp / f"cache-{machine}"))
        if not wait:
            with open(tmp / "killed.log", "wb") as log:
                return subprocess.Popen([bin_path, *args], cwd=REPO, env=e, stdout=log,
                                        stderr=subprocess.STDOUT)
        return subprocess.run([bin_path, *args], cwd=REPO, env=e, capture_output=True,
                              text=True, timeout=600)

    def ok(label, r):
        return check(label, r.returncode == 0, f"exit {r.returncode}: {r.stderr[-800:]}")

    def objects():
        return keys(h.s3, f"{prefix}/")

    print("== 2. a run into the bucket, killed when its first cases part is uploaded")
    kill_prefix = "kill/bench_forward_1000"

    def killed_objects():
        return keys(h.s3, f"{kill_prefix}/")

    with guarded("2. the killed run"):
        proc = rf("A", "run", KILLED, "--out", f"s3://{BUCKET}/kill", "-j", "1",
                  "--progress", "none", wait=False)
        deadline = time.monotonic() + 300
        while proc.poll() is None and time.monotonic() < deadline and not any(
                CHUNK.fullmatch(k) for k in killed_objects()):
            time.sleep(0.02)
        alive = proc.poll() is None
        proc.kill()
        proc.wait()
        check("2. the run was still going when its first cases part appeared (SIGKILL)", alive,
              f"exit {proc.returncode}: {(tmp / 'killed.log').read_text()[-600:]}")
        got = killed_objects()
        cases = [k for k in got if CHUNK.fullmatch(k)]
        check("2. the killed run left some but not all of its 16 cases parts",
              1 <= len(cases) < 16, got)
        check("2. ... each with its harmonics part (uploaded before it)",
              all(k.replace("cases/", "harmonics/", 1) in got for k in cases), got)
        check("2. ... and no _SUCCESS", "_SUCCESS" not in got, got)

    print("== 3. resumed from another machine (a fresh cache dir)")
    with guarded("3. the resumed run"):
        r = rf("B", "run", KILLED, "--out", f"s3://{BUCKET}/kill", "--resume", "-j", "2",
               "--progress", "none")
        ok("3. the resumed run exits 0", r)
        m = re.search(r"ran (\d+) \((\d+) kept from a previous run\)", r.stdout)
        check("3. resume keeps the killed run's chunks (64 cases each) and runs the rest of 1005",
              m and int(m.group(2)) >= 64 and int(m.group(2)) % 64 == 0
              and int(m.group(1)) + int(m.group(2)) == 1005,
              m.group(0) if m else r.stdout[-400:])
        got = killed_objects()
        check("3. the bucket holds 16 cases parts and _SUCCESS",
              len([k for k in got if CHUNK.fullmatch(k)]) == 16 and "_SUCCESS" in got, got)
        manifest_matches(h, kill_prefix, "3. after the resumed run")
        reference = tmp / "local"
        ok("3. the same campaign run locally", rf("B", "run", KILLED, "--out", str(reference),
                                                  "-j", "2", "--progress", "none"))
        same_rows(h, reference / "bench_forward_1000", kill_prefix, hive=False,
                  label="3. killed and resumed in the bucket")

    print("== 3b. the smoke campaign into the bucket")
    with guarded("3b. the smoke run"):
        ok("3b. the run exits 0", rf("A", "run", CAMPAIGN, "--out", runs, "--progress", "none"))
        got = [k for k in objects() if visible(k)]
        want = sorted(k for k in (p.relative_to(local).as_posix() for p in local.rglob("*")
                                  if p.is_file()) if visible(k))
        check("3b. the bucket holds the local run's files (3 cases and 3 harmonics parts, "
              "deltas, features, manifest.json, README.md, _SUCCESS)", got == want,
              f"extra {sorted(set(got) - set(want))}, missing {sorted(set(want) - set(got))}")
        manifest_matches(h, prefix, "3b. after the run")

    print("== 4. finalize --verify and featuremap on the bucket")
    with guarded("4. verify and featuremap"):
        ok("4. finalize --verify exits 0", rf("B", "finalize", "--verify", url))
        r, want = rf("B", "featuremap", url), rf("B", "featuremap", str(local))
        ok("4. featuremap on the bucket exits 0", r)
        check("4. featuremap prints what it prints for the local dataset",
              want.stdout.strip() and r.stdout.replace(url, "DATASET")
              == want.stdout.replace(str(local), "DATASET"), (r.stdout[:400], want.stdout[:400]))

    print("== 5. DuckDB, pyarrow and Polars read the chunked dataset from the bucket")
    with guarded("5. the readers on the chunked dataset"):
        same_rows(h, local, prefix, hive=False)

    print("== 6. finalize --compact from machine A, verified from A and from B (whose copy "
          "still holds the chunk files)")
    with guarded("6. compaction in the bucket"):
        ok("6. finalize --compact exits 0",
           rf("A", "finalize", url, "--compact", "--target-size-mb", "0.002"))
        got = objects()
        for table in ["cases", "harmonics"]:
            check(f"6. no chunk file left in data/{table}",
                  not [k for k in got if k.startswith(f"data/{table}/part-s")], got)
            part = re.compile(rf"data/{table}/fault_kind=[^/]+/part-\d+\.parquet")
            check(f"6. data/{table} is Hive-partitioned by fault kind",
                  any(part.fullmatch(k) for k in got), got)
        check("6. _SUCCESS after the compaction", "_SUCCESS" in got, got)
        manifest_matches(h, prefix, "6. after the compaction")
        for machine in ["A", "B"]:  # B's mirror still has the chunk files
            ok(f"6. finalize --verify of the compacted dataset exits 0 on machine {machine}",
               rf(machine, "finalize", "--verify", url))
    with guarded("6. the readers on the compacted dataset"):
        same_rows(h, local, prefix, hive=True)

    print("== 7. a filter on fault_kind reads one partition's objects")
    with guarded("7. pruning on S3"):
        pruning(h, local, prefix)

    print("== 8. evaluate --calibrate on the bucket (machine A), its calibration read from B")
    with guarded("8. calibration in the bucket"):
        r = rf("A", "evaluate", "--db", url, "--holdout", CAMPAIGN, "--calibrate")
        ok("8. evaluate --calibrate on the bucket exits 0", r)
        m = re.search(r"calibration: temperature (\d+\.\d+)", r.stdout)
        check("8. ... and says the temperature it fitted", m, r.stdout[-400:])
        got = objects()
        check("8. the bucket holds calibration.toml, and still _SUCCESS",
              "calibration.toml" in got and "_SUCCESS" in got, got)
        body = h.s3.get_object(Bucket=BUCKET, Key=f"{prefix}/calibration.toml")["Body"].read()
        check("8. ... the temperature evaluate printed",
              m and f"temperature = {m.group(1)}" in body.decode(), body[:300])
        r = rf("B", "evaluate", "--db", url, "--holdout", CAMPAIGN)
        ok("8. evaluate on the bucket from machine B exits 0", r)
        check("8. ... and checks the database's calibration (pulled from the bucket)",
              m and f"calibration.toml): temperature {m.group(1)}" in r.stdout, r.stdout[-600:])
        ok("8. finalize --verify still passes from B", rf("B", "finalize", "--verify", url))

    print("== 9. a bucket that does not exist")
    with guarded("9. a bad URL"):
        bad = "s3://no-such-bucket/x"
        r = rf("C", "run", CAMPAIGN, "--out", bad, "--progress", "none")
        check("9. a run into a missing bucket exits 2 or 3", r.returncode in (2, 3),
              f"exit {r.returncode}: {r.stderr[-400:]}")
        check("9. ... naming the URL on stderr", bad in r.stderr, r.stderr[-400:])
        check("9. ... without a panic", "panicked" not in r.stderr, r.stderr[-800:])


def main(bin_path, local):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        print("== 1. moto's S3 server on loopback, a bucket")
        moto = None
        with guarded("1. moto's server starts and answers"):
            moto, port = start_moto(open(tmp / "moto.log", "wb"))
        if moto is not None:
            try:
                steps(tmp, bin_path, local, port)
            finally:
                stop(moto)


if __name__ == "__main__":
    main(str(pathlib.Path(sys.argv[1]).resolve()), pathlib.Path(sys.argv[2]).resolve())
    TALLY.finish()
