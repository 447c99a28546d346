"""The two FMUs under two masters besides our own FMPy loop (scripts/closed_loop.py):

- the Open Simulation Platform's libcosim (PyPI `libcosimpy`), fixed-step algorithm;
- `fmu-manipulation-toolbox`'s `fmucontainer` (default, parallel scheduling), the container
  simulated by `fmpy.simulate_fmu`.

Both connect the FMUs by name (plant outputs R[i,j], Omega[i], z, v_z, ... to the controller's
inputs of the same names, the controller's f_l, f_r, beta_l, beta_r to the plant) and step them
in parallel (Jacobi): in step k the plant holds the command the controller output at the end of
step k-1, i.e. the command computed from the plant's outputs at t_{k-1}. In the first step it
holds the command computed in Initialization Mode from the initial outputs, which is why the plant
must report its initial attitude there. Our master is sequential (plant -> controller -> plant in
the same communication point) and has no delay.

So each third-party master must equal, to rounding, our FMPy loop with a one-step delay on the
controller -> plant path (the first step using the initial command), and differ from the undelayed
loop by no more than the effect of that one-step delay, which is measured here (printed with -s) and
stated in NOTES-hardening.md: for the stabilisation from (pi/6, -pi/6, pi/6) at 50 Hz, 0.040 rad
in roll, 0.043 rad in pitch, 0.036 rad in yaw, 0.019 m in altitude over the first 4 s.
"""
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from bicopter_tools import closed_loop as cl
from bicopter_tools.fmu import Fmu

STEP = 0.02
DURATION = 4.0
COLS = ["phi", "theta", "psi", "z"]
SCENARIOS = ["stabilise-geometric", "hover-drift"]


@pytest.fixture(scope="module")
def pair(fmus):
    return fmus["controller"], fmus["plant"]


def ours(name, ctrl_path, plant_path):
    """Our FMPy master: rows of t and COLS."""
    rows = cl.run(name, ctrl_path, plant_path, STEP, duration=DURATION, progress=False)
    idx = [cl.HEADER.index(c) for c in COLS]
    return np.array([[r[0]] + [r[i] for i in idx] for r in rows], dtype=float)


def ours_delayed(name, ctrl_path, plant_path):
    """Our FMPy master with a one-communication-step delay on the controller -> plant path:
    in step k the plant holds u_{k-1}; in step 0, u_0 (the command of the initial outputs)."""
    sc = cl.SCENARIOS[name]
    ctrl, plant = Fmu(ctrl_path, "controller"), Fmu(plant_path, "plant")
    try:
        linked = [x for x in ctrl.names("input") if x in plant.names("output")]
        # by name and type: the Reals, and the flow module's Integer quality and Boolean flag
        to_ctrl = [x for x in linked if ctrl.vars[x].type == "Real"]
        ints = [x for x in linked if ctrl.vars[x].type == "Integer"]
        bools = [x for x in linked if ctrl.vars[x].type == "Boolean"]
        to_plant = [x for x in plant.names("input") if x in ctrl.names("output")]
        plant.start(0.0, DURATION, sc["plant"])
        ctrl.start(0.0, DURATION, sc["controller"])
        ctrl.set(sc["inputs"])
        vr_po, vr_ci = plant.vr(to_ctrl), ctrl.vr(to_ctrl)
        vr_co, vr_pi = ctrl.vr(to_plant), plant.vr(to_plant)
        vr_log = plant.vr(COLS)
        n = int(round(DURATION / STEP))
        rows, held = [], None
        for k in range(n + 1):
            t = k * STEP
            ctrl.fmu.setReal(vr_ci, plant.fmu.getReal(vr_po))
            ctrl.fmu.setInteger(ctrl.vr(ints), plant.fmu.getInteger(plant.vr(ints)))
            ctrl.fmu.setBoolean(ctrl.vr(bools), plant.fmu.getBoolean(plant.vr(bools)))
            u = ctrl.fmu.getReal(vr_co)
            rows.append([t] + plant.fmu.getReal(vr_log))
            if k == n:
                break
            plant.fmu.setReal(vr_pi, held if held is not None else u)
            held = u
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        return np.array(rows, dtype=float)
    finally:
        ctrl.close()
        plant.close()


def connections(ctrl_path, plant_path):
    """(plant output -> controller input) and (controller output -> plant input), by name."""
    from fmpy import read_model_description
    mc, mp = read_model_description(ctrl_path), read_model_description(plant_path)
    vc = {v.name: v for v in mc.modelVariables}
    vp = {v.name: v for v in mp.modelVariables}
    p2c = [n for n, v in vp.items()
           if v.causality == "output" and n in vc and vc[n].causality == "input" and vc[n].type == v.type]
    c2p = [n for n, v in vc.items() if v.causality == "output" and n in vp and vp[n].causality == "input"]
    assert {"R[1,1]", "Omega[3]", "z", "v_z"} <= set(p2c)
    assert set(c2p) == {"f_l", "f_r", "beta_l", "beta_r"}
    return vc, vp, p2c, c2p


def libcosim(name, ctrl_path, plant_path):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    vc, vp, p2c, c2p = connections(ctrl_path, plant_path)
    sc = cl.SCENARIOS[name]
    ex = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))  # ns
    ic = ex.add_local_slave(CosimLocalSlave(fmu_path=ctrl_path, instance_name="controller"))
    ip = ex.add_local_slave(CosimLocalSlave(fmu_path=plant_path, instance_name="plant"))
    # Reals only: these scenarios do not read the flow module's Integer quality and Boolean
    # flag, and libcosimpy's connect_integer_variables fails (AttributeError on its
    # private binding in the pinned version)
    for n in p2c:
        if vp[n].type == "Real":
            ex.connect_real_variables(ip, vp[n].valueReference, ic, vc[n].valueReference)
    for n in c2p:
        ex.connect_real_variables(ic, vc[n].valueReference, ip, vp[n].valueReference)
    for k, x in sc["plant"].items():
        ex.real_initial_value(ip, vp[k].valueReference, float(x))
    for k, x in sc["controller"].items():
        ex.integer_initial_value(ic, vc[k].valueReference, int(x))
    for k, x in sc["inputs"].items():
        ex.real_initial_value(ic, vc[k].valueReference, float(x))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    vrs = [vp[c].valueReference for c in COLS]
    rows = []
    for k in range(1, int(round(DURATION / STEP)) + 1):
        assert ex.step()
        rows.append([k * STEP] + list(obs.last_real_values(ip, vrs)))
    return np.array(rows, dtype=float)


def container(name, ctrl_path, plant_path, workdir):
    from fmpy import simulate_fmu

    vc, vp, p2c, c2p = connections(ctrl_path, plant_path)
    sc = cl.SCENARIOS[name]
    for p in (ctrl_path, plant_path):
        shutil.copy(p, workdir)
    c, p = os.path.basename(ctrl_path), os.path.basename(plant_path)
    lines = ["rule;from_fmu;from_port;to_fmu;to_port", f"FMU;{c};;;", f"FMU;{p};;;"]
    lines += [f"LINK;{p};{n};{c};{n}" for n in p2c]
    lines += [f"LINK;{c};{n};{p};{n}" for n in c2p]
    lines += [f"START;{p};{k};{float(x)!r};" for k, x in sc["plant"].items()]
    lines += [f"START;{c};{k};{int(x)};" for k, x in sc["controller"].items()]
    lines += [f"START;{c};{k};{float(x)!r};" for k, x in sc["inputs"].items()]
    lines += [f"OUTPUT;{p};{n};;{n}" for n in COLS]
    with open(os.path.join(workdir, "loop.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    exe = os.path.join(os.path.dirname(sys.executable), "fmucontainer")
    subprocess.run([exe, "-container", f"loop.csv:{STEP}", "-fmu-directory", ".", "-no-auto-link",
                    "-no-auto-input", "-no-auto-output"], cwd=workdir, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    res = simulate_fmu(os.path.join(workdir, "loop.fmu"), stop_time=DURATION, step_size=STEP,
                       output_interval=STEP, output=COLS)
    return np.array([[r["time"]] + [r[n] for n in COLS] for r in res], dtype=float)


def compare(label, name, got, ref, delayed):
    """`got` (rows from t = STEP or 0) against our loops; returns the deviations."""
    off = int(round(got[0, 0] / STEP))
    n = min(len(got), len(ref) - off)
    assert n >= int(round(DURATION / STEP)) - 1
    np.testing.assert_allclose(got[:n, 0], ref[off:off + n, 0], atol=1e-9)
    to_delayed = np.abs(got[:n, 1:] - delayed[off:off + n, 1:]).max(axis=0)
    to_ours = np.abs(got[:n, 1:] - ref[off:off + n, 1:]).max(axis=0)
    effect = np.abs(delayed[:, 1:] - ref[:, 1:]).max(axis=0)
    print(f"\n{label} {name}: one-step-delay effect {dict(zip(COLS, effect.round(6)))}; "
          f"{label} - ours {dict(zip(COLS, to_ours.round(6)))}; {label} - ours delayed "
          f"{dict(zip(COLS, to_delayed))}")
    # the master's scheme is exactly a one-step delay on the command ...
    assert to_delayed.max() < 1e-9, (label, name, to_delayed)
    # ... so it agrees with our master within the effect of that delay, and that effect is real
    assert np.all(to_ours <= effect * (1 + 1e-9) + 1e-12), (label, name, to_ours, effect)
    assert effect.max() > 1e-4
    return to_ours, effect


@pytest.mark.parametrize("name", SCENARIOS)
def test_libcosim_closes_the_loop_like_our_master_with_one_step_delay(pair, name):
    pytest.importorskip("libcosimpy")
    ctrl, plant = pair
    ref, delayed = ours(name, ctrl, plant), ours_delayed(name, ctrl, plant)
    got = libcosim(name, ctrl, plant)
    compare("libcosim", name, got, ref, delayed)
    # the first step uses the command of the initial attitude: equal to ours, no delay yet
    np.testing.assert_allclose(got[0, 1:], ref[1, 1:], atol=1e-12)


@pytest.mark.parametrize("name", SCENARIOS)
def test_fmucontainer_closes_the_loop_like_our_master_with_one_step_delay(pair, name, tmp_path):
    ctrl, plant = pair
    ref, delayed = ours(name, ctrl, plant), ours_delayed(name, ctrl, plant)
    got = container(name, ctrl, plant, str(tmp_path))
    compare("fmucontainer", name, got, ref, delayed)
    assert got[0, 1] == pytest.approx(ref[0, 1], abs=1e-15)  # initial roll: phi0 in the output


def test_plant_outputs_in_initialization_mode_follow_phi0(pair):
    """What libcosim reads before the first step (FMPy, Initialization Mode)."""
    _, plant_path = pair
    p = Fmu(plant_path, "p")
    f, vr = p.fmu, {n: v.valueReference for n, v in p.vars.items()}
    try:
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        phi, theta, psi = 0.4, -0.3, 1.1
        f.setReal([vr["phi0"], vr["theta0"], vr["psi0"], vr["xi0[3]"]], [phi, theta, psi, 1.5])
        got = f.getReal([vr[f"R[{i},{j}]"] for i in (1, 2, 3) for j in (1, 2, 3)] + [vr["z"], vr["phi"]])
        cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                                  math.cos(psi), math.sin(psi))
        want = [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
                sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
                -st, ct * sf, ct * cf]
        np.testing.assert_allclose(got[:9], want, atol=1e-15)
        assert got[9] == 1.5 and got[10] == pytest.approx(phi, abs=1e-12)
        f.exitInitializationMode()
        assert f.getReal([vr["R[3,1]"]])[0] == pytest.approx(-st, abs=1e-15)
    finally:
        p.close()


def test_controller_outputs_in_initialization_mode_follow_the_inputs_set(pair):
    """A master reading the controller in Initialization Mode gets the eq. (33) command of
    the inputs set so far, not zeros (libcosim and fmucontainer read outputs there)."""
    ctrl_path, _ = pair
    c = Fmu(ctrl_path, "c")
    f, vr = c.fmu, {n: v.valueReference for n, v in c.vars.items()}
    try:
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setReal([vr["z"], vr["z_d"]], [0.5, 0.6])
        m, g, k_z = 4.7, 9.8, 2.5
        want = m * (g + k_z * 0.1)  # F_z = m (g - k_z e_z), e_z = -0.1, level, at rest
        got = f.getReal([vr["F_z"], vr["f_l"], vr["f_r"]])
        assert got[0] == pytest.approx(want, rel=1e-12)
        assert got[1] == pytest.approx(want / 2, rel=1e-12) and got[2] == pytest.approx(want / 2, rel=1e-12)
        f.exitInitializationMode()
        assert f.getReal([vr["F_z"]])[0] == pytest.approx(want, rel=1e-12)
    finally:
        c.close()
