"""Control laws of thesis chapter 5: PD, PID, fractional PID and sliding mode."""

from worm_control.laws.base import Law, LawInput, LawOutput
from worm_control.laws.fpid import FPID, gl_weights
from worm_control.laws.pd import PD
from worm_control.laws.pid import PID
from worm_control.laws.smc import SMC


__all__ = ['FPID', 'Law', 'LawInput', 'LawOutput', 'PD', 'PID', 'SMC', 'gl_weights']
