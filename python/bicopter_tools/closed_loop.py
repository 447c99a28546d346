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
  figure-eight position control: the controller's built-in figure-eight
               (reference 4: 2 m x 1 m, period 10 s, about (0, 0, 0.6)) from a hover at
               (0, 0, 0.6), the plant's true xi and v fed back, 40 s; and in 5 s
               (eight_period = 5), 25 s
  position-step position control on a reference the master feeds (reference 3, inputs
               x_d, v_d, a_d, psi_ref): a 1 m step in x at t = 2 s from a hover at 0.6 m, 10 s
  master-fed   the same figure-eights sent by this master through reference 3 with every
               flat derivative (x_d, v_d, a_d, jerk_d, snap_d), computed here; and
               without jerk and snap (*-no-jerk), to compare
  disturbance  a hold at 0.6 m pushed sideways by 4.7 N from t = 5 s through the plant's
               external-force input f_ext, 60 s
  all          every scenario above

Writes OUT_DIR/<run>.csv (the columns of `bicopter-sim`, with its position columns for the
position scenarios) and PNG figures in OUT_DIR/plots.
A user's own plant FMU works in place of ours (--plant PATH.fmu) if its outputs carry the
controller's input names (R[i,j], Omega[i], z, v_z) and its inputs f_l, f_r, beta_l, beta_r.

Examples:
  .venv/bin/python scripts/closed_loop.py all        (or .venv/bin/bicopter-closed-loop all)
  .venv/bin/python scripts/closed_loop.py track --step 0.001 --out-dir out/fmu-1khz
  .venv/bin/python scripts/closed_loop.py stabilise --plant my_plant.fmu
"""
import argparse
import math
import os
import sys
import time

import numpy as np

from bicopter_tools import ROOT, results
from bicopter_tools.fmu import FmuError, Pair
from bicopter_tools.scenarios import GROUPS, SCENARIOS


HEADER = (["t", "x", "y", "z", "v_x", "v_y", "v_z"] + [f"R[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)]
          + ["Omega[1]", "Omega[2]", "Omega[3]", "phi", "theta", "psi", "phi_d", "theta_d", "psi_d", "z_d",
             "e_R[1]", "e_R[2]", "e_R[3]", "e_Omega[1]", "e_Omega[2]", "e_Omega[3]", "Psi", "att_err",
             "tau[1]", "tau[2]", "tau[3]", "F_z", "f_l", "f_r", "beta_l", "beta_r", "P_l", "P_r",
             "saturated", "faults"])
# after HEADER in a position scenario, as bicopter-sim's POSITION_COLUMNS
POSITION_COLUMNS = ["x_d", "y_d", "e_x[1]", "e_x[2]", "e_x[3]", "int_e_x[1]", "int_e_x[2]", "int_e_x[3]",
                    "force_limit", "hover_ratio"]


def header_for(name):
    """The CSV columns of scenario `name`'s log."""
    return HEADER + (POSITION_COLUMNS if SCENARIOS[name].get("position") else [])


def run(name, controller_path, plant_path, step, duration=None, progress=True, extra_plant=None, extra_ctrl=None,
        on_sample=None):
    """Runs one scenario; returns the log as a list of rows (header_for(name) order).
    `on_sample(t, ctrl, plant)`, if given, sees both FMUs at every logged instant (to read
    more outputs)."""
    sc = SCENARIOS[name]
    t_end = duration if duration is not None else sc["duration"]
    n = int(round(t_end / step))
    position = bool(sc.get("position"))
    need = ["z", "v_z", "R[1,1]", "Omega[1]"] + (["xi[1]", "xi[2]", "xi[3]", "v[1]", "v[2]", "v[3]"] if position else [])
    with Pair.open(controller_path, plant_path, need=need, drive=["f_l", "f_r", "beta_l", "beta_r"]) as fm:
        ctrl, plant = fm.ctrl, fm.plant
        fm.start(t_end, {**sc["plant"], **(extra_plant or {})}, {**sc["controller"], **(extra_ctrl or {})},
                 sc["inputs"])
        log_p = (["xi[1]", "xi[2]", "z", "v[1]", "v[2]", "v_z"] + [f"R[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)]
                 + ["Omega[1]", "Omega[2]", "Omega[3]", "phi", "theta", "psi"])
        log_c = ["phi_d", "theta_d", "psi_d", "e_R[1]", "e_R[2]", "e_R[3]", "e_Omega[1]", "e_Omega[2]", "e_Omega[3]",
                 "Psi", "tau[1]", "tau[2]", "tau[3]", "F_z", "f_l", "f_r", "beta_l", "beta_r", "P_l", "P_r"]
        vr_log_p, vr_log_c = plant.vr(log_p), ctrl.vr(log_c)
        vr_flags = ctrl.vr(["saturation_bits", "faults"])
        if position:
            vr_pos = ctrl.vr(["xi_d[1]", "xi_d[2]", "xi_d[3]", "e_x[1]", "e_x[2]", "e_x[3]",
                              "int_e_x[1]", "int_e_x[2]", "int_e_x[3]", "hover_ratio"])
            vr_limit = ctrl.vr(["force_limit"])
        z_d = sc["inputs"].get("z_d")
        rows = []
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=n, desc=f"{name:>20}", unit="step", leave=False, file=sys.stderr)
        inputs_at, plant_at = sc.get("inputs_at"), sc.get("plant_at")
        for k in range(n + 1):
            t = k * step
            if inputs_at is not None:
                ctrl.set(inputs_at(t))
            _, u = fm.exchange(t)
            ps, cs = plant.fmu.getReal(vr_log_p), ctrl.fmu.getReal(vr_log_c)
            # |log(R_d^T R)| = atan2(sin, cos) with |e_R| = 2 sin(angle), Psi = 2 - 2 cos(angle)
            att = math.atan2(math.sqrt(cs[3] ** 2 + cs[4] ** 2 + cs[5] ** 2) / 2.0, 1.0 - cs[9] / 2.0)
            pos = ctrl.fmu.getReal(vr_pos) if position else None
            rows.append([t] + ps[:21] + cs[:3] + [pos[2] if position else z_d] + cs[3:10] + [att] + cs[10:]
                        + ctrl.fmu.getInteger(vr_flags)
                        + (pos[:2] + pos[3:9] + [ctrl.fmu.getInteger(vr_limit)[0], pos[9]] if position else []))
            if on_sample is not None:
                on_sample(t, ctrl, plant)
            if k == n:
                break
            if plant_at is not None:
                plant.set(plant_at(t))
            fm.step(u, t, step)
            if bar is not None and k % 50 == 0:
                bar.update(min(50, n - k))
        if bar is not None:
            bar.close()
        return rows


def write_csv(path, rows, header=None):
    results.write_csv(path, rows, header or HEADER)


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
        try:
            rows = run(name, args.controller, args.plant, args.step, args.duration, progress=not args.quiet)
        except FmuError as e:
            raise SystemExit(str(e)) from None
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
        from bicopter_tools import plots

        plots.main([args.out_dir, "--out", os.path.join(args.out_dir, "plots")])


if __name__ == "__main__":
    main()
