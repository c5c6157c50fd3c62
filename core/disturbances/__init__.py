"""Disturbance torques besides gravity gradient.

models: constant, orbit-harmonic, aerodynamic, magnetic dipole; tables: the models as the compiled
kernel's arrays; atmosphere: NRLMSIS density.
"""
