"""PD law (thesis eq. 5.2–5.7): u = K_p e + K_v ė."""

from __future__ import annotations

from worm_control.laws.base import Law, LawInput, LawOutput, per_joint


__all__ = ['PD']


class PD(Law):
    """Proportional-derivative law; the derivative uses the velocities given, not a difference."""

    name = 'pd'
    components = ('p', 'd')

    def __init__(self, n: int, kp: float | tuple[float, ...], kv: float | tuple[float, ...],
                 output_limit: float | tuple[float, ...] | None = None) -> None:
        super().__init__(n, output_limit)
        self.kp = per_joint(kp, n, 'kp')
        self.kv = per_joint(kv, n, 'kv')

    def output(self, x: LawInput, dt: float) -> LawOutput:
        """U = K_p e + K_v ė (eq. 5.4) per joint."""
        p = self.kp * x.error
        d = self.kv * x.error_rate
        return self._finish({'p': p, 'd': d}, p + d)


