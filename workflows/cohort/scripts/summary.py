#!/usr/bin/env python3
"""The cohort workflow's summary: every case's status.json as one CSV row,
and a Markdown report (totals, failures with their errors, the slowest
case, a table with each case's quality histogram)."""

import argparse
import csv
import json
import os

COLUMNS = [
    "case", "input", "size_value", "size_unit", "size", "dim", "status", "error", "seconds",
    "input_triangles", "triangles", "tetrahedra", "genus",
    "kappa_min", "kappa_mean", "gamma_min", "gamma_mean", "mesh", "png",
]


def fmt(x, digits=3):
    return "" if x is None else f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--csv", required=True)
    ap.add_argument("--report", required=True)
    ap.add_argument("status", nargs="+")
    a = ap.parse_args()
    rows = [json.load(open(s)) for s in a.status]
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    here = os.path.dirname(os.path.abspath(a.report))
    lines = [
        "# harmesh cohort",
        "",
        f"{len(rows)} cases: {len(ok)} meshed, {len(failed)} failed; "
        f"{sum(r['seconds'] or 0 for r in rows):.1f} s of meshing in all.",
        "",
    ]
    if ok:
        slow = max(ok, key=lambda r: r["seconds"] or 0)
        lines += [f"Slowest: {slow['case']} at size {slow['size_value']} ({slow['seconds']:.1f} s).", ""]
    if failed:
        lines += ["## Failed", ""] + [f"- {r['case']} at size {r['size_value']}: {r['error']}" for r in failed] + [""]
    lines += [
        "## Cases",
        "",
        "| case | size | triangles | tetrahedra | κ min | κ mean | γ min | s | quality |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in ok:
        png = os.path.relpath(r["png"], here)
        lines.append(
            f"| {r['case']} | {r['size_value']} ({fmt(r.get('size'), 4)}) | {r['triangles']} | {r['tetrahedra']} "
            f"| {fmt(r['kappa_min'])} | {fmt(r['kappa_mean'])} | {fmt(r['gamma_min'])} | {fmt(r['seconds'], 1)} "
            f"| ![]({png}) |"
        )
    with open(a.report, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
