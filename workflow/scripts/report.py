"""Snakemake job: the reproduction report, rendered from the tables."""

from pathlib import Path

from vtd3.analysis.report import ReportInputs, write_report
from vtd3.config import job_config
from vtd3.jobs import Provenance, job_log

sm = snakemake  # noqa: F821  (injected by Snakemake)
with job_log(sm.log[0]):
    cfg = job_config(sm.config, sm.params.config, sm.rule)
    detector = sm.input.get("detector_metrics")  # only where the perception is yolo
    noise = sm.input.get("box_noise")  # only where TD3 trained on the fast path with it
    matched = sm.input.get("matched_md")  # only where a TD3 runs
    ablation = sm.input.get("ablation_perception")  # only once its target is built
    with Provenance(sm.output.provenance, cfg.raw):
        inputs = ReportInputs(
            **{k: Path(sm.input[k]) for k in ("template", "departures", "metrics_csv",
                                              "summary_csv", "summary_md", "claims_csv")},
            figures=[Path(p) for p in sm.input.figures],
            provenance=[Path(p) for p in sm.input.provenance],
            detector_metrics=Path(detector) if detector else None,
            td3_training=[Path(p) for p in sm.input.get("td3_training", [])],
            td3_provenance=[Path(p) for p in sm.input.get("td3_provenance", [])],
            box_noise=Path(noise) if noise else None,
            box_errors=Path(sm.input.box_errors) if noise else None,
            # keys(): iterating a Namedlist gives its files, not its names.
            job_costs={key.removeprefix("cost_"): [Path(p) for p in sm.input[key]]
                       for key in sm.input.keys() if key.startswith("cost_")},  # noqa: SIM118
            # Only where the run caches rules (--cache): their provenance and logs.
            cached_jobs={rule: list(zip(map(Path, sm.input[f"cached_{rule}"]), map(Path, logs),
                                        strict=True))
                         for rule, logs in sm.params.get("cached_logs", {}).items()},
            job_threads=sm.params.job_threads,
            cores=sm.params.cores,
            matched_md=Path(matched) if matched else None,
            ablation_perception=Path(ablation) if ablation else None,
        )
        write_report(cfg, inputs, sm.output.md)
