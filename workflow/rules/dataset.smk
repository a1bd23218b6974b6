# The rendered vehicle dataset (paper Section 4.1.1) and its contact sheet (Fig. 7).


rule render_dataset:
    """Render the vehicle dataset: images, YOLO labels and index.csv."""
    output:
        data_yaml=f"{RESULTS}/dataset/data.yaml",
        index=f"{RESULTS}/dataset/index.csv",
        images=directory(f"{RESULTS}/dataset/images"),
        labels=directory(f"{RESULTS}/dataset/labels"),
        provenance=f"{RESULTS}/dataset/provenance.json",
    log:
        f"{RESULTS}/logs/dataset/render_dataset.log",
    cache: cached("render_dataset")
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=dataset_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("render_dataset"),
        **cache_params("render_dataset"),
    script:
        "../scripts/render_dataset.py"


benchmarked("render_dataset", f"{RESULTS}/benchmarks/dataset/render_dataset.tsv")


rule fig07_dataset:
    """Fig. 7: samples of the rendered dataset, one per scenario."""
    input:
        index=rules.render_dataset.output.index,
        images=rules.render_dataset.output.images,
    output:
        png=report(
            f"{RESULTS}/figures/fig07_dataset.png",
            caption="../report/fig07_dataset.rst",
            category=REPORT_PERCEPTION,
            subcategory="Dataset",
        ),
        pdf=f"{RESULTS}/figures/fig07_dataset.pdf",
    log:
        f"{RESULTS}/logs/figures/fig07_dataset.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig07_dataset.tsv"
    threads: 1
    resources:
        mem_mb=job_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/vtd3.yaml"
    params:
        config=declared_config("fig07_dataset"),
    script:
        "../scripts/fig07_dataset.py"
