"""`sarpath scene from-octomap`: scenes over real OctoMaps, start and goal
picked in known free space (OctoMap's own geb079.bt, read in place)."""

import numpy as np
import pytest
from typer.testing import CliRunner

from sarpath import _core
from sarpath.cli import app
from sarpath.reference import check_solvable
from sarpath.scenario import SceneError, data_root, load_scene
from sarpath.scenegen.octomap_site import FAR, octomap_site, read_tree
from sarpath.sim import GroundTruth, check_endpoints

from helpers import data_marker

BT = data_root() / "octomap" / "geb079.bt"
pytestmark = data_marker(BT)
#: the corridor and the rooms beside it, above the floor (the flight volume of the built-in fr079),
#: on its 0.05 m grid (on the map's 0.08 m voxels the inflated fire door closes the corridor)
CORRIDOR = ((-6.4, -6.8, 0.4), (27.6, 6.8, 2.0))
runner = CliRunner()


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("octomap") / "geb079.yaml"
    r = runner.invoke(app, ["scene", "from-octomap", str(BT), "--bounds", "-6.4,-6.8,0.4,27.6,6.8,2.0",
                            "--resolution", "0.05", "--seed", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_ends_are_known_free_far_apart_hidden_and_joined(written):
    s = load_scene(written)
    assert s.map.octomap == "data:octomap/geb079.bt" and s.octomap_path() == BT
    assert s.bounds.min == CORRIDOR[0] and s.bounds.max == CORRIDOR[1] and s.grid.resolution == 0.05
    ends = np.array([s.start, s.goal])
    assert (read_tree(BT).getLabels(ends) == 0).all()  # inside free leaves of the tree
    truth = GroundTruth.of(s)
    check_endpoints(truth)  # clear of the occupied leaves by the vehicle radius
    check_solvable(s, truth)  # the same connected free space
    gap = float(np.linalg.norm(ends[1] - ends[0]))
    assert gap >= FAR * float(np.linalg.norm(np.subtract(*CORRIDOR))) * 0.8 and gap > 10
    hit = _core.RayScene(truth.obstacles).cast(ends[:1], (ends[1:] - ends[:1]) / gap, gap)
    assert hit[0] < gap  # the line of sight hits an occupied leaf
    assert s.reference_length > gap and s.sensor.params.mount.spin is not None


def test_the_same_seed_gives_the_same_file(written, tmp_path):
    again = octomap_site(BT, CORRIDOR, seed=1, resolution=0.05).dump(tmp_path / "geb079.yaml")
    assert again.read_bytes() == written.read_bytes()


def test_no_known_free_space_or_no_pair_is_a_clear_error(tmp_path):
    with pytest.raises(SceneError, match=r"geb079.bt within .*: no known free space"):
        octomap_site(BT, ((-8.0, -7.5, 2.7), (-7.0, -7.0, 2.8)))  # a corner outside the building
    with pytest.raises(SceneError, match="found no start and goal in known free space .* out of each other's sight"):
        octomap_site(BT, ((0.0, -0.6, 0.8), (2.0, 0.6, 1.6)))  # a short open stretch of the corridor
    r = runner.invoke(app, ["scene", "from-octomap", str(tmp_path / "none.bt"), "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "OctoMap file not found" in r.output
    r = runner.invoke(app, ["scene", "from-octomap", str(BT), "--bounds", "0,0,0,1,1", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "bounds must be six numbers x0,y0,z0,x1,y1,z1" in " ".join(r.output.split())
    assert not (tmp_path / "x.yaml").exists()
