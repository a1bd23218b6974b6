# The software of every rule, for `snakemake --sdm conda`. The README's venv install is the
# tested route; this file lists the same pins (pyproject.toml) for conda users.
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
