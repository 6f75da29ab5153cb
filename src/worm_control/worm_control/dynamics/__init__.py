"""
Dynamics of the planar pitch chain: parameters, the Euler–Lagrange and the motor-algebra models.

``lagrange`` is the closed-form model in absolute angles φ (thesis eq. 4.1–4.13) with its
joint-space form; ``screw`` computes the same dynamics from joint screws and Lie brackets
(eq. 4.14–4.47); ``JointModel`` is what controllers and the experiment use.
"""

from worm_control.dynamics.chain import ChainParameters
from worm_control.dynamics.joint_model import JointModel


__all__ = ['ChainParameters', 'JointModel']
