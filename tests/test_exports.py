"""The dynamic symbol table of each packaged FMU binary: exactly the 34 functions of the FMI 2.0
co-simulation API and the 10 of model exchange, as global text (T) symbols, and no other function.

`nm -D --defined-only` lists the defined symbols of .dynsym only. For these Rust cdylibs it lists
the 34 fmi2* functions and nothing else: no _init/_fini (they are not exported from .dynsym), no
data, no weak symbols. So nothing is excluded below except symbol types that are not functions
(data D/d, bss B/b, read-only R/r, weak objects V/v), which the brief allows to ignore; a weak or
indirect function (W/w/i) or a local text symbol (t) would count as another function and fail.
"""

import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")

FMI2_CS_FUNCTIONS = frozenset("""
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString
fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString
fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep
fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus
""".split())

FMI2_ME_FUNCTIONS = frozenset("""
fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep
fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetContinuousStates
fmi2GetNominalsOfContinuousStates
""".split())
FMI2_FUNCTIONS = FMI2_CS_FUNCTIONS | FMI2_ME_FUNCTIONS

# nm symbol types that denote code: text (T/t), weak (W/w), indirect function (i).
FUNCTION_TYPES = set("TtWwi")
# Types that are not functions (data, bss, read-only data, weak objects, absolute): ignored.
NON_FUNCTION_TYPES = set("DdBbRrVvAGgSs")


def test_the_lists_have_34_and_10_functions():
    assert len(FMI2_CS_FUNCTIONS) == 34 and len(FMI2_ME_FUNCTIONS) == 10 and len(FMI2_FUNCTIONS) == 44


@pytest.fixture(scope="module")
def nm():
    tool = shutil.which("nm")
    if tool is None:
        pytest.skip("nm (binutils) is not installed")
    return tool


def dynamic_symbols(nm, so):
    out = subprocess.run([nm, "-D", "--defined-only", str(so)], check=True,
                         capture_output=True, text=True).stdout
    symbols = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            _, kind, name = parts
        elif len(parts) == 2:  # absolute/undefined-address entries print no value
            kind, name = parts
        else:
            continue
        symbols.append((kind, name.split("@")[0]))
    return symbols


@pytest.mark.parametrize("model", FMUS)
def test_exports_exactly_the_fmi2_api(model, nm, tmp_path, request):
    fmu = Path(request.config.getoption("--dist-dir")).resolve() / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
    member = f"binaries/linux64/{model}.so"
    with zipfile.ZipFile(fmu) as z:
        z.extract(member, tmp_path)
    symbols = dynamic_symbols(nm, tmp_path / member)
    assert symbols, "nm listed no defined dynamic symbols"

    unknown_types = sorted({k for k, _ in symbols} - FUNCTION_TYPES - NON_FUNCTION_TYPES)
    assert not unknown_types, f"unexpected nm symbol types {unknown_types}: {symbols}"

    functions = {name: kind for kind, name in symbols if kind in FUNCTION_TYPES}
    missing = sorted(FMI2_FUNCTIONS - functions.keys())
    extra = sorted(functions.keys() - FMI2_FUNCTIONS)
    not_text = sorted(n for n in FMI2_FUNCTIONS & functions.keys() if functions[n] != "T")
    assert not missing, f"{model}.so does not export {missing}"
    assert not extra, f"{model}.so exports other functions: {extra}"
    assert not not_text, f"not global text (T) symbols: {[(n, functions[n]) for n in not_text]}"
