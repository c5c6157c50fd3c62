"""Linear models of the attitude about LVLH.

rigid_body: the rigid body's state matrices and modes (circular orbit).
"""
