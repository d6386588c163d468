"""Writes the seed corpora of the fuzz targets (fuzz/corpus/<target>/), from the packed FMUs:

    cargo xtask dist && .venv/bin/python fuzz/seeds.py dist

deserialize_state: the serialized FMU states of the three models, co-simulation and model exchange, in
their states a master reaches (instantiated, initialization mode, step complete, event mode,
continuous-time mode, terminated), each after the selector byte the target reads (bit 0 the plant or the
controller, bit 7 the encoder, bit 1 the interface, bit 2 whether its own instance is initialized, bit 3 whether the target
recomputes the CRC-32). call_sequence: a start, steps
and an FMU-state round trip of each model and interface, through FMI 2.0 and FMI 3.0 (selector bit 3),
in the target's encoding (see the doc comment of fuzz_targets/call_sequence.rs). Existing files are
kept (a file is named by the SHA-1 of its bytes).
"""

import ctypes as C
import hashlib
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "support"))

from fmu_binaries import unzip_all  # noqa: E402
from hostile.common import CS, ME, reals  # noqa: E402
from hostile.fmi2 import Ctx2 as Ctx, c_bool, c_state  # noqa: E402


def write(target, data):
    out = HERE / "corpus" / target
    out.mkdir(parents=True, exist_ok=True)
    (out / hashlib.sha1(data).hexdigest()).write_bytes(data)


def states(ctx, kind):
    """Serialized states of one instance as it goes through its life."""
    L = ctx.lib
    c = ctx.instantiate(kind=kind)
    out = []

    def take():
        s = c_state()
        assert L.fmi2GetFMUstate(c, C.byref(s)) == 0
        size = C.c_size_t()
        assert L.fmi2SerializedFMUstateSize(c, s, C.byref(size)) == 0
        buf = C.create_string_buffer(size.value)
        assert L.fmi2SerializeFMUstate(c, s, buf, size.value) == 0
        L.fmi2FreeFMUstate(c, C.byref(s))
        out.append(buf.raw)

    take()
    assert L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert L.fmi2EnterInitializationMode(c) == 0
    take()
    assert L.fmi2ExitInitializationMode(c) in (0, 1)
    take()
    if kind == CS:
        assert L.fmi2DoStep(c, 0.0, 1e-3, 1) in (0, 1)
    else:
        nx = ctx.md.nx
        assert L.fmi2EnterContinuousTimeMode(c) == 0
        assert L.fmi2SetTime(c, 1e-3) == 0
        assert L.fmi2SetContinuousStates(c, reals(*[0.05] * nx), nx) == 0
        assert L.fmi2CompletedIntegratorStep(c, 1, C.byref(c_bool()), C.byref(c_bool())) == 0
    take()
    assert L.fmi2Terminate(c) == 0
    take()
    L.fmi2FreeInstance(c)
    return out


def main(dist):
    with tempfile.TemporaryDirectory() as tmp:
        for model_bit, unzipped in zip((0, 1, 0x80), unzip_all(Path(dist), Path(tmp))):
            ctx = Ctx(unzipped.dir)
            for kind in (CS, ME):
                for k, blob in enumerate(states(ctx, kind)):
                    init = 4 if k % 2 else 0
                    for crc in (0, 8):  # bit 3: the target recomputes the CRC-32 (here the same)
                        write("deserialize_state", bytes([model_bit | (2 if kind == ME else 0) | init | crc]) + blob)
            nx = ctx.md.nx
            start = [0, 0, 0, 0, 1, 2]            # setup (0, no stop time), enter, exit initialization
            round_trip = [12, 0, 15, 0, 0, 16, 0, 0, 0, 0, 13, 0]  # get, serialize, deserialize, set
            cs = start + [11, 0, 0, 0] * 3 + round_trip + [11, 0, 0, 0, 3]
            me = start + [19, 21, 1, 22, 0, *[1, 140] * nx, 0, 23, 0, 0, 24, 0, 0, 20, 0, 0,
                          17, 18, 0, 19] + round_trip + [21, 2, 20, 0, 0, 3]
            write("call_sequence", bytes([model_bit]) + bytes(cs))
            write("call_sequence", bytes([model_bit | 2]) + bytes(me))
            write("call_sequence", bytes([model_bit | 2 | 4]) + bytes(me))
            # FMI 3.0 (bit 3): fmi3EnterInitializationMode takes the experiment (op 0), a step reads
            # one more byte (its NULL outputs), fmi3UpdateDiscreteStates six (its six outputs)
            start3 = [0, 0, 0, 0, 2]
            step3 = [11, 0, 0, 0, 0]
            cs3 = start3 + step3 * 3 + round_trip + step3 + [3]
            me3 = start3 + [19, 21, 1, 22, 0, *[1, 140] * nx, 0, 23, 0, 0, 24, 0, 0, 20, 0, 0,
                            17, 18, 0, 0, 0, 0, 0, 0, 19] + round_trip + [21, 2, 20, 0, 0, 3]
            write("call_sequence", bytes([model_bit | 8]) + bytes(cs3))
            write("call_sequence", bytes([model_bit | 8 | 4]) + bytes(cs3))
            write("call_sequence", bytes([model_bit | 8 | 2]) + bytes(me3))
            write("call_sequence", bytes([model_bit | 8 | 2 | 4]) + bytes(me3))
    print(f"wrote {HERE / 'corpus'}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "dist")
