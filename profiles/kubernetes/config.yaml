# Kubernetes (snakemake-executor-plugin-kubernetes, pinned in envs/requirements-kubernetes.txt):
#   snakemake --workflow-profile profiles/kubernetes --container-image YOUR-IMAGE
# Every job is a pod running the container image (build it from envs/requirements.txt +
# `pip install -e .`). Inputs and outputs live on a shared volume: the persistent volume
# claim `geldp-results` mounted at /mnt/geldp in every pod, reached through the `fs`
# storage provider (snakemake-storage-plugin-fs, pinned). For object storage use
# `default-storage-provider: s3` and `default-storage-prefix: s3://BUCKET/geldp` instead
# (install snakemake-storage-plugin-s3). Checked by dry runs only (tests/test_profiles.py):
# no Kubernetes cluster can be started here.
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
# one pod per family of cases (config cluster.simulation_jobs) and per connected group
# component (the rules' group: sims, figures, tables); a --config on the command line
# replaces this list: add cluster="{simulation_jobs: family}" to it
config:
  - "cluster={simulation_jobs: family}"
# runtime and mem_mb of the pipeline's rules come from config cluster.resources; these
# apply to the study rules (fidelity, benchmark, stress)
default-resources:
  runtime: 30          # minutes
  mem_mb: 2000
  cpu: 1
