# Kubernetes (snakemake-executor-plugin-kubernetes, pinned in envs/requirements.txt):
#   snakemake --workflow-profile profiles/kubernetes --container-image YOUR-IMAGE
# Every job is a pod running the container image (build it from envs/requirements.txt +
# `pip install -e .`). Inputs and outputs live on a shared volume: the persistent volume
# claim `geldp-results` mounted at /mnt/geldp in every pod, reached through the `fs`
# storage provider (snakemake-storage-plugin-fs, pinned). For object storage use
# `default-storage-provider: s3` and `default-storage-prefix: s3://BUCKET/geldp` instead
# (install snakemake-storage-plugin-s3). The resources below are per rule (pod requests).
executor: kubernetes
jobs: 64
latency-wait: 60
rerun-incomplete: true
keep-going: true
show-failed-logs: true
retries: 1
kubernetes-namespace: default
kubernetes-persistent-volumes: ["geldp-results:/mnt/geldp"]
default-storage-provider: fs
default-storage-prefix: /mnt/geldp
default-resources:
  runtime: 10          # minutes
  mem_mb: 2000
  cpu: 1
set-resources:
  simulate:
    runtime: 15        # the engine's own budget is max_wall_time (600 s)
    mem_mb: 2000
    cpu: 1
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
