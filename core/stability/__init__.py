"""Stability of a design: verdicts, the Kx-Ky plane, robustness, bounded motion, many designs at once.

classification: per-mode verdicts, the eight regions, the map; k_plane: the diagram's boundaries and
margins; robustness: everything at once; bounded_motion: the largest initial angles the verdict survives;
linear_validity: the amplitude where the linear model departs; batch: many designs vectorised.
"""
