"""The spacecraft body: inertia, its principal axes, mass models, orientations.

inertia: validation, principal axes, K parameters; inertia_tolerance: the moment error that keeps the
verdict; mass_models: parts to an inertia tensor; body_axes: structure (given) axes and principal axes;
orientations: every assignment of principal axes to LVLH.
"""
