"""Eccentric orbits: the periodic pitch libration and the motion about it.

pitch: the planar pitch equation, its periodic solution and Floquet multipliers (compiled);
librations: every odd periodic libration at one (Kz, e); chart: the Kz x e chart; linear: the
linearised motion about the libration.
"""
