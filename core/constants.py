"""Physical constants, SI units, unit in every name."""

MU_EARTH_M3_S2 = 398600.4418e9
"""Earth's gravitational parameter (m^3/s^2): 398600.4418 km^3/s^2."""

R_EARTH_M = 6378.137e3
"""Earth's equatorial radius (m), WGS-84."""

MU_MOON_M3_S2 = 4902.800066e9
R_MOON_M = 1737.4e3
MU_MARS_M3_S2 = 42828.37e9
R_MARS_M = 3396.19e3

BODIES = {
    "earth": (MU_EARTH_M3_S2, R_EARTH_M),
    "moon": (MU_MOON_M3_S2, R_MOON_M),
    "mars": (MU_MARS_M3_S2, R_MARS_M),
}
"""Named central bodies: name -> (mu (m^3/s^2), equatorial radius (m))."""

RTOL_MIN = 1e-14
"""Tightest integrator tolerance accepted (~45 eps; the web schemas' floor too). DOP853 still behaves
there (100 orbits of a 40 deg pitch libration: ~6,900 steps, no collapse); much below it the
error estimate is rounding noise."""
RTOL_MAX = 1e-3
"""Loosest integrator tolerance accepted; beyond it the history is not worth computing."""
