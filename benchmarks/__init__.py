"""Speed benchmarks, each printing its baseline beside it (docs/performance.md): run from the
repository root as `python benchmarks/NAME.py`. A package so that research/ may import from
it and the import contracts (pyproject.toml) can see it; it never imports research/."""
