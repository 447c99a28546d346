"""Misuse of the FMU binaries through ctypes (no FMPy in between): NULL instance and arrays,
unknown value references, wrong GUID, calls in the wrong state, bad step sizes, NaN inputs,
double free, many instances, FMU state save / restore / serialisation. Every case must
return the documented status with a logged message, and the host process survives.
"""
import ctypes as C
import math
import os
import subprocess
import tempfile
import zipfile

import pytest

from bicopter_tools import ROOT
OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

# The logger is variadic in C; it is called with (env, name, status, category, "%s", message).
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)


class Callbacks(C.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", C.c_void_p), ("freeMemory", C.c_void_p),
                ("stepFinished", C.c_void_p), ("componentEnvironment", C.c_void_p)]


@pytest.fixture(scope="module")
def build():
    subprocess.run([os.path.join(ROOT, "scripts", "build_fmus.sh")], cwd=ROOT, check=True,
                   env={**os.environ, "DIST": tempfile.mkdtemp()}, stdout=subprocess.DEVNULL)
    return os.path.join(ROOT, "target", "release")


class Lib:
    def __init__(self, path, guid):
        self.dll = C.CDLL(path)
        self.guid = guid.encode()
        self.messages = []

        def log(env, name, status, category, fmt, msg):
            self.messages.append((status, (category or b"").decode(), (msg or b"").decode()))

        self._logger = LOGGER(log)
        self.callbacks = Callbacks(self._logger, None, None, None, None)
        d = self.dll
        d.fmi2Instantiate.restype = C.c_void_p
        d.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(Callbacks), C.c_int, C.c_int]
        for f in ["fmi2FreeInstance"]:
            getattr(d, f).argtypes = [C.c_void_p]
            getattr(d, f).restype = None
        for f in ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2CancelStep"]:
            getattr(d, f).argtypes = [C.c_void_p]
            getattr(d, f).restype = C.c_int
        d.fmi2SetupExperiment.argtypes = [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]
        d.fmi2DoStep.argtypes = [C.c_void_p, C.c_double, C.c_double, C.c_int]
        for f, t in [("fmi2GetReal", C.c_double), ("fmi2SetReal", C.c_double), ("fmi2GetInteger", C.c_int),
                     ("fmi2SetInteger", C.c_int), ("fmi2GetBoolean", C.c_int), ("fmi2SetBoolean", C.c_int)]:
            getattr(d, f).argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(t)]
        d.fmi2GetRealStatus.argtypes = [C.c_void_p, C.c_int, C.POINTER(C.c_double)]
        d.fmi2GetFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        d.fmi2SetFMUstate.argtypes = [C.c_void_p, C.c_void_p]
        d.fmi2FreeFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        d.fmi2SerializedFMUstateSize.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]
        d.fmi2SerializeFMUstate.argtypes = [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]
        d.fmi2DeSerializeFMUstate.argtypes = [C.c_void_p, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]
        d.fmi2SetDebugLogging.argtypes = [C.c_void_p, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]
        d.fmi2GetVersion.restype = C.c_char_p
        d.fmi2GetTypesPlatform.restype = C.c_char_p

    def instantiate(self, name=b"inst", guid=None, uri=b"file:///tmp/x%20y/resources"):
        return self.dll.fmi2Instantiate(name, 1, guid or self.guid, uri, C.byref(self.callbacks), 0, 1)

    def ready(self):
        c = self.instantiate()
        assert c
        assert self.dll.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
        assert self.dll.fmi2EnterInitializationMode(c) == OK
        assert self.dll.fmi2ExitInitializationMode(c) == OK
        return c

    def last(self):
        return self.messages[-1] if self.messages else (None, "", "")


def guid_of(ident):
    text = open(os.path.join(ROOT, "modelDescription", f"{ident}.xml")).read()
    return text.split('guid="', 1)[1].split('"', 1)[0]


@pytest.fixture(scope="module")
def ctrl(build):
    return Lib(os.path.join(build, "libbicopter_controller_fmu.so"), guid_of("BicopterController"))


@pytest.fixture(scope="module")
def plant(build):
    return Lib(os.path.join(build, "libbicopter_plant_fmu.so"), guid_of("BicopterPlant"))


def vrs(*xs):
    return (C.c_uint * len(xs))(*xs)


def reals(*xs):
    return (C.c_double * len(xs))(*xs)


def vr_of(ident, name):
    text = open(os.path.join(ROOT, "modelDescription", f"{ident}.xml")).read()
    part = text.split(f'name="{name}"', 1)[1]
    return int(part.split('valueReference="', 1)[1].split('"', 1)[0])


def test_static_strings(ctrl):
    assert ctrl.dll.fmi2GetVersion() == b"2.0"
    assert ctrl.dll.fmi2GetTypesPlatform() == b"default"


def test_null_instance_everywhere_returns_error(ctrl):
    d = ctrl.dll
    v = reals(0.0)
    for status in [d.fmi2EnterInitializationMode(None), d.fmi2ExitInitializationMode(None), d.fmi2Terminate(None),
                   d.fmi2Reset(None), d.fmi2DoStep(None, 0.0, 0.02, 1), d.fmi2GetReal(None, vrs(0), 1, v),
                   d.fmi2SetReal(None, vrs(0), 1, v), d.fmi2SetupExperiment(None, 0, 0.0, 0.0, 0, 0.0)]:
        assert status == ERROR
    d.fmi2FreeInstance(None)  # ignored


def test_wrong_guid_and_bad_arguments_at_instantiate(ctrl):
    assert not ctrl.instantiate(guid=b"{00000000-0000-0000-0000-000000000000}")
    assert "Wrong GUID" in ctrl.last()[2]
    assert not ctrl.instantiate(name=b"")
    assert "instance name is empty" in ctrl.last()[2]
    assert not ctrl.dll.fmi2Instantiate(b"x", 0, ctrl.guid, None, C.byref(ctrl.callbacks), 0, 0)
    assert "Co-Simulation only" in ctrl.last()[2]
    assert not ctrl.dll.fmi2Instantiate(b"x", 1, ctrl.guid, None, None, 0, 0)


def test_null_value_arrays_and_unknown_value_references(ctrl):
    c = ctrl.ready()
    d = ctrl.dll
    out = reals(0.0)
    assert d.fmi2GetReal(c, None, 1, out) == ERROR
    assert "NULL" in ctrl.last()[2]
    assert d.fmi2Reset(c) == OK
    assert ctrl.dll.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
    assert d.fmi2EnterInitializationMode(c) == OK and d.fmi2ExitInitializationMode(c) == OK
    assert d.fmi2GetReal(c, vrs(0), 1, None) == ERROR
    d.fmi2Reset(c), d.fmi2EnterInitializationMode(c), d.fmi2ExitInitializationMode(c)
    assert d.fmi2GetReal(c, vrs(999_999), 1, out) == ERROR
    assert "unknown value reference 999999" in ctrl.last()[2]
    d.fmi2Reset(c), d.fmi2EnterInitializationMode(c), d.fmi2ExitInitializationMode(c)
    # a Real read of an Integer variable
    assert d.fmi2GetReal(c, vrs(vr_of("BicopterController", "controller")), 1, out) == ERROR
    assert "Integer variable" in ctrl.last()[2]
    # nvr = 0 is a no-op even with NULL arrays
    d.fmi2Reset(c), d.fmi2EnterInitializationMode(c), d.fmi2ExitInitializationMode(c)
    assert d.fmi2GetReal(c, None, 0, None) == OK
    d.fmi2FreeInstance(c)


def test_calls_in_the_wrong_state(ctrl):
    d = ctrl.dll
    c = ctrl.instantiate()
    assert d.fmi2DoStep(c, 0.0, 0.02, 1) == ERROR
    assert "Illegal call sequence" in ctrl.last()[2]
    assert d.fmi2Reset(c) == OK
    assert d.fmi2ExitInitializationMode(c) == ERROR  # not in initialisation mode
    assert "Illegal call sequence" in ctrl.last()[2]
    d.fmi2Reset(c)
    out = reals(0.0)
    assert d.fmi2GetReal(c, vrs(vr_of("BicopterController", "f_l")), 1, out) == ERROR  # Instantiated
    d.fmi2Reset(c)
    c2 = ctrl.ready()
    # a fixed parameter after initialisation
    assert d.fmi2SetReal(c2, vrs(vr_of("BicopterController", "m")), 1, reals(5.0)) == ERROR
    assert "fixed parameter" in ctrl.last()[2]
    # after an error only reset (or free) helps
    assert d.fmi2DoStep(c2, 0.0, 0.02, 1) == ERROR
    assert d.fmi2Reset(c2) == OK
    d.fmi2FreeInstance(c)
    d.fmi2FreeInstance(c2)


def test_bad_step_sizes_and_time_points(plant):
    d = plant.dll
    for t, h, why in [(0.0, -0.01, "must be positive"), (0.0, float("nan"), "must be positive"),
                      (0.0, float("inf"), "must be positive"), (0.5, 0.01, "does not match")]:
        c = plant.ready()
        assert d.fmi2DoStep(c, t, h, 1) == ERROR, (t, h)
        assert why in plant.last()[2]
        d.fmi2FreeInstance(c)
    # stop time respected
    c = plant.instantiate()
    d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 0.05)
    d.fmi2EnterInitializationMode(c), d.fmi2ExitInitializationMode(c)
    assert d.fmi2DoStep(c, 0.0, 0.04, 1) == OK
    assert d.fmi2DoStep(c, 0.04, 0.04, 1) == ERROR
    assert "stop time" in plant.last()[2]
    d.fmi2FreeInstance(c)


def test_nan_inputs_are_rejected_and_change_nothing(plant):
    d = plant.dll
    c = plant.ready()
    f_l = vr_of("BicopterPlant", "f_l")
    assert d.fmi2SetReal(c, vrs(f_l), 1, reals(10.0)) == OK
    assert d.fmi2SetReal(c, vrs(f_l, f_l + 1), 2, reals(20.0, float("nan"))) == ERROR
    assert "`f_r` = NaN is not finite" in plant.last()[2]
    # the whole call was rejected: f_l still 10, f_r still 0 (values readable in Error)
    out = reals(0.0, 0.0)
    assert d.fmi2GetReal(c, vrs(f_l, f_l + 1), 2, out) == OK
    assert list(out) == [10.0, 0.0]
    d.fmi2FreeInstance(c)
    # and a good input moves the plant as eq. (6) says
    c = plant.ready()
    assert d.fmi2SetReal(c, vrs(f_l, f_l + 1), 2, reals(10.0, 10.0)) == OK
    assert d.fmi2DoStep(c, 0.0, 0.1, 1) == OK
    v = reals(0.0)
    assert d.fmi2GetReal(c, vrs(vr_of("BicopterPlant", "v_z")), 1, v) == OK
    assert abs(v[0] - (20.0 / 4.7 - 9.8) * 0.1) < 1e-12
    d.fmi2FreeInstance(c)


def test_double_free_and_use_after_free_survive(plant):
    d = plant.dll
    c = plant.ready()
    d.fmi2FreeInstance(c)
    d.fmi2FreeInstance(c)  # second free: ignored
    assert d.fmi2DoStep(c, 0.0, 0.01, 1) == ERROR  # stale handle: error, no crash
    assert d.fmi2GetReal(c, vrs(0), 1, reals(0.0)) == ERROR


def test_many_instances_are_independent(plant):
    d = plant.dll
    insts = []
    z0 = vr_of("BicopterPlant", "xi0[3]")
    for k in range(64):
        c = plant.instantiate(name=f"p{k}".encode())
        assert c
        d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
        assert d.fmi2SetReal(c, vrs(z0), 1, reals(float(k))) == OK
        d.fmi2EnterInitializationMode(c), d.fmi2ExitInitializationMode(c)
        insts.append(c)
    for c in insts:
        assert d.fmi2DoStep(c, 0.0, 0.5, 1) == OK
    out = reals(0.0)
    for k, c in enumerate(insts):
        d.fmi2GetReal(c, vrs(vr_of("BicopterPlant", "z")), 1, out)
        assert abs(out[0] - (k - 9.8 * 0.25 / 2)) < 1e-9
        d.fmi2FreeInstance(c)


def test_fmu_state_get_set_and_serialize_round_trip(plant):
    d = plant.dll
    c = plant.ready()
    f_l, z = vr_of("BicopterPlant", "f_l"), vr_of("BicopterPlant", "z")
    d.fmi2SetReal(c, vrs(f_l, f_l + 1, f_l + 2), 3, reals(30.0, 20.0, 0.2))
    assert d.fmi2DoStep(c, 0.0, 0.5, 1) == OK
    state = C.c_void_p()
    assert d.fmi2GetFMUstate(c, C.byref(state)) == OK and state.value
    size = C.c_size_t()
    assert d.fmi2SerializedFMUstateSize(c, state, C.byref(size)) == OK
    buf = C.create_string_buffer(size.value)
    assert d.fmi2SerializeFMUstate(c, state, buf, size.value) == OK
    out = reals(0.0)
    assert d.fmi2DoStep(c, 0.5, 0.5, 1) == OK
    d.fmi2GetReal(c, vrs(z), 1, out)
    z_after = out[0]
    # restore in memory and repeat the step: identical
    assert d.fmi2SetFMUstate(c, state) == OK
    assert d.fmi2DoStep(c, 0.5, 0.5, 1) == OK
    d.fmi2GetReal(c, vrs(z), 1, out)
    assert out[0] == z_after
    # restore from bytes into another instance: identical
    c2 = plant.ready()
    s2 = C.c_void_p()
    assert d.fmi2DeSerializeFMUstate(c2, buf, size.value, C.byref(s2)) == OK
    assert d.fmi2SetFMUstate(c2, s2) == OK
    assert d.fmi2DoStep(c2, 0.5, 0.5, 1) == OK
    d.fmi2GetReal(c2, vrs(z), 1, out)
    assert out[0] == z_after
    # corrupted bytes are rejected by name; freeing twice is an error, not a crash
    bad = C.create_string_buffer(b"garbage" * 4)
    s3 = C.c_void_p()
    assert d.fmi2DeSerializeFMUstate(c2, bad, 28, C.byref(s3)) == ERROR
    assert "bad magic" in plant.last()[2]
    assert d.fmi2FreeFMUstate(c, C.byref(state)) == OK and not state.value
    stale = C.c_void_p(s2.value)
    assert d.fmi2FreeFMUstate(c2, C.byref(s2)) == OK
    assert d.fmi2FreeFMUstate(c2, C.byref(stale)) == ERROR
    d.fmi2FreeInstance(c)
    d.fmi2FreeInstance(c2)


def test_last_successful_time_and_logging_categories(plant):
    d = plant.dll
    c = plant.ready()
    for k in range(3):
        assert d.fmi2DoStep(c, k * 0.1, 0.1, 1) == OK
    t = C.c_double()
    assert d.fmi2GetRealStatus(c, 2, C.byref(t)) == OK
    assert abs(t.value - 0.3) < 1e-15
    cats = (C.c_char_p * 1)(b"logNonsense")
    assert d.fmi2SetDebugLogging(c, 1, 1, cats) == ERROR
    assert "unknown log category" in plant.last()[2]
    d.fmi2Reset(c)
    n = len(plant.messages)
    cats = (C.c_char_p * 1)(b"logCalls")
    assert d.fmi2SetDebugLogging(c, 1, 1, cats) == OK
    d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    assert any(m[1] == "logCalls" and "fmi2SetupExperiment" in m[2] for m in plant.messages[n:])
    d.fmi2FreeInstance(c)


def test_unsupported_functions_are_errors_with_a_reason(ctrl):
    c = ctrl.ready()
    assert ctrl.dll.fmi2CancelStep(c) == ERROR
    assert "not supported" in ctrl.last()[2]
    ctrl.dll.fmi2FreeInstance(c)


def test_invalid_parameters_fail_initialisation_with_the_name(ctrl):
    d = ctrl.dll
    c = ctrl.instantiate()
    d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    assert d.fmi2SetReal(c, vrs(vr_of("BicopterController", "J[2]")), 1, reals(-1.0)) == OK
    assert d.fmi2EnterInitializationMode(c) == OK
    assert d.fmi2ExitInitializationMode(c) == ERROR
    assert "J[2]" in ctrl.last()[2]
    d.fmi2FreeInstance(c)


def test_packaged_binary_is_the_one_tested(build):
    # the .fmu packs exactly the cdylib these tests load
    dist = tempfile.mkdtemp()
    subprocess.run([os.path.join(ROOT, "target", "release", "fmu-pack"), "--out", dist, "--xml-dir",
                    tempfile.mkdtemp()], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    packed = zipfile.ZipFile(os.path.join(dist, "BicopterPlant.fmu")).read("binaries/linux64/BicopterPlant.so")
    assert packed == open(os.path.join(build, "libbicopter_plant_fmu.so"), "rb").read()
    assert math.isfinite(len(packed))
