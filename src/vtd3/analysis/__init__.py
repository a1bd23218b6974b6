"""From rollout logs to the paper's numbers: metrics, intervals, claims, tables, ablation, the PD
gain search and front, every figure and the report."""
