"""Checks a page written by `rotorfault report` against the dataset it was made from.

    python3 tests/python/check_report.py PAGE.html OUT/NAME [--browser] [--screenshot FILE.png]

1. Structure: the page is well-formed XML (rotorfault writes it so), has every section, every
   figure has an SVG, a caption and a table of the values it shows; no NaN or inf in any text
   or attribute; every value a figure's marks carry (data-value, data-y, data-magnitude) is in
   its table.
2. Numbers: every table row that names a case is recomputed from the dataset read by DuckDB
   (harmonics: cos and sin; a change against the baseline the row names, which must be the
   fault-free case of the same condition, or for a carpet map the flap at rest), and the
   provenance's counts from pyarrow.
3. With --browser: headless Chromium (Debian's chromium and chromium-driver, through Selenium)
   loads the page from its file with no console message and no network request but the page
   itself, every figure is laid out with a size, and a full-page screenshot is written.

Exit status 0 when every check passes; each failure is printed.
"""

import argparse
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

SECTIONS = [
    "provenance",
    "featuremaps",
    "harmonics",
    "trends",
    "clock",
    "severity",
    "carpets",
    "evaluation",
]
XHTML = ""  # the page has no namespace on its HTML elements
SVG = "{http://www.w3.org/2000/svg}"

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print(f"FAIL: {what}")


def text_of(el):
    return "".join(el.itertext()).strip()


def structure(page):
    root = ET.parse(page).getroot()
    ids = [s.get("id") for s in root.iter("section")]
    check(ids == SECTIONS, f"sections {ids} are {SECTIONS}")
    for el in root.iter():
        for v in list(el.attrib.values()) + [el.text or "", el.tail or ""]:
            for bad in ("NaN", "-inf", "Infinity"):
                check(bad not in v, f"no {bad} in {el.tag}: {v[:80]!r}")
            check(v.strip() not in ("inf", "nan"), f"no inf or nan in {el.tag}")
    figures = list(root.iter("figure"))
    check(len(figures) > 0, "the page has figures")
    tables = {}
    for f in figures:
        fid = f.get("id")
        svgs = [c for c in f if c.tag == SVG + "svg"]
        check(len(svgs) == 1, f"figure {fid} has one SVG")
        check(f.find("figcaption") is not None, f"figure {fid} has a caption")
        t = next((t for t in f.iter("table") if t.get("class") == "figure-data"), None)
        check(t is not None, f"figure {fid} has its values' table")
        if t is None or not svgs:
            continue
        rows = []
        for tr in list(t)[1:]:
            cells = [text_of(td) for td in tr]
            rows.append(cells)
        check(len(rows) > 0, f"figure {fid} shows values")
        values = {r[10] for r in rows}
        for el in svgs[0].iter():
            for attr in ("data-value", "data-y", "data-magnitude"):
                v = el.get(attr)
                if v is not None:
                    check(v in values, f"{fid}: {attr}={v} is in its table")
        tables[fid] = rows
    return root, tables


def numbers(root, tables, dataset):
    import duckdb
    import pyarrow.dataset as pads

    data = Path(dataset) / "data"
    con = duckdb.connect()
    h = con.execute(
        f"SELECT case_id, source, component, blade, harmonic, unit, cos, sin "
        f"FROM read_parquet('{data}/harmonics/*.parquet')"
    ).fetchall()
    rows = {}
    for case, source, comp, blade, n, unit, c, s in h:
        rows.setdefault((case, source, comp, blade, n), []).append((unit, c, s))
    cases = {
        r[0]: r[1:]
        for r in con.execute(
            f"SELECT case_id, condition_id, fault_kind, status, flap_harmonic, flap_cos_deg, flap_sin_deg "
            f"FROM read_parquet('{data}/cases/*.parquet')"
        ).fetchall()
    }

    def value(q, c, s, b):
        if q == "magnitude":
            return math.hypot(c, s)
        if q == "phase_deg":
            return math.degrees(math.atan2(s, c))
        if q == "cos":
            return c
        if b is None:
            return None
        if q == "change_magnitude":
            return math.hypot(c - b[1], s - b[2])
        if q == "change_phase_deg":
            return math.degrees(math.atan2(s - b[2], c - b[1]))
        if q == "magnitude_change_pct":
            return 100.0 * (math.hypot(c, s) / math.hypot(b[1], b[2]) - 1.0)
        return None

    checked = 0
    for fid, table in tables.items():
        for label, case, base, source, comp, blade, n, unit_shown, q, scale, v in table:
            if not case:
                check(q == "evaluation", f"{fid}: {label}: a row without a case is the evaluation's")
                continue
            blade = int(blade) if blade else None
            key = (case, source, comp, blade, int(n))
            check(case in cases, f"{fid}: {label}: case {case} is in the dataset")
            check(cases.get(case, ("", "", ""))[2] == "converged", f"{fid}: {label}: case {case} converged")
            if base and q == "magnitude_change_pct":
                # A carpet's reference: the flap at rest (no input, or the grid's zero input).
                b = cases.get(base)
                at_rest = b is not None and (b[3] is None or (b[4] == 0 and b[5] == 0))
                check(
                    b is not None and b[1] == "none" and b[2] == "converged" and at_rest,
                    f"{fid}: {label}: {base} is a converged case with the flap at rest",
                )
            elif base:
                b = cases.get(base)
                check(
                    b is not None and b[1] == "none" and b[0] == cases[case][0] and b[2] == "converged",
                    f"{fid}: {label}: {base} is the converged baseline of {case}'s condition",
                )
            got = float(v)
            found = False
            for unit, c, s in rows.get(key, []):
                if unit != unit_shown:
                    continue
                bh = None
                if base:
                    bh = next((x for x in rows.get((base,) + key[1:], []) if x[0] == unit), None)
                want = value(q, c, s, bh)
                if want is not None and abs(want / float(scale) - got) <= 1e-9 * max(1.0, abs(got)):
                    found = True
                    break
            check(found, f"{fid}: {label}: {q} of {key} in {unit_shown} is {got} in the dataset")
            checked += 1
    print(f"{checked} figure values recomputed from the dataset with DuckDB")
    check(checked > 0, "some figure values name dataset rows")
    # The provenance's status counts against pyarrow.
    t = pads.dataset(str(data / "cases"), format="parquet").to_table(columns=["status"])
    counts = {}
    for s in t.column("status").to_pylist():
        counts[s] = counts.get(s, 0) + 1
    want = ", ".join(f"{k} {counts[k]}" for k in sorted(counts))
    facts = {}
    prov = next(s for s in root.iter("section") if s.get("id") == "provenance")
    for tr in prov.iter("tr"):
        cells = [text_of(td) for td in tr]
        if len(cells) == 2:
            facts[cells[0]] = cells[1]
    check(facts.get("status") == want, f"provenance status {facts.get('status')!r} is pyarrow's {want!r}")
    check(
        facts.get("cases", "").startswith(f"{t.num_rows} "),
        f"provenance cases {facts.get('cases')!r} starts with pyarrow's {t.num_rows}",
    )


def browser(page, screenshot, svg_count):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        "--window-size=1400,1000",
    ):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:
        url = Path(page).resolve().as_uri()
        drv.get(url)
        console = drv.get_log("browser")
        check(console == [], f"no console messages: {console}")
        requests = []
        for entry in drv.get_log("performance"):
            m = json.loads(entry["message"])["message"]
            if m.get("method") == "Network.requestWillBeSent":
                requests.append(m["params"]["request"]["url"])
        others = [u for u in requests if u != url]
        check(others == [], f"no network request but the page: {others}")
        n = drv.execute_script("return document.querySelectorAll('figure > svg').length")
        check(n == svg_count, f"the browser sees {n} figures' SVGs, the file has {svg_count}")
        empty = drv.execute_script(
            "return [...document.querySelectorAll('figure > svg')]"
            ".filter(s => { const r = s.getBoundingClientRect(); return !(r.width > 0 && r.height > 0); })"
            ".map(s => s.parentElement.id)"
        )
        check(empty == [], f"every figure is laid out with a size: {empty}")
        text = drv.execute_script("return document.body.innerText")
        check("NaN" not in text, "no NaN in the rendered text")
        if screenshot:
            height = drv.execute_script("return document.documentElement.scrollHeight")
            drv.set_window_size(1400, min(int(height) + 40, 30000))
            drv.save_screenshot(screenshot)
            print(f"screenshot: {screenshot} ({height} px tall)")
    finally:
        drv.quit()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page")
    ap.add_argument("dataset")
    ap.add_argument("--browser", action="store_true")
    ap.add_argument("--screenshot")
    a = ap.parse_args()
    root, tables = structure(a.page)
    numbers(root, tables, a.dataset)
    if a.browser:
        browser(a.page, a.screenshot, len(tables))
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print(f"report checks passed: {len(tables)} figures")


if __name__ == "__main__":
    main()
