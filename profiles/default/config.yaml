# Snakemake reads this workflow profile on every run from the repository root.
cores: 2
rerun-incomplete: true
show-failed-logs: true
# No printshellcmds: every rule runs a script, for which Snakemake 9 prints `Shell command: None`
# under each job. A failed job shows its log (show-failed-logs).
