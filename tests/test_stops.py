"""A run stops within seconds of SIGINT, SIGTERM or SIGHUP, sent to Snakemake's process or to
its whole process group (what ``timeout``, a closed terminal or SSH session and a batch system
send), with Snakemake's interrupted-job handling and nothing partial left: no temporary file,
no existing output marked incomplete, no lock, no result of the stopped run, and no process of
the group left behind (the pool's forkserver and workers included).

Three targets, each with engine work in flight at the signal (tests/wfutil.py: ``stop_once``):
``all`` (the workers of the pool run the simulations, one of which never ends by itself),
``calibrate`` (the calibration's parts in the workers) and a cluster job (the command a cluster
executor runs for one simulation: Snakemake's ``--mode remote``, whose job runs in a
``--mode subprocess`` process of its own).

Every signal x {process, group} x target is a test. The default run takes two of them (both
ways of sending: the reported hang, SIGTERM to the group of ``all`` as ``timeout`` sends it, and
SIGHUP to a cluster job's process); ``GELDP_STOP_TESTS=1`` (.ci/run) takes all 18, every
signal and the study target's among them.
``tools/stop_census.py`` loops the matrix under a CPU-bound process and reports the worst times.
"""

from __future__ import annotations

import os
import signal

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")

# seconds from the signal until no process of the run is left, on a loaded CI machine (the
# census measures the real figure: about a second)
LIMIT_S = 20.0
ALL = os.environ.get("GELDP_STOP_TESTS") == "1"
DEFAULT = {("all", signal.SIGTERM, True), ("cluster job", signal.SIGHUP, False)}
MATRIX = [pytest.param(target, sig, group, id=f"{target.replace(' ', '_')}-{sig.name}-{'group' if group else 'process'}",
                       marks=() if ALL or (target, sig, group) in DEFAULT else pytest.mark.skip(
                           reason="the full matrix is opt-in: GELDP_STOP_TESTS=1"))
          for target in wfutil.STOP_TARGETS for sig in wfutil.STOP_SIGNALS for group in (False, True)]


@pytest.mark.parametrize("target,sig,group", MATRIX)
def test_a_signal_to_the_process_or_its_group_stops_the_run(tmp_path, target, sig, group):
    d = wfutil.stop_workflows(tmp_path, 1)[0]
    o = wfutil.stop_once(d, target, sig, group)
    # the simulation in flight would run for hours: a run gone within the limit stopped it
    # inside its step instead of waiting for it
    assert o.rc not in (None, 0) and o.gone_s <= LIMIT_S and not o.leftovers, (
        f"rc {o.rc}, Snakemake gone after {o.exit_s:.1f} s, its group after {o.gone_s:.1f} s, "
        f"left {o.leftovers}\n{o.log[-3000:]}")
