"""What the variant study keeps in the repository, read back: the variants file and the kept
seeds' records and metrics. research.td3_variant writes them and research.variant_table builds
docs/td3.md's tables from them; both read them through here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import yaml

from vtd3.config import merge


def read_variants(path: Path) -> list[dict]:
    """The variants of a {base, variants: [{name, set}]} file, each set merged onto the base."""
    spec = yaml.safe_load(path.read_text())
    return [{"name": v["name"], "set": merge(spec.get("base") or {}, v["set"] or {})}
            for v in spec["variants"]]


def kept_seeds(folder: Path) -> list[int]:
    """The seeds kept whole in `folder` (seed.json is written last)."""
    return sorted(int(p.parent.name.removeprefix("seed")) for p in folder.glob("seed*/seed.json"))


def records(folder: Path, seeds: list[int]) -> list[dict]:
    missing = [s for s in seeds if not (folder / f"seed{s}" / "seed.json").exists()]
    if missing:
        raise SystemExit(f"{folder}: seeds {missing} are not kept; "
                         "run python -m research.td3_variant")
    return [json.loads((folder / f"seed{s}" / "seed.json").read_text()) for s in seeds]


def means(folder: Path, seeds: list[int]) -> pd.DataFrame:
    records(folder, seeds)
    runs = pd.concat(pd.read_csv(folder / f"seed{s}" / "metrics.csv") for s in seeds)
    return runs.groupby("trajectory", sort=False).mean(numeric_only=True)
