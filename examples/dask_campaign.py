"""Fans a rotorfault campaign out over a Dask cluster, one task per shard, then finalizes it
and reads the dataset back.

    python3 examples/dask_campaign.py CAMPAIGN OUT [--shards N] [--workers W]
        [--threads T] [--rotorfault BIN] [--scheduler ADDRESS] [--compare OUT/NAME]

Each task runs `rotorfault run CAMPAIGN --out OUT --shard-index I --shard-count N --resume`
on a worker; when every shard is done, one task runs `rotorfault finalize OUT/NAME`. Without
--scheduler the cluster is a `LocalCluster` of W worker processes on this machine; with
--scheduler (`tcp://host:8786`) it is any dask.distributed cluster whose workers can run the
binary and see OUT (a shared file system: the shards write disjoint files into one
directory). Nothing but the command line crosses the cluster: the workers need no Python
package of this project.

Retries: Dask runs a task again when its worker dies (`retries=2` below). A shard's files are
named by shard and chunk and written whole, and `--resume` keeps the chunks an earlier attempt
finished, so a retried or duplicated task neither loses nor repeats a case. A shard that exits
1 (some cases did not converge: rows with a status, the dataset still complete) is a success;
2 (configuration: do not retry) and 3 (I/O) fail the task with the shard's own message.

With --compare OUT2/NAME (an unsharded run of the same campaign) the script checks that the
cases and harmonics read back equal that run's, wall times aside, and exits 1 if not. CI runs
it so on the smoke campaign (.ci/run; the packages are in examples/requirements-dask.txt).
"""

import argparse
import json
import pathlib
import subprocess
import sys
import uuid


def run_shard(binary, campaign, out, index, count, threads):
    """One shard, on a worker. Returns its summary lines."""
    cmd = [binary, "run", campaign, "--out", out, "--shard-index", str(index),
           "--shard-count", str(count), "--resume", "--progress", "none", "-j", str(threads)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        raise RuntimeError(f"shard {index}/{count} exited {p.returncode}: {p.stderr.strip()}")
    return f"shard {index}/{count}: exit {p.returncode}\n{p.stdout.strip()}"


def finalize(binary, root, _shards_done):
    """After every shard (the shards' results are this task's inputs, so Dask orders it)."""
    p = subprocess.run([binary, "finalize", root], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"finalize exited {p.returncode}: {p.stderr.strip()}")
    return p.stdout.strip()


def campaign_name(binary, campaign):
    p = subprocess.run([binary, "plan", campaign, "--format", "json", "--calibrate", "0"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"rotorfault plan {campaign}: {p.stderr.strip()}")
    return json.loads(p.stdout)["campaign"]


def rows(data, table):
    import pyarrow.dataset as ds
    t = ds.dataset(pathlib.Path(data) / table, format="parquet").to_table()
    keep = [c for c in t.schema.names if c != "wall_time_s"]
    return sorted(map(repr, t.select(keep).to_pylist()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("campaign")
    ap.add_argument("out")
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="rotorfault -j per shard")
    ap.add_argument("--rotorfault", default="rotorfault", help="the binary the workers run")
    ap.add_argument("--scheduler", help="address of a running dask.distributed scheduler")
    ap.add_argument("--compare", help="an unsharded run of the same campaign, OUT2/NAME")
    a = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    binary = str(pathlib.Path(a.rotorfault).resolve()) if "/" in a.rotorfault else a.rotorfault
    campaign = str(pathlib.Path(a.campaign).resolve())
    out = str(pathlib.Path(a.out).resolve())
    root = str(pathlib.Path(out) / campaign_name(binary, campaign))
    cluster = None if a.scheduler else LocalCluster(
        n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    # Keys unique to this invocation: a scheduler shared by two runs would merge equal keys.
    tag = uuid.uuid4().hex[:12]
    with Client(a.scheduler or cluster) as client:
        shards = [client.submit(run_shard, binary, campaign, out, i, a.shards, a.threads,
                                key=f"rotorfault-{tag}-shard-{i}-of-{a.shards}", retries=2,
                                pure=False)
                  for i in range(a.shards)]
        done = client.submit(finalize, binary, root, shards, key=f"rotorfault-{tag}-finalize",
                             retries=1, pure=False)
        for line in client.gather(shards):
            print(line)
        print(client.gather(done))
    if cluster is not None:
        cluster.close()

    import pyarrow.dataset as ds
    data = pathlib.Path(root) / "data"
    cases = ds.dataset(data / "cases", format="parquet").to_table()
    manifest = json.loads((pathlib.Path(root) / "manifest.json").read_text())
    print(f"read back: {cases.num_rows} cases of {manifest['plan_cases']} planned, "
          f"{manifest['shard_count']} shards, statuses {manifest['status_counts']}")
    ok = cases.num_rows == manifest["plan_cases"]
    if a.compare:
        ref = pathlib.Path(a.compare) / "data"
        for table in ["cases", "harmonics"]:
            same = rows(data, table) == rows(ref, table)
            print(f"{table}: {'the same rows as' if same else 'DIFFERENT rows from'} {a.compare}")
            ok = ok and same
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
