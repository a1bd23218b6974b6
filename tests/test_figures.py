"""Figures 11 to 16 on synthetic inputs: what each panel draws, and the PNG and PDF on disk."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from vtd3.analysis.figures.common import save
from vtd3.analysis.figures.comparison import (
    bar_figure_name,
    bars_figure,
    fig12_tracking,
    fig_bars,
    tracking_figure,
    trajectories_figure,
)
from vtd3.analysis.metrics import METRICS
from vtd3.sim.trajectories import CarPath

RGB = {"red": (214, 39, 40), "blue": (31, 119, 180), "green": (44, 160, 44)}


def rollout(offset: float, n: int = 200) -> pd.DataFrame:
    """A car driving +x at 2 m/s and a drone `offset` m to its side, 40 m behind, at 4 m."""
    t = np.arange(n) * 0.1
    car_x = 30 + 2.0 * t
    return pd.DataFrame({
        "t": t, "vehicle_x": car_x, "vehicle_y": np.full(n, 100.0),
        "drone_x": car_x + offset, "drone_y": np.full(n, 60.0), "drone_z": 4.0 + 0.01 * offset,
        "drone_vx": np.full(n, 2.0), "drone_vy": np.zeros(n),
    })


def pixels(png, color: str) -> int:
    """How many pixels of the image are (nearly) the given matplotlib tab colour."""
    img = (imread(png)[..., :3] * 255).astype(int)
    return int((np.abs(img - np.array(RGB[color])).max(axis=-1) < 12).sum())


def test_bar_figures_are_named_after_the_papers_figures():
    assert [bar_figure_name(t) for t in ("triangular", "square", "sawtooth", "square_wave")] == \
        ["fig13_triangular", "fig14_square", "fig15_sawtooth", "fig16_square_wave"]
    assert bar_figure_name("circle") == "bars_circle"


def test_fig11_draws_the_simulated_path_and_every_wall(cfg):
    trajectories = [cfg.trajectories[t] for t in ("square", "square_wave")]
    fig = trajectories_figure(trajectories, cfg.vehicle, (30.0, 60.0))
    for ax, trajectory in zip(fig.axes, trajectories, strict=True):
        path = next(line for line in ax.lines if line.get_label() == "car path")
        x, y = path.get_data()
        end = CarPath(trajectory, cfg.vehicle).pose(1e9)
        assert (x[0], y[0]) == trajectory.waypoints[0]
        assert (x[-1], y[-1]) == pytest.approx((end.x, end.y))
        walls = [p for p in ax.patches if p.get_label() == "wall"]
        assert len(walls) == len(trajectory.walls)
    first_wall = trajectories[1].walls[0]
    assert fig.axes[1].patches[0].get_x() == pytest.approx(first_wall.x - first_wall.width / 2)
    plt.close(fig)


def test_fig12_panels_show_car_and_each_controller(tmp_path):
    logs = {t: {"pd": rollout(1.0), "td3": rollout(-1.0)} for t in ("triangular", "square")}
    fig = tracking_figure(logs, 40.0, 4.0)
    assert len(fig.axes) == 2 * 5
    x_panel, y_panel, z_panel, vx_panel = fig.axes[0], fig.axes[1], fig.axes[2], fig.axes[3]
    lines = {line.get_label(): line for line in x_panel.lines}
    assert lines["car"].get_color() == "tab:red"
    assert lines["TD3"].get_color() == "tab:blue" and lines["PD"].get_color() == "tab:green"
    np.testing.assert_allclose(lines["PD"].get_ydata(), rollout(1.0)["drone_x"])
    goal = next(ln for ln in y_panel.lines if "goal" in ln.get_label())
    np.testing.assert_allclose(goal.get_ydata(), 60.0)  # the drone's place: 40 m behind the car
    assert "car" not in {ln.get_label() for ln in z_panel.lines}  # the car has no altitude
    car_vx = next(ln for ln in vx_panel.lines if ln.get_label() == "car")
    np.testing.assert_allclose(car_vx.get_ydata(), 2.0)  # derivative of the car's x
    plt.close(fig)

    both, pd_only = tmp_path / "both.png", tmp_path / "pd.png"
    fig12_tracking(logs, 40.0, 4.0, both)
    fig12_tracking({t: {"pd": v["pd"]} for t, v in logs.items()}, 40.0, 4.0, pd_only)
    assert both.with_suffix(".pdf").read_bytes().startswith(b"%PDF")
    assert pixels(both, "blue") > 500 and pixels(both, "green") > 500
    assert pixels(pd_only, "blue") == 0 and pixels(pd_only, "red") > 500


def metrics_frame() -> pd.DataFrame:
    rows = []
    for seed, (pd_value, td3_value) in enumerate([(2.0, 1.0), (4.0, 1.5), (6.0, 2.0)]):
        for controller, value in (("pd", pd_value), ("td3", td3_value)):
            rows.append({"trajectory": "sawtooth", "controller": controller, "seed": seed,
                         **{m: value * (1 + i) for i, m in enumerate(METRICS)}})
    return pd.DataFrame(rows)


def test_bars_show_the_mean_with_the_seed_spread():
    fig = bars_figure("sawtooth", metrics_frame())
    left, right = fig.axes
    bars = {p.get_gid(): p for ax in (left, right) for p in ax.patches if p.get_gid()}
    assert len(bars) == 2 * len(METRICS)
    assert bars["pd/Xdif"].get_height() == pytest.approx(4.0)
    assert bars["td3/Xdif"].get_height() == pytest.approx(1.5)
    assert bars["pd/Xdif"] in left.patches and bars["pd/Zdif"] in right.patches
    assert bars["pd/JrmsY"].get_height() == pytest.approx(4.0 * (1 + METRICS.index("JrmsY")))
    blue = tuple(c / 255 for c in RGB["blue"])
    assert bars["td3/Xdif"].get_facecolor()[:3] == pytest.approx(blue, abs=0.01)
    pd_xdif = next(c for c in left.containers if bars["pd/Xdif"] in getattr(c, "patches", ()))
    (bottom, top), = [seg[:, 1] for seg in pd_xdif.errorbar.lines[2][0].get_segments()]
    assert (bottom, top) == pytest.approx((2.0, 6.0))  # mean 4 +- sample std 2
    plt.close(fig)


def test_bars_mark_the_car_over_its_smoothness_metrics_where_the_table_has_it():
    car = {"car_JvX": 0.3, "car_JvY": 0.2, "car_JrmsX": 1.1, "car_JrmsY": 0.9}
    fig = bars_figure("sawtooth", metrics_frame().assign(**car))
    left, right = fig.axes
    floors = {line.get_gid(): line for line in right.lines if line.get_gid()}
    assert set(floors) == {"car/JvX", "car/JvY", "car/JrmsX", "car/JrmsY"}
    assert floors["car/JvX"].get_ydata() == pytest.approx([0.3, 0.3])
    assert floors["car/JrmsY"].get_ydata() == pytest.approx([0.9, 0.9])
    jvx = METRICS.index("JvX")  # over its own bar group
    assert min(floors["car/JvX"].get_xdata()) < jvx < max(floors["car/JvX"].get_xdata())
    legend = [t.get_text() for t in left.get_legend().get_texts()]
    assert legend.count("car (a perfect follower)") == 1
    plt.close(fig)
    # An older metrics.csv, without the car's columns, or with NaN in one: nothing drawn there.
    for metrics in (metrics_frame(), metrics_frame().assign(**{**car, "car_JvX": np.nan})):
        fig = bars_figure("sawtooth", metrics)
        drawn = {line.get_gid() for ax in fig.axes for line in ax.lines if line.get_gid()}
        assert "car/JvX" not in drawn
        assert drawn == ({"car/JvY", "car/JrmsX", "car/JrmsY"} if "car_JvY" in metrics else set())
        plt.close(fig)


def test_bars_write_png_and_pdf_and_refuse_an_unknown_trajectory(tmp_path):
    png = tmp_path / "fig15_sawtooth.png"
    fig_bars("sawtooth", metrics_frame(), png)
    assert imread(png).shape[1] > 1000
    assert png.with_suffix(".pdf").exists()
    with pytest.raises(ValueError, match="'square'"):
        bars_figure("square", metrics_frame())


def test_a_saved_figure_is_the_same_file_every_time(tmp_path):
    """No creation date in the PDF, so a rerun on the same data rewrites the same bytes."""
    def draw() -> plt.Figure:
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        return fig

    save(draw(), tmp_path / "a.png", tmp_path / "elsewhere.pdf")
    save(draw(), tmp_path / "b.png")
    pdf = (tmp_path / "elsewhere.pdf").read_bytes()
    assert b"CreationDate" not in pdf
    assert pdf == (tmp_path / "b.pdf").read_bytes()
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
