# Cluster runs (profiles/slurm) that cannot hang: before the first submission, the
# status query the SLURM plugin will use is tried and a query that cannot work is one
# clear error; during the run a watchdog thread stops a run that can no longer finish,
# and SIGTERM cancels the run's jobs as Ctrl-C does. geldp.pipeline.cluster has the
# logic; this file passes the plugin's own query commands and the scheduler's state in.
# Called from the Snakefile's onstart (main process only; not in a dry run).
import sys as _sys

from geldp.pipeline import cluster as _cluster


def _waiting_cluster_jobs():
    """Cluster jobs the scheduler waits for (local rules run in this process)."""
    running = getattr(getattr(workflow, "scheduler", None), "running", None) or ()
    return sum(1 for job in list(running) if not getattr(job, "is_local", False))


def guard_cluster_run():
    plugin = workflow.executor_plugin
    if plugin is None or plugin.name != "slurm" or not workflow.is_main_process:
        return None
    from snakemake_executor_plugin_slurm import job_status_query as _query

    settings = workflow.executor_settings
    summary = _cluster.preflight(
        requested=getattr(settings, "status_command", None) or "sacct",
        init_seconds=float(getattr(settings, "init_seconds_before_status_checks", 40) or 40),
        queries={
            "sacct": _query.query_job_status_sacct("geldp-preflight"),
            "squeue": _query.query_job_status_squeue("geldp-preflight"),
        },
        min_job_age=_cluster.min_job_age(),
        sacct_available=_query.is_query_tool_available("sacct"),
    )
    logger.info(f"geldp: cluster pre-flight ok: {summary}")
    _cluster.interrupt_on_terminate()
    executor = getattr(workflow.scheduler, "_executor", None)
    run_name = getattr(executor, "run_uuid", None)
    if run_name is None:
        logger.warning("geldp: the SLURM plugin's run id is not readable: no watchdog for this run")
        return None
    watchdog = _cluster.Watchdog(
        run_name, _waiting_cluster_jobs, _cluster.GuardSettings.from_config(config["cluster"]["guard"])
    )
    watchdog.start()
    _WATCHDOG.append(watchdog)
    return watchdog


_WATCHDOG = []


def stop_cluster_watchdog():
    for watchdog in _WATCHDOG:
        watchdog.finished.set()
