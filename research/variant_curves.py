"""The learning curves of the kept variants: mean reward a step per 1000 training steps, one
line per seed, one panel per variant, with the stage boundaries marked.

    python -m research.variant_curves NAME [NAME ...] [--kept research/variants]
        [--out results/variants/curves.png]

Reads KEPT/NAME/seedN/curve.csv (written by research/td3_variant.py as each seed finishes).
A variant's reward form sets the scale, so compare panels of one form only.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="+")
    parser.add_argument("--kept", type=Path, default=ROOT / "research/variants")
    parser.add_argument("--out", type=Path, default=ROOT / "results/variants/curves.png")
    args = parser.parse_args()
    fig, axes = plt.subplots(1, len(args.names), figsize=(4.2 * len(args.names), 3.2),
                             sharey=True, squeeze=False)
    for ax, name in zip(axes[0], args.names, strict=True):
        curves = sorted((args.kept / name).glob("seed*/curve.csv"))
        if not curves:
            raise SystemExit(f"{args.kept / name}: no curve.csv kept; "
                             "run python -m research.td3_variant")
        for path in curves:
            curve = pd.read_csv(path)
            ax.plot(curve["step_end"], curve["reward"], marker=".", label=path.parent.name)
        for end in curve.groupby("stage")["step_end"].max().iloc[:-1]:
            ax.axvline(end, color="0.7", lw=0.8, ls="--")
        ax.set_title(name, fontsize=8)
        ax.set_xlabel("training step")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("mean reward a step (per 1000)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
