"""Pictures for dashboards: the Kx-Ky stability diagram and time-history plots (matplotlib).

Figures are built with matplotlib's object API (no pyplot state), so rendering is safe from
worker threads, and saved with fixed metadata so the same request gives the same bytes.
"""
