# YOLOv8 trained from scratch on the rendered dataset (paper Section 4.1.2), its validation
# metrics overall and per scenario, its box error (the noise of the TD3 training fast path), and
# the figures of its training (Fig. 8) and detections (Fig. 9).

rule train_detector:
    """Train YOLOv8 from scratch on the rendered dataset: best.pt and its val metrics."""
    input:
        data_yaml=rules.render_dataset.output.data_yaml,
        index=rules.render_dataset.output.index,
        images=rules.render_dataset.output.images,
        labels=rules.render_dataset.output.labels,
    output:
        weights=f"{RESULTS}/detector/weights/best.pt",
        results_csv=f"{RESULTS}/detector/results.csv",
        metrics=f"{RESULTS}/detector/metrics.json",
        provenance=f"{RESULTS}/detector/provenance.json",
    log:
        f"{RESULTS}/logs/detector/train_detector.log",
    cache: cached("train_detector")
    threads: CFG.detector.threads
    resources:
        mem_mb=detector_mem_mb,
        runtime=detector_runtime,
        gpu=torch_gpu,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("train_detector"),
        **cache_params("train_detector"),
    script:
        "../scripts/train_detector.py"


benchmarked("train_detector", f"{RESULTS}/benchmarks/detector/train_detector.tsv")


# The CPU inference model of detector.runtime (OpenVINO by default) that the rollouts and the
# TD3 training run, and its val metrics beside best.pt's (export_metrics.json; the job fails if
# mAP50 or mAP50-95 moved by more than 0.01). No rule where runtime is torch: best.pt runs as is
# (on a GPU it must: the config refuses device cuda with openvino or onnx). A CPU job.
if CFG.detector.runtime != "torch":

    rule export_detector:
        """Export best.pt to detector.runtime, OpenVINO by default, and check its val metrics."""
        input:
            weights=rules.train_detector.output.weights,
            metrics=rules.train_detector.output.metrics,
            data_yaml=rules.render_dataset.output.data_yaml,
            index=rules.render_dataset.output.index,
            images=rules.render_dataset.output.images,
            labels=rules.render_dataset.output.labels,
        output:
            model=detector_model(),
            # Each file a name of its own: Snakemake's cache stores a rule's outputs by name.
            **detector_model_outputs(),
            metrics=f"{RESULTS}/detector/export_metrics.json",
            provenance=f"{RESULTS}/detector/export_provenance.json",
        log:
            f"{RESULTS}/logs/detector/export_detector.log",
        cache: cached("export_detector")
        # One thread, as fit_box_noise: the two start together when best.pt is written. On
        # two, it waited for a core pair that the first TD3 trainings had taken, and every PD
        # rollout waited for it (3 min of the 320 px run).
        threads: 1
        resources:
            mem_mb=job_mem_mb,
            runtime=detection_runtime,
        # Above the TD3 trainings' 10: every PD rollout waits for it, and with it done they
        # fill the core the trainings' last round leaves (five trainings on two cores).
        priority: 20
        conda:
            "../envs/vtd3.yaml"
        params:
            config=declared_config("export_detector"),
            **cache_params("export_detector"),
        script:
            "../scripts/export_detector.py"

    benchmarked("export_detector", f"{RESULTS}/benchmarks/detector/export_detector.tsv")


rule fit_box_noise:
    """Fit the detector's box error: the box noise of TD3's fast-path training."""
    input:
        weights=rules.train_detector.output.weights,
        index=rules.render_dataset.output.index,
        images=rules.render_dataset.output.images,
    output:
        json=f"{RESULTS}/detector/box_noise.json",
        errors=f"{RESULTS}/detector/box_errors.csv",
        provenance=f"{RESULTS}/detector/box_noise.provenance.json",
    log:
        f"{RESULTS}/logs/detector/fit_box_noise.log",
    cache: cached("fit_box_noise")
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=detection_runtime,
        gpu=torch_gpu,
    # Every TD3 training on the fast path waits for it.
    priority: 20
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fit_box_noise"),
        **cache_params("fit_box_noise"),
    script:
        "../scripts/fit_box_noise.py"


benchmarked("fit_box_noise", f"{RESULTS}/benchmarks/detector/fit_box_noise.tsv")


rule fig08_detector_training:
    """Fig. 8: the detector's losses and val metrics per epoch."""
    input:
        results_csv=rules.train_detector.output.results_csv,
    output:
        png=report(
            f"{RESULTS}/figures/fig08_detector_training.png",
            caption="../report/fig08_detector_training.rst",
            category=REPORT_PERCEPTION,
            subcategory="Detector",
        ),
        pdf=f"{RESULTS}/figures/fig08_detector_training.pdf",
    log:
        f"{RESULTS}/logs/figures/fig08_detector_training.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig08_detector_training.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig08_detector_training"),
    script:
        "../scripts/fig08_detector_training.py"


rule fig09_detections:
    """Fig. 9: the trained detector's boxes on validation images."""
    input:
        weights=rules.train_detector.output.weights,
        index=rules.render_dataset.output.index,
        images=rules.render_dataset.output.images,
    output:
        png=report(
            f"{RESULTS}/figures/fig09_detections.png",
            caption="../report/fig09_detections.rst",
            category=REPORT_PERCEPTION,
            subcategory="Detector",
        ),
        pdf=f"{RESULTS}/figures/fig09_detections.pdf",
    log:
        f"{RESULTS}/logs/figures/fig09_detections.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig09_detections.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
        gpu=torch_gpu,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig09_detections"),
    script:
        "../scripts/fig09_detections.py"
