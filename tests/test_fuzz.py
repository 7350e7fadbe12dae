"""Fuzzed scene files never crash, hang or abort: 500 mutations of the
built-in scenes drawn by hypothesis, each loaded and flown in a child
process with time and memory limits (`tests/fuzz_scenes.py`; `make fuzz`
runs 10,000)."""

from __future__ import annotations

import random
from concurrent.futures import ThreadPoolExecutor

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_scenes import Server, make_case

pytestmark = pytest.mark.slow

#: 10 examples of 50 cases: 500 cases, two fork servers at a time
BATCH = 50


@pytest.fixture(scope="module")
def servers():
    pair = [Server(), Server()]
    yield pair
    for s in pair:
        s.close()


@settings(max_examples=10, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(seeds=st.lists(st.integers(0, 2**63), min_size=BATCH, max_size=BATCH, unique=True))
def test_no_scene_file_crashes_hangs_or_aborts(servers, seeds, tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    cases = [make_case(random.Random(s), root) for s in seeds]
    n = len(servers)
    with ThreadPoolExecutor(n) as pool:  # each server runs its share of the cases, one at a time
        shares = list(pool.map(lambda k: [servers[k].run(c) for c in cases[k::n]], range(n)))
    answers = [shares[i % n][i // n] for i in range(len(cases))]
    bad = [(c, a) for c, a in zip(cases, answers) if a["outcome"] not in ("flew", "refused")]
    assert not bad, "\n\n".join(f"{a['outcome']}: {c.scene} {c.planner} {c.map_mode}\n{a['detail']}\n{c.text[:400]}"
                                for c, a in bad[:3])


def test_the_fuzzer_reports_what_it_finds(servers, tmp_path):
    """The child classifies: a clean refusal, a flight, and a crash."""
    from fuzz_scenes import Case

    from sarpath.scenario import builtin_dir

    def case(text, name):
        (tmp_path / name).mkdir()
        (tmp_path / name / "meshes").symlink_to(builtin_dir() / "meshes")
        c = Case("demo", text, "prm", "ground_truth", str(tmp_path / name))
        c.file.write_text(text)
        return c

    demo = (builtin_dir() / "demo.yaml").read_text()
    assert servers[0].run(case(demo, "ok"))["outcome"] == "flew"
    assert servers[0].run(case(demo.replace("radius: 0.5", "radius: -3"), "neg"))["outcome"] == "refused"
    # a refusal that names none of the fields the case mutated is vague
    named = Case("demo", demo.replace("radius: 0.5", "radius: -3"), "gprm_route", "ground_truth",
                 str(tmp_path / "neg"), ("radius",))
    unnamed = Case("demo", named.text, "gprm_route", "ground_truth", str(tmp_path / "neg"), ("goal_tolerance",))
    assert [servers[0].run(c)["outcome"] for c in (named, unnamed)] == ["refused", "vague"]
    assert servers[0].run(case("bounds: !!python/name:os.system", "tag"))["outcome"] == "refused"
