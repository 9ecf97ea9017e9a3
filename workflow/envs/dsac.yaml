# Software of every rule (for `snakemake --sdm conda`): the dsac package of this repository and
# its dependencies. The profiles run in the project's .venv instead.
channels: [conda-forge, nodefaults]
dependencies:
  - python >=3.10
  - numpy >=1.24
  - scipy >=1.10
  - numba >=0.59
  - xarray >=2023.1
  - netcdf4 >=1.6
  - matplotlib-base >=3.7
  - pyyaml >=6.0
  - jsonschema >=4.0
  - pillow >=9.0
  - tqdm >=4.60
  - pip
  - pip:
      - -e ../..
