"""Seeing architectures and runs: diagrams (graphviz), plots (matplotlib), recording summaries and a
self-contained HTML report. ``docs/visualisation.md`` describes the commands and the visual vocabulary."""
