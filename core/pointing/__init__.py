"""Pointing budgets.

budget: the steady periodic response of the linear model to the disturbance torques, per source.
"""
