"""The one FMU wrapper: an FMI 2.0 Co-Simulation FMU driven through fmpy.fmi2.FMU2Slave with
its variables by name (`Fmu`), and two FMUs closed by variable name (`Pair`). The closed
loop, the campaign engine and the benchmarks all use these."""
import hashlib
import math
import os
import shutil
import tempfile


class FmuError(RuntimeError):
    """An FMU that cannot be used as asked (missing, not Co-Simulation, a variable or a
    connection it lacks, a state that became non-finite). The command-line tools print it;
    the campaign engine fails the one run."""


def cached_archives():
    """The FMU archives extracted in this process so far: content hash -> (unzipdir, model
    description)."""
    import fmpy

    return fmpy.__dict__.setdefault("_bicopter_fmus", {})


def _scratch_dir():
    """Where this process extracts FMU archives: a Dask worker's own local directory (which
    the worker removes when it closes, and which `dask worker --local-directory` places),
    else the system temp directory, cleaned at exit."""
    try:
        from distributed import get_worker

        return get_worker().local_directory
    except (ImportError, ValueError):
        import atexit

        import fmpy

        if not fmpy.__dict__.get("_bicopter_cleanup"):
            fmpy.__dict__["_bicopter_cleanup"] = True
            atexit.register(lambda: [shutil.rmtree(os.path.dirname(u), ignore_errors=True)
                                     for u, _ in cached_archives().values()])
        return None


def _extracted(data):
    """The FMU archive `data` (bytes), extracted once per process: (unzipdir, model
    description). The cache lives on the fmpy module, which every Dask worker imports once,
    because the campaign's task functions are shipped by value (their globals are fresh per
    task)."""
    from fmpy import extract, read_model_description

    cache = cached_archives()
    key = hashlib.sha256(data).hexdigest()
    if key not in cache:
        d = tempfile.mkdtemp(prefix=f"bicopter-fmu-{key[:12]}-", dir=_scratch_dir())
        path = os.path.join(d, "model.fmu")
        with open(path, "wb") as f:
            f.write(data)
        md = read_model_description(path)
        cache[key] = (extract(path, unzipdir=os.path.join(d, "x")), md)
    return cache[key]


class Fmu:
    """One instance of a Co-Simulation FMU, from a path (extracted here, removed at `close`)
    or from the archive's bytes (`data`, extracted once per process and kept)."""

    def __init__(self, path=None, name="instance", data=None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.path = path or "<FMU bytes>"
        self.owned_dir = None
        if data is not None:
            self.unzipdir, self.md = _extracted(data)
        else:
            if not os.path.isfile(path):
                raise FmuError(f"{path}: no such FMU (build ours with scripts/build_fmus.sh)")
            self.md = read_model_description(path)
            self.unzipdir = self.owned_dir = extract(path)
        try:
            if self.md.coSimulation is None:
                raise FmuError(f"{self.path}: not a Co-Simulation FMU")
            self.vars = {v.name: v for v in self.md.modelVariables}
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            self.fmu.instantiate()
        except BaseException:
            if self.owned_dir is not None:
                shutil.rmtree(self.owned_dir, ignore_errors=True)
            raise
        self.live = True

    def names(self, causality, types=None):
        """The variables of a causality, in model order (of the given types only, if set)."""
        return [v.name for v in self.md.modelVariables
                if v.causality == causality and (types is None or v.type in types)]

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, values):
        """Sets variables of any type from a dict name -> value."""
        groups = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
        for n, x in values.items():
            if n not in self.vars:
                raise FmuError(f"{self.path}: has no variable `{n}`")
            v = self.vars[n]
            groups[v.type][0].append(v.valueReference)
            groups[v.type][1].append(x)
        if groups["Real"][0]:
            self.fmu.setReal(groups["Real"][0], [float(x) for x in groups["Real"][1]])
        if groups["Integer"][0]:
            self.fmu.setInteger(groups["Integer"][0], [int(x) for x in groups["Integer"][1]])
        if groups["Boolean"][0]:
            self.fmu.setBoolean(groups["Boolean"][0], [bool(x) for x in groups["Boolean"][1]])

    def start(self, t0, t1, params):
        """setupExperiment, the start values, and initialisation."""
        self.fmu.setupExperiment(startTime=t0, stopTime=t1)
        self.set(params)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        if not self.live:
            return
        self.live = False
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - already in error; the original error is what matters
            pass
        self.fmu.freeInstance()
        if self.owned_dir is not None:
            shutil.rmtree(self.owned_dir, ignore_errors=True)


class Pair:
    """A controller and a plant FMU connected by variable name and type: every controller
    input named like a plant output is fed from it (Reals each step, Integers and Booleans
    alongside), every plant input named like a controller output is fed from that. A context
    manager that frees both. `need` names the plant outputs the controller must get and
    `drive` the plant inputs it must set; `discrete = False` exchanges the Reals only."""

    def __init__(self, ctrl, plant, need=(), drive=(), discrete=True):
        self.ctrl, self.plant = ctrl, plant
        c_in, p_out = ctrl.names("input"), plant.names("output")
        c_out, p_in = ctrl.names("output"), plant.names("input")

        def typed(names, ty):
            return [x for x in names if ctrl.vars[x].type == ty and plant.vars[x].type == ty]

        linked = [x for x in c_in if x in p_out]
        self.to_ctrl = typed(linked, "Real")
        to_ctrl_int, to_ctrl_bool = (typed(linked, "Integer"), typed(linked, "Boolean")) if discrete else ([], [])
        self.to_plant = typed([x for x in p_in if x in c_out], "Real")
        for n in drive:
            if n not in self.to_plant:
                raise FmuError(f"{plant.path}: plant has no input `{n}` (rebuild with scripts/build_fmus.sh?)")
        for n in need:
            if n not in self.to_ctrl:
                raise FmuError(f"{plant.path}: plant has no output `{n}` for the controller "
                                 "(rebuild with scripts/build_fmus.sh?)")
        self.vr_p_out, self.vr_c_in = plant.vr(self.to_ctrl), ctrl.vr(self.to_ctrl)
        self.vr_p_int, self.vr_c_int = plant.vr(to_ctrl_int), ctrl.vr(to_ctrl_int)
        self.vr_p_bool, self.vr_c_bool = plant.vr(to_ctrl_bool), ctrl.vr(to_ctrl_bool)
        self.vr_c_out, self.vr_p_in = ctrl.vr(self.to_plant), plant.vr(self.to_plant)

    @classmethod
    def open(cls, controller, plant, need=(), drive=(), discrete=True):
        """Instantiates both from paths or archive bytes; frees what was made on an error."""
        def make(src, name):
            return Fmu(data=src, name=name) if isinstance(src, (bytes, bytearray)) else Fmu(src, name)

        c = make(controller, "controller")
        p = None
        try:
            p = make(plant, "plant")
            return cls(c, p, need, drive, discrete)
        except BaseException:
            c.close()
            if p is not None:
                p.close()
            raise

    def start(self, t1, plant_set, ctrl_set, inputs=None):
        """Initialises the plant, then the controller, then sets the controller's inputs."""
        self.plant.start(0.0, t1, plant_set)
        self.ctrl.start(0.0, t1, ctrl_set)
        if inputs:
            self.ctrl.set(inputs)

    def exchange(self, t):
        """The plant's outputs at `t` (Reals checked finite) into the controller; returns the
        plant's Real outputs and the controller's outputs for the plant."""
        y = self.plant.fmu.getReal(self.vr_p_out)
        if not all(math.isfinite(v) for v in y):
            raise FmuError(f"plant state became non-finite at t = {t} s")
        self.ctrl.fmu.setReal(self.vr_c_in, y)
        if self.vr_c_int:
            self.ctrl.fmu.setInteger(self.vr_c_int, self.plant.fmu.getInteger(self.vr_p_int))
        if self.vr_c_bool:
            self.ctrl.fmu.setBoolean(self.vr_c_bool, self.plant.fmu.getBoolean(self.vr_p_bool))
        return y, self.ctrl.fmu.getReal(self.vr_c_out)

    def step(self, u, t, h):
        """The controller's outputs `u` into the plant, then both FMUs step from `t` by `h`."""
        self.plant.fmu.setReal(self.vr_p_in, u)
        self.ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        self.plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.ctrl.close()
        self.plant.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
