# The study on a SLURM cluster, one sbatch job per Snakemake job (snakemake-executor-plugin-slurm;
# `pip install -e '.[slurm]'`). Use it as the workflow profile, in place of profiles/default:
#
#   snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml \
#     --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION
#
# Account and partition are the user's, never written here: give them as above (the shell may
# expand them from the environment, e.g. slurm_account=$SBATCH_ACCOUNT); without them the plugin
# guesses the account from the user's last job (sacct) and takes the cluster's default partition
# (sinfo). Each rule declares its threads (sbatch --cpus-per-task) and resources mem_mb (--mem)
# and runtime in minutes (--time), scaled from the config's sizes (workflow/rules/resources.smk),
# so nothing here names a rule.
#
# On GPUs: add `--config device=cuda` (with a config whose detector runs in torch, as
# config/paper.yaml's does). The jobs that run torch then declare gpu=1, which the plugin submits
# as --gpus=1; the others ask for none. Where GPUs sit in a partition of their own, give the
# plugin a partition file (--slurm-partition-config FILE, the partitions' limits, max_gpu among
# them) in place of slurm_partition: it sends each job to a partition that fits, the GPU jobs to
# one with GPUs. device auto asks for no GPU: the planner cannot know where a job will land.
executor: slurm
# Jobs queued or running at once.
jobs: 100
# Snakemake caps every rule's threads at --cores even on a cluster, and a dry run would take 1:
# this is the most CPUs one job may ask for, not a limit on the jobs together.
cores: 64
# A failed job is submitted once more, with its time and memory doubled (resources.smk: attempt).
retries: 1
# A file written on a compute node may take a while to show on the login node's file system.
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
# No printshellcmds: as profiles/default, every rule runs a script (`Shell command: None`).
