# Conda environment for `snakemake --software-deployment-method conda` users.
# The pinned pip path (envs/requirements.txt) is what CI and the README use.
name: geldp
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - numpy=2.4
  - scipy=1.15                                   # envs/requirements.txt says why not 1.16+
  - numba=0.68
  - h5py=3.16
  - pandas=3.1
  - matplotlib=3.11
  - py-pde=0.59
  - sundials
  - snakemake-minimal=9.27
  - pytest
  - pytest-xdist=3.9
  - threadpoolctl=3.8                            # tests: the worker processes' BLAS thread count
  - pip
  - pip:
      - scikit-sundae==1.2.0
      # profiles/slurm only: add snakemake-executor-plugin-slurm==2.8.0 and
      # snakemake-executor-plugin-slurm-jobstep==0.6.1 (envs/requirements-slurm.txt: where
      # SLURM's client tools are installed but no controller answers, importing it waits
      # 10 s at every snakemake start)
      # profiles/kubernetes only: add snakemake-executor-plugin-kubernetes==0.5.1 and
      # snakemake-storage-plugin-fs==1.1.3 (envs/requirements-kubernetes.txt; every
      # installed executor plugin is imported at each snakemake start, ~1.2 s for this one)
      - websocket-client==1.9.2                     # tests/test_browser.py (DevTools protocol)
      - markdown-it-py==4.4.0                       # tests/test_html_escaping.py (Markdown as GitHub renders it)
      - linkify-it-py==2.2.2
      - snakefmt==2.1.0                             # CI: snakefmt --check .
      - ruff==0.17.7                                # CI: ruff check .
      - -e ../
