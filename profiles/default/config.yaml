# Snakemake reads this workflow profile on every run from the repository root.
cores: 2
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true
