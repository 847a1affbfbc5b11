# SLURM (snakemake-executor-plugin-slurm 2.8: pip install -r envs/requirements-slurm.txt):
#   snakemake --profile profiles/slurm [TARGET ...]
# Tested on a real one-node cluster (tools/slurm-local/start; tests/test_slurm.py) and
# described in docs/cluster.md. profiles/default is still read as the workflow profile
# and wins key by key (cores: 2, keep-going: false, force-use-threads); nothing here
# depends on those.
#
# Partition and account: not set, the plugin takes the default partition from sinfo and
# submits without an account when it finds none. On your cluster add them here, e.g.
#   default-resources: {slurm_partition: "short", slurm_account: "myproject", ...}
# or on the command line: --default-resources slurm_partition=short slurm_account=myproject
# (a --default-resources on the command line replaces this whole list: repeat lanes=1).
#
# Job status: squeue. The plugin's default, sacct, needs an accounting database; where a
# status query fails the plugin drops the job silently and Snakemake waits forever. Run
# `python -m geldp.pipeline.cluster` first: it tries the query and says in one line when it
# cannot work (docs/cluster.md); squeue needs slurm.conf MinJobAge >= 240 s.
executor: slurm
jobs: 64
latency-wait: 60
rerun-incomplete: true
keep-going: true       # profiles/default (the workflow profile) wins with keep-going: false
show-failed-logs: true # brings SLURM's "CANCELLED ... DUE TO TIME LIMIT" into Snakemake's output
printshellcmds: false
retries: 1             # a failed, cancelled or timed-out job (or group) is resubmitted once
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 2
# one SLURM job per family of cases (config cluster.simulation_jobs): a job imports the
# engine and loads its compiled kernels once for all its cases. A --config on the
# command line replaces this list: add cluster="{simulation_jobs: family}" to it.
config:
  - "cluster={simulation_jobs: family}"
# The rules carry group: sims (parameters, simulate + check, a reading's counterfactual
# runs), figures, tables; these numbers put the groups' connected components into SLURM
# jobs: a run of one reading is 8 SLURM jobs (2 sims, 2 figures, 1 tables, then the
# side-by-side headline, the captions and the reproduction document), the default three
# readings 17 (6 sims, 5 figures, 3 tables and those 3). Members of a group job run one after another (the
# slurm-jobstep executor is serial), each as its own srun + Snakemake process. A
# component must be a chain: inside the job Snakemake plans a component's parallel
# members side by side again and asks srun for more CPUs than the job has.
group-components:
  sims: 3              # per reading: parameters, 4 families (simulate_X -> check_X), counterfactuals_<reading> -> 2 jobs
  figures: 5           # 8 figures and the dashboard -> 2 jobs (three readings: 25 -> 5)
  tables: 4            # parameter_table, headline -> captions, tables, provenance -> 1 job
  # the calibration's parts, by stage (geldp.study.calibration.study): 18 fits -> 5 jobs;
  # 8 components (a flux fit with its reading's part is one) -> 2 jobs; 34 parts at the optima
  # -> 5 jobs; the 3 group fits -> 1 job; the audit; `calibrate` assembles: 15 SLURM jobs
  calibration1: 4
  calibration2: 4
  calibration3: 8
  calibration4: 4
  calibration5: 1
  fidelity: 5          # 14 readings and 5 scans -> 4 jobs
  stress: 25           # 150 runs -> 6 jobs
# "lanes": a resource only for sizing group jobs. Every job takes 1 and a group job may
# take 1 (local scope: per group, not across the run), so a group is planned as one
# member after the other and asks SLURM for its largest member (CPUs, memory) and the
# summed runtime, which is how it runs. Without it Snakemake adds up the CPUs of a group's
# parallel members and asks for more than one node has (the job pends forever).
resources:
  lanes: 1
set-resource-scopes:
  lanes: local
# runtime and mem_mb of the pipeline's rules come from config cluster.resources; these
# apply to the study rules (fidelity, benchmark, stress)
default-resources:
  lanes: 1
  runtime: 30          # minutes
  mem_mb: 2000
  cpus_per_task: 1
