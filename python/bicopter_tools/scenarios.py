"""The paper's scenarios for the FMU loop: the one table the closed loop, the campaign engine
and the tests read (the same scenarios as `bicopter-sim`).

Each entry: `duration` (s), the controller's start values (`controller`), its inputs set
once (`inputs`), the plant's start values (`plant`), `position` for the position scenarios
(their logs have the position columns) and `inputs_at(t)` for inputs the master sets at every
communication point.
"""
import math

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
}
GROUPS = {"track": ["track"], "stabilise": ["stabilise-geometric", "stabilise-lmi"],
          "hover-drift": ["hover-drift"], "figure-eight": ["figure-eight"], "position-step": ["position-step"]}
GROUPS["all"] = (GROUPS["track"] + GROUPS["stabilise"] + GROUPS["hover-drift"] + GROUPS["figure-eight"]
                 + GROUPS["position-step"])

