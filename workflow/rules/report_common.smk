# Helpers of workflow/rules/report.smk: the comparison's target lists and what the report reads.
from snakemake.exceptions import WorkflowError

from vtd3.analysis.figures.comparison import bar_figure_name  # noqa: E402
from vtd3.analysis.publish import check_study_config, published_path  # noqa: E402

# One bar figure per evaluated trajectory, named after the paper's figure (fig13_triangular ...).
BAR_FIGURES = {bar_figure_name(t): t for t in TRAJECTORIES}
# Fig. 12 shows the rollouts of one seed, the first configured.
TRACKING_SEED = SEEDS[0]
# The tracked copy of the study's run (rule publish); its layout is results/'s.
PUBLISHED = "paper/results"


def metrics_runs():
    """(trajectory, controller, seed) of every run, the held-out trajectories' last, in the
    order of metrics_files()."""
    return [[t, c, s] for t in ROLLOUT_TRAJECTORIES for c in CONTROLLERS for s in SEEDS]


def generalisation_output():
    """The held-out trajectories' table, only where the config has some."""
    if not HELDOUT:
        return {}
    return {
        "generalisation_csv": report(
            f"{RESULTS}/tables/generalisation.csv",
            caption="../report/generalisation_csv.rst",
            category=REPORT_COMPARISON,
            subcategory=REPORT_ALL_TRAJECTORIES,
        )
    }


def metrics_files():
    runs = metrics_runs()
    return expand(
        rules.metrics.output.json,
        zip,
        trajectory=[r[0] for r in runs],
        controller=[r[1] for r in runs],
        seed=[r[2] for r in runs],
    )


def bar_runs(trajectory):
    """(trajectory, controller, seed) of the runs one trajectory's bar figure shows."""
    return [[trajectory, c, s] for c in CONTROLLERS for s in SEEDS]


def bar_metrics(wildcards):
    """The metrics json of each run of a bar figure's trajectory, in bar_runs' order: one
    trajectory's figure needs that trajectory's runs alone."""
    return bar_metrics_of(BAR_FIGURES[wildcards.bar_figure])


def bar_metrics_of(trajectory):
    return [rules.metrics.output.json.format(trajectory=t, controller=c, seed=s)
            for t, c, s in bar_runs(trajectory)]


def tracking_runs():
    return [[t, c] for t in TRAJECTORIES for c in CONTROLLERS]


def trajectory_subcategory(trajectory):
    """A trajectory's subcategory in the HTML report (its bar figure, its video): the paper's
    figure and the trajectory, so that the menu, sorted by name, lists them in the paper's
    order (Fig. 13: triangular, ...)."""
    name, label = bar_figure_name(trajectory), trajectory.replace("_", " ")
    return f"Fig. {name[3:5]}: {label}" if name.startswith("fig") else label


def bar_subcategory(wildcards):
    return trajectory_subcategory(BAR_FIGURES[wildcards.bar_figure])


def comparison_figures():
    return [
        f"{RESULTS}/figures/{name}.png"
        for name in ["fig11_trajectories", "fig12_tracking", *BAR_FIGURES, "fig18_pd_front"]
    ]


def _seed_expanded(pattern):
    return expand(pattern, seed=SEEDS) if "{seed}" in pattern else [pattern]


def upstream_figures(ext="png"):
    """The figures of the stages the rollouts used (paper Figs. 7 to 10: the detector's where
    the perception runs it; TD3's training and its policy map, Fig. 17, where td3 runs), where a
    rule of that name exists with an output of that extension."""
    wanted = []
    if CFG.perception in DETECTOR_PERCEPTIONS:
        wanted += ["fig07_dataset", "fig08_detector_training", "fig09_detections"]
    if "td3" in CONTROLLERS:
        wanted += ["fig10_td3_training", "fig17_policy_map"]
    if "td3_paper" in CONTROLLERS:
        wanted += ["fig10_td3_paper_training", "fig17_td3_paper_policy_map"]
    return [
        path
        for name in wanted
        if rules.has(name) and hasattr(getattr(rules, name).output, ext)
        for path in _seed_expanded(getattr(getattr(rules, name).output, ext))
    ]


def provenance_inputs():
    """Provenance records of the jobs behind the rollouts: the rollouts themselves, and the
    detector and TD3 trainings when the config uses them."""
    paths = expand(
        rules.rollout.output.provenance,
        trajectory=TRAJECTORIES,
        controller=CONTROLLERS,
        seed=SEEDS,
    )
    detector = CFG.perception in DETECTOR_PERCEPTIONS
    stages = ["render_dataset", "train_detector"] if detector else []
    for name in stages:
        if rules.has(name) and hasattr(getattr(rules, name).output, "provenance"):
            paths += _seed_expanded(getattr(rules, name).output.provenance)
    paths += expand(rules.train_td3.output.provenance, td3=TD3_RUN, seed=SEEDS)
    return paths


def training_inputs(wildcards):
    """The training outcomes the report states: the detector's validation metrics where the
    perception runs the detector, each seed's TD3 training log and its provenance where td3
    runs, and the detector box noise it trained with on the fast path."""
    inputs = {}
    if CFG.perception in DETECTOR_PERCEPTIONS and rules.has("train_detector"):
        inputs["detector_metrics"] = rules.train_detector.output.metrics
    if "td3" in CONTROLLERS and rules.has("train_td3"):
        inputs["td3_training"] = expand(rules.train_td3.output.training_csv, td3="td3",
                                        seed=SEEDS)
        inputs["td3_provenance"] = expand(rules.train_td3.output.provenance, td3="td3",
                                          seed=SEEDS)
        if trained_with_box_noise():
            inputs["box_noise"] = rules.fit_box_noise.output.json
            inputs["box_errors"] = rules.fit_box_noise.output.errors
    return inputs


def trained_with_box_noise():
    """Whether a TD3 runs that trained on the fast path with the detector's fitted box noise."""
    return any(r.env.box == "projected" and r.env.box_noise == "detector"
               for r in RECIPES.values())


def timed_by(name, **wildcards):
    """The files that time the jobs of rule `name` (its wildcards' values crossed, as expand
    does) and their logs: their benchmark files and no logs; where this run caches the rule,
    which Snakemake then allows no benchmark, their provenance.json, whose wall time the report
    reads, and their logs, which Snakemake leaves empty where it took the job from the cache."""
    proxy = getattr(rules, name)
    if name not in CACHED:
        return expand(proxy.benchmark, **wildcards), []
    return expand(proxy.output.provenance, **wildcards), expand(proxy.log[0], **wildcards)


def job_cost_files():
    """The files that time every job behind the report (`timed_by`), by rule (the rollouts and
    their metrics, the trainings and the PD search the config uses, the tables and the
    figures, PD's front, PI's front and the pick of pi_tuned's gains where it runs, and the
    jobs of the perception ablation once built); and the logs of the cached rules' jobs."""
    runs = metrics_runs()
    zipped = {"trajectory": [r[0] for r in runs], "controller": [r[1] for r in runs],
              "seed": [r[2] for r in runs]}
    costs = {"rollout": expand(rules.rollout.benchmark, zip, **zipped),
             "metrics": expand(rules.metrics.benchmark, zip, **zipped),
             "fig_bars": expand(rules.fig_bars.benchmark, bar_figure=list(BAR_FIGURES))}
    logs = {}
    single = ["tables", "claims_check", "fig11_trajectories", "fig12_tracking"]
    single += list(dict.fromkeys(Path(f).stem for f in upstream_figures()))
    if CFG.perception in DETECTOR_PERCEPTIONS:
        single += ["render_dataset", "train_detector"]
        single += ["export_detector"] if CFG.detector.runtime != "torch" else []
    if TD3_RUN:
        costs["train_td3"], logs["train_td3"] = timed_by("train_td3", td3=TD3_RUN, seed=SEEDS)
        if trained_with_box_noise():
            single.append("fit_box_noise")
    if "pd_tuned" in CONTROLLERS:
        single.append("tune_pd")
    costs["pd_front_point"] = expand(rules.pd_front_point.benchmark, family=PD_FRONT.section,
                                     point=front_members())
    single.append("pd_front")
    single += ["matched"] if TD3_RUN else []
    if "pi_tuned" in CONTROLLERS:
        costs["pi_front_point"] = expand(rules.pi_front_point.benchmark,
                                         family=PI_FRONT.section, point=front_members(PI_FRONT))
        single += ["pi_front", "tune_pi"]
    if "ablation_perception" in built_optional_tables():
        single.append("ablation_perception")
        flown = [r for r in ablation_runs() if r[0] != CFG.perception]
        for name in ("ablation_rollout", "ablation_metrics"):
            costs[name] = [getattr(rules, name).benchmark.format(
                perception=p, trajectory=t, controller=c, seed=s) for p, t, c, s in flown]
    for name in single:
        costs[name], logs[name] = timed_by(name)
    return costs, {name: paths for name, paths in logs.items() if name in CACHED}


def job_cost_inputs(wildcards):
    """The files that time every job behind the report (job_cost_files), by rule: each one's
    Snakemake benchmark file (`cost_<rule>`), or, for a rule this run caches, its
    provenance.json (`cached_<rule>`). Declared as inputs, so the report's cost table lists
    exactly this run's jobs, each one finished."""
    costs, _ = job_cost_files()
    return {f"{'cached' if name in CACHED else 'cost'}_{name}": paths
            for name, paths in costs.items()}


def report_cache_params():
    """The report's params where this run caches rules behind it: the logs of their jobs, in
    the order of their provenance files in job_cost_inputs. Nothing otherwise."""
    if not CACHED:
        return {}
    return {"cached_logs": lambda wildcards: job_cost_files()[1]}


def matched_targets():
    """Each TD3 against PD's front (rule matched), where a TD3 runs."""
    if not TD3_RUN:
        return []
    return [f"{RESULTS}/tables/matched.csv", f"{RESULTS}/tables/matched.md"]


def matched_input():
    """The report's view of the matched table, where a TD3 runs."""
    return {"matched_md": f"{RESULTS}/tables/matched.md"} if TD3_RUN else {}


def run_cores():
    """The --cores of a local run, for the report's timeline; None where jobs run elsewhere
    (a cluster executor) or no core count was given."""
    if not workflow.local_exec:
        return None
    try:
        return workflow.cores
    except WorkflowError:
        return None


# Tables of targets outside `rule all` that the report shows once they are built, by the name the
# report's input gives each: the perception ablation's (workflow/rules/ablation.smk). Each is
# shown as markdown; the csv of the same name beside it is published with it.
OPTIONAL_TABLES = {"ablation_perception": f"{RESULTS}/tables/ablation_perception.md"}


def built_optional_tables():
    return {name: md for name, md in OPTIONAL_TABLES.items() if Path(md).exists()}


def report_figures():
    return upstream_figures() + comparison_figures()


def published_sources():
    """What paper/results/ holds: the report, every figure it shows (PNG and PDF), the tables,
    and the small files that figures and tables are drawn from, so that each can be redrawn
    from there without flying anything (redraw.smk): every rollout log and its metrics, the
    detector's training log and metrics where the rollouts ran it, each seed's TD3 training
    log and policy, the PD search's gains and trials, the detector box noise TD3 trained with,
    PD's front (its points and front.csv) and the matched table, PI's front (its points and
    pi_front.csv) and pi_tuned's gains where it runs, and, once built, the perception
    ablation's metrics. Not the dataset's images, the detector's weights or the videos."""
    files = [
        f"{RESULTS}/report/reproduction.md",
        *report_figures(),
        *upstream_figures("pdf"),
        *[f.removesuffix(".png") + ".pdf" for f in comparison_figures()],
        f"{RESULTS}/tables/metrics.csv",
        f"{RESULTS}/tables/summary.csv",
        f"{RESULTS}/tables/summary.md",
        f"{RESULTS}/tables/improvement_range.csv",
        *([f"{RESULTS}/tables/generalisation.csv"] if HELDOUT else []),
        f"{RESULTS}/tables/claims.csv",
        rules.pd_front.output.csv,
        *front_points(),
        *matched_targets(),
        *[f for md in built_optional_tables().values()
          for f in (md, md.removesuffix(".md") + ".csv")],
        *all_rollouts(),
        *all_metrics(),
    ]
    if CFG.perception in DETECTOR_PERCEPTIONS:  # as Figs. 7 to 9 (Fig. 8 drawn from results_csv)
        files += [rules.train_detector.output.results_csv, rules.train_detector.output.metrics,
                  *export_targets()]
    files += expand([rules.train_td3.output.training_csv, rules.train_td3.output.model],
                    td3=TD3_RUN, seed=SEEDS)
    if trained_with_box_noise():
        files += [rules.fit_box_noise.output.json, rules.fit_box_noise.output.errors]
    if "pd_tuned" in CONTROLLERS:
        files += [rules.tune_pd.output.gains, rules.tune_pd.output.trials]
    if "pi_tuned" in CONTROLLERS:
        files += [rules.tune_pi.output.gains, rules.pi_front.output.csv,
                  *front_points(PI_FRONT)]
    if "ablation_perception" in built_optional_tables():
        files += ablation_metrics_files()  # the study's own among them, listed once below
    return list(dict.fromkeys(files))


def publish_inputs(wildcards):
    """What rule publish copies, once this run is shown to be the study's."""
    check_study_config(CFG.raw, workflow.basedir)
    return {"files": published_sources()}


def published(path):
    """Where a file (or a pattern) under results/ is published: the same path below
    paper/results/."""
    return published_path(path, RESULTS, PUBLISHED).as_posix()


def report_targets():
    """What `rule all` builds of this stage; never the copy under paper/ (`publish` alone)."""
    targets = [
        f"{RESULTS}/report/reproduction.md",
        f"{RESULTS}/tables/claims.csv",
        *matched_targets(),
        *comparison_figures(),
    ]
    return targets
