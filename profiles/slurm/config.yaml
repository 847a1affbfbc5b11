# SLURM (snakemake-executor-plugin-slurm, pinned in envs/requirements.txt):
#   snakemake --workflow-profile profiles/slurm
# Each job is submitted with sbatch; the resources below are per rule. Set your account
# and partition here or on the command line (--default-resources slurm_account=...).
# Measured sizes (2-core laptop, docs/pipeline.md): a simulation takes < 1 s of solver
# time and < 200 MB; a figure 2-4 s and < 300 MB. The limits below leave 10x headroom.
executor: slurm
jobs: 64
latency-wait: 60
rerun-incomplete: true
keep-going: true
show-failed-logs: true
printshellcmds: false
retries: 1
default-resources:
  slurm_partition: ""
  slurm_account: ""
  runtime: 10          # minutes
  mem_mb: 2000
  cpus_per_task: 1
  tasks: 1
set-resources:
  simulate:
    runtime: 15        # the engine's own budget is max_wall_time (600 s)
    mem_mb: 2000
    cpus_per_task: 1
  parameters: {runtime: 5, mem_mb: 1000}
  check_simulation: {runtime: 5, mem_mb: 1000}
  provenance: {runtime: 5, mem_mb: 1000}
  parameter_table: {runtime: 5, mem_mb: 1000}
  tables: {runtime: 15, mem_mb: 4000}
  headline: {runtime: 15, mem_mb: 4000}
  plot_model1: {runtime: 10, mem_mb: 3000}
  plot_ap_Phi_model1: {runtime: 10, mem_mb: 3000}
  plot_ch2_figure1: {runtime: 10, mem_mb: 3000}
  plot_app_figure2: {runtime: 10, mem_mb: 3000}
  plot_ch2_figure5: {runtime: 10, mem_mb: 3000}
  plot_ap_phi_varying_R: {runtime: 10, mem_mb: 3000}
  plot_diffusive_force_vs_diffusiophoretic_force: {runtime: 10, mem_mb: 3000}
  plot_ch2_figure3: {runtime: 10, mem_mb: 3000}
