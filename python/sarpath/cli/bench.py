"""`sarpath bench` and `sarpath report`: the command-line front of the
benchmark (:mod:`sarpath.bench`)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from sarpath.cli.common import LASERS, console, fail, split_list, writable_folders
from sarpath.planners import ParameterError
from sarpath.scenario import SceneError

if TYPE_CHECKING:
    from sarpath.bench.record import RunRecord


#: the campaigns `--suite` names
SUITES = ("generalization", "heldout", "thesis", "audit")


ALLOW_MIXED = ("report a store flown by several versions of the code (the report says so); without it such a "
               "report is refused, as no single commit reproduces it")


def bench(
    scenes: Optional[str] = typer.Option(None, help="comma-separated scene names or files (default: the thesis' "
                                                    "window,maze,rescue; with --suite, the suite's, or those of "
                                                    "its scenes named)"),
    planners: Optional[str] = typer.Option(None, help="comma-separated planners, e.g. gprm,ompl:RRTConnect, one "
                                                      "with its own parameters as "
                                                      "ompl:BITstar[max_checks=6000,time_limit=60] "
                                                      "(default: prm,gprm,pprm; with --suite, the suite's)"),
    seeds: Optional[str] = typer.Option(None, help="a count (30 = seeds 0-29), a range (5-9) or a list (1,4,7) "
                                                   "(default 30; with --suite, its own)"),
    map_mode: Optional[str] = typer.Option(None, "--map", help="sensor | ground_truth, or both comma-separated "
                                                               "(default: each scene's; with a generalization "
                                                               "suite, only those of its maps)"),
    unknown: Optional[str] = typer.Option(None, help="the map built in flight sees unknown space as free, "
                                                     "occupied, or both (free,occupied): one run per policy"),
    clearance: Optional[str] = typer.Option(None, help="when an obstacle blocks a voxel: centre (its centre "
                                                       "within radius + half a diagonal), exact (a point of it "
                                                       "within the radius), or both (centre,exact): one run per "
                                                       "rule (default: each scene's grid.clearance)"),
    sensor: Optional[str] = typer.Option(None, help=f"replace every scene's laser on the map built in flight: {LASERS}"),
    suite: Optional[str] = typer.Option(None, help="generalization: the project's suite of scenes nobody tuned "
                                                   "for, every planner, the true map and the map built in flight "
                                                   "(report: OUT/generalization.md); heldout: the worlds held "
                                                   "out for the headline, the recommended planner and the peers "
                                                   "(report: OUT/heldout.md); thesis: the thesis' "
                                                   "comparison like for like, its claims tested (report: "
                                                   "OUT/thesis-comparison.md); audit: over 10,000 short flights, "
                                                   "every path judged again (report: OUT/audit.md)"),
    set_: list[str] = typer.Option([], "--set", help="parameter override: key=v, planner.key=v, or a grid "
                                   "key=v1,v2 (repeatable; grids multiply)"),
    jobs: int = typer.Option(1, "--jobs", "-j", help="runs in parallel on this machine"),
    executor: str = typer.Option("local", help="local (process pool) or dask://HOST:PORT"),
    out: Path = typer.Option(Path("out/bench"), help="folder for bench.db, runs.csv, iterations.csv, report.md"),
    report: Optional[Path] = typer.Option(None, help="write the report here instead of OUT/report.md"),
    figures: Optional[Path] = typer.Option(None, help="folder for the report's figures (default: beside it)"),
    ompl_log: Optional[Path] = typer.Option(None, "--ompl-log", help="also write OMPL benchmark log(s) here"),
    profile: Optional[str] = typer.Option(None, help="loop profile for every scene: default | thesis"),
    motion: Optional[str] = typer.Option(None, help="linear,stop,smooth: fly every run (a suite's too) once per "
                                                    "motion (default: each scene's loop.motion)"),
    frontier: Optional[str] = typer.Option(None, help="straight,round: fly every run (a suite's too) once per "
                                                      "frontier rule (default: each scene's loop.frontier)"),
    allow_mixed: bool = typer.Option(False, "--allow-mixed", help=ALLOW_MIXED),
    rerun_dir: Optional[Path] = typer.Option(None, "--rerun-dir", help="write each run flown now as a Rerun "
                                             "recording (.rrd) into this folder (runs already stored are not "
                                             "flown again); `sarpath view FILE` opens one"),
) -> None:
    """Fly every scene x planner x seed, store the runs in OUT/bench.db
    (resumable: stored runs are skipped) and write the report."""
    from sarpath.bench import Store
    from sarpath.bench.execute import executor as executor_for
    from sarpath.bench.store import FolderLock

    try:
        loops = {k: split_list(v) if v else None for k, v in (("motion", motion), ("frontier", frontier))}
        specs, unmade = _campaign(suite, scenes, planners, seeds, map_mode, unknown, clearance, sensor, profile,
                                  loops, set_, out)
        executor_for(executor, jobs)  # a bad --jobs or --executor fails before anything is stored
        writable_folders(out, report.parent if report else None, figures, ompl_log.parent if ompl_log else None,
                         rerun_dir)
        if rerun_dir is not None:
            specs = [replace(s, rerun_dir=str(rerun_dir.resolve())) for s in specs]
        lock = FolderLock(out).__enter__()
    except (SceneError, ParameterError, ValueError) as e:
        fail(e)
    with lock, Store(out / "bench.db") as store:
        for m in unmade:
            console.print(f"[yellow]no scene of {m.name}:[/yellow] {m.reason}", highlight=False)
            store.add_unmade(m.name, m.reason)
        flying = [s for s in specs if s.key not in store.done_keys()]
        todo = len(flying)
        console.print(f"{len(specs)} runs: {len(specs) - todo} already stored, {todo} to fly", highlight=False)
        _warn_of_mixing(store, todo, allow_mixed)
        session = _fly(specs, store, executor, jobs, todo)
        console.print(f"flew {session.done} runs ({session.failed} failed) in {session.wall_s:.0f} s", highlight=False)
        if rerun_dir is not None and flying:
            _count_replays(rerun_dir, flying)
        if session.no_result:
            console.print(f"{session.no_result} runs stopped by the wall-clock guard are not stored: rerun the "
                          f"same command to fly them again", highlight=False)
        _write_outputs(store, out, report, figures, ompl_log, suite, allow_mixed)


def _count_replays(folder: Path, flown) -> None:
    """Say how many of the runs flown now left their recording in `folder`."""
    written = sum((folder / s.replay_name).is_file() for s in flown)
    console.print(f"wrote {written} Rerun recordings into {folder}", highlight=False)
    if written < len(flown):
        console.print(f"[yellow]warning:[/yellow] {len(flown) - written} runs flown have no recording: a run that "
                      "raised, was stopped by the wall-clock guard, or whose file could not be written",
                      highlight=False)


def _campaign(suite, scenes, planners, seeds, map_mode, unknown, clearance, sensor, profile, loops, set_, out):
    """The runs of the command line (a suite's, or scenes x planners x
    seeds x grids, each once per value of the loop options in `loops`) and
    the suite's scenes that could not be made."""
    from sarpath.bench import expand, parse_grid, parse_seeds

    if suite is not None:
        given = [name for name, v in (("--unknown", unknown), ("--clearance", clearance), ("--sensor", sensor),
                                      ("--profile", profile)) if v]
        # the generalization suites fly their maps once per motion and frontier rule, or only some of their maps
        given += [name for name, v in (("--map", map_mode), ("--motion", loops["motion"]),
                                       ("--frontier", loops["frontier"]))
                  if v and suite not in ("generalization", "heldout")]
        if given:
            raise ValueError(f"a --suite flies its own maps and loop: leave out {', '.join(given)}")
        return _suite_specs(suite, scenes, planners, seeds, set_, out, loops,
                            split_list(map_mode) if map_mode else None)
    modes = split_list(map_mode) if map_mode else None
    specs = expand(split_list(scenes or "window,maze,rescue"), split_list(planners or "prm,gprm,pprm"), parse_grid(set_),
                   parse_seeds(seeds or "30"), modes, profile, split_list(unknown) if unknown else None, sensor,
                   split_list(clearance) if clearance else None, **loops)
    return specs, []


def _fly(specs, store, executor, jobs: int, todo: int):
    """Fly the runs not stored yet, with a progress bar; the session."""
    from sarpath.bench import Interrupted, run_campaign

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn())
    with Progress(*columns, console=console) as progress:
        task = progress.add_task("flying", total=todo)

        def advance(record: RunRecord) -> None:
            r = record.run
            progress.update(task, advance=1, description=f"{r.scene} {r.config} seed {r.seed}: "
                                                         f"{'reached' if r.success else 'failed'}")
        try:
            return run_campaign(specs, store, executor, jobs, on_record=advance)
        except (ValueError, RuntimeError) as e:
            fail(e)
        except Interrupted as e:
            progress.stop()
            fail(e, 130 if e.signal_name == "SIGINT" else 143)


def _warn_of_mixing(store, todo: int, allow_mixed: bool) -> None:
    """A resumed campaign whose stored runs another version of the code
    flew would mix versions: said before flying, not after."""
    from sarpath.bench.provenance import code_version, label

    now = label(*code_version())
    stored = {label(r.code_commit, r.code_dirty) for r in store.runs()}
    if todo and stored - {now} and not allow_mixed:
        console.print(f"[yellow]warning:[/yellow] runs stored here were flown at {', '.join(sorted(stored - {now}))}; "
                      f"this code is {now}: the report will refuse the mix (fly into a new --out for one commit, "
                      "or give --allow-mixed)", highlight=False)


def _suite_specs(suite: str, scenes: Optional[str], planners: Optional[str], seeds: Optional[str], set_: list[str],
                 out: Path, loops: dict[str, Optional[list[str]]], maps: Optional[list[str]] = None):
    from sarpath.bench import parse_seeds
    from sarpath.bench.generalization import GROUND_TRUTH_PLANNERS, SENSOR_PLANNERS, suite_scenes, suite_specs

    if suite not in SUITES:
        raise ValueError(f"--suite must be one of {', '.join(SUITES)}, got {suite!r}")
    if set_:
        raise ValueError("--set does not apply to --suite: a suite flies its own configurations")
    if suite == "audit":
        from sarpath.bench.audit import audit_scenes, audit_specs

        with console.status("making the audit's scene files (once)..."):
            files = audit_scenes(out / "scenes")
        return audit_specs(files, split_list(planners) if planners else None, parse_seeds(seeds) if seeds else None), []
    if suite == "thesis":
        from sarpath.bench.thesis_comparison import thesis_specs

        if scenes or planners:
            raise ValueError("--suite thesis flies the thesis' scenes and planners: no --scenes or --planners")
        return thesis_specs(parse_seeds(seeds) if seeds else None), []
    held_out = suite == "heldout"
    with console.status("making the suite's scene files (once)..."):
        files, unmade = suite_scenes(out / "scenes", split_list(scenes) if scenes else None, held_out=held_out)
    chosen = tuple(split_list(planners)) if planners else None
    if held_out:
        from sarpath.bench.generalization import HELD_OUT_SEEDS, PEERS
        from sarpath.planners import RECOMMENDED

        chosen = chosen or (RECOMMENDED, *PEERS)
        seeds = seeds or str(HELD_OUT_SEEDS)
    planned = (chosen, chosen) if chosen else (GROUND_TRUTH_PLANNERS, SENSOR_PLANNERS)
    return suite_specs(files, parse_seeds(seeds) if seeds else None, *planned, only=maps, **loops), unmade


def report(
    folder: Path = typer.Argument(..., help="a bench folder (with bench.db) or a bench.db file"),
    out: Optional[Path] = typer.Option(None, help="report file (default: FOLDER/report.md)"),
    figures: Optional[Path] = typer.Option(None, help="folder for the figures (default: beside the report)"),
    ompl_log: Optional[Path] = typer.Option(None, "--ompl-log", help="also write OMPL benchmark log(s) here"),
    suite: Optional[str] = typer.Option(None, help="generalization: write the suite's report instead"),
    allow_mixed: bool = typer.Option(False, "--allow-mixed", help=ALLOW_MIXED),
    html: Optional[Path] = typer.Option(None, "--html", help="also write the report as one page that opens "
                                                             "offline: every flight in 3D with the obstacles and "
                                                             "the map built in flight, box plots, the tables"),
) -> None:
    """Regenerate the report, the CSV files and optionally OMPL logs from a benchmark database alone."""
    from sarpath.bench import Store

    db = folder if folder.suffix == ".db" else folder / "bench.db"
    if not db.is_file():
        fail(f"no benchmark database at {db}")
    if html is not None:
        _check_page_path(html)
    with Store(db) as store:
        _write_outputs(store, db.parent, out, figures, ompl_log, suite, allow_mixed, html)


def _check_page_path(page: Path) -> None:
    """Refused before any report is written: a page into a folder that is
    not there, or onto a folder."""
    if page.is_dir():
        fail(f"--html {page} is a folder: give the page's file name, e.g. {page / 'report.html'}")
    if not page.parent.is_dir():
        fail(f"--html {page}: there is no folder {page.parent}")


def _write_outputs(store, folder: Path, report: Optional[Path], figures: Optional[Path],
                   ompl_log: Optional[Path], suite: Optional[str] = None, allow_mixed: bool = False,
                   html: Optional[Path] = None) -> None:
    from sarpath.bench.ompl_log import write_ompl_logs
    from sarpath.bench.provenance import provenance
    from sarpath.bench.report import write_report

    for path in store.export_csv(folder):
        console.print(f"wrote {path}", highlight=False)
    if not store.runs():
        console.print("no runs stored yet: no report", highlight=False)
        return
    try:
        made_from = provenance(store.runs(), allow_mixed)
    except ValueError as e:
        fail(f"no report: {e}")
    if suite in ("generalization", "heldout"):
        from sarpath.bench.generalization import write_generalization_report
        from sarpath.planners import RECOMMENDED

        path = write_generalization_report(store, report or folder / f"{suite}.md", RECOMMENDED, suite)
    elif suite == "audit":
        from sarpath.bench.audit import write_audit_report

        path = write_audit_report(store, report or folder / "audit.md")
    elif suite == "thesis":
        from sarpath.bench.thesis_comparison import write_thesis_comparison

        path = write_thesis_comparison(store, report or folder / "thesis-comparison.md", figures)
    else:
        path = write_report(store, report or folder / "report.md", figures)
    _stamp(path, made_from)
    console.print(f"wrote {path}", highlight=False)
    if html is not None:
        _write_page(store, path, html)
    if ompl_log is not None and suite is None:
        for log in write_ompl_logs(store, ompl_log):
            console.print(f"wrote {log}", highlight=False)


def _write_page(store, report: Path, page: Path) -> None:
    from sarpath.bench.html import write_html_report

    try:
        write_html_report(store, report, page)
    except OSError as e:
        fail(f"cannot write {page}: {e.strerror or e}")
    console.print(f"wrote {page} ({page.stat().st_size / 1e6:.1f} MB)", highlight=False)


def _stamp(report: Path, line: str) -> None:
    """The line naming the code the runs were flown with, under the
    report's title, where every report states what it was made from."""
    title, _, rest = report.read_text().partition("\n")
    report.write_text(f"{title}\n\n{line}\n{rest}")
