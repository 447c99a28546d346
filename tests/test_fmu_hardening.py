"""FMU hardening through ctypes, as a C master sees the binaries (the fixtures and helpers of
test_fmu_misuse.py): a freed handle stays rejected after free + instantiate reuses its memory,
a freed FMU state stays rejected, and a deserialised state with a huge R entry or a NaN sensor
value is refused with a message. Each passed through on the code before.
"""
import ctypes as C
import struct

from test_fmu_misuse import ERROR, OK, build, plant, reals, vr_of, vrs  # noqa: F401 (fixtures)


def test_stale_instance_handles_stay_rejected(plant):  # noqa: F811
    d = plant.dll
    stale = []
    for _ in range(20):
        c = plant.ready()
        assert d.fmi2DoStep(c, 0.0, 0.01, 1) == OK
        d.fmi2FreeInstance(c)
        stale.append(c)
    live = plant.ready()
    assert live not in stale
    for c in stale:
        assert d.fmi2DoStep(c, 0.0, 0.01, 1) == ERROR
        assert d.fmi2GetReal(c, vrs(0), 1, reals(0.0)) == ERROR
    assert d.fmi2DoStep(live, 0.0, 0.01, 1) == OK
    d.fmi2FreeInstance(live)


def test_stale_fmu_state_handles_stay_rejected(plant):  # noqa: F811
    d = plant.dll
    c = plant.ready()
    freed = []
    for _ in range(20):
        s = C.c_void_p()
        assert d.fmi2GetFMUstate(c, C.byref(s)) == OK
        freed.append(s.value)
        assert d.fmi2FreeFMUstate(c, C.byref(s)) == OK
    s = C.c_void_p()
    assert d.fmi2GetFMUstate(c, C.byref(s)) == OK
    assert s.value not in freed
    for p in freed:
        assert d.fmi2SetFMUstate(c, C.c_void_p(p)) == ERROR
    d.fmi2FreeInstance(c)


def serialised_state(plant):  # noqa: F811
    d = plant.dll
    c = plant.ready()
    f_l = vr_of("BicopterPlant", "f_l")
    d.fmi2SetReal(c, vrs(f_l), 1, reals(20.0))
    assert d.fmi2DoStep(c, 0.0, 0.1, 1) == OK
    s = C.c_void_p()
    assert d.fmi2GetFMUstate(c, C.byref(s)) == OK
    n = C.c_size_t()
    assert d.fmi2SerializedFMUstateSize(c, s, C.byref(n)) == OK
    buf = C.create_string_buffer(n.value)
    assert d.fmi2SerializeFMUstate(c, s, buf, n.value) == OK
    d.fmi2FreeFMUstate(c, C.byref(s))
    d.fmi2FreeInstance(c)
    raw = bytearray(buf.raw)
    glen = struct.unpack_from("<I", raw, 12)[0]
    nvals = int(struct.unpack_from("<d", raw, 16 + glen + 8 * 5)[0])
    return raw, 16 + glen + 8 * (7 + nvals)


def test_deserialised_states_are_validated(plant):  # noqa: F811
    d = plant.dll
    good, data = serialised_state(plant)
    for index, value, needle in [(6, 1e18, "not a rotation"), (30, float("nan"), "not finite"),
                                 (3, float("inf"), "not finite")]:
        bad = bytearray(good)
        struct.pack_into("<d", bad, data + 8 * index, value)
        c = plant.ready()
        s = C.c_void_p()
        assert d.fmi2DeSerializeFMUstate(c, bytes(bad), len(bad), C.byref(s)) == ERROR
        assert needle in plant.last()[2], plant.last()
        d.fmi2FreeInstance(c)
    c = plant.ready()
    s = C.c_void_p()
    assert d.fmi2DeSerializeFMUstate(c, bytes(good), len(good), C.byref(s)) == OK
    assert d.fmi2SetFMUstate(c, s) == OK
    d.fmi2FreeFMUstate(c, C.byref(s))
    d.fmi2FreeInstance(c)
