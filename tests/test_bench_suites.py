"""The campaigns behind `--suite`: what they fly, and reports that say
what the runs say (small real campaigns and hand-made records)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sarpath.bench import Store, expand, run_campaign
from sarpath.bench.report import map_label
from sarpath.bench.audit import LIMITS, audit_specs, write_audit_report
from sarpath.bench.generalization import BUDGETED_BITSTAR, suite_specs, write_generalization_report
from sarpath.bench.record import IterationRow, RunRecord, RunRow
from sarpath.bench.thesis_comparison import SETUPS, SWEEPS, claims, thesis_specs, write_thesis_comparison
from sarpath.planners import ParameterError
from sarpath.scenario.sensors import PRESETS as SENSOR_PRESETS

from helpers import wall_scene


def test_specs_of_several_maps_policies_lasers_and_caps(tmp_path):
    scene = wall_scene().dump(tmp_path / "w.yaml")
    specs = expand([str(scene)], ["prm"], [], [0], ["ground_truth", "sensor"], unknown=["free", "occupied"],
                   sensor="spinning-hokuyo")
    assert [(s.map_mode, s.changes.get("mapping", {}).get("unknown")) for s in specs] == [
        ("ground_truth", None), ("sensor", "free"), ("sensor", "occupied")]
    assert specs[1].changes["sensor"]["mount"]["spin"]["rate_hz"] == 1.0
    assert len({s.key for s in specs}) == 3
    with pytest.raises(ParameterError, match="--unknown must be one of free, occupied"):
        expand([str(scene)], ["prm"], [], [0], "sensor", unknown=["maybe"])
    with pytest.raises(ParameterError, match="--sensor must be one of"):
        expand([str(scene)], ["prm"], [], [0], "sensor", sensor="sonar")
    capped = audit_specs([str(scene)], ["prm"], [0])
    # the true map and the map built in flight, then blind with unknown space occupied by each of three lasers
    assert all(s.limits == LIMITS for s in capped) and len(capped) == 5
    assert [s.changes.get("sensor", {}).get("fov_deg") for s in capped[2:]] == [None, None, 90.0]
    assert capped[0].key != expand([str(scene)], ["prm"], [], [0], "ground_truth")[0].key
    whole = [s for s in audit_specs([str(scene)]) if not s.limits]
    # whole blind flights of the recommended planner, 9 seeds x both policies x the scene's motion and the two
    # timed ones: 60 scenes make 3,240
    assert {s.planner for s in whole} == {"gprm_route"} and len(whole) == 54 and len({s.key for s in whole}) == 54
    assert {s.changes["mapping"]["unknown"] for s in whole} == {"free", "occupied"}
    assert sorted({s.loop.get("motion", "linear") for s in whole}) == ["linear", "smooth", "stop"]


def test_thesis_suite_flies_every_setup_and_sweep():
    specs = thesis_specs([0])
    sensor = [s for s in specs if s.map_mode == "sensor"]
    assert len(sensor) == len(SETUPS) * 9
    faithful = [s for s in sensor if s.params["obstacles"] == "clusters"]
    assert all(s.loop["profile"] == "thesis" and s.changes == {"sensor": {"type": "hokuyo"}} for s in faithful)
    assert all(s.params["cluster_order"] == "leaf" for s in faithful)
    truth = [s for s in specs if s.map_mode == "ground_truth"]
    assert {s.planner for s in truth} == {p for p, _, _ in SWEEPS} and len({s.key for s in specs}) == len(specs)


def test_generalization_report_of_a_small_campaign(tmp_path):
    scenes = [str(wall_scene(name="maze-narrow-s0").dump(tmp_path / "a.yaml")),
              str(wall_scene(name="rooms-s0", goal=[18, 8, 2]).dump(tmp_path / "b.yaml"))]
    specs = suite_specs(scenes, [0, 1], ground_truth=("gprm", "gprm_route"), sensor=())
    with Store(tmp_path / "g.db") as store:
        run_campaign(specs, store)
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()
    assert "| maze | **gprm_route** | 2 | 100 % | 0 |" in text
    assert "success >= 99 % of flights (true map) | 100.0 % of 4 | yes" in text
    assert "## ground_truth map" in text


def test_moving_ai_crops_fly_the_true_map_as_voxels_and_blind_as_solid_cubes(tmp_path):
    from sarpath.scenegen.suite import SUITE, MovingAICrop

    crops = [e for e in SUITE if isinstance(e, MovingAICrop)]
    assert {(e.query, e.map) for e in crops if e.solid} == {(e.query, e.map) for e in crops if not e.solid}
    names = ["movingai-simple-q2", "movingai-simple-q2-solid", "rooms-s0", "mine"]
    files = [str(wall_scene(name=n).dump(tmp_path / f"{n}.yaml")) for n in names]
    specs = suite_specs(files, [0], ground_truth=("gprm",), sensor=("gprm",))
    flown = sorted((Path(s.scene).stem, s.map_mode, s.changes.get("mapping", {}).get("unknown")) for s in specs)
    assert flown == sorted([("movingai-simple-q2", "ground_truth", None),
                            *[("movingai-simple-q2-solid", "sensor", u) for u in ("free", "occupied")],
                            *[(n, m, u) for n in ("rooms-s0", "mine") for m, u in
                              (("ground_truth", None), ("sensor", "free"), ("sensor", "occupied"))]])


def _record(scene, planner, seed, distance, plan_s, iterations=10, success=1, profile="thesis", mode="sensor",
            params=None, changes=None, **fields):
    """A run as a worker would record it, with the `fields` given set besides."""
    run = RunRow(run_key=f"{scene}-{planner}-{seed}-{profile}-{mode}-{json.dumps(params)}", scene=scene,
                 scene_hash="h", planner=planner, config=planner, seed=seed, map_mode=mode,
                 params=json.dumps(params or {"obstacles": "voxels"}), success=success,
                 distance_m=distance, plan_mean_s=plan_s, plan_total_s=plan_s * iterations,
                 iterations=iterations, collisions=0, profile=profile,
                 changes=json.dumps(changes) if changes else None, reason="goal reached",
                 host="test", sarpath_version="test", finished_at="2025-01-01T00:00:00.000000")
    return RunRecord(replace(run, **fields), [])


CAVES = ("cave-s0", "cave-s1", "cave-s2", "cave-small-s0", "cave-large-s0")


def test_ahead_of_the_peers_is_judged_on_the_flights_both_reached(tmp_path):
    blind = {"mapping": {"unknown": "occupied"}}
    with Store(tmp_path / "g.db") as store:
        for seed in range(4):
            # Ours reaches every goal; BIT* only the first, there 2 % longer;
            # RRTConnect every goal, each 5 % shorter than ours.
            store.add(_record("maze-narrow-s0", "gprm_route", seed, 50.0 + seed, 0.01, profile="default", changes=blind))
            store.add(_record("maze-narrow-s0", "ompl:BITstar", seed, 51.0 if seed == 0 else None, 0.1,
                              success=int(seed == 0), profile="default", changes=blind))
            store.add(_record("maze-narrow-s0", "ompl:RRTConnect", seed, (50.0 + seed) / 1.05, 0.1, profile="default",
                              changes=blind))
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()
    line = next(x for x in text.splitlines() if x.startswith("| maze | sensor, unknown occupied | 100 %"))
    cells = [c.strip() for c in line.split("|")[1:-1]]
    # one scene: its four seeds are one unit
    assert cells[3].endswith("(1.050 over 1 scene)") and cells[4].startswith("25 %")
    assert cells[4].endswith("(0.980 over 1 scene)")
    assert cells[5] == "**no**"  # as often as RRTConnect, but longer, and one scene's interval is that scene
    pooled = next(x for x in text.splitlines() if x.startswith("| sensor, unknown occupied | 4/4"))
    assert [c.strip() for c in pooled.split("|")[2:-1]] == ["4/4 vs 4/4; 1.050 [1.050, 1.050] over 1 scene",
                                                            "4/4 vs 1/4; 0.980 [0.980, 0.980] over 1 scene"]


def test_the_timed_peers_decide_ahead_and_the_budgeted_bitstar_is_shown(tmp_path):
    blind = {"mapping": {"unknown": "free"}}
    budgeted = BUDGETED_BITSTAR
    with Store(tmp_path / "g.db") as store:
        for scene in CAVES[:3]:
            for seed in range(3):
                store.add(_record(scene, "gprm_route", seed, 50.0, 0.01, profile="default", changes=blind))
                # Under its clock BIT* flies longer; at its budget it happens to fly shorter.
                store.add(_record(scene, "ompl:BITstar", seed, 52.0, 0.1, profile="default", changes=blind))
                store.add(_record(scene, "ompl:BITstar", seed, 49.0, 0.03, profile="default", changes=blind,
                                  params={"max_checks": 6000}, config=budgeted))
                store.add(_record(scene, "ompl:RRTConnect", seed, 60.0, 0.1, profile="default", changes=blind))
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()
    line = next(x for x in text.splitlines() if x.startswith("| cave | sensor, unknown free | 100 %"))
    cells = [c.strip() for c in line.split("|")[1:-1]]
    assert cells[4].endswith("(0.962 over 3 scenes)") and cells[5].endswith("(1.020 over 3 scenes)")
    assert cells[6] == "yes"
    assert f"against ompl:RRTConnect and ompl:BITstar; {budgeted} is shown beside them" in text
    assert ("| ahead of ompl:RRTConnect and ompl:BITstar on every kind and map: success at least theirs, distance "
            "not behind beyond the scene-level 95 % interval (the rows not ahead are below) | 1 of 1 rows | yes |") in text
    assert "| the same on every kind, its maps pooled (looser than the target) | 1 of 1 kinds | yes |" in text


def test_a_row_behind_beyond_the_scene_level_interval_and_one_that_trails_in_success(tmp_path):
    blind = {"mapping": {"unknown": "free"}}
    with Store(tmp_path / "g.db") as store:
        for seed in range(6):
            # 2 % further on every flight of five caves (equal ratios: an interval no resampling moves).
            for scene in CAVES:
                store.add(_record(scene, "gprm_route", seed, 51.0, 0.01, profile="default", changes=blind))
                store.add(_record(scene, "ompl:RRTConnect", seed, 50.0, 0.1, profile="default", changes=blind))
            store.add(_record("rooms-s0", "gprm_route", seed, 30.0, 0.01, success=int(seed > 0), profile="default",
                              changes=blind))
            store.add(_record("rooms-s0", "ompl:RRTConnect", seed, 40.0, 0.1, profile="default", changes=blind))
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()
    cave = next(x for x in text.splitlines() if x.startswith("| cave | sensor, unknown free | ompl:RRTConnect |"))
    # five scenes, each further: p = 2 / 2^5; the six seeds of a scene do not count as six sites
    assert cave.endswith("| 30/30 vs 30/30 | 1.020 [1.020, 1.020] | 5 of 5 | 0.06 |"), cave
    # Shorter on every pair, but it reached one goal fewer.
    assert "| rooms | sensor, unknown free | ompl:RRTConnect | 5/6 vs 6/6 | 0.750 [0.750, 0.750] | 0 of 1 | 1.00 |" in text


def test_the_suite_flies_bitstar_under_its_clock_and_at_a_budget_of_checks(tmp_path):
    files = [str(wall_scene(name="rooms-s0").dump(tmp_path / "rooms-s0.yaml"))]
    specs = suite_specs(files, [0])
    bitstar = sorted({(s.config, s.map_mode) for s in specs if s.planner == "ompl:BITstar"})
    assert bitstar == [("ompl:BITstar", "ground_truth"), ("ompl:BITstar", "sensor"),
                       ("ompl:BITstar[max_checks=6000,time_limit=60]", "ground_truth"),
                       ("ompl:BITstar[max_checks=6000,time_limit=60]", "sensor")]
    budgeted = next(s for s in specs if s.config.startswith("ompl:BITstar["))
    assert budgeted.params["max_checks"] == 6000 and budgeted.params["time_limit"] == 60
    assert len({s.key for s in specs}) == len(specs)
    with pytest.raises(ParameterError, match="expected key=value, got 'max_checks'"):
        expand(files, ["ompl:BITstar[max_checks]"], [], [0], "ground_truth")
    with pytest.raises(ParameterError, match="unknown parameter 'checks'"):
        expand(files, ["ompl:BITstar[checks=5]"], [], [0], "ground_truth")


def test_claims_hold_when_the_runs_say_so_and_not_otherwise(tmp_path):
    rng = np.random.default_rng(0)
    with Store(tmp_path / "t.db") as store:
        for seed in range(10):
            for scene in ("window", "maze", "rescue"):
                # GPRM clearly shortest and steadiest; PPRM as long as PRM; PPRM fastest everywhere
                store.add(_record(scene, "gprm", seed, 40 + rng.normal(0, 0.2), 0.05))
                store.add(_record(scene, "prm", seed, 60 + rng.normal(0, 5), 0.08))
                store.add(_record(scene, "pprm", seed, 60 + rng.normal(0, 5), 0.01))
        found = {(c.text, c.scene): c.holds for c in claims(store)}
    assert found[("GPRM flies the shortest paths", "maze")] is True
    assert found[("GPRM's distances are the least dispersed", "window")] is True
    assert found[("PPRM flies less than PRM", "rescue")] is False
    assert found[("PPRM is the fastest (mean planning time per iteration) in the simple scenes", "window")] is True
    assert found[("GPRM is the fastest in Rescue", "rescue")] is False


def test_thesis_comparison_states_the_differences(tmp_path):
    with Store(tmp_path / "t.db") as store:
        for seed in range(3):
            store.add(_record("window", "gprm", seed, 40.0 + seed, 0.05))
        for seed in range(3, 6):
            reason = (f"collision on the segment [{seed}, 1.0, 2.0] -> [3.0, 4.0, 5.0] (clearance -0.{seed} m)"
                      if seed < 5 else "no path found in 50 consecutive iterations")
            store.add(_record("window", "gprm", seed, None, 0.05, success=0, reason=reason))
        text = write_thesis_comparison(store, tmp_path / "c.md").read_text()
    for words in ("## How this compares to the thesis", "rigid level Hokuyo", "iterations that flew",
                  "| GPRM | distance flown (m) | 51.74 |", "## The thesis' conclusions, tested"):
        assert words in text
    # the failures by cause, the numbers left out so that the two collisions count together
    assert ("| thesis loop | window | gprm | 3 of 6 | collision on the segment … -> … (clearance N m) (2); no path "
            "found in N consecutive iterations (1) |") in text


def test_audit_report_counts_collisions(tmp_path):
    with Store(tmp_path / "a.db") as store:
        store.add(_record("audit-maze-0", "prm", 0, 10.0, 0.01, mode="ground_truth"))
        store.add(_record("audit-maze-0", "gprm", 0, 10.0, 0.01, mode="ground_truth", collisions=2))
        store.add(_record("audit-maze-0", "prm", 1, None, 0.01, success=0, profile="default",
                          changes={"mapping": {"unknown": "occupied"}, "sensor": SENSOR_PRESETS["narrow-hokuyo"]},
                          loop_limits=json.dumps(LIMITS)))
        text = write_audit_report(store, tmp_path / "a.md").read_text()
    assert "**2 colliding segments** in 1 flights" in text and "audit-maze-0 gprm ground_truth seed 0" in text
    assert "(1 short ones of at most 25 iterations and 300 scans, 2 whole ones" in text
    assert "| short | prm | sensor, unknown occupied, narrow-hokuyo | 1 | 0 | 0 |" in text


def test_ahead_on_a_kind_pools_its_maps_and_pairs_flights_within_one_map(tmp_path):
    free, occupied = {"mapping": {"unknown": "free"}}, {"mapping": {"unknown": "occupied"}}
    with Store(tmp_path / "g.db") as store:
        for scene in CAVES:
            for seed in range(2):
                # On the true map ours is 10 % shorter, blind with unknown space free 2 % longer: behind on
                # that row, ahead on the kind. The same scene and seed flown on two maps are two pairs.
                store.add(_record(scene, "gprm_route", seed, 45.0, 0.01, profile="default", mode="ground_truth"))
                store.add(_record(scene, "ompl:RRTConnect", seed, 50.0, 0.1, profile="default", mode="ground_truth"))
                store.add(_record(scene, "gprm_route", seed, 51.0, 0.01, profile="default", changes=free))
                store.add(_record(scene, "ompl:RRTConnect", seed, 50.0, 0.1, profile="default", changes=free))
                # Blind with unknown space occupied the peer fails once: ours is ahead there in success.
                for record in (_record(scene, "gprm_route", seed, 60.0, 0.01, profile="default", changes=occupied),
                               _record(scene, "ompl:RRTConnect", seed, 60.0 if seed == 0 else None, 0.1,
                                       success=int(seed == 0), profile="default", changes=occupied)):
                    store.add(replace(record, run=replace(record.run, run_key=record.run.run_key + "-occupied")))
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()
    assert "| the same on every kind, its maps pooled (looser than the target) | 1 of 1 kinds | yes |" in text
    assert "the scene-level 95 % interval (the rows not ahead are below) | 2 of 3 rows | **no** |" in text
    # Each scene: 2 pairs at 0.9, 2 at 1.02 and 1 at 1.0, their geometric mean 0.966; five scenes alike.
    kind = next(x for x in text.splitlines() if x.startswith("| cave | 30/30 vs 25/30;"))
    assert kind == "| cave | 30/30 vs 25/30; 0.966 [0.966, 0.966]; 0 of 5; 0.062 | yes |", kind
    assert "| cave | sensor, unknown free | ompl:RRTConnect | 10/10 vs 10/10 | 1.020 [1.020, 1.020] | 5 of 5 | 0.06 |" in text


def test_distance_over_best_is_per_kind(tmp_path):
    """Each kind's row gives that kind's flights' distance over the best,
    not one number pooled over every kind."""
    free = {"mapping": {"unknown": "free"}}
    with Store(tmp_path / "g.db") as store:
        for seed in range(2):
            # ours is the best in the maze, 20 % longer than the peer in the cave
            for scene, ours, peer in (("maze-narrow-s0", 40.0, 44.0), ("cave-s0", 60.0, 50.0)):
                store.add(_record(scene, "gprm_route", seed, ours, 0.01, profile="default", changes=free))
                store.add(_record(scene, "ompl:RRTConnect", seed, peer, 0.1, profile="default", changes=free))
        text = write_generalization_report(store, tmp_path / "g.md", "gprm_route").read_text()

    def best(kind):
        line = next(x for x in text.splitlines() if x.startswith(f"| {kind} | **gprm_route** |"))
        return line.split("|")[8].strip()

    assert (best("maze"), best("cave")) == ("1.00", "1.20")


def test_the_held_out_worlds_hold_no_seed_or_query_of_the_suite():
    from sarpath.scenegen.heldout import HELD_OUT_SEEDS, SolidCrop, held_out_entries
    from sarpath.scenegen.suite import SUITE, Generated, MovingAICrop, OctoMapSite

    held = held_out_entries()
    suite_seeds = {e.seed for e in SUITE if isinstance(e, (Generated, OctoMapSite))}
    assert not suite_seeds & set(HELD_OUT_SEEDS) and len(HELD_OUT_SEEDS) >= 5
    # every recipe of the suite, the 1.4 m maze and three real maps at 5 seeds each; 2 crops per Moving AI map
    assert sum(isinstance(e, Generated) for e in held) == 19 * 5
    octomaps = [e for e in held if isinstance(e, OctoMapSite)]
    assert len(octomaps) == 15 and all(e.resolution is None for e in octomaps)
    crops = [e for e in held if isinstance(e, SolidCrop)]
    suite_queries = {(e.map, e.query) for e in SUITE if isinstance(e, MovingAICrop)}
    assert len(crops) == 10 and not suite_queries & {(e.map, e.query) for e in crops}
    assert all(e.solid and e.maps == ("ground_truth", "sensor") for e in crops)
    tight = [e for e in held if e.name.startswith("heldout-maze-tight-")]
    assert len(tight) == 5 and all(e.options == {"corridor": 1.4} for e in tight)


@pytest.mark.campaign
def test_a_held_out_campaign_flies_the_recommended_planner_and_reports_per_policy(tmp_path):
    from typer.testing import CliRunner

    from sarpath.cli import app

    r = CliRunner().invoke(app, ["bench", "--suite", "heldout", "--scenes", "heldout-rubble-s10", "--planners",
                                 "gprm_route", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "heldout.md").read_text()
    assert text.startswith("# Held-out worlds: the headline\n\nEvery run flown at commit ")
    assert "| success >= 97 % (map built in flight, unknown free) |" in text
    assert "| success >= 97 % (map built in flight, unknown occupied) |" in text
    assert "| distance / reference: median <= 1.1 |" in text
    assert "| planning blind, fresh plans: p95 <= 25 ms |" in text
    assert "planning ms, every iteration: median, p95, max | planning ms, fresh plans: median, p95, max |" in text
    with Store(tmp_path / "bench.db") as store:
        assert sorted(map_label(r) for r in store.runs()) == [
            "ground_truth", "sensor, unknown free", "sensor, unknown occupied"]
        # gprm_route says of every plan whether it kept the last one: on the true map it plans once
        kept = {(r.map_mode, i.reused) for r in store.runs() for i in store.iterations(r.run_key)
                if not i.recovered}
        assert ("ground_truth", 1) in kept and ("ground_truth", 0) in kept and None not in {k for _, k in kept}


def test_a_world_no_scene_can_be_made_of_is_stored_and_counted(tmp_path):
    with Store(tmp_path / "g.db") as store:
        store.add(_record("heldout-rooms-s10", "gprm_route", 0, 20.0, 0.01, profile="default", mode="ground_truth"))
        store.add_unmade("heldout-octomap-geb079-s10", "found no start and goal joined through free space")
        text = write_generalization_report(store, tmp_path / "h.md", "gprm_route", "heldout").read_text()
    assert "| every world made into a scene (one that cannot be made flies no flight, below) | 1 of 2 | **no** |" in text
    assert "- heldout-octomap-geb079-s10: found no start and goal joined through free space" in text
    # made by a later campaign: flown, no longer unmade
    with Store(tmp_path / "g.db") as store:
        store.add(_record("heldout-octomap-geb079-s10", "gprm_route", 0, 20.0, 0.01, profile="default",
                          mode="ground_truth"))
        text = write_generalization_report(store, tmp_path / "h.md", "gprm_route", "heldout").read_text()
    assert "every world made into a scene" not in text and "geb079-s10: found no" not in text


def test_a_recovery_s_move_is_no_iteration_s_planning_time(tmp_path):
    from sarpath.bench.generalization import rows

    record = _record("rooms-s0", "gprm_route", 0, 20.0, 0.01, profile="default")
    key = record.run.run_key

    def iteration(idx, planning_s, reused, recovered):
        return IterationRow(run_key=key, idx=idx, px=0.0, py=0.0, pz=0.0, planned=1 - recovered,
                            planning_s=planning_s, sensing_s=0.0, mapping_s=0.0, clustering_s=0.0, samples=0,
                            nodes=0, edges=0, scans=0, stopped_short=0, reused=reused, recovered=recovered)

    with Store(tmp_path / "g.db") as store:
        store.add(replace(record, iterations=[iteration(0, 0.02, 0, 0), iteration(1, 0.0, 0, 1),
                                              iteration(2, 0.001, 1, 0)]))
        (row,) = rows(store)
    assert row.plan_s == [0.02, 0.001] and row.fresh_s == [0.02]


def test_the_suite_flies_each_motion_asked_for_and_reports_them_apart(tmp_path):
    scenes = [str(wall_scene(name="rooms-s0", goal=[18, 8, 2]).dump(tmp_path / "a.yaml"))]
    plain = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",))
    both = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",), motion=["linear", "stop"])
    # the default motion's runs keep their keys: a store flown before resumes
    assert {s.key for s in plain} < {s.key for s in both} and len(both) == 2 * len(plain)
    assert {s.loop["motion"] for s in both} == {"linear", "stop"}
    ground = [s for s in both if s.map_mode == "ground_truth"]
    with Store(tmp_path / "m.db") as store:
        run_campaign(ground, store)
        text = write_generalization_report(store, tmp_path / "m.md", "gprm_route").read_text()
    assert "## ground_truth map" in text and "## ground_truth map, stop motion" in text


def test_the_suite_flies_each_frontier_rule_asked_for_and_reports_them_apart(tmp_path):
    from sarpath.bench.report import map_label
    from sarpath.planners import ParameterError

    scenes = [str(wall_scene(name="rooms-s0", goal=[18, 8, 2]).dump(tmp_path / "a.yaml"))]
    plain = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",), only=["sensor"])
    both = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",), only=["sensor"],
                       frontier=["straight", "round"], motion=["linear"])
    # the default rule's runs keep their keys: a store flown before resumes
    assert {s.key for s in plain} < {s.key for s in both} and len(both) == 2 * len(plain)
    assert {(s.loop["frontier"], s.loop["motion"]) for s in both} == {("straight", "linear"), ("round", "linear")}
    occupied = [s for s in both if s.changes == {"mapping": {"unknown": "occupied"}}]
    with Store(tmp_path / "f.db") as store:
        run_campaign(occupied, store)
        labels = {map_label(r) for r in store.runs()}
    assert labels == {"sensor, unknown occupied", "sensor, unknown occupied, round frontier"}
    with pytest.raises(ParameterError, match="--frontier must be one of straight, round, got 'nearest'"):
        suite_specs(scenes, [0], frontier=["nearest"])


def test_the_suite_flies_only_the_maps_asked_for(tmp_path):
    scenes = [str(wall_scene(name="rooms-s0", goal=[18, 8, 2]).dump(tmp_path / "a.yaml"))]
    every = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",), motion=["stop", "smooth"])
    blind = suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=("gprm_route",), motion=["stop", "smooth"],
                        only=["sensor"])
    # the blind part only, under both policies and both motions, the same runs as in the whole suite
    assert {s.map_mode for s in blind} == {"sensor"} and len(blind) == 4
    assert {s.key for s in blind} == {s.key for s in every if s.map_mode == "sensor"}
    with pytest.raises(ValueError, match="--map must be among ground_truth, sensor, got 'blind'"):
        suite_specs(scenes, [0], only=["blind"])


def test_only_the_generalization_and_held_out_suites_take_a_motion(tmp_path):
    from typer.testing import CliRunner

    from sarpath.cli import app

    r = CliRunner().invoke(app, ["bench", "--suite", "audit", "--motion", "smooth", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "--motion" in r.output
    r = CliRunner().invoke(app, ["bench", "--suite", "thesis", "--map", "sensor", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "leave out --map" in r.output
    # the generalization suite passes --map on to its runs (checked before anything flies)
    r = CliRunner().invoke(app, ["bench", "--suite", "generalization", "--scenes", "rooms-s0", "--map", "blind",
                                 "--out", str(tmp_path / "g")])
    assert r.exit_code == 2 and "--map must be among ground_truth, sensor, got 'blind'" in r.output
