# Conda environment for `snakemake --software-deployment-method conda` users.
# The pinned pip path (envs/requirements.txt) is what CI and the README use.
name: geldp
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - numpy=2.4
  - scipy=1.17
  - numba=0.68
  - h5py=3.16
  - pandas=3.1
  - matplotlib=3.11
  - py-pde=0.59
  - sundials
  - snakemake-minimal=9.27
  - pytest
  - pip
  - pip:
      - scikit-sundae==1.2.0
      - -e ../
