"""Check a config before a run: `python -m vtd3.config my.yaml`.

It reads config/config.yaml, lays the overlays over it in their order, as `snakemake --configfile
my.yaml` does, and checks the result as the workflow does before any job (the schema, the checks
between keys, the TD3 recipes the controllers train with). It prints one line, what is wrong and
where (the file and its line, or the key), or that the config is valid; exit status 1 or 0.

Snakemake reads the files of --configfile itself, before the Snakefile runs, so a missing overlay
stops `snakemake` with a Python traceback (whose last line names the file) and one that is not
YAML with "Config file is not valid JSON or YAML", naming neither the file nor the line; this
check names both.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from vtd3.config.errors import ConfigError
from vtd3.config.model import load_config, read_yaml
from vtd3.config.recipes import TD3_CONTROLLERS, recipe_config

STUDY = "config/config.yaml"


def check(overlays: Sequence[str], base: str = STUDY) -> str:
    """What a run of `base` with `overlays` would run on, in a line; ConfigError where it would
    stop."""
    cfg = load_config(read_yaml(base, *overlays))
    for controller in cfg.controllers:
        if controller in TD3_CONTROLLERS:
            recipe_config(cfg, controller, Path.cwd())
    files = " + ".join((base, *overlays))
    return (f"valid: {files} (seeds {', '.join(map(str, cfg.seeds))}; controllers "
            f"{', '.join(cfg.controllers)}; trajectories {', '.join(cfg.evaluate)}; held out "
            f"{', '.join(cfg.heldout) or 'none'})")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m vtd3.config",
        description="Check config overlays as `snakemake --configfile FILE ...` would.")
    parser.add_argument("overlays", nargs="*", metavar="FILE",
                        help="overlay files, merged in order on the base config")
    parser.add_argument("--base", default=STUDY, help=f"the base config (default: {STUDY})")
    args = parser.parse_args(argv)
    try:
        print(check(args.overlays, args.base))
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
