import numpy as np
import pytest

from worm_control.dynamics import ChainParameters, JointModel
from worm_control.errors import ConfigError, InputError
from worm_control.laws import FPID, gl_weights, LawInput, PD, PID, SMC


def x(q_des, q, qd_des=0.0, qd=0.0, n=2):
    def full(v):
        return np.full(n, float(v)) if np.ndim(v) == 0 else np.asarray(v, float)
    return LawInput(full(q_des), full(qd_des), full(q), full(qd))


def test_pd_with_only_kp_is_proportional():
    out = PD(2, kp=3.0, kv=0.0).step(x(1.0, 0.5), 0.01)
    np.testing.assert_allclose(out.u, [1.5, 1.5])
    np.testing.assert_allclose(out.components['d'], 0.0)


def test_pd_derivative_opposes_measured_velocity():
    out = PD(2, kp=0.0, kv=2.0).step(x(0.0, 0.0, qd=0.5), 0.01)
    np.testing.assert_allclose(out.u, [-1.0, -1.0])


def test_gains_per_joint_apply_per_joint():
    out = PD(3, kp=(1.0, 2.0, 3.0), kv=0.0).step(x(1.0, 0.0, n=3), 0.01)
    np.testing.assert_allclose(out.u, [1.0, 2.0, 3.0])


def test_pid_integral_after_known_steps():
    law = PID(1, kp=0.0, ki=2.0, kd=0.0)
    for _ in range(10):
        out = law.step(x(0.5, 0.0, n=1), 0.1)
    np.testing.assert_allclose(law.integral, [0.5])          # ∫ 0.5 dt over 1 s
    np.testing.assert_allclose(out.components['i'], [1.0])


def test_pid_has_no_derivative_kick_on_a_setpoint_step():
    law = PID(1, kp=0.0, ki=0.0, kd=5.0)
    law.step(x(0.0, 0.0, n=1), 0.01)
    out = law.step(x(1.0, 0.0, n=1), 0.01)                    # θd jumps, θ and θ̇ still
    np.testing.assert_allclose(out.components['d'], [0.0])


def test_pid_anti_windup_stops_the_integral_in_saturation():
    law = PID(1, kp=1.0, ki=1.0, kd=0.0, output_limit=1.0)
    for _ in range(100):
        out = law.step(x(5.0, 0.0, n=1), 0.1)
    assert out.u[0] == 1.0 and out.saturated[0]
    assert law.integral[0] < 0.1                                # froze instead of growing to 50
    out = law.step(x(-0.5, 0.0, n=1), 0.1)                      # the error reverses
    assert out.u[0] < 0                                         # it leaves saturation at once


def test_pid_integral_limit_clamps_the_integral_term():
    law = PID(1, kp=0.0, ki=2.0, kd=0.0, integral_limit=0.3)
    for _ in range(50):
        out = law.step(x(1.0, 0.0, n=1), 0.1)
    np.testing.assert_allclose(out.components['i'], [0.3])


def test_reset_forgets_the_integral():
    law = PID(1, kp=0.0, ki=1.0, kd=0.0)
    law.step(x(1.0, 0.0, n=1), 0.1)
    law.reset()
    np.testing.assert_allclose(law.step(x(1.0, 0.0, n=1), 0.1).u, [0.1])


def test_gl_weights_follow_the_recurrence():
    np.testing.assert_allclose(gl_weights(0.5, 4), [1.0, -0.5, -0.125, -0.0625])
    np.testing.assert_allclose(gl_weights(-1.0, 4), [1, 1, 1, 1])
    np.testing.assert_allclose(gl_weights(1.0, 4), [1, -1, 0, 0])
    np.testing.assert_allclose(gl_weights(-0.5, 3), [1.0, 0.5, 0.375])


def test_fractional_integral_of_a_constant_matches_the_analytic_value():
    from math import gamma
    lam, dt, steps = 0.7, 1e-3, 1000
    law = FPID(1, kp=0, ki=1.0, kd=0, lam=lam, mu=0.5, memory=steps + 1)
    for _ in range(steps):
        out = law.step(x(1.0, 0.0, n=1), dt)
    t = steps * dt                                   # D^{-λ} 1 = t^λ / Γ(1 + λ)
    assert out.components['i'][0] == pytest.approx(t ** lam / gamma(1 + lam), rel=2e-3)


def test_fpid_reduces_to_pid_at_unit_orders():
    rng = np.random.default_rng(3)
    dt = 0.01
    fpid = FPID(2, kp=1.2, ki=0.7, kd=0.3, lam=1.0, mu=1.0, memory=500)
    pid = PID(2, kp=1.2, ki=0.7, kd=0.3)
    target = np.array([0.3, -0.2])
    q_prev = target.copy()                           # start at rest on target: e = 0 before t = 0
    for k in range(200):
        q = q_prev + (rng.normal(scale=0.01, size=2) if k else 0.0)
        inp = LawInput(target, np.zeros(2), q, (q - q_prev) / dt)
        a, b = fpid.step(LawInput(inp.q_des, inp.qd_des, q, inp.qd), dt), pid.step(inp, dt)
        np.testing.assert_allclose(a.u, b.u, rtol=1e-9, atol=1e-12)
        q_prev = q


def test_fpid_forgets_beyond_its_memory():
    law = FPID(1, kp=0, ki=1.0, kd=0, lam=1.0, mu=1.0, memory=10)
    for _ in range(30):
        out = law.step(x(1.0, 0.0, n=1), 0.1)
    np.testing.assert_allclose(out.components['i'], [1.0])  # 10 samples × 0.1 s


#: One rod about its end with M = 1 kg·m², no gravity: a double integrator q̈ = u.
UNIT = JointModel(ChainParameters.uniform_rods(1, 3.0, 1.0, gravity=0.0))


def double_integrator(law, target, steps, dt):
    q, qd, history = 0.0, 0.0, []
    for _ in range(steps):
        out = law.step(x(target, q, qd=qd, n=1), dt)
        qd += out.u[0] * dt
        q += qd * dt
        history.append(out)
    return history


def test_smc_reaches_the_boundary_layer_in_bounded_time():
    law = SMC(1, beta=2.0, ks=5.0, boundary=0.05, model=UNIT)
    hist = double_integrator(law, 1.0, 3000, 1e-3)
    s = np.array([h.components['s'][0] for h in hist])
    inside = np.flatnonzero(np.abs(s) <= 0.05)
    assert inside.size and inside[0] * 1e-3 <= abs(s[0]) / 5.0 * 1.05  # t_r ≤ |s0| M / K_s
    assert np.all(np.abs(s[inside[0]:]) <= 0.05 + 1e-9)                # and stays inside


def test_smc_sat_does_not_chatter_where_sign_does():
    def flips(boundary):
        law = SMC(1, beta=2.0, ks=5.0, boundary=boundary, model=UNIT)
        hist = double_integrator(law, 1.0, 3000, 1e-3)
        u = np.array([h.components['switching'][0] for h in hist[1000:]])
        return int(np.sum(np.diff(np.sign(u)) != 0))
    assert flips(0.0) > 100
    assert flips(0.05) <= 1


def test_smc_equivalent_term_cancels_the_model():
    model = JointModel(ChainParameters.uniform_rods(2, 0.1, 0.1), damping=0.2)
    law = SMC(2, beta=3.0, ks=0.0, boundary=0.01, model=model)
    inp = LawInput(np.array([0.5, -0.2]), np.zeros(2), np.array([0.1, 0.2]), np.array([0.3, 0.1]))
    out = law.step(inp, 0.01)
    qdd = model.forward(inp.q, inp.qd, out.u)        # closed loop: q̈ = θ̈d + β ė
    np.testing.assert_allclose(qdd, 3.0 * inp.error_rate, atol=1e-9)


def test_laws_refuse_bad_gains_and_dt():
    with pytest.raises(ConfigError, match=r'kp\[1\] = nan'):
        PD(2, kp=(1.0, float('nan')), kv=0.0)
    with pytest.raises(ConfigError, match='kv needs 1 or 3 values'):
        PD(3, kp=1.0, kv=(1.0, 2.0))
    with pytest.raises(ConfigError, match='memory'):
        FPID(1, 1, 1, 1, 0.5, 0.5, memory=1)
    with pytest.raises(ConfigError, match='boundary layer'):
        SMC(1, 1.0, 1.0, boundary=-1.0)
    with pytest.raises(InputError, match='dt 0.0'):
        PD(1, 1.0, 1.0).step(x(1.0, 0.0, n=1), 0.0)


def test_fpid_memory_keeps_only_the_share_l_over_t_to_the_lambda_of_the_integral() -> None:
    # docs/control.md: for a constant error, 1 s of memory keeps (L/t)^λ of D^{-λ}e at time t.
    from math import gamma
    lam, dt, steps, window = 0.9, 1e-2, 1000, 1.0

    def integral(memory: int) -> float:
        law = FPID(1, kp=0, ki=1.0, kd=0, lam=lam, mu=0.2, memory=memory)
        for _ in range(steps):
            out = law.step(x(1.0, 0.0, n=1), dt)
        return float(out.components['i'][0])

    t = steps * dt
    full, cut = integral(steps + 1), integral(round(window / dt))
    assert full == pytest.approx(t ** lam / gamma(1 + lam), rel=1e-2)
    assert cut / full == pytest.approx((window / t) ** lam, rel=1e-2)
