# VTD3 reproduction: the only entry point. `snakemake --cores 2` builds everything in `rule all`;
# `snakemake --cores 2 --configfile config/smoke.yaml` overlays the tiny CI config.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


# Defaults are filled from the schema and the whole config is checked before any job runs.
validate(config, "config/schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/evaluate.smk"


rule all:
    input:
        rollouts=all_rollouts(),
        metrics=all_metrics(),
