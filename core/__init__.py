"""gg-attitude numerical core: numpy, scipy and numba only, SI units, no web imports.

Conventions (docs/physics.md#frames): LVLH x radial outward, y along-track,
z orbit normal; attitude A_B/LVLH = A_123(alpha_x, alpha_y, alpha_z) maps LVLH components
to body components; omega is the inertial angular velocity in body axes.
"""

__version__ = "0.1.0"
