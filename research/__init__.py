"""The TD3 variant study and the loop checks behind docs/td3.md: scripts run from the repository
root as `python -m research.NAME`, never by the workflow (research/README.md)."""
