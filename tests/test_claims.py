"""The paper's numbers as transcribed, and the verdict logic of the claims check on paired runs
whose intervals are known."""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import ROOT

from vtd3.analysis.claims import (
    FAILS,
    HOLDS,
    NOT_EVALUATED,
    PARTLY,
    UNDECIDED,
    ClaimsError,
    PaperClaims,
    check_claims,
    claims_table,
    combine,
    evaluate_claims,
    interval_verdict,
    load_claims,
)
from vtd3.analysis.intervals import Bootstrap, Interval, Paired
from vtd3.analysis.metrics import METRICS

CLAIMS = ROOT / "paper" / "claims.yaml"
PAPER = load_claims(CLAIMS)
BOOT = Bootstrap(resamples=2000, confidence=0.95, seed=0)
# PD's metric on five seeds; TD3's is a share of it.
PD_SEEDS = np.array([9.0, 10.0, 11.0, 10.5, 9.5])


def exact(improvements: dict[tuple[str, str], float]) -> dict[tuple[str, str], Paired]:
    """Paired runs that improve by exactly the given percent on every seed: every resample
    gives that percent, so each interval is the point itself."""
    return {key: Paired(PD_SEEDS, PD_SEEDS * (1 - pct / 100))
            for key, pct in improvements.items()}


def paper_as_ours(paper: PaperClaims) -> dict[tuple[str, str], float]:
    """Improvements equal to every number the paper gives, the trajectories it leaves open split
    evenly so that each metric's average is the paper's."""
    ours: dict[tuple[str, str], float] = {}
    for metric, r in paper.ranges.items():
        known = {t: v.percent for (m, t), v in paper.per_trajectory.items() if m == metric}
        rest = [t for t in paper.trajectories if t not in known]
        fill = (len(paper.trajectories) * r.average - sum(known.values())) / max(len(rest), 1)
        for t in paper.trajectories:
            ours[(metric, t)] = known.get(t, fill)
    return ours


def verdicts(ours: dict[tuple[str, str], float], tolerance: float = 5.0) -> dict[str, str]:
    return {r.claim.id: r.verdict for r in evaluate_claims(PAPER, exact(ours), tolerance, BOOT)}


def everywhere(pct: float) -> dict[tuple[str, str], float]:
    return {(m, t): pct for m in METRICS for t in PAPER.trajectories}


def test_transcription_of_section_4_3_3():
    assert PAPER.trajectories == ("triangular", "square", "sawtooth", "square_wave")
    x = PAPER.ranges["Xdif"]
    assert (x.min.percent, x.min.trajectory, x.max.percent, x.max.trajectory, x.average) == \
        (9.89, "sawtooth", 34.35, "square_wave", 20.20)
    assert PAPER.ranges["Zdif"].max.trajectory == "triangular"
    assert PAPER.per_trajectory[("Ydif", "square_wave")].percent == 35.52
    # Ydif and Zdif are given on three trajectories; the average pins the fourth.
    assert PAPER.per_trajectory[("Ydif", "triangular")].percent == pytest.approx(28.59)
    assert PAPER.per_trajectory[("Zdif", "sawtooth")].percent == pytest.approx(55.02)
    assert PAPER.per_trajectory[("Zdif", "sawtooth")].how == "derived"
    assert ("Xdif", "triangular") not in PAPER.per_trajectory  # two unknown: not derivable
    # 11 listed claims + one range claim per metric.
    assert len(PAPER.claims) == 11 + len(METRICS)


def test_paper_number_of_each_improvement_check():
    by_id = {c.id: c for c in PAPER.claims}
    smooth = by_id["abstract-smoothness"].checks
    assert PAPER.expected(smooth[0]) == (37.70, "JvY, sawtooth")
    assert PAPER.expected(smooth[1]) == (60.64, "JrmsX, sawtooth")
    # The abstract's altitude number disagrees with Section 4.3.3 (70.38); it is checked as printed.
    assert PAPER.expected(by_id["abstract-altitude"].checks[0])[0] == 66.10
    assert PAPER.expected(by_id["square-wave-occlusion"].checks[1]) == (35.52, "square_wave")


@pytest.mark.parametrize(("low", "high", "verdict"), [
    (40.0, 50.0, HOLDS), (29.35, 40.0, HOLDS), (29.34, 40.0, PARTLY), (0.1, 40.0, PARTLY),
    (0.0, 40.0, UNDECIDED), (-20.0, 20.0, UNDECIDED), (-20.0, -0.1, FAILS),
    (math.nan, math.nan, UNDECIDED)])
def test_interval_verdict_with_a_5_point_tolerance(low, high, verdict):
    iv = Interval(30.0, low, high, "one seed" if math.isnan(low) else "")
    assert interval_verdict(iv, 34.35, 5.0) == verdict


def test_combining_check_verdicts():
    assert combine([HOLDS, HOLDS]) == HOLDS
    assert combine([FAILS, FAILS]) == FAILS
    assert combine([HOLDS, FAILS]) == PARTLY
    assert combine([PARTLY]) == PARTLY
    assert combine([HOLDS, UNDECIDED]) == PARTLY
    assert combine([FAILS, UNDECIDED]) == UNDECIDED
    assert combine([UNDECIDED]) == UNDECIDED
    assert combine([HOLDS, NOT_EVALUATED]) == NOT_EVALUATED


def test_the_papers_own_numbers_pass_every_claim():
    assert set(verdicts(paper_as_ours(PAPER), tolerance=1e-6).values()) == {HOLDS}


def test_td3_worse_everywhere_fails_every_claim():
    assert set(verdicts(everywhere(-10.0)).values()) == {FAILS}


def test_smaller_gains_hold_partly_and_one_loss_is_named():
    ours = everywhere(10.0)
    ours[("Zdif", "square")] = -3.0
    results = {r.claim.id: r for r in evaluate_claims(PAPER, exact(ours), 5.0, BOOT)}
    outperforms = results["abstract-outperforms"]
    assert outperforms.verdict == PARTLY
    assert outperforms.checks[0].ours == ("better on 27 of 28, worse on 1, undecided on 0; "
                                          "worse: Zdif square -3.0 % [-3.0, -3.0]")
    # Xdif: min 10 >= 9.89 holds, max 10 < 34.35 - 5 partly, mean 10 < 20.20 - 5 partly.
    assert [c.verdict for c in results["Xdif-range"].checks] == [HOLDS, PARTLY, PARTLY]
    assert results["Xdif-range"].verdict == PARTLY
    # Zdif improves least on average, not most; on the square it even gets worse.
    assert results["altitude-largest"].checks[0].verdict == PARTLY
    assert results["square-altitude"].verdict == FAILS


def test_outperforming_on_a_minority_of_pairs_does_not_hold():
    ours = everywhere(-10.0)
    pairs = sorted(ours)
    for pair in pairs[:14]:
        ours[pair] = 10.0
    assert verdicts(ours)["abstract-outperforms"] == PARTLY  # 14 of 28
    ours[pairs[0]] = -10.0
    assert verdicts(ours)["abstract-outperforms"] == FAILS  # 13 of 28


def test_largest_trajectory_needs_the_largest_gain_with_its_margin():
    ours = everywhere(10.0)
    ours[("Ydif", "sawtooth")] = 50.0
    ours[("JrmsX", "sawtooth")] = 61.0
    assert verdicts(ours)["sawtooth-best"] == HOLDS
    ours[("JrmsX", "square")] = 70.0
    result = next(r for r in evaluate_claims(PAPER, exact(ours), 5.0, BOOT)
                  if r.claim.id == "sawtooth-best")
    assert [c.verdict for c in result.checks] == [HOLDS, PARTLY, HOLDS, HOLDS]
    assert result.checks[1].ours == ("sawtooth +61.0 % [+61.0, +61.0]; ahead of the next "
                                     "(square +70.0 %) by -9.0 pp [-9.0, -9.0]")


def noisy(improvement_pct: float, noise_pct: float, seed: int) -> Paired:
    """Five seeds around a known improvement, each seed's share off by up to noise_pct."""
    rng = np.random.default_rng(seed)
    share = improvement_pct + rng.uniform(-noise_pct, noise_pct, len(PD_SEEDS))
    return Paired(PD_SEEDS, PD_SEEDS * (1 - share / 100))


def test_a_known_improvement_with_noise_holds_and_a_coin_toss_is_undecided():
    by_id = {c.id: c for c in PAPER.claims}
    check = by_id["square-wave-occlusion"]  # Xdif 34.35 %, Ydif 35.52 % on square_wave
    good = {("Xdif", "square_wave"): noisy(36.0, 2.0, 0),
            ("Ydif", "square_wave"): noisy(37.0, 2.0, 1)}
    result = next(r for r in evaluate_claims(PAPER, good, 5.0, BOOT) if r.claim is check)
    assert result.verdict == HOLDS
    for c in result.checks:
        assert 34.0 < c.interval.low < c.interval.estimate < c.interval.high < 39.0
    # Half the seeds win by 10 %, half lose by 10 %, one ties: the interval holds zero.
    coin = Paired(PD_SEEDS, PD_SEEDS * (1 - np.array([10.0, -10.0, 10.0, -10.0, 0.0]) / 100))
    tossed = {("Xdif", "square_wave"): coin, ("Ydif", "square_wave"): coin}
    result = next(r for r in evaluate_claims(PAPER, tossed, 5.0, BOOT) if r.claim is check)
    assert [c.verdict for c in result.checks] == [UNDECIDED, UNDECIDED]
    assert result.verdict == UNDECIDED
    assert result.checks[0].interval.low < 0 < result.checks[0].interval.high


def test_one_seed_leaves_every_claim_undecided():
    one = {key: Paired(p.baseline[:1], p.candidate[:1])
           for key, p in exact(paper_as_ours(PAPER)).items()}
    results = evaluate_claims(PAPER, one, 5.0, BOOT)
    assert {r.verdict for r in results} == {UNDECIDED}
    assert "no interval: one seed" in results[1].checks[0].ours


def test_a_missing_trajectory_leaves_only_its_claims_unevaluated():
    ours = {key: v for key, v in everywhere(50.0).items() if key[1] != "square"}
    results = {r.claim.id: r for r in evaluate_claims(PAPER, exact(ours), 5.0, BOOT)}
    assert results["abstract-outperforms"].verdict == NOT_EVALUATED
    assert results["abstract-outperforms"].checks[0].ours == "no TD3 vs PD comparison on square"
    assert results["square-altitude"].verdict == NOT_EVALUATED
    assert results["square-wave-occlusion"].verdict == HOLDS


def metrics_frame(shares: dict[str, float]) -> pd.DataFrame:
    """metrics.csv of five seeds on the paper's four trajectories: PD's metrics PD_SEEDS, each
    other controller's the given share of them."""
    rows = []
    for t in PAPER.trajectories:
        for seed, value in enumerate(PD_SEEDS):
            rows.append({"trajectory": t, "controller": "pd", "seed": seed,
                         **dict.fromkeys(METRICS, value)})
            for c, share in shares.items():
                rows.append({"trajectory": t, "controller": c, "seed": seed,
                             **dict.fromkeys(METRICS, share * value)})
    return pd.DataFrame(rows)


def test_claims_are_checked_against_each_pd_separately():
    # TD3 60 % below the hand PD (passes every "up to" the paper states), 5 % above the tuned.
    results = check_claims(PAPER, metrics_frame({"pd_tuned": 0.38, "td3": 0.4}), 5.0, BOOT)
    assert list(results) == [("td3", "pd"), ("td3", "pd_tuned")]
    by = {b: {r.claim.id: r.verdict for r in rs} for (_, b), rs in results.items()}
    assert by["pd"]["all-metrics"] == HOLDS and by["pd_tuned"]["all-metrics"] == FAILS
    assert by["pd"]["abstract-xy-error"] == HOLDS
    table = claims_table(results)
    assert set(table["baseline"]) == {"pd", "pd_tuned"} and set(table["controller"]) == {"td3"}
    assert len(table) == 2 * sum(len(c.checks) for c in PAPER.claims)
    row = table[(table["baseline"] == "pd_tuned") & (table["claim"] == "Xdif-range")].iloc[0]
    assert row["estimate_pct"] == pytest.approx(100 * (0.38 - 0.4) / 0.38)
    assert row["ci_low_pct"] == pytest.approx(row["estimate_pct"])
    assert "no TD3 vs PD (tuned)" not in " ".join(table["ours"])


def flat_front(error: float) -> pd.DataFrame:
    """front.csv at seed 0 whose front on every trajectory and axis is (almost) flat at `error`
    across the jitter 0.1 to 10 and the error `error` - 1 to `error` + 1, its jerk 2."""
    rows = []
    for t in PAPER.trajectories:
        for axis in ("x", "y"):
            for point, (jitter, e) in enumerate([(0.1, error + 1.0), (10.0, error - 1.0)]):
                rows.append({"point": point, "kp": 20.0, "kd": 2.0, "beta": 0.0, "seed": 0,
                             "trajectory": t, "axis": axis, "error": e, "jitter": jitter,
                             "jerk": 2.0, "on_front": True})
    return pd.DataFrame(rows)


def test_each_td3_is_checked_against_the_front_at_equal_smoothness():
    """Both TD3 controllers against each PD and against the front: per seed, the front's error
    at TD3's jitter, moved by the hand PD's seeds. A claim reading Zdif, on no axis of the
    front, is not evaluated there."""
    metrics = metrics_frame({"td3": 0.4, "td3_paper": 1.2})
    results = check_claims(PAPER, metrics, 5.0, BOOT, front=flat_front(10.0))
    assert list(results) == [("td3", "pd"), ("td3", "front"), ("td3_paper", "pd"),
                             ("td3_paper", "front")]
    by = {key: {r.claim.id: r for r in rs} for key, rs in results.items()}
    assert by[("td3", "front")]["abstract-altitude"].verdict == NOT_EVALUATED
    # The count of better pairs over the 24 the front has, shown but not a verdict: Zdif is
    # not on the front, so "better on all 28" cannot be decided there.
    [count] = by[("td3", "front")]["abstract-outperforms"].checks
    assert count.verdict == NOT_EVALUATED
    assert re.fullmatch(r"better on \d+ of 24, worse on \d+, undecided on \d+.*; "
                        r"Zdif: no PD's front value", count.ours)
    [against_pd] = by[("td3", "pd")]["abstract-outperforms"].checks
    assert against_pd.ours.startswith("better on ") and " of 28," in against_pd.ours
    assert by[("td3_paper", "pd")]["abstract-xy-error"].verdict == FAILS
    # The front's Xdif at TD3's jitter j on seed i: 10 + 1 - 2 (j - d_i - 0.1) / 9.9 + d_i,
    # with d_i the hand PD's change from seed 0.
    d = PD_SEEDS - PD_SEEDS[0]
    jitter = 0.4 * PD_SEEDS
    front = 11.0 - 2.0 * (jitter - d - 0.1) / 9.9 + d
    expected = 100 * (front.mean() - jitter.mean()) / front.mean()
    [xdif, _] = by[("td3", "front")]["abstract-xy-error"].checks
    assert xdif.interval.estimate == pytest.approx(expected)
    assert xdif.interval.low <= expected <= xdif.interval.high
    table = claims_table(results)
    assert set(zip(table["controller"], table["baseline"], strict=True)) == set(results)


def test_no_td3_leaves_every_claim_unevaluated():
    results = check_claims(PAPER, metrics_frame({}), 5.0, BOOT)
    assert {r.verdict for r in results[("td3", "pd")]} == {NOT_EVALUATED}
    table = claims_table(results)
    assert len(table) == sum(len(r.checks) for r in results[("td3", "pd")])
    assert set(table["ours"]) == {"no TD3 vs PD comparison in this run"}


def _edited(tmp_path, edit):
    raw = yaml.safe_load(CLAIMS.read_text())
    edit(raw)
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def test_an_unknown_metric_is_named(tmp_path):
    path = _edited(tmp_path, lambda raw: raw["claims"][0]["checks"][0].update(
        metrics=["Xdif", "Wdif"]))
    with pytest.raises(ClaimsError, match="'Wdif'"):
        load_claims(path)


def test_two_different_numbers_for_one_trajectory_are_refused(tmp_path):
    path = _edited(tmp_path, lambda raw: raw["stated"].append(
        {"metric": "Xdif", "trajectory": "sawtooth", "percent": 12.0,
         "claim": "abstract-outperforms"}))
    with pytest.raises(ClaimsError, match="Xdif on sawtooth: 9.89 and 12.0"):
        load_claims(path)


def test_a_trajectory_check_needs_a_paper_number(tmp_path):
    path = _edited(tmp_path, lambda raw: raw["claims"].append(
        {"id": "x", "source": "s", "quote": "q",
         "checks": [{"kind": "improvement", "metrics": ["Xdif"], "trajectory": "square"}]}))
    with pytest.raises(ClaimsError, match="no improvement of Xdif on square"):
        load_claims(path)
