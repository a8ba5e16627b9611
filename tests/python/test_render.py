"""lightwell.render gives the pixels of `lightwell render`."""

import numpy as np
import pytest

import lightwell


@pytest.fixture(scope="module")
def cornell(data, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cornell")
    scene = data / "cornell-box" / "scene.json"
    cli("solve", scene, "-o", out / "solved")
    return lightwell.solve(scene), out


@pytest.mark.parametrize("final_gather", [False, True])
def test_same_pixels_as_the_command_line(cornell, cli, final_gather):
    sol, out = cornell
    exr = out / f"cli-{final_gather}.exr"
    args = ["render", out / "solved", "--view", "camera", "--spp", "2", "--size", "48", "32", "-o", exr]
    cli(*args, *(["--final-gather"] if final_gather else []))
    reference = lightwell.read_image(exr)
    img = lightwell.render(sol, "camera", spp=2, size=(48, 32), final_gather=final_gather)
    assert isinstance(img, lightwell.Image) and isinstance(img, np.ndarray)
    assert img.shape == (32, 48, 3) and img.dtype == np.float32
    assert img.info["view"] == "camera" and img.info["mode"] == ("final-gather" if final_gather else "interpolated")
    np.testing.assert_array_equal(np.asarray(img), np.asarray(reference))
    # From the solved folder, as `lightwell render OUTDIR` reads it.
    again = lightwell.render(out / "solved", "camera", spp=2, size=(48, 32), final_gather=final_gather)
    np.testing.assert_array_equal(np.asarray(again), np.asarray(reference))
    # The box's light is Mitsuba's unit radiance (about 0.1 cd/m² on its walls).
    assert img.luminance_cd_m2.mean() > 0.01, "the box is lit"


def test_save_round_trips(cornell, tmp_path):
    sol, _ = cornell
    img = lightwell.render(sol, spp=1, size=(16, 16), illuminance=True)
    assert img.illuminance_lx.shape == (16, 16) and img.illuminance_lx.max() > 0
    img.save(tmp_path / "x.exr")
    back = lightwell.read_image(tmp_path / "x.exr")
    np.testing.assert_array_equal(np.asarray(back), np.asarray(img))
    np.testing.assert_array_equal(back.illuminance_lx, img.illuminance_lx)
    assert back.info["view"] == "camera"
    ev = img.save(tmp_path / "x.png")
    # Auto exposure: 1.2 × 2^EV100 cd/m² is white, for a dim box a negative EV100.
    assert -10 < ev < 0 and (tmp_path / "x.png").stat().st_size > 100
    assert img.save(tmp_path / "y.png", exposure=5.0) == 5.0


def test_bad_requests(cornell, tmp_path):
    sol, _ = cornell
    with pytest.raises(RuntimeError, match="no view named 'nope'"):
        lightwell.render(sol, "nope")
    with pytest.raises(ValueError):
        lightwell.render(sol, spp=0)
    with pytest.raises(lightwell.InputError):
        lightwell.render(tmp_path)
