"""The paper's numbers and claims (paper/claims.yaml), and their check against our intervals.

An improvement is the relative reduction of a metric from PD to TD3 in percent,
100 (PD - TD3) / PD of the means over seeds, positive when TD3 is better (every metric is an
error or a roughness). The check reads each statistic with its bootstrap confidence interval,
the seeds resampled in pairs (vtd3.analysis.intervals), and is run for each TD3 controller
(`td3`, the study's; `td3_paper`, the paper's recipe) against each PD baseline separately (`pd`,
the paper-style hand gains; `pd_tuned`, the searched ones) and against PD's front at equal
smoothness (`front`: per seed, the front's error at TD3's jitter and its jitter and jerk at
TD3's error, vtd3.analysis.matched). Verdicts per check:

    improvement         holds: low >= paper - tolerance;  partly: low > 0;  does not hold:
                        high < 0;  else undecided (the interval holds 0, or is undefined)
    better_everywhere   holds: TD3's interval above 0 on every pair;  partly: on at least half;
                        does not hold: under half even counting every undecided pair;
                        else undecided
    largest_metric /    holds: the improvement's interval above 0 and its margin over the next
    largest_trajectory  largest (mean over the trajectories, or the trajectory) above 0 too;
                        partly: improves but the margin's interval does not lie above 0;
                        does not hold: the improvement's interval below 0;  else undecided

An aggregate (the average over the four trajectories, the max behind "up to", a margin) is
bootstrapped as one statistic, its pairs sharing each resample of the seeds. A claim holds when
all its checks hold, does not hold when all do not, is undecided when none holds even partly
and some are undecided, and holds partly otherwise. A check that needs a trajectory or
controller we did not run is "not evaluated", and so is its claim: a verdict is never drawn from
part of the evidence. A count of better pairs against a baseline that lacks a metric everywhere
(PD's front has no Zdif) still shows the count over the metrics it has, unevaluated.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from vtd3.analysis.intervals import (
    BASELINES,
    CANDIDATE,
    LABELS,
    Bootstrap,
    Interval,
    Paired,
    Pairs,
    format_interval,
    interval,
    largest,
    mean,
    paired_runs,
    percent_improvement,
    single,
    smallest,
)
from vtd3.analysis.matched import FRONT, front_pairs, td3_controllers
from vtd3.analysis.metrics import METRICS

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"
UNDECIDED, NOT_EVALUATED = "undecided", "not evaluated"
VERDICTS = (HOLDS, PARTLY, FAILS, UNDECIDED, NOT_EVALUATED)
KINDS = ("better_everywhere", "improvement", "largest_metric", "largest_trajectory")
AGGREGATES = {"max": largest, "min": smallest, "mean": mean}
# Where a "better everywhere" check's text starts listing the pairs TD3 is worse on.
WORSE_PAIRS = "; worse: "

# The paired runs one check reads, in the order of its metrics then trajectories.
Table = Mapping[tuple[str, str], Paired]


class ClaimsError(ValueError):
    """paper/claims.yaml is inconsistent; the message names the entry."""


@dataclass(frozen=True)
class Extreme:
    percent: float
    trajectory: str


@dataclass(frozen=True)
class MetricRange:
    """One bullet of Section 4.3.3 (1)/(2): the min, max and average improvement of a metric."""

    metric: str
    source: str
    min: Extreme
    max: Extreme
    average: float
    quote: str


@dataclass(frozen=True)
class Check:
    kind: str
    metrics: tuple[str, ...] = ()
    aggregate: str = "mean"
    trajectory: str | None = None
    percent: float | None = None
    metric: str | None = None
    among: tuple[str, ...] = ()


@dataclass(frozen=True)
class Claim:
    id: str
    source: str
    quote: str
    checks: tuple[Check, ...]
    note: str = ""


@dataclass(frozen=True)
class PaperValue:
    """The paper's improvement of one metric on one trajectory; `how` is "stated" or "derived"
    (four times the average minus the three stated values, when only one is missing)."""

    percent: float
    how: str


@dataclass(frozen=True)
class PaperClaims:
    trajectories: tuple[str, ...]
    ranges: Mapping[str, MetricRange]
    per_trajectory: Mapping[tuple[str, str], PaperValue]
    claims: tuple[Claim, ...]

    def expected(self, check: Check) -> tuple[float, str]:
        """The paper's number for an `improvement` check and where it belongs."""
        if check.percent is not None:
            return check.percent, "as printed"
        if check.trajectory is not None:
            return self.per_trajectory[(check.metrics[0], check.trajectory)].percent, \
                check.trajectory
        if check.aggregate == "mean":
            return self.ranges[check.metrics[0]].average, "average"
        pick = max if check.aggregate == "max" else min
        metric = pick(check.metrics,
                      key=lambda m: getattr(self.ranges[m], check.aggregate).percent)
        extreme: Extreme = getattr(self.ranges[metric], check.aggregate)
        where = extreme.trajectory if len(check.metrics) == 1 else f"{metric}, {extreme.trajectory}"
        return extreme.percent, where


@dataclass(frozen=True)
class CheckResult:
    check: Check
    verdict: str
    description: str
    paper: str
    ours: str
    interval: Interval | None = None  # of the improvement read; None for a count of pairs


@dataclass(frozen=True)
class ClaimResult:
    claim: Claim
    verdict: str
    checks: tuple[CheckResult, ...]


def load_claims(path: str | Path) -> PaperClaims:
    """Read and cross-check paper/claims.yaml; add one claim per metric range."""
    with open(path) as fh:
        raw = yaml.safe_load(fh)
    try:
        return _build(raw)
    except (KeyError, TypeError) as err:
        raise ClaimsError(f"{path}: malformed entry ({err!r})") from None


def _build(raw: Mapping[str, Any]) -> PaperClaims:
    trajectories = tuple(raw["trajectories"])
    ranges: dict[str, MetricRange] = {}
    for metric, spec in raw["metrics"].items():
        _known(metric, METRICS, f"metrics/{metric}")
        ext = {}
        for end in ("min", "max"):
            _known(spec[end]["trajectory"], trajectories, f"metrics/{metric}/{end}/trajectory")
            ext[end] = Extreme(float(spec[end]["percent"]), spec[end]["trajectory"])
        ranges[metric] = MetricRange(metric, spec["source"], ext["min"], ext["max"],
                                     float(spec["average"]), " ".join(spec["quote"].split()))
    claims = [_claim(spec) for spec in raw["claims"]]
    ids = [c.id for c in claims]
    stated: dict[tuple[str, str], float] = {}
    for r in ranges.values():
        _state(stated, r.metric, r.min.trajectory, r.min.percent)
        _state(stated, r.metric, r.max.trajectory, r.max.percent)
    for i, spec in enumerate(raw.get("stated", [])):
        _known(spec["metric"], METRICS, f"stated/{i}/metric")
        _known(spec["trajectory"], trajectories, f"stated/{i}/trajectory")
        _known(spec["claim"], ids, f"stated/{i}/claim")
        _state(stated, spec["metric"], spec["trajectory"], float(spec["percent"]))
    per_trajectory = _with_derived(stated, ranges, trajectories)
    claims += [_range_claim(r) for r in ranges.values()]
    paper = PaperClaims(trajectories, ranges, per_trajectory, tuple(claims))
    for claim in paper.claims:
        for check in claim.checks:
            _validate(paper, claim.id, check)
    return paper


def _known(value: str, allowed: Sequence[str], where: str) -> None:
    if value not in allowed:
        raise ClaimsError(f"claims.yaml at '{where}': unknown {value!r} (known: "
                          f"{', '.join(allowed)})")


def _state(stated: dict[tuple[str, str], float], metric: str, trajectory: str,
           percent: float) -> None:
    old = stated.setdefault((metric, trajectory), percent)
    if old != percent:
        raise ClaimsError(f"claims.yaml states two improvements of {metric} on {trajectory}: "
                          f"{old} and {percent}")


def _with_derived(stated: Mapping[tuple[str, str], float], ranges: Mapping[str, MetricRange],
                  trajectories: Sequence[str]) -> dict[tuple[str, str], PaperValue]:
    """Stated values, plus the one missing trajectory of a metric where the average pins it."""
    out = {key: PaperValue(v, "stated") for key, v in stated.items()}
    for metric, r in ranges.items():
        missing = [t for t in trajectories if (metric, t) not in stated]
        if len(missing) == 1:
            known = sum(stated[(metric, t)] for t in trajectories if t != missing[0])
            value = round(len(trajectories) * r.average - known, 2)
            out[(metric, missing[0])] = PaperValue(value, "derived")
    return out


def _claim(spec: Mapping[str, Any]) -> Claim:
    checks = []
    for c in spec["checks"]:
        unknown = set(c) - {"kind", "metrics", "aggregate", "trajectory", "percent", "metric",
                            "among"}
        if unknown:
            raise ClaimsError(f"claims.yaml claim {spec['id']!r}: unknown keys {sorted(unknown)}")
        checks.append(Check(
            kind=c["kind"], metrics=tuple(c.get("metrics", ())),
            aggregate=c.get("aggregate", "mean"), trajectory=c.get("trajectory"),
            percent=None if c.get("percent") is None else float(c["percent"]),
            metric=c.get("metric"), among=tuple(c.get("among", ())),
        ))
    return Claim(spec["id"], spec["source"], " ".join(spec["quote"].split()), tuple(checks),
                 " ".join(spec.get("note", "").split()))


def _range_claim(r: MetricRange) -> Claim:
    return Claim(
        id=f"{r.metric}-range", source=r.source, quote=r.quote,
        checks=tuple(Check("improvement", (r.metric,), agg) for agg in ("min", "max", "mean")),
    )


def _validate(paper: PaperClaims, claim_id: str, check: Check) -> None:
    where = f"claims.yaml claim {claim_id!r}"
    _known(check.kind, KINDS, f"{where} kind")
    _known(check.aggregate, AGGREGATES, f"{where} aggregate")
    for m in (*check.metrics, *check.among, *([check.metric] if check.metric else [])):
        _known(m, METRICS, f"{where} metric")
    if check.trajectory is not None:
        _known(check.trajectory, paper.trajectories, f"{where} trajectory")
    if check.kind in ("better_everywhere", "improvement") and not check.metrics:
        raise ClaimsError(f"{where}: a {check.kind} check needs `metrics`")
    if check.kind == "improvement":
        single = check.trajectory is not None or check.aggregate == "mean"
        if single and len(check.metrics) != 1:
            raise ClaimsError(f"{where}: a mean or per-trajectory improvement takes one metric")
        if check.percent is None and check.trajectory is not None and \
                (check.metrics[0], check.trajectory) not in paper.per_trajectory:
            raise ClaimsError(f"{where}: the paper gives no improvement of {check.metrics[0]} "
                              f"on {check.trajectory}; add it to `stated` or give `percent`")
    if check.kind == "largest_metric" and (check.metric is None or check.metric not in
                                           check.among):
        raise ClaimsError(f"{where}: largest_metric needs `metric` listed in `among`")
    if check.kind == "largest_trajectory" and (check.metric is None or check.trajectory is None):
        raise ClaimsError(f"{where}: largest_trajectory needs `metric` and `trajectory`")


def evaluate_claims(paper: PaperClaims, ours: Pairs, tolerance_pp: float, boot: Bootstrap,
                    baseline: str = "pd") -> list[ClaimResult]:
    """Decide every claim from our paired runs against one baseline (a (metric, trajectory)
    missing from `ours`: its checks are not evaluated)."""
    against = LABELS.get(baseline, baseline)
    results = []
    for claim in paper.claims:
        checks = tuple(_evaluate(paper, check, ours, tolerance_pp, boot, against)
                       for check in claim.checks)
        results.append(ClaimResult(claim, combine([c.verdict for c in checks]), checks))
    return results


def baselines_of(metrics: pd.DataFrame) -> tuple[str, ...]:
    """The PD baselines the runs hold (pd when none, so that a TD3-only run says so)."""
    ran = set(metrics["controller"])
    return tuple(b for b in BASELINES if b in ran) or BASELINES[:1]


def check_claims(paper: PaperClaims, metrics: pd.DataFrame, tolerance_pp: float,
                 boot: Bootstrap, front: pd.DataFrame | None = None
                 ) -> dict[tuple[str, str], list[ClaimResult]]:
    """Every claim for each TD3 controller of metrics.csv (td3 where none ran, so that a PD-only
    run says so) against each PD baseline, from its runs paired by seed, and, given front.csv,
    against PD's front at equal smoothness (matched.front_pairs: Zdif is on no axis of the
    front, so a check that reads it is not evaluated there). Keyed (controller, baseline)."""
    results = {}
    for controller in td3_controllers(metrics) or [CANDIDATE]:
        for b in baselines_of(metrics):
            results[(controller, b)] = evaluate_claims(
                paper, paired_runs(metrics, b, controller), tolerance_pp, boot, b)
        if front is not None and controller in set(metrics["controller"]):
            results[(controller, FRONT)] = evaluate_claims(
                paper, front_pairs(front, metrics, controller), tolerance_pp, boot, FRONT)
    return results


def combine(verdicts: Sequence[str]) -> str:
    if NOT_EVALUATED in verdicts:
        return NOT_EVALUATED
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    if all(v == FAILS for v in verdicts):
        return FAILS
    if HOLDS in verdicts or PARTLY in verdicts:
        return PARTLY
    return UNDECIDED


def interval_verdict(iv: Interval, paper: float, tolerance_pp: float) -> str:
    """An improvement check's verdict from the interval of our improvement."""
    if not iv.defined:
        return UNDECIDED
    if iv.low >= paper - tolerance_pp:
        return HOLDS
    if iv.low > 0:
        return PARTLY
    return FAILS if iv.high < 0 else UNDECIDED


def _pct(x: float) -> str:
    return f"{x:+.1f} %"


def _table(ours: Pairs, metrics: Sequence[str], trajectories: Sequence[str],
           against: str) -> Table | str:
    """Our paired runs of every (metric, trajectory), or why some are missing."""
    wanted = [(m, t) for m in metrics for t in trajectories]
    found = {key: ours[key] for key in wanted if key in ours}
    if not found:
        return f"no TD3 vs {against} comparison in this run"
    gaps = [t for t in trajectories if any((m, t) not in found for m in metrics)]
    return f"no TD3 vs {against} comparison on {', '.join(gaps)}" if gaps else found


def _scope(paper: PaperClaims, check: Check) -> tuple[list[str], list[str]]:
    """The metrics and the trajectories whose improvements a check reads."""
    on = [check.trajectory] if check.trajectory else list(paper.trajectories)
    if check.kind == "largest_metric":
        return list(check.among), on
    if check.kind == "largest_trajectory":
        return [str(check.metric)], list(paper.trajectories)
    return list(check.metrics), on


def _evaluate(paper: PaperClaims, check: Check, ours: Pairs, tol: float, boot: Bootstrap,
              against: str) -> CheckResult:
    desc, expected = _describe(paper, check, against)
    metrics, trajectories = _scope(paper, check)
    # Where a count of better pairs reads a metric the baseline has nowhere (PD's front has no
    # Zdif), the count over the others is still shown, but the check is not evaluated.
    absent = ([m for m in metrics if not any((m, t) in ours for t in trajectories)]
              if check.kind == "better_everywhere" else [])
    if len(absent) < len(metrics):
        metrics = [m for m in metrics if m not in absent]
    table = _table(ours, metrics, trajectories, against)
    if isinstance(table, str):
        return CheckResult(check, NOT_EVALUATED, desc, expected, table)
    result = {
        "better_everywhere": _better_everywhere,
        "improvement": _improvement,
        "largest_metric": _largest_metric,
        "largest_trajectory": _largest_trajectory,
    }[check.kind](paper, check, table, tol, boot, desc, expected)
    if absent:
        result = replace(result, verdict=NOT_EVALUATED,
                         ours=f"{result.ours}; {', '.join(absent)}: no {against} value")
    return result


def _describe(paper: PaperClaims, check: Check, against: str) -> tuple[str, str]:
    """What a check tests, and the paper's side of it."""
    if check.kind == "better_everywhere":
        n = len(check.metrics) * len(paper.trajectories)
        return (f"TD3 below {against} in {', '.join(check.metrics)} on every trajectory",
                f"better on all {n}")
    if check.kind == "improvement":
        expected, where = paper.expected(check)
        desc = (f"improvement of {check.metrics[0]} on {check.trajectory}" if check.trajectory
                else f"{check.aggregate} improvement of {', '.join(check.metrics)} "
                     "over the trajectories")
        return desc, f"{expected:.2f} % ({where})"
    if check.kind == "largest_metric":
        on = f"on {check.trajectory}" if check.trajectory else "on average"
        return (f"{check.metric} improves most among {', '.join(check.among)} ({on})",
                f"{check.metric} largest")
    return f"{check.metric} improves most on {check.trajectory}", f"{check.trajectory} largest"


def _point(pair: Paired) -> float:
    """A pair's improvement of the means (the tables' number)."""
    return float(percent_improvement(pair.baseline, pair.candidate))


def _better_everywhere(paper: PaperClaims, check: Check, table: Table, tol: float,
                       boot: Bootstrap, desc: str, expected: str) -> CheckResult:
    ivs = {key: interval([pair], single, boot) for key, pair in table.items()}
    better = sum(iv.defined and iv.low > 0 for iv in ivs.values())
    worse = {key: iv for key, iv in ivs.items() if iv.defined and iv.high < 0}
    n = len(ivs)
    undecided = n - better - len(worse)
    # "Outperforms" on a minority of the pairs is not a partial confirmation.
    verdict = (HOLDS if better == n else PARTLY if 2 * better >= n
               else FAILS if 2 * (better + undecided) < n else UNDECIDED)
    text = f"better on {better} of {n}, worse on {len(worse)}, undecided on {undecided}"
    if worse:
        text += WORSE_PAIRS + ", ".join(f"{m} {t} {format_interval(iv)}"
                                        for (m, t), iv in worse.items())
    return CheckResult(check, verdict, desc, expected, text)


def _improvement(paper: PaperClaims, check: Check, table: Table, tol: float,
                 boot: Bootstrap, desc: str, expected: str) -> CheckResult:
    number, _ = paper.expected(check)
    if check.trajectory:
        iv, at = interval(list(table.values()), single, boot), ""
    else:
        iv = interval(list(table.values()), AGGREGATES[check.aggregate], boot)
        if check.aggregate == "mean":
            at = " (average)"
        else:
            pick = max if check.aggregate == "max" else min
            m, t = pick(table, key=lambda key: _point(table[key]))
            at = f" ({t})" if len(check.metrics) == 1 else f" ({m}, {t})"
    return CheckResult(check, interval_verdict(iv, number, tol), desc, expected,
                       format_interval(iv) + at, iv)


def _largest(check: Check, pairs: Sequence[Paired], names: Sequence[str], subject: str,
             groups: int, boot: Bootstrap, desc: str, expected: str) -> CheckResult:
    """Does `subject` (one of `names`, each the mean of an equal share of `pairs`) improve, and
    by more than every other? Holds when both intervals lie above 0."""
    s = list(names).index(subject)

    def means(x: np.ndarray) -> np.ndarray:
        return x.reshape(groups, -1, *x.shape[1:]).mean(axis=1)

    def own(x: np.ndarray) -> np.ndarray:
        return means(x)[s]

    def margin(x: np.ndarray) -> np.ndarray:
        g = means(x)
        return g[s] - np.delete(g, s, axis=0).max(axis=0)

    gain, lead = interval(pairs, own, boot), interval(pairs, margin, boot)
    point = means(np.array([_point(p) for p in pairs]))
    runner = max((n for n in names if n != subject), key=lambda n: point[list(names).index(n)])
    if not gain.defined:
        verdict = UNDECIDED
    elif gain.low > 0:
        verdict = HOLDS if lead.defined and lead.low > 0 else PARTLY
    else:
        verdict = FAILS if gain.high < 0 else UNDECIDED
    text = (f"{subject} {format_interval(gain)}; ahead of the next ({runner} "
            f"{_pct(point[list(names).index(runner)])}) by {format_interval(lead, ' pp')}")
    return CheckResult(check, verdict, desc, expected, text, gain)


def _largest_metric(paper: PaperClaims, check: Check, table: Table, tol: float,
                    boot: Bootstrap, desc: str, expected: str) -> CheckResult:
    # The table is ordered metric by metric, each over the same trajectories.
    return _largest(check, list(table.values()), check.among, str(check.metric),
                    len(check.among), boot, desc, expected)


def _largest_trajectory(paper: PaperClaims, check: Check, table: Table, tol: float,
                        boot: Bootstrap, desc: str, expected: str) -> CheckResult:
    trajectories = [t for (_, t) in table]
    return _largest(check, list(table.values()), trajectories, str(check.trajectory),
                    len(trajectories), boot, desc, expected)


CLAIMS_COLUMNS = ["controller", "baseline", "claim", "source", "verdict", "quote", "note",
                  "check", "paper", "ours", "estimate_pct", "ci_low_pct", "ci_high_pct",
                  "check_verdict"]


def claims_table(results: Mapping[tuple[str, str], Sequence[ClaimResult]]) -> pd.DataFrame:
    """claims.csv: per TD3 controller and baseline, one row per check, with its claim's
    verdict, quote and note, and the interval of the improvement it reads (NaN for a count of
    pairs)."""
    rows = []
    for (controller, baseline), claims in results.items():
        for r in claims:
            for c in r.checks:
                iv = c.interval or Interval(math.nan, math.nan, math.nan)
                rows.append([controller, baseline, r.claim.id, r.claim.source, r.verdict,
                             r.claim.quote,
                             r.claim.note, c.description, c.paper, c.ours, iv.estimate,
                             iv.low, iv.high, c.verdict])
    return pd.DataFrame(rows, columns=CLAIMS_COLUMNS)
