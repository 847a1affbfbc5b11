"""Census of hostile and careless pipeline configurations, end to end.

    python tools/pipeline_census.py [--attempts 300] [--seed 1] [--confirm-every 5]

Every attempt mutates one key of a small configuration (every key of config/config.yaml is a
candidate, nested ones included, and the names of the sections whose keys are names): a value
of the wrong type, out of range, markup (HTML, reStructuredText, mathtext, Markdown), a path,
unicode, control characters, an empty value, a plausible other value (a number scaled, a flag
flipped, a list cut), a renamed or a deleted key. About one attempt in four (``--files``)
tampers with the finished run's files instead, or stops a run:

* a crafted dataset shape (a chunked dataset of up to 10^13 elements added to a result, a few
  hundred KB on disk), a special file in place of a result (a FIFO, a directory, a symlink to
  /dev/zero), a tampered calibration part (truncated, garbage, another part's name): a dry run
  must set it aside with one ``integrity:`` line within 60 s, without a traceback and under
  1 GiB, and the next run (``all``) must re-make it;
* a signal (SIGINT, SIGTERM or SIGHUP) to the process group of ``all`` or ``calibrate`` with
  engine work in flight (tests/wfutil.py's ``stop_once``): it must end within 20 s, leaving no
  temporary file, partial output, lock or result of the stopped run.

A run that "ran" must also leave every Markdown file of ``results/`` inert: rendered as GitHub
does (``markdown-it-py``), no link, image or raw HTML holds the census's hostile address.

Each attempt must end in exactly one of:

* refused: the configuration check (the function the Snakefile calls,
  ``geldp.pipeline.validation.check_workflow_config``) raises ConfigError with one line
  starting ``config``; every ``--confirm-every``-th refusal is also run through a real
  ``snakemake -n``, which must exit non-zero with that line, no traceback and no results/;
* ran: Snakemake runs the targets that read the key (``all`` for the pipeline's keys, the
  study's target for a study section; ``calibrate`` only as a dry run, it takes minutes) from
  a finished run of the small configuration, exits 0 without a traceback, and every result
  file verifies;
* stopped by policy: ``failed_runs: fail`` and a failed simulation (exit 1, its one line);

anything else (a traceback, a message of several lines, a run that fails otherwise, a result
that does not verify, a file written outside the working directory) is a DEFECT and is
listed. Exit status 1 if there is any defect. The counts are printed at the end.
"""

from __future__ import annotations

import argparse
import collections
import copy
import json
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import wfutil  # noqa: E402  (the tests' helpers: the small configuration, stop_once)

SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"

# mutations of a value
VALUES = {
    "type": ["text", 3, 2.5, True, None, [1, 2], {"a": 1}],
    "range": [-1, 0, -1e300, 1e300, 1e-300, 2**70, "nan", "inf", "-inf", 1e400],
    "markup": ["<script>alert(1)</script>", "<img src=x onerror=alert(1)>", r"$\frac{1$",
               "a\n\n.. raw:: html\n\n   <b>x</b>", "*b* `c` |s| _u_", "{{ config }}", "${HOME}"],
    "markdown": ["[z](http://census-evil.example/)", "![i](http://census-evil.example/i.png)",
                 "see http://census-evil.example/x", "www.census-evil.example", "[a]: http://census-evil.example/"],
    "path": ["../../../../census-escape", "/etc/passwd", "a/b", ".hidden", "~", "-rf", "x" * 300],
    "unicode": ["ü", "日本語", "\u202eevil", "🙂", "a\x00b", "tab\there", "line\nbreak", "\u200b"],
    "empty": ["", [], {}],
}
PLAUSIBLE = "plausible"  # another value of the same kind: a number scaled, a flag flipped, a list cut


def plausible(value, rng: random.Random):
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        scaled = value * rng.choice([0.5, 2, 1.5])
        return type(value)(scaled) if isinstance(value, int) else scaled
    if isinstance(value, list) and len(value) > 1:
        return value[: rng.randint(1, len(value) - 1)]
    if isinstance(value, list):
        return value * 2
    if isinstance(value, str):
        return value.upper() if value.islower() else value + "x"
    return value
NAMED_SECTIONS = ("stress.blocks", "sensitivity.scans", "case_overrides", "figures", "overrides")


def small_config() -> dict:
    """The tests' small configuration with study sections small enough to run in seconds."""
    return wfutil.small_study_config()


def leaves(node, path=()):
    """Every key path of the configuration (dict keys, list items), the root's children first."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*path, key)
            yield from leaves(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield (*path, i)
            yield from leaves(value, (*path, i))


def mutate(cfg: dict, rng: random.Random) -> tuple[dict, str]:
    """One mutated copy of ``cfg`` and a one-line description of the mutation."""
    out = copy.deepcopy(cfg)
    paths = list(leaves(out))
    path = rng.choice(paths)
    parent = out
    for part in path[:-1]:
        parent = parent[part]
    key = path[-1]
    where = ".".join(str(p) for p in path)
    section = ".".join(str(p) for p in path[:-1])
    kinds = [*VALUES, PLAUSIBLE, PLAUSIBLE, PLAUSIBLE]
    kind = rng.choice([*kinds, "delete", "rename"] if isinstance(parent, dict) else kinds)
    if kind == "delete":
        del parent[key]
        return out, f"{where}: deleted"
    if kind == "rename":
        name = rng.choice(VALUES["path"] + VALUES["markup"] + VALUES["unicode"])
        parent[name] = parent.pop(key)
        return out, f"{where}: renamed to {name!r}" + (" (a name section)" if section in NAMED_SECTIONS else "")
    value = plausible(parent[key], rng) if kind == PLAUSIBLE else rng.choice(VALUES[kind])
    parent[key] = copy.deepcopy(value)
    return out, f"{where} = {value!r} ({kind})"


def target_of(description: str) -> tuple[str, bool]:
    """(the target that reads the mutated key, whether to run it for real)."""
    top = description.split(":", 1)[0].split(" ", 1)[0].split(".")[0]
    if description.startswith("benchmark.scaling"):
        return "scaling", True
    return {"benchmark": ("benchmark", True), "stress": ("stress", True), "sensitivity": ("fidelity", True),
            "calibration": ("calibrate", False)}.get(top, ("all", True))


def snakemake(workdir: Path, *args, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--directory", str(workdir),
                           "-s", str(workdir / "Snakefile"), *args], capture_output=True, text=True, timeout=timeout)


def copy_workflow(dest: Path, cfg: dict, base_run: Path | None = None) -> Path:
    if base_run is not None:
        shutil.copytree(base_run, dest, symlinks=True)
    else:
        dest.mkdir(parents=True)
        shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
        for sub in ("workflow", "profiles", "config", "envs"):
            shutil.copytree(ROOT / sub, dest / sub)
        shutil.copytree(ROOT / "src" / "geldp", dest / "src" / "geldp", ignore=shutil.ignore_patterns("__pycache__"))
    (dest / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, allow_unicode=True))
    return dest


def traceback_in(output: str) -> bool:
    """A Python traceback, or Snakemake's rendering of one (stack frames: '  File "...", line N')."""
    return "Traceback (most recent call last)" in output or re.search(r'^\s*File ".*", line \d+', output, re.M) is not None


def results_verify(workdir: Path) -> str:
    """'' when every result file verifies, else why not."""
    from geldp.engine.io import CorruptResultError, kind

    for path in sorted((workdir / "results" / "readings").glob("*/sims/*.h5")):
        try:
            kind(path)
        except CorruptResultError as err:
            return f"{path.name}: {err}"
    return ""


def escaped(scratch: Path) -> list[str]:
    """Files a run wrote outside its working directory (the census's scratch folder's siblings)."""
    return [str(p) for p in scratch.parent.glob("census-escape*")] + [str(p) for p in Path("/").glob("census-escape*")]


def attempt(cfg, description, scratch: Path, base_run: Path, confirm: bool) -> tuple[str, str, bool]:
    """(outcome, detail, whether a traceback was seen) of one attempt."""
    from geldp.pipeline.validation import ConfigError, check_workflow_config, merged_files

    work = scratch / "wf"
    config_file = scratch / "config.yaml"
    try:
        config_file.write_text(yaml.safe_dump(cfg, allow_unicode=True))
    except (yaml.YAMLError, ValueError) as err:
        return "skipped", f"not representable in YAML: {err}", False
    loaded = yaml.safe_load(config_file.read_text())  # the file the copy's Snakefile reads first
    try:
        # what Snakemake checks: config.yaml, then config/calibrated.yaml over it (the Snakefile's configfiles)
        merged = merged_files([config_file, ROOT / "config" / "calibrated.yaml"]) if isinstance(loaded, dict) else loaded
        check_workflow_config(merged, [config_file], SCHEMA)
    except ConfigError as err:
        text = str(err)
        if "\n" in text or not text.startswith("config"):
            return "DEFECT", f"refusal is not one line starting 'config': {text!r}", False
        if confirm:
            copy_workflow(work, loaded)
            proc = snakemake(work, "-n")
            out = proc.stdout + proc.stderr
            if proc.returncode == 0 or traceback_in(out) or text not in out or (work / "results").exists():
                return ("DEFECT", f"snakemake -n did not refuse it the same way (exit {proc.returncode}): {out[-400:]!r}",
                        traceback_in(out))
        return "refused", text, False
    except Exception as err:  # noqa: BLE001 - what the census looks for
        return "DEFECT", f"{type(err).__name__} in the configuration check: {err}", True
    target, run = target_of(description)
    copy_workflow(work, loaded, base_run)
    proc = snakemake(work, target, *([] if run else ["-n"]))
    out = proc.stdout + proc.stderr
    if traceback_in(out):
        return "DEFECT", f"traceback running {target}: {out[-600:]!r}", True
    if escaped(scratch):
        return "DEFECT", f"wrote outside the working directory: {escaped(scratch)}", False
    if proc.returncode != 0:
        if loaded.get("failed_runs") == "fail" and "simulation failed" in out:
            return "stopped by policy", "failed_runs: fail", False
        return "DEFECT", f"{target} failed (exit {proc.returncode}): {out[-600:]!r}", False
    why = results_verify(work)
    if why:
        return "DEFECT", f"a result does not verify after {target}: {why}", False
    live = markdown_live(work)
    if live:
        return "DEFECT", f"markup reached a Markdown file: {live}", False
    return "ran", target, False


def markdown_live(workdir: Path) -> str:
    """'' when no Markdown file of ``results/`` renders the hostile address as a link or an
    image or holds raw HTML, else the first file that does."""
    from markdown_it import MarkdownIt

    md = MarkdownIt("gfm-like")
    for path in sorted((workdir / "results").rglob("*.md")):
        html = md.render(path.read_text(errors="replace"))
        if re.search(r"<(a|img)\b[^>]*census-evil", html) or re.search(r"<(script|img)\b", html):
            return str(path.relative_to(workdir))
    return ""


# --- the run's files tampered with, and stops --------------------------------------------------
SHAPES = [(10**13,), (2 * 10**8,), (10**6, 10**6)]


def tamper(work: Path, rng: random.Random) -> tuple[str, Path]:
    """Tamper with one file of the finished run in ``work``; (description, the path)."""
    import os

    import h5py

    sims = sorted((work / "results" / "readings").glob("*/sims/*.h5"))
    kind = rng.choice(["shape", "fifo", "directory", "symlink", "part"])
    if kind == "shape":
        path, shape = rng.choice(sims), rng.choice(SHAPES)
        with h5py.File(path, "a") as f:
            f.create_dataset("series/census", shape=shape, dtype="f8", chunks=tuple(min(n, 1024) for n in shape))
            f["series/census"][(0,) * len(shape)] = 1.0
        return f"{path.relative_to(work)}: a dataset of shape {shape} added", path
    if kind == "part":
        path = work / "results" / "calibration" / "parts" / "fit" / "census" / "0.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        how = rng.choice(["truncated", "garbage", "another part"])
        text = {"truncated": '{"part": "fit/census/0", "result": {"values": {"a": 1.',
                "garbage": "\x89PNG not json at all",
                "another part": json.dumps({"part": "relaxed", "result": {}, "line": "", "counters": {}, "wall_s": 0})}[how]
        path.write_text(text)
        return f"{path.relative_to(work)}: a calibration part, {how}", path
    path = rng.choice(sims)
    path.unlink()
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    else:
        path.symlink_to("/dev/zero")
    return f"{path.relative_to(work)}: a {kind} in its place", path


def file_attempt(scratch: Path, base_run: Path, rng: random.Random) -> tuple[str, str, str, bool]:
    """(description, outcome, detail, traceback seen) of one tampered file."""
    import resource

    work = scratch / "wf"
    shutil.copytree(base_run, work, symlinks=True)
    description, path = tamper(work, rng)
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    try:
        proc = snakemake(work, "-n", timeout=60)
    except subprocess.TimeoutExpired:
        return description, "DEFECT", "the dry run did not end within 60 s", False
    out = proc.stdout + proc.stderr
    grew = max(0, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss - before) / 1024
    lines = [x for x in out.splitlines() if x.startswith("integrity:") and str(path.name) in x]
    if traceback_in(out):
        return description, "DEFECT", f"traceback: {out[-600:]!r}", True
    if proc.returncode != 0 or len(lines) != 1 or path.exists() or path.is_symlink():
        return description, "DEFECT", f"not set aside in one line (exit {proc.returncode}): {out[-600:]!r}", False
    if grew > 1024:
        return description, "DEFECT", f"the dry run grew to {grew:.0f} MB", False
    if "calibration" not in description:
        proc = snakemake(work, "all")
        if proc.returncode != 0 or results_verify(work):
            return description, "DEFECT", f"not re-made: {(proc.stdout + proc.stderr)[-600:]!r}", False
    return description, "set aside", lines[0], False


def stop_attempt(scratch: Path, rng: random.Random) -> tuple[str, str, str, bool]:
    """(description, outcome, detail, traceback seen) of a signal to a run's process group."""
    sig = rng.choice(wfutil.STOP_SIGNALS)
    target = rng.choice(["all", "calibrate"])
    d = wfutil.stop_workflows(scratch, 1)[0]
    o = wfutil.stop_once(d, target, sig, True, after=rng.uniform(0.0, 2.0), limit=60.0)
    description = f"{sig.name} to the group of {target}"
    if o.rc in (None, 0) or o.gone_s > 20.0 or o.leftovers:
        return description, "DEFECT", f"rc {o.rc}, gone after {o.gone_s:.1f} s, left {o.leftovers}", False
    return description, "stopped", f"gone after {o.gone_s:.2f} s", False


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--attempts", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--confirm-every", type=int, default=5, help="every N-th refusal also through snakemake -n")
    ap.add_argument("--files", type=float, default=0.25, help="the share of attempts that tamper with files or stop a run")
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    base_cfg = small_config()
    counts: collections.Counter = collections.Counter()
    defects, refusals, tracebacks = [], 0, 0
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="geldp-census-") as tmp:
        tmp = Path(tmp)
        base = copy_workflow(tmp / "base", base_cfg)
        for target in ("all", "stress", "benchmark", "scaling", "fidelity"):
            proc = snakemake(base, target)
            if proc.returncode != 0:
                print(f"the base run ({target}) failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
                return 2
        print(f"base run ready in {time.perf_counter() - start:.0f} s", flush=True)
        for i in range(1, args.attempts + 1):
            scratch = tmp / f"a{i}"
            scratch.mkdir()
            if rng.random() < args.files:
                try:
                    if rng.random() < 0.2:
                        description, outcome, detail, tb = stop_attempt(scratch, rng)
                    else:
                        description, outcome, detail, tb = file_attempt(scratch, base, rng)
                except subprocess.TimeoutExpired:
                    description, outcome, detail, tb = "a file attempt", "DEFECT", "a run did not end in time", False
                tracebacks += tb
                counts[outcome] += 1
                print(f"[{i}/{args.attempts}] {outcome:17s} {description[:90]} -> {detail[:140]}", flush=True)
                if outcome == "DEFECT":
                    defects.append(f"{description}: {detail}")
                shutil.rmtree(scratch, ignore_errors=True)
                continue
            cfg, description = mutate(base_cfg, rng)
            confirm = False
            try:
                outcome, detail, tb = attempt(cfg, description, scratch, base, confirm=False)
                if outcome == "refused":
                    refusals += 1
                    if args.confirm_every and refusals % args.confirm_every == 0:
                        confirm = True
                        outcome, detail, tb = attempt(cfg, description, scratch, base, confirm=True)
            except subprocess.TimeoutExpired:
                outcome, detail, tb = "DEFECT", "a run did not end within 900 s", False
            tracebacks += tb
            counts[outcome] += 1
            counts["confirmed by snakemake -n"] += confirm and outcome == "refused"
            print(f"[{i}/{args.attempts}] {outcome:17s} {description[:90]} -> {detail[:140]}", flush=True)
            if outcome == "DEFECT":
                defects.append(f"{description}: {detail}")
            shutil.rmtree(scratch, ignore_errors=True)
    print(f"\n{args.attempts} attempts (seed {args.seed}) in {time.perf_counter() - start:.0f} s:")
    for outcome in ("refused", "confirmed by snakemake -n", "ran", "stopped by policy", "skipped", "set aside",
                    "stopped", "DEFECT"):
        print(f"  {outcome:26s} {counts[outcome]}")
    print(f"  {'tracebacks':26s} {tracebacks}")
    for d in defects:
        print("DEFECT:", d)
    return 1 if defects else 0


if __name__ == "__main__":
    sys.exit(main())
