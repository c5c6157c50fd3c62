"""Pointing budgets.

budget: the steady periodic response of the linear model to the disturbance torques, per source.
statistics: the ECSS budget (error indices over windows, probability, interpretation, method, line of sight),
on indices (the index filters), noise (torque noise through the model), distributions and grid (quantiles of sums)
and sources (ensemble scales, random torque noise).
"""
