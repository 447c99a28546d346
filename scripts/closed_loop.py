#!/usr/bin/env python3
"""Closed loop of the BicopterController FMU and a plant FMU from FMPy (fmpy.fmi2.FMU2Slave).

The two FMUs are connected by variable name: every controller input named like a plant
output is fed from it, and every plant input named like a controller output is fed from
that. Each communication step runs the natural master loop: read the plant, set the
controller, read the controller, set the plant, step both. The controller's outputs are
direct feedthrough, so this adds no delay.

Scenarios (the paper's, as in `bicopter-sim`):
  track        fig. 4: attitude tracking of eq. (36), altitude 0 -> 0.6 m, 60 s
  stabilise    figs. 5-7: geometric and LMI laws from (pi/6, -pi/6, pi/6), 15 s each
  hover-drift  figs. 11-12: take-off to 0.6 m holding R_d = I from a 2 deg tilt, 12 s
  figure-eight position control (issue 10): the controller's built-in figure-eight
               (reference 4: 2 m x 1 m, period 10 s, about (0, 0, 0.6)) from a hover at
               (0, 0, 0.6), the plant's true xi and v fed back, 40 s
  position-step position control on a reference the master feeds (reference 3, inputs
               x_d, v_d, a_d, psi_ref): a 1 m step in x at t = 2 s from a hover at 0.6 m, 10 s
  all          every scenario above

Writes OUT_DIR/<run>.csv (the columns of `bicopter-sim`, with its position columns for the
position scenarios) and PNG figures in OUT_DIR/plots.
A user's own plant FMU works in place of ours (--plant PATH.fmu) if its outputs carry the
controller's input names (R[i,j], Omega[i], z, v_z) and its inputs f_l, f_r, beta_l, beta_r.

Examples:
  .venv/bin/python scripts/closed_loop.py all
  .venv/bin/python scripts/closed_loop.py track --step 0.001 --out-dir out/fmu-1khz
  .venv/bin/python scripts/closed_loop.py stabilise --plant my_plant.fmu
"""
import argparse
import csv
import math
import os
import shutil
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)


class Fmu:
    """One FMU instance driven through fmpy.fmi2.FMU2Slave, with variables by name."""

    def __init__(self, path, name):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        if not os.path.isfile(path):
            raise SystemExit(f"{path}: no such FMU (build ours with scripts/build_fmus.sh)")
        self.md = read_model_description(path)
        if self.md.coSimulation is None:
            raise SystemExit(f"{path}: not a Co-Simulation FMU")
        self.unzipdir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.path = path

    def names(self, causality):
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, values):
        """Set variables of any type from a dict name -> value."""
        groups = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
        for n, x in values.items():
            if n not in self.vars:
                raise SystemExit(f"{self.path}: has no variable `{n}`")
            v = self.vars[n]
            groups[v.type][0].append(v.valueReference)
            groups[v.type][1].append(x)
        if groups["Real"][0]:
            self.fmu.setReal(*groups["Real"])
        if groups["Integer"][0]:
            self.fmu.setInteger(groups["Integer"][0], [int(x) for x in groups["Integer"][1]])
        if groups["Boolean"][0]:
            self.fmu.setBoolean(groups["Boolean"][0], [bool(x) for x in groups["Boolean"][1]])

    def start(self, t0, t1, params):
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=t0, stopTime=t1)
        self.set(params)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - already in error; the original error is what matters
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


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

HEADER = (["t", "x", "y", "z", "v_x", "v_y", "v_z"] + [f"R[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)]
          + ["Omega[1]", "Omega[2]", "Omega[3]", "phi", "theta", "psi", "phi_d", "theta_d", "psi_d", "z_d",
             "e_R[1]", "e_R[2]", "e_R[3]", "e_Omega[1]", "e_Omega[2]", "e_Omega[3]", "Psi", "att_err",
             "tau[1]", "tau[2]", "tau[3]", "F_z", "f_l", "f_r", "beta_l", "beta_r", "P_l", "P_r",
             "saturated", "faults"])
# after HEADER in a position scenario, as bicopter-sim's POSITION_COLUMNS
POSITION_COLUMNS = ["x_d", "y_d", "e_x[1]", "e_x[2]", "e_x[3]", "int_e_x[1]", "int_e_x[2]", "int_e_x[3]",
                    "force_limit"]


def header_for(name):
    """The CSV columns of scenario `name`'s log."""
    return HEADER + (POSITION_COLUMNS if SCENARIOS[name].get("position") else [])


def run(name, controller_path, plant_path, step, duration=None, progress=True, extra_plant=None, extra_ctrl=None):
    """Runs one scenario; returns the log as a list of rows (header_for(name) order)."""
    sc = SCENARIOS[name]
    t_end = duration if duration is not None else sc["duration"]
    n = int(round(t_end / step))
    ctrl, plant = Fmu(controller_path, "controller"), Fmu(plant_path, "plant")
    try:
        p_out, c_in = plant.names("output"), ctrl.names("input")
        c_out, p_in = ctrl.names("output"), plant.names("input")
        # connected by name and type: Reals every step, Integers and Booleans (the flow
        # module's quality and validity) alongside
        def typed(names, ty):
            return [x for x in names if ctrl.vars[x].type == ty and plant.vars[x].type == ty]
        linked = [x for x in c_in if x in p_out]
        to_ctrl = typed(linked, "Real")
        to_ctrl_int, to_ctrl_bool = typed(linked, "Integer"), typed(linked, "Boolean")
        to_plant = typed([x for x in p_in if x in c_out], "Real")
        for needed in ["f_l", "f_r", "beta_l", "beta_r"]:
            if needed not in to_plant:
                raise SystemExit(f"{plant_path}: plant has no input `{needed}`")
        for needed in ["z", "v_z", "R[1,1]", "Omega[1]"]:
            if needed not in to_ctrl:
                raise SystemExit(f"{plant_path}: plant has no output `{needed}` for the controller")
        plant.start(0.0, t_end, {**sc["plant"], **(extra_plant or {})})
        ctrl.start(0.0, t_end, {**sc["controller"], **(extra_ctrl or {})})
        ctrl.set(sc["inputs"])
        vr_p_out, vr_c_in = plant.vr(to_ctrl), ctrl.vr(to_ctrl)
        vr_p_int, vr_c_int = plant.vr(to_ctrl_int), ctrl.vr(to_ctrl_int)
        vr_p_bool, vr_c_bool = plant.vr(to_ctrl_bool), ctrl.vr(to_ctrl_bool)
        vr_c_out, vr_p_in = ctrl.vr(to_plant), plant.vr(to_plant)
        log_p = (["xi[1]", "xi[2]", "z", "v[1]", "v[2]", "v_z"] + [f"R[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)]
                 + ["Omega[1]", "Omega[2]", "Omega[3]", "phi", "theta", "psi"])
        log_c = ["phi_d", "theta_d", "psi_d", "e_R[1]", "e_R[2]", "e_R[3]", "e_Omega[1]", "e_Omega[2]", "e_Omega[3]",
                 "Psi", "tau[1]", "tau[2]", "tau[3]", "F_z", "f_l", "f_r", "beta_l", "beta_r", "P_l", "P_r"]
        vr_log_p, vr_log_c = plant.vr(log_p), ctrl.vr(log_c)
        vr_sat, vr_faults = ctrl.vr(["saturation_bits"]), ctrl.vr(["faults"])
        position = bool(sc.get("position"))
        if position:
            for needed in ["xi[1]", "xi[2]", "xi[3]", "v[1]", "v[2]", "v[3]"]:
                if needed not in to_ctrl:
                    raise SystemExit(f"{plant_path}: plant has no output `{needed}` for position control")
            vr_pos = ctrl.vr(["xi_d[1]", "xi_d[2]", "xi_d[3]", "e_x[1]", "e_x[2]", "e_x[3]",
                              "int_e_x[1]", "int_e_x[2]", "int_e_x[3]"])
            vr_limit = ctrl.vr(["force_limit"])
        z_d = sc["inputs"].get("z_d")
        rows = []
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=n, desc=f"{name:>20}", unit="step", leave=False, file=sys.stderr)
        inputs_at = sc.get("inputs_at")
        for k in range(n + 1):
            t = k * step
            if inputs_at is not None:
                ctrl.set(inputs_at(t))
            ctrl.fmu.setReal(vr_c_in, plant.fmu.getReal(vr_p_out))
            if vr_c_int:
                ctrl.fmu.setInteger(vr_c_int, plant.fmu.getInteger(vr_p_int))
            if vr_c_bool:
                ctrl.fmu.setBoolean(vr_c_bool, plant.fmu.getBoolean(vr_p_bool))
            u = ctrl.fmu.getReal(vr_c_out)
            ps, cs = plant.fmu.getReal(vr_log_p), ctrl.fmu.getReal(vr_log_c)
            # |log(R_d^T R)| = atan2(sin, cos) with |e_R| = 2 sin(angle), Psi = 2 - 2 cos(angle)
            att = math.atan2(math.sqrt(cs[3] ** 2 + cs[4] ** 2 + cs[5] ** 2) / 2.0, 1.0 - cs[9] / 2.0)
            pos = ctrl.fmu.getReal(vr_pos) if position else None
            rows.append([t] + ps[:21] + cs[:3] + [pos[2] if position else z_d] + cs[3:10] + [att] + cs[10:]
                        + [ctrl.fmu.getInteger(vr_sat)[0], ctrl.fmu.getInteger(vr_faults)[0]]
                        + (pos[:2] + pos[3:] + [ctrl.fmu.getInteger(vr_limit)[0]] if position else []))
            if k == n:
                break
            plant.fmu.setReal(vr_p_in, u)
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            if bar is not None and k % 50 == 0:
                bar.update(min(50, n - k))
        if bar is not None:
            bar.close()
        return rows
    finally:
        ctrl.close()
        plant.close()


def write_csv(path, rows, header=None):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header or HEADER)
        for r in rows:
            w.writerow([repr(float(x)) if isinstance(x, float) else x for x in r])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", choices=sorted(GROUPS), help="what to run")
    ap.add_argument("--controller", default=os.path.join(ROOT, "dist", "BicopterController.fmu"), help="controller FMU")
    ap.add_argument("--plant", default=os.path.join(ROOT, "dist", "BicopterPlant.fmu"), help="plant FMU (ours or yours)")
    ap.add_argument("--step", type=float, default=0.02, help="communication step in s (default 0.02 = the 50 Hz control period)")
    ap.add_argument("--duration", type=float, help="override the scenario's duration (s)")
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "out", "fmu"), help="where the CSV logs and plots go")
    ap.add_argument("--no-plots", action="store_true", help="write the CSV logs only")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if not (args.step > 0 and math.isfinite(args.step)):
        ap.error(f"--step must be positive, got {args.step}")
    os.makedirs(args.out_dir, exist_ok=True)
    for name in GROUPS[args.scenario]:
        t0 = time.perf_counter()
        rows = run(name, args.controller, args.plant, args.step, args.duration, progress=not args.quiet)
        path = os.path.join(args.out_dir, f"{name}.csv")
        write_csv(path, rows, header_for(name))
        last = rows[-1]
        extra = ""
        if SCENARIOS[name].get("position"):
            e = np.array(rows, dtype=float)[:, len(HEADER) + 2:len(HEADER) + 5]
            extra = f" | RMS |e_x| {math.sqrt(np.mean(np.sum(e * e, axis=1))):.3e} m"
        print(f"{name:<20} {len(rows)} samples in {time.perf_counter() - t0:6.2f} s | final attitude error "
              f"{last[HEADER.index('att_err')]:.2e} rad | z - z_d {last[3] - last[HEADER.index('z_d')]:+.2e} m{extra}"
              f" -> {path}")
    if not args.no_plots:
        import plots

        plots.main([args.out_dir, "--out", os.path.join(args.out_dir, "plots")])


if __name__ == "__main__":
    main()
