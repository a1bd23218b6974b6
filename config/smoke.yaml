# Overlay for CI and the test suite: the same DAG as config.yaml, tiny. Use it with
#   snakemake --cores 2 --configfile config/smoke.yaml
seeds: [0]
camera:
  width: 320
  height: 180
