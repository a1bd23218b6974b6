"""The paper's numbers as transcribed, and the verdict logic of the claims check."""

from __future__ import annotations

import pytest
import yaml
from conftest import ROOT

from vtd3.claims import (
    FAILS,
    HOLDS,
    NOT_EVALUATED,
    PARTLY,
    ClaimsError,
    Improvements,
    PaperClaims,
    claims_table,
    combine,
    evaluate_claims,
    improvement_verdict,
    load_claims,
)
from vtd3.metrics import METRICS

CLAIMS = ROOT / "paper" / "claims.yaml"
PAPER = load_claims(CLAIMS)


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


def verdicts(ours: Improvements, tolerance: float = 5.0) -> dict[str, str]:
    return {r.claim.id: r.verdict for r in evaluate_claims(PAPER, ours, tolerance)}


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


@pytest.mark.parametrize(("ours", "verdict"), [
    (40.0, HOLDS), (34.35, HOLDS), (29.36, HOLDS), (29.34, PARTLY), (0.1, PARTLY), (0.0, FAILS),
    (-12.0, FAILS)])
def test_improvement_verdict_with_a_5_point_tolerance(ours, verdict):
    assert improvement_verdict(ours, 34.35, 5.0) == verdict


def test_combining_check_verdicts():
    assert combine([HOLDS, HOLDS]) == HOLDS
    assert combine([FAILS, FAILS]) == FAILS
    assert combine([HOLDS, FAILS]) == PARTLY
    assert combine([PARTLY]) == PARTLY
    assert combine([HOLDS, NOT_EVALUATED]) == NOT_EVALUATED


def test_the_papers_own_numbers_pass_every_claim():
    assert set(verdicts(paper_as_ours(PAPER), tolerance=1e-9).values()) == {HOLDS}


def test_td3_worse_everywhere_fails_every_claim():
    ours = {(m, t): -10.0 for m in METRICS for t in PAPER.trajectories}
    assert set(verdicts(ours).values()) == {FAILS}


def test_smaller_gains_hold_partly_and_one_loss_is_named():
    ours = {(m, t): 10.0 for m in METRICS for t in PAPER.trajectories}
    ours[("Zdif", "square")] = -3.0
    results = {r.claim.id: r for r in evaluate_claims(PAPER, ours, 5.0)}
    outperforms = results["abstract-outperforms"]
    assert outperforms.verdict == PARTLY
    assert outperforms.checks[0].ours == "better on 27 of 28; not better: Zdif square (-3.0 %)"
    # Xdif: min 10 >= 9.89 holds, max 10 < 34.35 - 5 partly, mean 10 < 20.20 - 5 partly.
    assert [c.verdict for c in results["Xdif-range"].checks] == [HOLDS, PARTLY, PARTLY]
    assert results["Xdif-range"].verdict == PARTLY
    # Zdif improves least on average, not most; on the square it even gets worse.
    assert results["altitude-largest"].checks[0].verdict == PARTLY
    assert results["square-altitude"].verdict == FAILS


def test_outperforming_on_a_minority_of_pairs_does_not_hold():
    ours = {(m, t): -10.0 for m in METRICS for t in PAPER.trajectories}
    pairs = sorted(ours)
    for pair in pairs[:14]:
        ours[pair] = 10.0
    assert verdicts(ours)["abstract-outperforms"] == PARTLY  # 14 of 28
    ours[pairs[0]] = -10.0
    assert verdicts(ours)["abstract-outperforms"] == FAILS  # 13 of 28


def test_largest_trajectory_needs_the_largest_gain():
    ours = {(m, t): 10.0 for m in METRICS for t in PAPER.trajectories}
    ours[("Ydif", "sawtooth")] = 50.0
    ours[("JrmsX", "sawtooth")] = 61.0
    assert verdicts(ours)["sawtooth-best"] == HOLDS
    ours[("JrmsX", "square")] = 70.0
    result = next(r for r in evaluate_claims(PAPER, ours, 5.0) if r.claim.id == "sawtooth-best")
    assert [c.verdict for c in result.checks] == [HOLDS, PARTLY, HOLDS, HOLDS]
    assert result.checks[1].ours == "sawtooth +61.0 %; largest: square +70.0 %"


def test_a_missing_trajectory_leaves_only_its_claims_unevaluated():
    ours = {(m, t): 50.0 for m in METRICS for t in PAPER.trajectories if t != "square"}
    results = {r.claim.id: r for r in evaluate_claims(PAPER, ours, 5.0)}
    assert results["abstract-outperforms"].verdict == NOT_EVALUATED
    assert results["abstract-outperforms"].checks[0].ours == "no TD3 vs PD comparison on square"
    assert results["square-altitude"].verdict == NOT_EVALUATED
    assert results["square-wave-occlusion"].verdict == HOLDS


def test_no_td3_leaves_every_claim_unevaluated():
    results = evaluate_claims(PAPER, {}, 5.0)
    assert {r.verdict for r in results} == {NOT_EVALUATED}
    table = claims_table(results)
    assert len(table) == sum(len(r.checks) for r in results)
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
