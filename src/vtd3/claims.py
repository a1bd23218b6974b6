"""The paper's numbers and claims (paper/claims.yaml), and their check against our improvements.

An improvement is the relative reduction of a metric from PD to TD3 in percent,
100 (PD - TD3) / PD, positive when TD3 is better (every metric is an error or a roughness).
`evaluate_claims` decides each claim from a table of our improvements per (metric, trajectory),
with three verdicts per check:

    improvement         holds: ours >= paper - tolerance;  partly: 0 < ours;  else does not hold
    better_everywhere   holds: TD3 better on every pair;    partly: on at least half;
                                                                else does not hold
    largest_metric /    holds: ours > 0 and the largest;    partly: ours > 0;  else does not hold
    largest_trajectory

and a claim holds when all its checks hold, does not hold when none does, and partly otherwise.
A check that needs a trajectory or controller we did not run is "not evaluated", and so is its
claim: a verdict is never drawn from part of the evidence.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from statistics import fmean
from typing import Any

import pandas as pd
import yaml

from vtd3.metrics import METRICS

HOLDS, PARTLY, FAILS, NOT_EVALUATED = "holds", "partly", "does not hold", "not evaluated"
KINDS = ("better_everywhere", "improvement", "largest_metric", "largest_trajectory")
AGGREGATES = ("max", "min", "mean")

# Our improvement of each metric on each trajectory, in percent (NaN where undefined).
Improvements = Mapping[tuple[str, str], float]
# The same, restricted to what one check reads, every value defined.
Table = Mapping[tuple[str, str], float]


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


def evaluate_claims(paper: PaperClaims, ours: Improvements,
                    tolerance_pp: float) -> list[ClaimResult]:
    """Decide every claim from our improvements (a missing or NaN value: not evaluated)."""
    results = []
    for claim in paper.claims:
        checks = tuple(_evaluate(paper, check, ours, tolerance_pp) for check in claim.checks)
        results.append(ClaimResult(claim, combine([c.verdict for c in checks]), checks))
    return results


def combine(verdicts: Sequence[str]) -> str:
    if NOT_EVALUATED in verdicts:
        return NOT_EVALUATED
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    if all(v == FAILS for v in verdicts):
        return FAILS
    return PARTLY


def improvement_verdict(ours: float, paper: float, tolerance_pp: float) -> str:
    if ours >= paper - tolerance_pp:
        return HOLDS
    return PARTLY if ours > 0 else FAILS


def _pct(x: float) -> str:
    return f"{x:+.1f} %"


def _table(ours: Improvements, metrics: Sequence[str],
           trajectories: Sequence[str]) -> dict[tuple[str, str], float] | str:
    """Our improvements for every (metric, trajectory), or why some are missing."""
    found = {(m, t): ours.get((m, t), math.nan) for m in metrics for t in trajectories}
    if all(math.isnan(v) for v in found.values()):
        return "no TD3 vs PD comparison in this run"
    gaps = sorted({t for (_, t), v in found.items() if math.isnan(v)})
    return f"no TD3 vs PD comparison on {', '.join(gaps)}" if gaps else found


def _scope(paper: PaperClaims, check: Check) -> tuple[list[str], list[str]]:
    """The metrics and the trajectories whose improvements a check reads."""
    on = [check.trajectory] if check.trajectory else list(paper.trajectories)
    if check.kind == "largest_metric":
        return list(check.among), on
    if check.kind == "largest_trajectory":
        return [str(check.metric)], list(paper.trajectories)
    return list(check.metrics), on


def _evaluate(paper: PaperClaims, check: Check, ours: Improvements, tol: float) -> CheckResult:
    desc, expected = _describe(paper, check)
    table = _table(ours, *_scope(paper, check))
    if isinstance(table, str):
        return CheckResult(check, NOT_EVALUATED, desc, expected, table)
    verdict, text = {
        "better_everywhere": _better_everywhere,
        "improvement": _improvement,
        "largest_metric": _largest_metric,
        "largest_trajectory": _largest_trajectory,
    }[check.kind](paper, check, table, tol)
    return CheckResult(check, verdict, desc, expected, text)


def _describe(paper: PaperClaims, check: Check) -> tuple[str, str]:
    """What a check tests, and the paper's side of it."""
    if check.kind == "better_everywhere":
        n = len(check.metrics) * len(paper.trajectories)
        return (f"TD3 below PD in {', '.join(check.metrics)} on every trajectory",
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


def _better_everywhere(paper: PaperClaims, check: Check, table: Table,
                       tol: float) -> tuple[str, str]:
    worse = [f"{m} {t} ({_pct(v)})" for (m, t), v in table.items() if v <= 0]
    better = len(table) - len(worse)
    # "Outperforms" on a minority of the pairs is not a partial confirmation.
    verdict = HOLDS if not worse else PARTLY if 2 * better >= len(table) else FAILS
    text = f"better on {better} of {len(table)}"
    return verdict, text + ("; not better: " + ", ".join(worse) if worse else "")


def _improvement(paper: PaperClaims, check: Check, table: Table, tol: float) -> tuple[str, str]:
    expected, _ = paper.expected(check)
    if check.aggregate == "mean":
        value, at = fmean(table.values()), "average"
    else:
        pick = max if check.aggregate == "max" else min
        (m, t), value = pick(table.items(), key=lambda kv: kv[1])
        at = t if len(check.metrics) == 1 else f"{m}, {t}"
    text = _pct(value) + ("" if check.trajectory else f" ({at})")
    return improvement_verdict(value, expected, tol), text


def _largest(subject: str, values: Mapping[str, float]) -> tuple[str, str]:
    """Holds when `subject` improves and by at least as much as any other (a tie counts)."""
    best = max(values, key=lambda k: values[k])
    mine = values[subject]
    verdict = HOLDS if mine > 0 and mine >= values[best] else PARTLY if mine > 0 else FAILS
    return verdict, f"{subject} {_pct(mine)}; largest: {best} {_pct(values[best])}"


def _largest_metric(paper: PaperClaims, check: Check, table: Table,
                    tol: float) -> tuple[str, str]:
    means = {m: fmean(v for (mm, _), v in table.items() if mm == m) for m in check.among}
    return _largest(str(check.metric), means)


def _largest_trajectory(paper: PaperClaims, check: Check, table: Table,
                        tol: float) -> tuple[str, str]:
    return _largest(str(check.trajectory), {t: v for (_, t), v in table.items()})


CLAIMS_COLUMNS = ["claim", "source", "verdict", "quote", "note", "check", "paper", "ours",
                  "check_verdict"]


def claims_table(results: Sequence[ClaimResult]) -> pd.DataFrame:
    """claims.csv: one row per check, with its claim's verdict, quote and note."""
    rows = [
        [r.claim.id, r.claim.source, r.verdict, r.claim.quote, r.claim.note, c.description,
         c.paper, c.ours, c.verdict]
        for r in results for c in r.checks
    ]
    return pd.DataFrame(rows, columns=CLAIMS_COLUMNS)
