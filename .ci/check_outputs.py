"""CI check after a full pipeline run: every figure of every reading exists and is non-empty (the
default reading's as PNG and PDF, the others' as PNG), the side-by-side headline names every
claim of ../shared/paper/NOTES.md with an outcome under every reading, and every row a reading
does not reproduce has a cause; the dashboard, the reproduction document and the accuracy
table exist."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pandas as pd

from geldp.pipeline.validation import WORKFLOW_FILES, merged_files
from geldp.report import FIGURES  # the figure registry


def claim_ids(notes: Path) -> list[str]:
    ids = re.findall(r"^\| ([A-Z]\d[a-d]?) \|", notes.read_text(), flags=re.M)
    return list(dict.fromkeys(ids))


def main() -> int:
    problems = []
    readings = merged_files(WORKFLOW_FILES)["readings"]
    for reading in readings:
        for name in FIGURES:
            for ext in ("png", "pdf") if reading == readings[0] else ("png",):
                path = Path("results/readings") / reading / "figures" / f"{name}.{ext}"
                if not path.exists() or path.stat().st_size < 1000:
                    problems.append(f"figure missing or empty: {path}")
    for path in (Path("results/figures/dashboard.png"), Path("results/tables/readings.md"),
                 Path("results/tables/accuracy.csv"), Path("results/reproduction.html"), Path("results/tables/choices.csv")):
        if not path.exists() or path.stat().st_size < 1000:
            problems.append(f"missing or empty: {path}")
    headline = pd.read_csv("results/tables/headline.csv")
    notes = next((p for p in (Path("../shared/paper/NOTES.md"), Path("shared/paper/NOTES.md")) if p.exists()), None)
    expected = claim_ids(notes) if notes else []
    if not expected:
        problems.append("could not read the claim ids from NOTES.md")
    missing = sorted(set(expected) - set(headline["id"]))
    if missing:
        problems.append(f"headline table lacks claims: {', '.join(missing)}")
    for reading in readings:
        column = f"{reading}_verdict"
        if column not in headline:
            problems.append(f"headline table lacks the column {column}")
            continue
        empty = headline[headline[column].isna() | (headline[column].astype(str).str.strip() == "")]
        if len(empty):
            problems.append(f"claims without a verdict under {reading}: {', '.join(empty['id'])}")
    import json

    rows = json.loads(Path("results/tables/headline.json").read_text())["rows"]
    for reading, judged in rows.items():
        uncaused = [r["key"] for r in judged if r["verdict"] in ("differs", "absent") and not r.get("cause")]
        if uncaused:
            problems.append(f"rows not reproduced without a cause under {reading}: {', '.join(uncaused)}")
    for name in ("verdict.md", "constants.csv", "residuals.csv", "heldout.csv", "loo.csv", "profiles.png",
                 "calibrated_reading.yaml"):
        path = Path("results/calibration") / name
        if not path.exists() or path.stat().st_size < 100:
            problems.append(f"calibration output missing or empty: {path}")
    if not Path("results/report.html").exists():
        problems.append("results/report.html missing")
    for p in problems:
        print("CHECK FAILED:", p)
    if not problems:
        print(f"outputs complete: {len(FIGURES)} figures for each of {len(readings)} readings, "
              f"{len(expected)} claims with outcomes under each and a cause for every miss, dashboard, "
              "reproduction.html, accuracy, calibration, report.html")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
