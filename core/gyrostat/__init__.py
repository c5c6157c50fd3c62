"""The gyrostat: a constant-momentum wheel and a damper.

inputs: wheel and damper inputs; linear: the linear model, modes, verdicts; conditions: the undamped
stability conditions and map; stiff: stiff-damper eigenvalues; equilibria (+ equilibria_symmetry,
amended_potential): every relative equilibrium and its verdict; damper_tuning: decay rate against the
coefficient; model: the reference equations of motion.
"""
