"""``python -m MODULE`` for the tests, forked from a process that has imported it already.

A test's ``snakemake`` run (:func:`wfutil.smk`) spends about 1 CPU-second importing
Snakemake, its plugins and the engine before it reads the Snakefile: about half of a dry
run, repeated for each of the suite's ~40 starts; a ``geldp`` command spends as long on the
engine's imports. Here a *server* process (one per test process and environment) imports
them once; each run is a child forked from it. The child is a process of its own with its
own working directory, environment, standard streams and process group; it runs the module
as ``python -m`` does (``runpy``, the module as ``__main__``, ``sys.argv[0]`` its file) and
leaves through the interpreter's normal exit (``atexit`` handlers, thread joins, the exit
status).

A test that signals or kills a run while it goes on (tests/wfutil.py: resumed_run,
tests/test_reliability.py) starts it with :func:`start`, which returns at once with a handle
that behaves as the ``subprocess.Popen`` it replaces (``pid``, ``poll``, ``wait``,
``send_signal``, ``kill``, ``returncode``); its output goes to files. The server waits for
that child, so a run started meanwhile gets another server. What stays a plain subprocess:
the SLURM tests, and every run when ``GELDP_TESTS_FORK=0`` (then :func:`start` is
``subprocess.Popen``). The README's commands and CI's from-empty run use the real command line.

Environment variables the preloaded libraries read when they are imported (numba's
``NUMBA_CACHE_DIR``, for one) are the server's, so a run whose environment differs from a
server's (apart from PER_RUN) gets a server of its own.
"""

from __future__ import annotations

import atexit
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ENABLED = os.environ.get("GELDP_TESTS_FORK", "1") != "0"

# what every Snakemake start imports before it reads the Snakefile, what the Snakefile and a
# simulate job import (a figure job draws in a worker process, forked from its own server), and
# the geldp command line
PRELOAD = (
    "snakemake.cli", "snakemake.api", "snakemake.workflow", "snakemake.dag", "snakemake.persistence",
    "snakemake.jobs", "snakemake.io", "snakemake.script", "snakemake.report",
    "jsonschema", "smart_open", "yaml", "pandas",
    "geldp.pipeline.validation", "geldp.pipeline.runner", "geldp.pipeline.jobs", "geldp.pipeline.workers",
    "geldp.pipeline.integrity", "geldp.pipeline.tables", "geldp.engine.simulation", "geldp.cli",
)
# plugin registries collect their plugins once per process (about 0.3 s)
REGISTRIES = (
    ("snakemake_interface_executor_plugins.registry", "ExecutorPluginRegistry"),
    ("snakemake_interface_storage_plugins.registry", "StoragePluginRegistry"),
    ("snakemake_interface_report_plugins.registry", "ReportPluginRegistry"),
    ("snakemake_interface_logger_plugins.registry", "LoggerPluginRegistry"),
    ("snakemake_interface_scheduler_plugins.registry", "SchedulerPluginRegistry"),
)


# ----------------------------------------------------------------------------- server side
def _send(message: dict) -> None:
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def _child(request: dict) -> None:
    """In the forked child: become the ``python -m MODULE`` process the request describes.
    Never returns: the module ends with ``sys.exit`` or an exception, and the interpreter
    exits as it would after ``python -m``."""
    import runpy

    os.setpgid(0, 0)  # a group of its own: a timeout stops the run and every process it started
    signal.signal(signal.SIGINT, signal.default_int_handler)
    write = os.O_WRONLY | os.O_CREAT | os.O_TRUNC
    streams = [(os.devnull, os.O_RDONLY), (request["stdout"], write)]
    if request["stderr"] is not None:  # None: into the stdout file (stderr=subprocess.STDOUT)
        streams.append((request["stderr"], write))
    for fd, (path, flags) in enumerate(streams):
        new = os.open(path, flags, 0o644)
        os.dup2(new, fd)  # replaces the server's pipes
        os.close(new)
    if request["stderr"] is None:
        os.dup2(1, 2)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    sys.path[0] = request["cwd"]  # as ``python -m`` sets it
    sys.argv = ["-m", *request["argv"]]
    loaded = sys.modules.get(request["module"])
    if loaded is not None and not hasattr(loaded, "__path__"):  # a preloaded module (not a package) runs
        del sys.modules[request["module"]]                      # afresh as __main__, as by python -m
    runpy._run_module_as_main(request["module"], alter_argv=True)  # what ``python -m`` calls
    sys.exit(0)


def serve() -> None:
    import importlib

    for module in PRELOAD:
        try:
            importlib.import_module(module)
        except ImportError:
            pass
    for module, name in REGISTRIES:
        try:
            getattr(importlib.import_module(module), name)()
        except (ImportError, AttributeError):
            pass
    import gc

    gc.collect()
    gc.freeze()  # the preloaded objects out of every child's garbage collections
    _send({"ready": os.getpid()})
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            _child(request)
        try:
            os.setpgid(pid, pid)  # as the child does: its group exists before the client may signal it
        except OSError:
            pass
        _send({"pid": pid})
        _, status = os.waitpid(pid, 0)
        _send({"rc": os.waitstatus_to_exitcode(status)})


# ----------------------------------------------------------------------------- client side
class _Server:
    def __init__(self, env: dict):
        self.proc = subprocess.Popen([sys.executable, __file__], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     env=env, cwd=Path(__file__).parent)
        self._buffer = b""
        self.busy = False  # a run of it in progress
        self.child: int | None = None  # the pid of a started run not yet waited for
        ready = self._read(120)
        if ready is None or "ready" not in ready:
            self.close()
            raise RuntimeError("the tests' fork server did not start")

    def _read(self, timeout: float | None) -> dict | None:
        """The next message, or None when ``timeout`` passed first."""
        deadline = None if timeout is None else time.monotonic() + timeout
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buffer:
            wait = None if deadline is None else max(0.0, deadline - time.monotonic())
            if not select.select([fd], [], [], wait)[0]:
                return None
            chunk = os.read(fd, 65536)
            if not chunk:
                raise RuntimeError(f"the tests' fork server ended (status {self.proc.wait()})")
            self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        return json.loads(line)

    def _fork(self, module: str, argv: list[str], env: dict, stdout: Path, stderr: Path | None) -> int:
        """Ask for a child running ``module``; returns its pid."""
        request = {"module": module, "argv": argv, "cwd": os.getcwd(), "env": env, "stdout": str(stdout),
                   "stderr": None if stderr is None else str(stderr)}
        self.proc.stdin.write((json.dumps(request) + "\n").encode())
        self.proc.stdin.flush()
        message = self._read(60)
        if message is None or "pid" not in message:
            self.proc.kill()
            raise RuntimeError("the tests' fork server did not start the run")
        return message["pid"]

    def run(self, module: str, argv: list[str], env: dict, timeout: float | None) -> subprocess.CompletedProcess:
        with tempfile.TemporaryDirectory(prefix="forkrun-") as tmp:
            out, err = Path(tmp, "stdout"), Path(tmp, "stderr")
            pid = self._fork(module, argv, env, out, err)
            done = self._read(timeout)
            if done is None:  # as subprocess.run does: stop it, then raise
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                if self._read(60) is None:  # not stopped: this server is out of step, the next run gets a new one
                    self.proc.kill()
                    self.proc.wait()
                raise subprocess.TimeoutExpired(argv, timeout, out.read_bytes(), err.read_bytes())
            return subprocess.CompletedProcess(argv, done["rc"], out.read_text(errors="replace"),
                                               err.read_text(errors="replace"))

    def release(self) -> None:
        """Its run has ended: free for the next one."""
        self.child, self.busy = None, False

    def close(self) -> None:
        child, self.child = self.child, None
        if child is not None:  # a started run never waited for (a failed test): not left running
            try:
                os.killpg(child, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


# variables that change from test to test and that nothing reads at import: a run gets them,
# but they do not call for a server of their own
PER_RUN = frozenset({"PYTEST_CURRENT_TEST"})
_SERVERS: dict[tuple, list[_Server]] = {}
_LOCK = threading.Lock()


def _take(env: dict) -> _Server:
    """An idle server for ``env`` (a new one where each is busy or gone), marked busy."""
    key = tuple(sorted((k, v) for k, v in env.items() if k not in PER_RUN))
    with _LOCK:
        servers = _SERVERS.setdefault(key, [])
        servers[:] = [s for s in servers if s.proc.poll() is None]
        server = next((s for s in servers if not s.busy), None)
        if server is None:
            server = _Server(env)
            servers.append(server)
        server.busy = True
        return server


def run(module: str, argv: list[str], env: dict, timeout: float | None = None) -> subprocess.CompletedProcess:
    """``python -m module *argv`` with ``env``, as ``subprocess.run(..., capture_output=True,
    text=True, timeout=timeout)`` would run it, forked from a server with ``env``."""
    server = _take(env)
    try:
        return server.run(module, list(argv), env, timeout)
    finally:
        server.release()


class Started:
    """A run started by :func:`start`: as much of ``subprocess.Popen`` as the tests use."""

    def __init__(self, server: _Server, pid: int):
        self._server, self.pid, self.returncode = server, pid, None

    def _done(self, timeout: float | None) -> int | None:
        if self.returncode is None:
            message = self._server._read(timeout)
            if message is not None:
                self.returncode = message["rc"]
                self._server.release()
        return self.returncode

    def poll(self) -> int | None:
        return self._done(0)

    def wait(self, timeout: float | None = None) -> int:
        if self._done(timeout) is None:
            raise subprocess.TimeoutExpired(f"forked run {self.pid}", timeout)
        return self.returncode

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:
            os.kill(self.pid, sig)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


def start(module: str, argv: list[str], env: dict, stdout: Path, stderr: Path | None = None):
    """``python -m module *argv`` with ``env``, started and not waited for (a handle as
    ``subprocess.Popen(..., start_new_session=True)`` returns, the child leading a process
    group of its own): its standard output into the file ``stdout``, its standard error into
    ``stderr`` (None: into ``stdout`` too, as ``stderr=subprocess.STDOUT``)."""
    if not ENABLED:
        with open(stdout, "w") as out, open(stderr or os.devnull, "w") as err:
            return subprocess.Popen([sys.executable, "-m", module, *argv], stdout=out,
                                    stderr=subprocess.STDOUT if stderr is None else err, env=env,
                                    start_new_session=True)
    server = _take(env)
    try:
        server.child = server._fork(module, list(argv), env, Path(stdout), None if stderr is None else Path(stderr))
    except BaseException:
        server.release()
        raise
    return Started(server, server.child)


@atexit.register
def _close_all() -> None:
    for servers in _SERVERS.values():
        for server in servers:
            server.close()
    _SERVERS.clear()


if __name__ == "__main__":
    serve()
