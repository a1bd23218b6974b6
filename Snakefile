# VTD3 reproduction: the only entry point. `snakemake --cores 2` builds everything in `rule all`;
# `snakemake --cores 2 --configfile config/smoke.yaml` overlays the tiny CI config.
import sys
from pathlib import Path

from snakemake.utils import min_version, update_config

min_version("9.0")

# This checkout's package first, before any installed one (as workflow/rules/common.smk does).
sys.path.insert(0, str(Path(workflow.basedir) / "src"))

from vtd3.config import ConfigError, validate_schema  # noqa: E402
from vtd3.config.overrides import coerce  # noqa: E402


configfile: "config/config.yaml"


# `--config` hands the scalars of a list or a mapping over as strings (seeds=[0,1] arrives as
# ['0', '1']): read them again by the schema's types and lay them over the config once more.
# Then defaults are filled from the schema and the whole config is checked before any job runs
# (common.smk: the checks between keys). A bad config stops with the one line that names the key,
# not Snakemake's traceback of the Snakefile.
try:
    update_config(config, coerce(workflow.config_settings.config))
    validate_schema(config)

    include: "workflow/rules/common.smk"

except ConfigError as err:
    sys.exit(str(err))


include: "workflow/rules/dataset.smk"
include: "workflow/rules/detector.smk"
include: "workflow/rules/controller.smk"
include: "workflow/rules/evaluate.smk"
# Last: the report shows the figures and provenance of the stages above.
include: "workflow/rules/report.smk"
# Each figure a target by its name (fig14_square ...): the bar figures' named rules.
include: "workflow/rules/targets.smk"
include: "workflow/rules/video.smk"
# Targets of their own, not in rule all: `snakemake --cores 2 ablation_perception`.
include: "workflow/rules/ablation.smk"
# Last: the figures and tables of paper/results/ redrawn under results/redraw/ by the rules above.
include: "workflow/rules/redraw.smk"


rule all:
    """The whole study: every rollout, metric, table, figure, video and the report."""
    input:
        rollouts=all_rollouts(),
        metrics=all_metrics(),
        detector_metrics=rules.train_detector.output.metrics,
        detector_export=export_targets(),
        figures_perception=[
            rules.fig07_dataset.output.png,
            rules.fig08_detector_training.output.png,
            rules.fig09_detections.output.png,
        ],
        figures_td3=(
            [rules.fig10_td3_training.output.png, rules.fig17_policy_map.output.png]
            if "td3" in CONTROLLERS
            else []
        ),
        figures_td3_paper=(
            [
                rules.fig10_td3_paper_training.output.png,
                rules.fig17_td3_paper_policy_map.output.png,
            ]
            if "td3_paper" in CONTROLLERS
            else []
        ),
        report=report_targets(),
        videos=comparison_videos(),
