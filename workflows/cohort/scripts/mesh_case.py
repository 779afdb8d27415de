#!/usr/bin/env python3
"""One case of the cohort workflow: mesh one input at one size with harmesh
(mesh.msh, the run's report.json), then its statistics (stats.json, as
`harmesh stats --json`) and quality histogram (quality.png); the outcome
(ok or failed, with harmesh's error) in status.json, written last. Exits 0 on a failed case, so
the workflow goes on and the summary lists it."""

import argparse
import json
import os
import subprocess
import time


def harmesh_json(harmesh, path):
    out = subprocess.run([harmesh, "stats", path, "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(last_error(out.stderr) or f"harmesh stats failed on {path}")
    return json.loads(out.stdout)


def last_error(text):
    errors = [l[len("Error   : "):] for l in text.splitlines() if l.startswith("Error   : ")]
    return errors[-1] if errors else text.strip().splitlines()[-1] if text.strip() else ""


def main():
    ap = argparse.ArgumentParser()
    for name in ["harmesh", "input", "size", "unit", "dim", "template", "setnumber", "threads", "status", "log"]:
        ap.add_argument("--" + name, default="")
    a = ap.parse_args()
    folder = os.path.dirname(a.status)
    os.makedirs(folder, exist_ok=True)
    case = os.path.basename(os.path.dirname(folder))
    status = {
        "case": case,
        "input": a.input,
        "size_value": float(a.size),
        "size_unit": a.unit,
        "dim": int(a.dim),
        "status": "failed",
        "error": "",
        "seconds": None,
    }
    log = open(a.log, "w")
    try:
        before = harmesh_json(a.harmesh, a.input)
        status["input_triangles"] = before["triangles"]
        lo, hi = before["bbox"]["min"], before["bbox"]["max"]
        diagonal = sum((h - l) ** 2 for l, h in zip(lo, hi)) ** 0.5
        size = float(a.size) * diagonal if a.unit == "diagonal" else float(a.size)
        status["size"] = size
        mesh = os.path.join(folder, "mesh.msh")
        report = os.path.join(folder, "report.json")
        if a.template:
            cmd = [a.harmesh, a.template, f"-{a.dim}", "-setstring", "input", os.path.abspath(a.input),
                   "-setnumber", "size", repr(size)]
            for pair in a.setnumber.split():
                name, value = pair.split("=", 1)
                cmd += ["-setnumber", name, value]
        else:
            cmd = [a.harmesh, a.input, f"-{a.dim}", "-clmax", repr(size)]
        cmd += ["-nt", a.threads or "1", "-o", mesh, "--report", report]
        log.write(" ".join(cmd) + "\n")
        log.flush()
        started = time.perf_counter()
        run = subprocess.run(cmd, stdout=log, stderr=subprocess.PIPE, text=True)
        status["seconds"] = round(time.perf_counter() - started, 3)
        log.write(run.stderr)
        if run.returncode != 0:
            raise RuntimeError(last_error(run.stderr) or f"exit code {run.returncode}")
        after = harmesh_json(a.harmesh, mesh)
        with open(os.path.join(folder, "stats.json"), "w") as f:
            json.dump(after, f, indent=1)
        png = os.path.join(folder, "quality.png")
        subprocess.run([a.harmesh, "stats", mesh, "--png", png], capture_output=True, check=True)
        q = lambda key, k: (after.get(key) or {}).get(k)
        status.update(
            status="ok",
            stats=os.path.join(folder, "stats.json"),
            report=report,
            mesh=mesh,
            png=png,
            triangles=after["triangles"],
            tetrahedra=after["tetrahedra"],
            genus=after["genus"],
            kappa_min=q("kappa", "min"),
            kappa_mean=q("kappa", "mean"),
            gamma_min=q("gamma", "min"),
            gamma_mean=q("gamma", "mean"),
        )
    except Exception as e:  # a failed case is a row of the summary, not a stop
        status["error"] = str(e)
    log.close()
    tmp = a.status + ".tmp"
    with open(tmp, "w") as f:
        json.dump(status, f, indent=1)
    os.replace(tmp, a.status)


if __name__ == "__main__":
    main()
