"""Shared helpers of the pipeline tests: a private copy of the workflow, a small
configuration, snakemake runs, and the makers of the pipeline runs several test modules
share (made once per test process by the session fixtures of tests/conftest.py)."""

from __future__ import annotations

import base64
import csv
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
HAVE_GELDP = shutil.which("geldp") is not None or (Path(sys.executable).parent / "geldp").exists()

# the small configuration's one ill-posed case (nu_dp_mode=constant at R_e = 3R: engine exit 3),
# kept as a marker (failed_runs: marker), so its figures and claims show a visible gap
FAILING_CASE = "s2_R3.00"
FAILING_OPTIONS = {"nu_dp_mode": "constant"}
# the cases the small configuration runs (8 of 21; every figure and claim still has one)
SMALL_FIGURES = {
    "model1": ["model1_alpha20"],
    "ap_Phi_model1": ["model1_alpha20"],
    "ch2_figure1": ["s1_1M", "s1_5M"],
    "app_figure2": ["s1_1M", "s1_5M"],
    "ch2_figure5": ["s2_R1.00", "s2_R2.00", FAILING_CASE],
    "ap_phi_varying_R": ["s2_R1.00", "s2_R2.00", FAILING_CASE],
    "diffusive_force_vs_diffusiophoretic_force": ["s2_R1.00", "s2_R2.00", FAILING_CASE],
    "ch2_figure3": ["s3_0M", "s3_5M"],
}
SMALL_CASES = sorted({c for cases in SMALL_FIGURES.values() for c in cases})
# the small configuration runs one reading (tests/test_readings.py runs several); its results
READING = "physical"
RESULTS = f"results/readings/{READING}"


def base_config() -> dict:
    """The configuration the Snakefile reads: config/config.yaml, then config/calibrated.yaml,
    with the schema's defaults (the figures' from their declarations, geldp.report.FIGURES)."""
    from geldp.pipeline.validation import SCHEMA, WORKFLOW_FILES, apply_defaults, merged_files

    return apply_defaults(merged_files([ROOT / f for f in WORKFLOW_FILES]), SCHEMA)


def small_config(**case_overrides) -> dict:
    cfg = base_config()
    cfg["track_engine_sources"] = False  # engine files may be edited while the tests run
    cfg["readings"] = [READING]
    cfg["overrides"] = {"n_gel": 16, "n_supernatant": 32, "n_output": 61}
    cfg["case_overrides"] = {FAILING_CASE: dict(FAILING_OPTIONS), **case_overrides}
    for fig, cases in SMALL_FIGURES.items():
        cfg["figures"][fig]["cases"] = list(cases)
    for fig in ("model1", "ap_Phi_model1"):
        cfg["figures"][fig]["profile_times"] = [0.0, 0.5, 5.0]
    cfg["headline"]["counterfactuals"] = ["inlet_flux"]  # two short runs: the causes' machinery, not all of it
    return cfg


def small_study_config() -> dict:
    """The small configuration with study sections small enough to run in seconds (the studies'
    test, tools/pipeline_census.py)."""
    cfg = small_config()
    cfg["benchmark"].update(cases=["s1_1M"], n_gel=[16], rtol=[1.0e-3], solvers=["cvode"], repeats=1,
                            reference={"n_gel": 32, "rtol": 1.0e-6}, gci={"n_gel": [16, 32, 64], "rtol": 1.0e-6},
                            explicit={"window": 1.0e-3, "dt_start": 1.0e-4, "dt_min": 1.0e-5, "accept": 1.0e-3})
    cfg["benchmark"]["scaling"].update(n_gel=[16, 24], windows=[0.5, 1.0], repeats=1, solvers=["cvode"])
    cfg["stress"] = {"max_wall_time": 5.0, "blocks": {"s1": {"case": "s1_1M", "axes": {"n_gel": [16, 20]}}}}
    sens = cfg["sensitivity"]
    sens.update(readings=["default"], cases=["s1_1M", "s1_5M"])
    sens["scans"] = {"mixing": {"option": "mixing_prefactor", "values": [0, 100], "targets": ["S1c 1M"]}}
    return cfg


def copy_workflow(dest: Path, config: dict | None = None) -> Path:
    """A private copy of the workflow (its library inputs included)."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    for sub in ("workflow", "profiles", "config", "envs"):
        shutil.copytree(ROOT / sub, dest / sub, dirs_exist_ok=True)
    # the library inputs of the rules (the installed package is still the one imported)
    shutil.copytree(ROOT / "src" / "geldp", dest / "src" / "geldp", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    if config is not None:
        (dest / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    return dest


def env() -> dict:
    path = str(Path(sys.executable).parent)
    return dict(os.environ, PATH=path + os.pathsep + os.environ.get("PATH", ""))


def smk_args(workdir: Path, *args) -> list[str]:
    """The arguments after ``python -m snakemake`` of a run of ``workdir``'s workflow."""
    return ["--cores", "2", "-s", str(workdir / "Snakefile"), "--directory", str(workdir), *args]


def smk_cmd(workdir: Path, *args) -> list[str]:
    return [*SNAKEMAKE, *smk_args(workdir, *args)]


def smk(workdir: Path, *args, check=True, timeout=300, process=False) -> subprocess.CompletedProcess:
    """``snakemake --cores 2 -s workdir/Snakefile --directory workdir *args``: its exit status and
    output, as a command gives them. In this process through Snakemake's own command-line entry
    point (``snakemake.cli.main``: the imports of Snakemake and the engine are paid once per
    test process, not once per run); with ``process`` (or GELDP_TESTS_PROCESS=1) as a command."""
    if process or os.environ.get("GELDP_TESTS_PROCESS") == "1":
        proc = subprocess.run(smk_cmd(workdir, *args), capture_output=True, text=True, env=env(), timeout=timeout)
    else:
        proc = _in_this_process(smk_args(workdir, *args))
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def _in_this_process(args: list[str]) -> subprocess.CompletedProcess:
    """``snakemake.cli.main(args)`` with file descriptors 1 and 2 (and ``sys.stdout``/``sys.stderr``)
    captured; the working directory restored; ``SystemExit`` as an exit status (a message as the
    interpreter would print it, with status 1). The run's frozen heap is unfrozen after it (the
    workflow freezes its DAG for a process that exits after one run:
    geldp.pipeline.pool.freeze_workflow_heap), so the next run's collector frees this one's."""
    import gc

    from snakemake.cli import main

    cwd, streams = os.getcwd(), (sys.stdout, sys.stderr)
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        for stream in streams:
            stream.flush()
        saved = (os.dup(1), os.dup(2))
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        sys.stdout, sys.stderr = os.fdopen(os.dup(1), "w", buffering=1), os.fdopen(os.dup(2), "w", buffering=1)
        code = 0
        try:
            main(args)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) or exc.code is None else 1
            if not isinstance(exc.code, int) and exc.code is not None:
                print(exc.code, file=sys.stderr)
            code = code or 0
        finally:
            sys.stdout.close()
            sys.stderr.close()
            sys.stdout, sys.stderr = streams
            for fd, copy in zip((1, 2), saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)
            os.chdir(cwd)
            gc.unfreeze()
        out.seek(0)
        err.seek(0)
        return subprocess.CompletedProcess(["snakemake", *args], code, out.read(), err.read())


def start(cmd: list[str], log: Path) -> subprocess.Popen:
    """``cmd`` started in a process group of its own (as a shell starts a command), its output to ``log``."""
    with open(log, "w") as out:
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env(), start_new_session=True)


def geldp(*args, timeout=60) -> subprocess.CompletedProcess:
    """``python -m geldp *args`` (the ``geldp`` command), its output captured."""
    return subprocess.run([sys.executable, "-m", "geldp", *args], capture_output=True, text=True, env=env(),
                          timeout=timeout)


def tree_state(folder: Path) -> dict[str, tuple]:
    """Every file and folder under ``folder`` -> (modification time in ns, size, SHA-256 of a
    regular file's bytes): what a step that must write nothing leaves as it was."""
    import hashlib

    state = {}
    for path in sorted(Path(folder).rglob("*")) if Path(folder).exists() else []:
        st = path.lstat()
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() and not path.is_symlink() else ""
        state[str(path.relative_to(folder))] = (st.st_mtime_ns, st.st_size, digest)
    return state


def dry_run_jobs(output: str) -> dict[str, int]:
    """rule -> count from the 'Job stats' table of a dry run."""
    stats = {}
    m = re.search(r"Job stats:\n(.*?)\n\n", output + "\n\n", re.S)
    if not m:
        return stats
    for line in m.group(1).splitlines()[2:]:
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] != "total":
            stats[parts[0]] = int(parts[1])
    return stats


def finished_jobs(output: str) -> list[str]:
    """Rules of the jobs a (non-dry) run finished, from its log."""
    return re.findall(r"Finished jobid: \d+ \(Rule: ([\w.]+)\)", output)


TABLES = ("parameters.json", "tables/metrics.csv", "tables/timeseries.csv", "tables/profiles.csv",
          "tables/headline.csv", "tables/parameters.csv", "tables/provenance.csv")
# timings: measurements of the machine, not results (the only non-deterministic columns)
TIMING_COLUMNS = re.compile(r"wall|seconds|elapsed|created")


def read_table(path: Path) -> list[dict]:
    if path.suffix == ".json":
        import json

        return [json.loads(path.read_text())]
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _flat(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _flat(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flat(v, f"{prefix}[{i}]")
    else:
        yield prefix, obj


def _same(a, b, tol) -> bool:
    import math

    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except (TypeError, ValueError):
        return False
    return (math.isnan(x) and math.isnan(y)) or math.isclose(x, y, rel_tol=tol, abs_tol=tol)


def table_differences(a: Path, b: Path, tol=1e-12) -> list[str]:
    """Cells that differ between two tables (CSV or JSON) beyond ``tol``; timing columns
    (TIMING_COLUMNS) are measurements of the machine and are left out."""
    ra, rb = read_table(a), read_table(b)
    if len(ra) != len(rb):
        return [f"{a.name}: {len(ra)} rows against {len(rb)}"]
    out = []
    for i, (x, y) in enumerate(zip(ra, rb, strict=True)):
        fx, fy = dict(_flat(x)), dict(_flat(y))
        if set(fx) != set(fy):
            out.append(f"{a.name} row {i}: columns {sorted(set(fx) ^ set(fy))}")
            continue
        for key in fx:
            if not TIMING_COLUMNS.search(key) and not _same(fx[key], fy[key], tol):
                out.append(f"{a.name} row {i} {key}: {fx[key]!r} != {fy[key]!r}")
    return out


def clean_run(factory) -> Path:
    """The small configuration, run to completion from scratch (tests/conftest.py's
    ``clean_run`` fixture shares it)."""
    d = factory.mktemp("clean")
    copy_workflow(d, small_config())
    smk(d)
    return d


# --- injected faults: one per failure class of the engine -------------------------------
FAULTS = {
    # case: (options, the failure class the engine names)
    "s2_R3.00": ({"nu_dp_mode": "constant"}, "parabolicity"),               # ill-posed
    "s2_R2.75": ({"nu_dp_mode": "constant", "check_parabolicity": False, "n_gel": 24, "mixing_prefactor": 4000.0,
                  "max_volume_change": 1e6}, "grid-scale"),  # one-cell runaway, J bound lifted
    "s1_1M": ({"max_wall_time": 0.01, "rtol": 1e-10}, "wall-clock budget"),  # out of time
    "s3_5M": ({"max_steps": 20}, "max_steps"),                              # step budget
}


# the faults run's Scenario 2 figures show two more cases (s2_R2.75 and s2_R3.00 are faults)
FAULTS_SCENARIO2 = ["s2_R1.00", "s2_R2.00", "s2_R2.75", "s2_R3.00"]
FAULTS_CASES = sorted(set(SMALL_CASES) | set(FAULTS_SCENARIO2))  # every case the faults run has


def faults_config() -> dict:
    cfg = small_config(**{case: dict(opts) for case, (opts, _) in FAULTS.items()})
    cfg["failed_runs"] = "fail"
    for fig in ("ch2_figure5", "ap_phi_varying_R", "diffusive_force_vs_diffusiophoretic_force"):
        cfg["figures"][fig]["cases"] = list(FAULTS_SCENARIO2)
    return cfg


def faults_run(factory):
    """The small configuration with four injected faults, failed_runs=fail, --keep-going;
    then the report. Returns (dir, the run's CompletedProcess); tests/conftest.py's
    ``faults_run`` fixture shares it."""
    d = factory.mktemp("faults")
    copy_workflow(d, faults_config())
    proc = smk(d, "--keep-going", check=False)
    smk(d, "--report", "results/report.html")
    return d, proc


# --- an interrupted run, resumed (tests/test_resume.py, tests/test_determinism.py) ------
def jobs_of_dag(d: Path, *targets: str, keys=("output:",)) -> list[frozenset[str]]:
    """The outputs (``keys``: also ``log:``) of every job of the DAG of ``targets`` (default:
    the default target), from a forced dry run's job listing."""
    out = smk(d, "-n", "-F", "--quiet", "progress", "--", *targets).stdout
    jobs = []
    for line in out.splitlines():
        line = line.strip()
        for key in keys:
            if line.startswith(key):
                jobs.append(frozenset(x.strip() for x in line[len(key):].split(",")))
    return jobs


def incomplete(d: Path) -> set[str]:
    """Outputs Snakemake marks incomplete (.snakemake/incomplete/<base64 of the path>)."""
    out = set()
    folder = d / ".snakemake" / "incomplete"
    for p in folder.rglob("*") if folder.is_dir() else []:
        if p.is_file():
            try:
                out.add(base64.urlsafe_b64decode(p.name + "=" * (-len(p.name) % 4)).decode())
            except (ValueError, UnicodeDecodeError):
                pass
    return out


def snapshot(d: Path, jobs: list[frozenset[str]]) -> dict[str, int]:
    """output -> mtime (ns) for the outputs of the jobs whose outputs are all present and
    complete. A job killed while Snakemake records its end can leave one output marked
    incomplete and another not: the job runs again, and the unmarked output is not finished."""
    inc = incomplete(d)
    return {o: (d / o).stat().st_mtime_ns for job in jobs if all((d / o).exists() and o not in inc for o in job)
            for o in job}


def run_and_kill(d: Path, sig: int, ready, timeout=240) -> int:
    """Start a run, wait until ``ready(d)``, send ``sig`` to its process group, wait."""
    proc = start(smk_cmd(d), d / f"run-{sig}.log")
    t0 = time.time()
    while not ready(d):
        assert proc.poll() is None, "the run ended before it could be interrupted (the gate holds it open)"
        assert time.time() - t0 < timeout
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    try:
        rc = proc.wait(timeout=120)
    except subprocess.TimeoutExpired:
        alive = subprocess.run(["ps", "-o", "pid,stat,etime,args", "-g", str(proc.pid)],
                               capture_output=True, text=True).stdout
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        tail = (d / f"run-{sig}.log").read_text()[-3000:]
        raise AssertionError(f"the run did not stop within 120 s of signal {sig}; still alive:\n{alive}\n"
                             f"log tail:\n{tail}") from None
    return rc


def finished_jobs_logged(log: Path, rule_prefix: str = "") -> int:
    """Jobs of rules starting with ``rule_prefix`` that a run's log reports finished."""
    text = log.read_text() if log.exists() else ""
    return sum(rule.startswith(rule_prefix) for rule in finished_jobs(text))


# The trap matters: without it bash ignores a SIGINT that arrives while its ``sleep`` child
# is exiting normally (bash's wait-and-cooperative-exit rule), keeps looping, and Snakemake
# waits for it for ever (about 1 in 100 signals; CI hit it on 2026-12-17).
GATE = """

rule gate:
    output:
        "results/gate.done",
    shell:
        "trap 'exit 130' INT TERM; while [ ! -e release ]; do sleep 0.05; done; touch {output}"
"""


def add_gate(d: Path) -> None:
    """A target that cannot finish before the test creates ``release``."""
    snakefile = d / "Snakefile"
    text = snakefile.read_text()
    assert "        rules.captions.output,\n" in text
    text = text.replace("        rules.captions.output,\n", '        rules.captions.output,\n        "results/gate.done",\n')
    snakefile.write_text(text + GATE)


@dataclass
class Resumed:
    """What :func:`resumed_run` saw; tests/test_resume.py judges it."""

    dir: Path
    jobs: list[frozenset[str]]              # the outputs of every job of the DAG (gate included)
    outputs: set[str] = field(default_factory=set)  # all of them
    rc_sigint: int = 0
    after_sigint: dict[str, int] = field(default_factory=dict)   # complete outputs -> mtime
    rc_sigkill: int = 0
    after_sigkill: dict[str, int] = field(default_factory=dict)
    planned_after_sigkill: dict[str, int] = field(default_factory=dict)  # rule -> jobs (dry run)
    final_run: str = ""                     # the last run's log
    final_mtimes: dict[str, int] = field(default_factory=dict)
    dry_run_after: str = ""                 # a dry run's output after the last run


def resumed_run(factory) -> Resumed:
    """The small configuration (wfutil.clean_run's) with a gate target, interrupted twice and
    resumed to the end: SIGINT to the process group (as Ctrl-C) once 3 simulations are done;
    the resumed run SIGKILLed (as a crash or an out-of-memory kill) once it has finished a
    figure job; ``--unlock``; then, the gate opened, the run to the end. Work is always
    pending at a signal: neither interrupted run can finish before the gate opens.
    tests/conftest.py's ``resumed_run`` fixture shares it."""
    d = factory.mktemp("resume")
    copy_workflow(d, small_config())
    add_gate(d)
    jobs = jobs_of_dag(d)
    rec = Resumed(dir=d, jobs=jobs, outputs=set().union(*jobs))
    # once Snakemake has logged 3 simulation jobs finished (recorded complete; a result file
    # alone is not enough: the job that wrote it in a worker process may not be recorded yet)
    rec.rc_sigint = run_and_kill(d, signal.SIGINT,
                                 lambda d: finished_jobs_logged(d / f"run-{signal.SIGINT}.log", "simulate") >= 3)
    rec.after_sigint = snapshot(d, rec.jobs)
    # Snakemake logs "Finished jobid" after it has recorded the job as complete; a new PNG
    # alone is not enough (the job may still be writing its PDF, and is then planned again)
    log = d / f"run-{signal.SIGKILL}.log"
    rec.rc_sigkill = run_and_kill(d, signal.SIGKILL, lambda d: finished_jobs_logged(log, "plot_") >= 1)
    smk(d, "--unlock")  # SIGKILL leaves Snakemake's lock behind: the one manual step
    rec.after_sigkill = snapshot(d, rec.jobs)
    rec.planned_after_sigkill = dry_run_jobs(smk(d, "-n").stdout)
    (d / "release").touch()
    proc = smk(d)
    rec.final_run = proc.stderr + proc.stdout
    rec.final_mtimes = {o: (d / o).stat().st_mtime_ns for o in rec.outputs if (d / o).exists()}
    rec.dry_run_after = smk(d, "-n").stdout
    return rec


# --- stops: a signal at any moment (tests/test_stops.py, tools/stop_census.py) ----------
# a simulation that would run for hours (the explicit solver at dt = 1e-8): whenever the signal
# comes, engine work is in flight
SLOW_CASE = "s1_1M"
SLOW_OPTIONS = {"solver": "explicit", "explicit_dt": 1e-8, "max_wall_time": 300.0}
# what is stopped: the command after ``python -m snakemake`` and the log line that says its work
# has begun. "cluster job" is the command a cluster executor starts for one job (Snakemake's
# --mode remote, which runs the job in a --mode subprocess process of its own).
STOP_TARGETS = {
    "all": (["--cores", "2"], f"case={SLOW_CASE}"),
    "calibrate": (["--cores", "2", "calibrate"], "localrule calibration_part:"),
    "cluster job": (["--mode", "remote", "--target-jobs", f"simulate:case={SLOW_CASE},reading={READING}",
                     "--cores", "1", "--force", "--nolock", "--no-hooks"], "localrule simulate:"),
}
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def stop_workflows(parent: Path, n: int) -> list[Path]:
    """``n`` copies of the small configuration with one simulation that never ends by itself."""
    first = copy_workflow(parent / "wf0", small_config(**{SLOW_CASE: dict(SLOW_OPTIONS)}))
    others = [parent / f"wf{i}" for i in range(1, n)]
    for d in others:
        shutil.copytree(first, d, symlinks=True)
    return [first, *others]


@dataclass
class Stopped:
    """What :func:`stop_once` saw."""

    target: str
    signal: str
    to: str                    # "process" or "group"
    rc: int | None             # Snakemake's exit status (None: killed at the limit)
    exit_s: float              # signal -> Snakemake's process ended
    gone_s: float              # signal -> no process of its group is left
    leftovers: list[str]       # what a stop must not leave: temporary files, incomplete outputs, a lock
    log: str


def group_members(pgid: int) -> dict[int, tuple[int, str]]:
    """The live processes of process group ``pgid`` (zombies are not: the machine's init may
    reap them a second later): pid -> (parent pid, command line). Linux's /proc."""
    from geldp.engine.control import process_stat

    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = process_stat(int(entry))
            if fields is not None and int(fields[2]) == pgid and fields[0] != "Z":
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                out[int(entry)] = (int(fields[1]), cmdline)
        except (OSError, ValueError, IndexError):
            continue
    return out


def _work_in_flight(pgid: int, target: str) -> bool:
    """The engine's work has begun: a worker of the pool exists (a child of the forkserver, which
    has imported the engine), or a cluster job's ``--mode subprocess`` process."""
    members = group_members(pgid)
    if target == "cluster job":
        return any("--mode subprocess" in cmd for _, cmd in members.values())
    servers = {pid for pid, (_, cmd) in members.items() if "multiprocessing.forkserver" in cmd}
    return any(ppid in servers for ppid, _ in members.values())


def stop_once(d: Path, target: str, sig: int, to_group: bool, after: float = 0.5, limit: float = 60.0,
              early: bool = False) -> Stopped:
    """Start ``target`` in ``d`` (a process group of its own), wait until its work has begun and
    ``after`` seconds more (``early``: ``after`` seconds from the start, whatever it is doing),
    send ``sig`` to Snakemake's process or to its whole group, and time the exit. A run still
    alive ``limit`` seconds after the signal is killed (rc None)."""
    args, ready = STOP_TARGETS[target]
    log = d / f"stop-{target.replace(' ', '_')}-{int(sig)}-{'group' if to_group else 'process'}.log"
    cmd = [*SNAKEMAKE, "-s", str(d / "Snakefile"), "--directory", str(d), *args]
    proc = start(cmd, log)
    t0 = time.monotonic()
    while not early and (ready not in log.read_text() or not _work_in_flight(proc.pid, target)):
        if proc.poll() is not None or time.monotonic() - t0 > 300:
            os.killpg(proc.pid, signal.SIGKILL) if proc.poll() is None else None
            raise AssertionError(f"{target}: its work never began:\n{log.read_text()[-3000:]}")
        time.sleep(0.05)
    time.sleep(after)
    assert proc.poll() is None, f"{target} ended before the signal:\n{log.read_text()[-3000:]}"
    sent = time.monotonic()
    (os.killpg if to_group else os.kill)(proc.pid, sig)
    try:
        rc = proc.wait(timeout=limit)
    except subprocess.TimeoutExpired:
        rc = None
    exit_s = time.monotonic() - sent
    while group_members(proc.pid) and time.monotonic() - sent < limit:
        time.sleep(0.02)
    gone_s = time.monotonic() - sent
    if group_members(proc.pid):
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    results = d / "results"
    leftovers = [str(p.relative_to(d)) for p in results.rglob(".geldp-*")] + \
        [str(p.relative_to(d)) for p in results.rglob("*.part")]
    if target != "cluster job":  # a cluster job leaves the bookkeeping to the main process
        # Ctrl-C leaves the interrupted jobs marked incomplete, by design, for the next run to
        # re-make (profiles/default: rerun-incomplete); a file so marked must not be there
        leftovers += [f"partial output: {o}" for o in sorted(incomplete(d)) if (d / o).exists()]
        locks = d / ".snakemake" / "locks"
        leftovers += [f"lock: {p.name}" for p in locks.iterdir()] if locks.is_dir() else []
    if (results / "readings" / READING / "sims" / f"{SLOW_CASE}.h5").exists():
        leftovers.append(f"a result of the run that was stopped: {SLOW_CASE}.h5")
    return Stopped(target, signal.Signals(sig).name, "group" if to_group else "process", rc, exit_s, gone_s,
                   leftovers, log.read_text())
