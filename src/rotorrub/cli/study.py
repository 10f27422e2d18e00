"""``rotorrub sweep``, ``rotorrub info``, ``rotorrub plot``: parameter studies from the command line.

Each command parses, calls one library function (:func:`rotorrub.study.sweep.execute`,
:func:`rotorrub.study.store.summary`, :func:`rotorrub.plots.study.save_study_figure`)
and reports. Store conflicts (exists without ``--resume``, locked by a live
writer, made by another study) are usage errors: exit code 2, one line, no
traceback.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..model.parameters import ParameterError
from ._output import failed_after_work, printable, writable_folder
from .group import cli


class StudyUsageError(click.ClickException):
    """A usage error of the study commands (exit code 2)."""

    exit_code = 2


def _usage(exc: Exception) -> StudyUsageError:
    return StudyUsageError(str(exc))


@cli.command("sweep")
@click.argument("study_file", metavar="STUDY.toml", type=click.Path(dir_okay=False))
@click.option("--out", "out", required=True, metavar="RESULTS.zarr", type=click.Path(file_okay=False),
              help="the Zarr store the results go to")
@click.option("--workers", type=int, default=None, metavar="N",
              help="local worker processes [default: every core; 0: in this process]")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="run on the Dask distributed cluster at ADDRESS (tcp://host:8786) instead")
@click.option("--resume", is_flag=True, help="continue a store that a killed or finished run left")
@click.option("--quiet", "-q", is_flag=True, help="no progress bar and no summary")
def sweep_command(study_file: str, out: str, workers, scheduler, resume: bool, quiet: bool):
    """Run the parameter study STUDY.toml into RESULTS.zarr (see docs/study-format.md)."""
    from ..study.store import StoreError
    from ..study.spec import load_study
    from ..study.sweep import SweepError, execute

    if workers is not None and workers < 0:
        raise ParameterError("workers", f"got {workers}; allowed: an integer >= 0 (0: in this process)")
    if workers is not None and scheduler:
        raise ParameterError("workers", "not with --scheduler (the cluster's workers run the study)")
    from .continuation_study import sweep_branches  # a [continuation] study: branches, not a sweep

    if sweep_branches(study_file, out, resume, quiet, scheduler=scheduler):
        return
    from .map import sweep_map  # a [map] study: a motion map store

    if sweep_map(study_file, out, resume, quiet, workers, scheduler):
        return
    study = load_study(study_file)
    writable_folder(out, "out", create=False)  # before any work; the store itself is made by its writer
    from ..study.spec import aliasing

    warning = aliasing(study)
    if warning and not quiet:
        click.echo(f"Warning: {warning}", err=True)
    try:
        stats = execute(study, out, workers=workers, scheduler=scheduler, resume=resume, progress=not quiet)
    except StoreError as exc:
        raise _usage(exc) from None
    except SweepError as exc:
        raise click.ClickException(str(exc)) from None
    except OSError as exc:
        raise failed_after_work(exc.filename or out, exc, f"The points written before the failure are kept in "
                                f"{out}; free the space or fix the folder, then run again with --resume.") from None
    if not quiet:
        if stats.points_computed == 0:
            click.echo(f"{out}: all {stats.points_total} points were already done")
        else:
            rate = stats.throughput
            click.echo(
                f"{out}: {stats.points_computed} points computed ({stats.failed} failed runs) on "
                f"{stats.workers} {stats.backend} worker(s) in {stats.compute_s:.1f} s "
                f"({rate:.2f} points/s, start-up {stats.startup_s:.1f} s); "
                f"{stats.points_before + stats.points_computed}/{stats.points_total} done"
            )


@cli.command("info")
@click.argument("results", metavar="RESULTS.zarr", type=click.Path(file_okay=False))
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def info_command(results: str, as_json: bool):
    """What a results store holds: the grid, points done / failed, the strategy."""
    from ..study.store import StoreError, summary
    from .continuation_study import info_branches  # a branch store ([continuation] study)

    if info_branches(results, as_json):
        return
    from ..transients.map_store import is_map_store, map_summary

    if is_map_store(results):  # a store `rotorrub map --out` wrote
        from .map import format_map_info

        info = map_summary(results)
        click.echo(json.dumps(info, default=str) if as_json else format_map_info(info))
        return
    from ..transients.basin_integrity import basin_summary, is_basin_store

    if is_basin_store(results):
        info = basin_summary(results)
        click.echo(json.dumps(info, default=str) if as_json else format_basin_info(info))
        return
    try:
        info = summary(results)
    except StoreError as exc:
        raise _usage(exc) from None
    if as_json:
        click.echo(json.dumps(info, default=str))
        return
    click.echo(format_info(info))


def format_basin_info(info: dict) -> str:
    """The human-readable form of :func:`rotorrub.transients.basin_integrity.basin_summary`."""
    sl = info["slice"]
    axes = "  ".join(f"{a.get('name')} {a.get('start'):g} … {a.get('stop'):g} ({a.get('num')})" for a in (sl["x"], sl["y"])
                     if a)
    lines = [f"{printable(info['path'])}  (basin map store, rotorrub {info.get('rotorrub_version')})",
             f"  slice  {axes}" + ("  fixed " + ", ".join(f"{k}={v:g}" for k, v in sl["fixed"].items())
                                  if sl.get("fixed") else ""),
             f"  rows   {info['rows_done']}/{info['rows']} done" + (" — complete" if info["complete"] else "")]
    if info.get("model_identity"):
        lines.append(f"  model  sha256 {info['model_identity']['digest']}")
    for a in info["attractors"]:
        lines.append(f"  attractor {a['label']}: {a['motion']} {printable(a['periodicity'])}, share {a['share']:.3f}")
    for problem in info["problems"]:
        lines.append(f"  {'DAMAGED ' if not problem.startswith('note:') else ''}{printable(problem)}")
    if not info["intact"]:
        lines.append("  repair: rerun the same `rotorrub basin ... --out STORE --resume` (it recomputes the affected rows)")
    return "\n".join(lines)


def format_info(info: dict) -> str:
    """The human-readable form of :func:`rotorrub.study.store.summary`."""
    lines = [f"{printable(info['path'])}  ({printable(info.get('title') or 'study')}, rotorrub {info.get('rotorrub_version')})"]
    for axis in info["grid"]:  # the swept parameters: range and count
        if "first" in axis:
            rpm = (f"  ({axis['first_rpm']:.0f} … {axis['last_rpm']:.0f} rpm)" if "first_rpm" in axis else "")
            lines.append(f"  swept  {axis['name']:<10} {axis['size']:>6} values  {axis['first']:g} … {axis['last']:g}{rpm}")
        else:
            lines.append(f"  swept  {axis['name']:<10} {axis['size']:>6} values  {', '.join(axis['values'])}")
    starts = f", {info['starts']} starts per point" if info["starts"] > 1 else ""
    initial = info.get("initial") or {}
    along = f" along {initial['along']}" if initial.get("along") else ""
    lines.append(f"  start  {info['strategy']}{along}{starts}")
    pct = 100.0 * info["done"] / info["points"] if info["points"] else 100.0
    lines.append(f"  points {info['done']}/{info['points']} done ({pct:.1f}%), {info['failed']} failed"
                 + (" — complete" if info["complete"] else ""))
    if info.get("outside_validity"):
        lines.append(f"  validity {info['outside_validity']} runs outside the contact model's validity "
                     "(penetration beyond max_penetration)")
    for problem in info.get("problems", []):  # what verify found (rotorrub.study.integrity)
        lines.append(f"  DAMAGED {printable(problem)}")
    if info.get("problems") and info.get("intact") is False:
        lines.append("  repair: rerun the sweep with --resume (it recomputes exactly the affected points)")
    for reason, count in sorted(info.get("failure_reasons", {}).items(), key=lambda kv: -kv[1])[:5]:
        lines.append(f"         {count} × {printable(reason)}")
    swept = {axis["name"] for axis in info["grid"]}
    fixed = {k: v for k, v in (info.get("parameters") or {}).items() if k not in swept}  # a swept one is not fixed
    if fixed:
        lines.append("  fixed  " + ", ".join(f"{k}={v}" for k, v in fixed.items()))
    identity = info.get("model_identity")
    if identity:  # rotorrub.store.identity: what --resume checks
        lines.append(f"  model  sha256 {identity['digest']}")
        for f in identity["files"]:
            lines.append(f"         {printable(f['name'])}  sha256 {f['sha256']}")
    s = info.get("settings") or {}
    if s:
        lines.append(f"  runs   {s.get('periods')} periods, last {s.get('keep')} kept, "
                     f"{s.get('samples_per_period')} samples/period, rtol {s.get('rtol')}, atol {s.get('atol')}"
                     + (f"; settle {s['settle']} up to {s.get('max_periods')} periods" if s.get("settle") else ""))
    if "periodicity" in info:
        counts = ", ".join(f"{n} {label}" for label, n in info["periodicity"].items())
        lines.append(f"  kinds  {counts}")
        extended = f"; {info['extended']} extended to settle (settle = extend)" if "extended" in info else ""
        lines.append(f"  settle {info['unsettled']} unsettled (kept window still drifting){extended}")
    writer = info.get("writer")
    if writer is not None:
        lines.append(f"  writer process {writer.get('pid')} on {writer.get('host')} since {writer.get('started')}")
    return "\n".join(lines)


def _plot_transient(kind: str, results: str, out: str, dpi: int, units: str, branches, select, x) -> None:
    """``plot --kind basin|spectrogram|motion-map``: a basin store's map (plots.basin), a ramp store's trace and
    spectrogram, a map store's chart (plots.motion_map)."""
    from ._output import FIGURE_SUFFIXES, writable_file

    for name, value in (("branches", branches), ("select", select or None), ("x", x)):
        if value is not None:
            raise ParameterError(name, f"not with --kind {kind} (drawn as stored); allowed: --out, --dpi")
    if units != "nd":
        raise ParameterError("units", f"got {units!r} with --kind {kind}; allowed: nd")
    if kind == "motion-map":  # a store `rotorrub map --out` wrote
        from ..plots.motion_map import motion_map_figure
        from ..transients.map_store import load_map

        make = lambda: motion_map_figure(load_map(results))  # noqa: E731
    elif kind == "basin":
        from ..plots.basin import basin_figure
        from ..transients.basin_store import load_basin

        make = lambda: basin_figure(load_basin(results))  # noqa: E731
    else:
        from ..plots.runup import ramp_figure
        from ..transients.ramp_store import load_ramp

        make = lambda: ramp_figure(load_ramp(results))  # noqa: E731
    writable_file(out, "out", FIGURE_SUFFIXES)
    fig = make()
    try:
        fig.savefig(out, dpi=dpi)
    except OSError as exc:
        raise failed_after_work(out, exc, "Nothing was lost: the store is unchanged.") from None
    click.echo(str(out))


@cli.command("plot")
@click.argument("results", metavar="RESULTS.zarr", type=click.Path(file_okay=False))
@click.option("--kind", required=True,
              type=click.Choice(["bifurcation", "bifurcation3d", "waterfall", "lyapunov", "motion-map", "basin",
                                 "spectrogram"]),
              help="which figure (basin: a store `rotorrub basin --out` wrote: the map with the clearance circle "
                   "and each attractor's share; spectrogram: a store `rotorrub runup --out` wrote: the trace and "
                   "its spectrogram with a colour bar)")
@click.option("--out", "out", required=True, metavar="FILE",
              help="figure file (.png, .pdf or .svg; missing folders are created)")
@click.option("--x", "x", default=None, metavar="NAME", help="swept parameter on the x-axis [default: speed]")
@click.option("--select", "select", multiple=True, metavar="NAME=VALUE",
              help="fix a further swept parameter to one of its stored values (in the units of --units), "
                   "or start=K; repeatable")
@click.option("--dpi", default="150", show_default=True, metavar="N",
              help="resolution of raster figures (10 to 2000)")
@click.option("--units", "units", default=None, metavar="nd|si",
              help="axes in nondimensional units (nd) or SI (si: rpm, µm, Hz; needs a study with a [machine] table, or a [model] store whose model has SI scales: --kind bifurcation) "
                   "[default: si for a [model] store with SI scales and --kind bifurcation, else nd]")
@click.option("--branches", "branches", default=None, metavar="BRANCHES.zarr", type=click.Path(file_okay=False),
              help="bifurcation: overlay the continued branches of this branch store (rotorrub sweep of a [continuation] study)")
def plot_command(results: str, kind: str, out: str, x, select, dpi, units: str, branches):
    """Draw a paper-style figure of a stored study (x-axis: a swept parameter).

    Exit code 1 when the selection holds no successful run (nothing to draw).
    """
    from ._output import FIGURE_SUFFIXES, writable_file
    from ._select import check_dpi, resolve_select, successful_runs

    dpi = check_dpi(dpi)
    if Path(out).suffix.lower() not in FIGURE_SUFFIXES:
        raise ParameterError("out", f"got {out!r}; allowed: a file name ending in {', '.join(FIGURE_SUFFIXES)}")
    default_units = units is None
    units = "nd" if units is None else units
    if units not in ("nd", "si"):
        raise ParameterError("units", f"got {units!r}; allowed: nd, si")
    if branches is not None and units != "nd":
        raise ParameterError("branches", f"not with --units {units} (branches are nondimensional); allowed: --units nd")
    from ..transients.map_store import is_map_store

    if kind in ("basin", "spectrogram") or (kind == "motion-map" and is_map_store(results)):
        return _plot_transient(kind, results, out, dpi, units, branches, select, x)
    from ..plots.study import save_study_figure, swept
    from ..study.store import StoreError, open_results

    try:
        ds = open_results(results)
    except StoreError as exc:
        raise _usage(exc) from None
    if default_units and kind == "bifurcation" and branches is None:  # a model store with SI scales: rpm and µm
        from ..plots.study import is_model_store

        units = "si" if is_model_store(ds) and ds.attrs.get("model_scales") else "nd"
    if units == "si":
        from ..plots.study import is_model_store, model_physical_dataset

        if is_model_store(ds):
            if kind != "bifurcation":
                raise ParameterError("units", f"si with --kind {kind} on a [model] store; allowed: nd "
                                     "(or --kind bifurcation: rpm and µm at each contact)")
            ds = model_physical_dataset(ds)
        else:
            from ..model.machine import physical_dataset

            ds = physical_dataset(ds)
    chosen = resolve_select(ds, tuple(select), swept(ds), x)
    if successful_runs(ds, chosen) == 0:
        where = " for " + ", ".join(f"{k}={v}" for k, v in chosen.items()) if chosen else ""
        raise click.ClickException(f"{results}: no successful run to draw{where} (every point failed or is not "
                                   "computed yet; `rotorrub info` lists the failure reasons)")
    writable_file(out, "out", FIGURE_SUFFIXES)  # before drawing
    options = {"select": chosen or None}
    if x is not None:
        options["x"] = x
    if branches is not None:
        from .continuation_study import plot_branches

        click.echo(str(plot_branches(ds, kind, branches, out, dpi, **options)))
        return
    try:
        path = save_study_figure(ds, kind, out, dpi=dpi, **options)
    except OSError as exc:
        raise failed_after_work(out, exc, "Nothing was lost: the store is unchanged.") from None
    click.echo(str(path))
