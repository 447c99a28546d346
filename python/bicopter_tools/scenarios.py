"""The paper's scenarios for the FMU loop: the one table the closed loop, the campaign engine
and the tests read (the same scenarios as `bicopter-sim`).

Each entry: `duration` (s), the controller's start values (`controller`), its inputs set
once (`inputs`), the plant's start values (`plant`), `position` for the position scenarios
(their logs have the position columns), `inputs_at(t)` for controller inputs the master sets at
every communication point and `plant_at(t)` for plant inputs (the external wrench `f_ext`,
`tau_ext`) it sets before every step.
"""
import math

from numpy.polynomial import Polynomial

# the speed ramp of the periodic references: the phase rate rises as omega * sigma(t / ramp),
# sigma(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 (docs/position-control.md)
_SIGMA = Polynomial([0, 0, 0, 0, 35, -84, 70, -20])
_SIGMA_D = [_SIGMA.integ()] + [_SIGMA.deriv(k) for k in range(4)]


def figure_eight_flat(t, period, center=(0.0, 0.0, 0.6), a=(1.0, 0.5), derivatives=True):
    """The project's figure-eight (x = a_x sin th, y = a_y sin 2 th about `center`, a speed ramp
    of one period) at `t` as the controller FMU's reference-3 inputs: position, velocity,
    acceleration and, with `derivatives`, jerk and snap (else left at 0, as a master that
    sends no more than the acceleration). Written here from the formulas, apart from the
    control crate's `PositionReference`, which the built-in reference 4 evaluates."""
    w, ramp = 2.0 * math.pi / period, period
    if t <= 0.0:
        th = [0.0] * 5
    elif t >= ramp:
        th = [w * (t - 0.5 * ramp), w, 0.0, 0.0, 0.0]
    else:
        u = t / ramp
        th = [w * ramp * _SIGMA_D[0](u)] + [w * _SIGMA_D[k](u) / ramp ** (k - 1) for k in range(1, 5)]
    _, t1, t2, t3, t4 = th
    out = {}
    for i, (amp, k) in enumerate([(a[0], 1.0), (a[1], 2.0)]):
        # d^n/dth^n amp sin(k th) = amp k^n sin(k th + n pi / 2), composed with th(t)
        f = [amp * k ** n * math.sin(k * th[0] + n * math.pi / 2) for n in range(5)]
        d = [f[0], f[1] * t1, f[2] * t1 ** 2 + f[1] * t2,
             f[3] * t1 ** 3 + 3 * f[2] * t1 * t2 + f[1] * t3,
             f[4] * t1 ** 4 + 6 * f[3] * t1 ** 2 * t2 + f[2] * (3 * t2 ** 2 + 4 * t1 * t3) + f[1] * t4]
        for name, x in zip(["x_d", "v_d", "a_d", "jerk_d", "snap_d"], d):
            out[f"{name}[{i + 1}]"] = x + (center[i] if name == "x_d" else 0.0)
    out["x_d[3]"] = center[2]
    if not derivatives:
        for i in (1, 2):
            out[f"jerk_d[{i}]"] = out[f"snap_d[{i}]"] = 0.0
    return out


SCENARIOS = {
    "track": dict(duration=60.0, controller=dict(reference=1), inputs=dict(z_d=0.6), plant={}),
    "stabilise-geometric": dict(duration=15.0, controller=dict(reference=2, controller=0), inputs=dict(z_d=0.0),
                                plant=dict(phi0=math.pi / 6, theta0=-math.pi / 6, psi0=math.pi / 6)),
    "stabilise-lmi": dict(duration=15.0, controller=dict(reference=2, controller=1), inputs=dict(z_d=0.0),
                          plant=dict(phi0=math.pi / 6, theta0=-math.pi / 6, psi0=math.pi / 6)),
    "hover-drift": dict(duration=12.0, controller=dict(reference=2), inputs=dict(z_d=0.6),
                        plant=dict(phi0=math.radians(2.0), theta0=math.radians(-1.5))),
    # position control: z_d is not used (the reference's height is the log's z_d)
    "figure-eight": dict(duration=40.0, controller={"reference": 4, "eight_center[3]": 0.6}, inputs={},
                         plant={"xi0[3]": 0.6}, position=True),
    # reference 3: the master sets the flat reference at every communication point
    "position-step": dict(duration=10.0, controller={"reference": 3}, inputs={}, plant={"xi0[3]": 0.6},
                          position=True,
                          inputs_at=lambda t: {"x_d[1]": 1.0 if t >= 2.0 else 0.0, "x_d[2]": 0.0, "x_d[3]": 0.6}),
    # the built-in figure-eight in half the time (eight_period)
    "figure-eight-5s": dict(duration=25.0, controller={"reference": 4, "eight_center[3]": 0.6, "eight_period": 5.0},
                            inputs={}, plant={"xi0[3]": 0.6}, position=True),
    # the same figures sent by the master through reference 3 with every flat derivative
    "figure-eight-master": dict(duration=40.0, controller={"reference": 3}, inputs={}, plant={"xi0[3]": 0.6},
                                position=True, inputs_at=lambda t: figure_eight_flat(t, 10.0)),
    "figure-eight-master-5s": dict(duration=25.0, controller={"reference": 3}, inputs={}, plant={"xi0[3]": 0.6},
                                   position=True, inputs_at=lambda t: figure_eight_flat(t, 5.0)),
    # a hold at 0.6 m pushed sideways by the master through the plant's f_ext input: 4.7 N
    # (a tenth of the weight) along y from t = 5 s (`plant_at(t)`: plant inputs at every step)
    "position-hold-side-force": dict(duration=60.0, controller={"reference": 3}, inputs={}, plant={"xi0[3]": 0.6},
                                     position=True, inputs_at=lambda t: {"x_d[3]": 0.6},
                                     plant_at=lambda t: {"f_ext[2]": 4.7 if t >= 5.0 else 0.0}),
    # a plant 20 % heavier than the controller's model, released in a hover: the hover-thrust
    # estimate takes it; and one 35 % heavier, beyond the thrust cap: a shortfall landing
    "position-hold-heavy": dict(duration=40.0, controller={"reference": 3}, inputs={},
                                plant={"xi0[3]": 0.6, "m": 1.2 * 4.7}, position=True,
                                inputs_at=lambda t: {"x_d[3]": 0.6}),
    "position-hold-overweight": dict(duration=6.0, controller={"reference": 3}, inputs={},
                                     plant={"xi0[3]": 0.6, "m": 1.35 * 4.7, "ground": True}, position=True,
                                     inputs_at=lambda t: {"x_d[3]": 0.6}),
    # and without jerk and snap, as a master that sends no more than the acceleration
    "figure-eight-master-no-jerk": dict(duration=40.0, controller={"reference": 3}, inputs={},
                                        plant={"xi0[3]": 0.6}, position=True,
                                        inputs_at=lambda t: figure_eight_flat(t, 10.0, derivatives=False)),
    "figure-eight-master-5s-no-jerk": dict(duration=25.0, controller={"reference": 3}, inputs={},
                                           plant={"xi0[3]": 0.6}, position=True,
                                           inputs_at=lambda t: figure_eight_flat(t, 5.0, derivatives=False)),
}
GROUPS = {"track": ["track"], "stabilise": ["stabilise-geometric", "stabilise-lmi"],
          "hover-drift": ["hover-drift"], "figure-eight": ["figure-eight", "figure-eight-5s"],
          "position-step": ["position-step"], "master-fed": ["figure-eight-master", "figure-eight-master-5s", "figure-eight-master-no-jerk",
                                                 "figure-eight-master-5s-no-jerk"]}
GROUPS["disturbance"] = ["position-hold-side-force", "position-hold-heavy", "position-hold-overweight"]
GROUPS["all"] = (GROUPS["track"] + GROUPS["stabilise"] + GROUPS["hover-drift"] + GROUPS["figure-eight"]
                 + GROUPS["position-step"] + GROUPS["master-fed"] + GROUPS["disturbance"])

