"""Attitude kinematics and the gravity-gradient torque.

frames: rotation matrices, 1-2-3 Euler angles, quaternions, kinematics; conventions: other attitude
conventions to and from the internal form; gravity_gradient: the torque (first order, linearised, exact).
"""
