"""The FMUs' icons: the committed modelDescription/icon/<model>.png, which `cargo xtask dist` packs as
model.png, are what python/sfjrm_cosim/icons.py draws now (to the rounding of antialiased edges), and every FMU in dist/
carries its own."""

import zipfile
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image

from sfjrm_cosim import icons

FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    out = tmp_path_factory.mktemp("icons")
    icons.main([str(out)])
    return out


@pytest.mark.parametrize("model", FMUS)
def test_the_committed_icon_is_what_the_script_draws(model, drawn):
    committed = image.imread(icons.ICON_DIR / f"{model}.png")
    now = image.imread(drawn / f"{model}.png")
    assert committed.shape == now.shape == (128, 128, 4), (committed.shape, now.shape)
    # Within the rounding of the drawing's coordinates, not bit for bit: numpy's sin and cos take a SIMD
    # path chosen per CPU and may differ in the last bit, which can move an antialiased edge pixel by a
    # level or two. A changed drawing moves whole strokes: many pixels, by far more.
    step = np.abs(committed - now).max(axis=-1) * 255
    differing = int(np.count_nonzero(step > 0.5))
    assert step.max() <= 8 and differing <= 0.005 * step.size, (
        f"{differing} pixels of {model}.png differ from what the script draws (by up to {step.max():.0f} levels): "
        "run `.venv/bin/python -m sfjrm_cosim.icons` and commit the result")


@pytest.mark.parametrize("model", FMUS)
def test_the_icon_is_a_drawing_not_a_blank(model, drawn):
    pixels = image.imread(drawn / f"{model}.png")
    ink = np.count_nonzero(pixels[..., :3].mean(axis=-1) < 0.5)
    assert 200 < ink < 0.5 * 128 * 128, ink


@pytest.mark.parametrize("model", FMUS)
def test_each_fmu_packs_its_icon(model, request):
    fmu = Path(request.config.getoption("--dist-dir")).resolve() / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
    with zipfile.ZipFile(fmu) as z:
        assert z.read("model.png") == (icons.ICON_DIR / f"{model}.png").read_bytes()
