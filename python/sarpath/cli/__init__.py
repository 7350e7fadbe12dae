"""The `sarpath` command line: one module per command group, registered here."""

from __future__ import annotations

import typer

from sarpath.cli import bench, fly, scene, tools, tune, view

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Real-time 3D path planning for UAVs in search-and-rescue sites.")
app.command()(fly.run)
app.command()(fly.scenes)
app.command()(fly.planners)
app.command()(fly.export)
app.add_typer(scene.app, name="scene")
app.command()(bench.bench)
app.command()(bench.report)
app.command()(tune.tune)
app.command()(tools.reference)
app.command()(tools.clusters)
app.command()(view.view)

__all__ = ["app"]
