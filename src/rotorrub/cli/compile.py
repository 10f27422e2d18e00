"""``rotorrub compile``: fill the compiled-code cache for every kernel family, on all cores (``make setup`` runs it)."""

from __future__ import annotations

import json

import click

from .group import cli


def collect_families() -> dict:
    """Every built-in kernel family: import each room that declares some (the CLI sits above them all).

    Each room registers its own families, or its part of one, when imported
    (:func:`rotorrub.solver.warmup.register_family`); the solver's own are
    declared with the registry. Returns :data:`rotorrub.solver.warmup.FAMILIES`.
    """
    from ..analysis import lyapunov, spectrum  # noqa: F401 - each declares its families on import
    from ..continuation import frame  # noqa: F401
    from ..solver.warmup import FAMILIES
    from ..transients import early_stop  # noqa: F401

    return FAMILIES


@cli.command("compile")
@click.option("--only", "only", multiple=True, metavar="FAMILY",
              help="compile this kernel family only (repeatable) [default: every family]")
@click.option("--jobs", type=int, default=None, metavar="N", help="processes at once [default: every core]")
@click.option("--check", "check_only", is_flag=True,
              help="compile nothing here: load each family in a new process, as a run would, and report it")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--quiet", "-q", is_flag=True, help="print nothing but errors")
def compile_command(only: tuple[str, ...], jobs: int | None, check_only: bool, as_json: bool, quiet: bool):
    """Compile the Numba kernels ahead, so that the first run of every command starts at once.

    Each kernel family (below) is loaded from the cache, or compiled and
    written to it, in a process of its own, the families in parallel; then
    every family is loaded once more in a new process, to check that the
    cache holds it (--check: only this). A cache written by another version
    or for another CPU is compiled again, without an error; a damaged one is
    removed and compiled again, with one warning line. Families: trajectory,
    lyapunov, monodromy, rotating, rotating_tangent.

    Exit code 0: every family is in the cache; 1: a family could not be
    compiled or loaded (named, the others are compiled all the same); 2: bad
    input.
    """
    from ..model.parameters import ParameterError

    if jobs is not None and jobs < 1:
        raise ParameterError("jobs", f"got {jobs!r}; allowed: an integer >= 1")
    from ..solver.warmup import available_cores, cache_location, check_families, compile_families, family_names

    FAMILIES = collect_families()

    names = family_names(list(only) if only else None)
    width = max(len(n) for n in names)

    def done(loaded) -> None:
        if as_json or quiet:
            return
        click.echo(_line(loaded, width, FAMILIES[loaded.family].description))

    if not (as_json or quiet):
        click.echo(f"rotorrub compile{' --check' if check_only else ''}: {len(names)} kernel "
                   f"famil{'y' if len(names) == 1 else 'ies'}; cache {cache_location()}")
    if check_only:
        checked, failed = check_families(names, jobs=jobs)
        result = {"families": [], "checked": checked, "failed": failed, "jobs": max(1, min(jobs or available_cores(), len(names)))}
    else:
        result = compile_families(names, jobs=jobs, on_done=done)
    checked = result["checked"]
    folders = sorted({f for r in list(checked.values()) + result["families"] for f in r.folders})
    location = cache_location(folders)
    recompiled = {name: r for name, r in checked.items() if not r.from_cache}
    if as_json:
        click.echo(json.dumps({
            "jobs": result["jobs"], "seconds": result.get("seconds"), "cache": location, "cache_folders": folders,
            "families": [r.to_dict() for r in result["families"]],
            "check": {name: r.to_dict() for name, r in checked.items()},
            "failed": result["failed"],
        }))
    elif not quiet:
        if check_only:
            for name in names:
                if name in checked:
                    click.echo(_line(checked[name], width, FAMILIES[name].description))
        else:
            compiled = [r for r in result["families"] if not r.from_cache]
            cpu = sum(r.cpu_s for r in compiled)
            click.echo(f"done in {result['seconds']:.1f} s wall on {result['jobs']} process"
                       f"{'es' if result['jobs'] > 1 else ''} ({len(compiled)} compiled, {cpu:.1f} s of CPU; "
                       f"{len(result['families']) - len(compiled)} already in the cache)")
        healed = [line for r in checked.values() for line in r.healed]
        if healed:
            click.echo(f"the check healed the cache: {healed[0]}" + (f" (and {len(healed) - 1} more)"
                                                                     if len(healed) > 1 else ""))
        if recompiled:
            click.echo("the check compiled again in a new process: " + ", ".join(recompiled) + " (now in the cache)")
        elif checked:
            load_s = max(r.seconds for r in checked.values())
            click.echo(f"check: every family loads from the cache in a new process (at most {load_s:.2f} s each); "
                       f"cache {location}")
    for name, error in result["failed"].items():
        click.echo(f"Error: kernel family {name} could not be compiled or loaded: {error}", err=True)
    if result["failed"]:
        raise click.exceptions.Exit(1)


def _line(loaded, width: int, description: str) -> str:
    if loaded.from_cache:
        what = f"in the cache   loaded in {loaded.seconds:5.2f} s"
    else:
        n = len(loaded.compiled)
        what = f"compiled       {loaded.seconds:5.1f} s ({loaded.cpu_s:.1f} s CPU, {n} function{'s' if n > 1 else ''})"
    return f"  {loaded.family:<{width}}  {what:<52}  {description}"
