"""The ``fuzzynav`` command line: thin commands over the library.

Exit status: 0 success (for ``run``: every robot arrived), 1 a run that did not
succeed, 2 bad input (one line on stderr naming the file, the field and the
reason; never a traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzynav.console import ProgressBar, int_at_least, rich_console
from fuzzynav.errors import InputError
from fuzzynav.version import __version__

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from fuzzynav.atomic import Writer


def _outcome_table(metrics: dict[str, Any]) -> Any:
    from rich.table import Table

    controller = metrics.get("controller", "fuzzy")
    table = Table(
        title=f"{metrics['scenario']} (config {metrics['config']}, controller {controller}, "
        f"seed {metrics['seed']})"
    )
    for col in (
        "robot",
        "outcome",
        "time to goal [s]",
        "path [units]",
        "path ratio",
        "min clearance",
        "OA time",
    ):
        text = col in ("robot", "outcome")
        table.add_column(col, justify="left" if text else "right", no_wrap=col == "robot")
    for r in metrics["robots"]:
        col = r["collision"]
        outcome = r["outcome"]
        if col:
            outcome += f" with {col['with']} at {col['time']:.1f} s"
        table.add_row(
            r["name"],
            outcome,
            "-" if r["time_to_goal"] is None else f"{r['time_to_goal']:.1f}",
            f"{r['path_length']:.1f}",
            "-" if r["path_ratio"] is None else f"{r['path_ratio']:.3f}",
            "-" if r["min_clearance"] is None else f"{r['min_clearance']:.2f}",
            f"{100 * r['oa_fraction']:.0f} %",
        )
    return table


#: ``save(name, writer) -> final path``: writes one output file (see ``_write_figures``).
Saver = Callable[[str, "Writer"], Path]


def _saver(out: Path) -> Saver:
    """Write files straight into the folder ``out``, each atomically."""
    from fuzzynav.atomic import atomic_write

    def save(name: str, writer: Writer) -> Path:
        atomic_write(out / name, writer)
        return out / name

    return save


def _png(fig: Figure, dpi: int) -> Writer:
    """A writer that saves ``fig`` as a PNG of ``dpi`` dots per inch."""
    return lambda p: fig.savefig(p, dpi=dpi, format="png")


def _write_figures(traj: Any, save: Saver, quiet: bool = False) -> tuple[list[Path], list[str]]:
    """Draw and write the run's figures; return the paths and the notices to print.

    A progress bar (on a terminal, after a second) counts the figures drawn and saved.
    """
    import matplotlib

    matplotlib.use("Agg")
    from fuzzynav.plot.run import figure_builders

    builders = figure_builders(traj)
    bar = ProgressBar(
        "drawing figures",
        enabled=not quiet,
        delay=1.0,
        amount="{task.completed:.0f}/{task.total:.0f} steps",
    )
    written, notices = [], []
    try:
        for k, (name, build) in enumerate(builders.items()):
            fig, notice = build()
            bar(2 * k + 1, 2 * len(builders))
            if notice:
                notices.append(f"{name}.png: {notice}")
            if fig is not None:
                written.append(save(f"{name}.png", _png(fig, dpi=130)))
            bar(2 * k + 2, 2 * len(builders))
    finally:
        bar.close()
    return written, notices


def cmd_run(args: argparse.Namespace) -> int:
    from fuzzynav.controllers import controller_names, make_controller
    from fuzzynav.io import load_config, load_scenario
    from fuzzynav.jit import prepare as prepare_kernels
    from fuzzynav.runlog import run_folder, write_run
    from fuzzynav.simulate import run, run_size_problem

    if args.controller not in controller_names():
        known = ", ".join(controller_names())
        raise InputError(None, "--controller", f"unknown {args.controller!r}; known: {known}")
    scenario = load_scenario(args.scenario)
    config = load_config(args.config)
    too_large = run_size_problem(scenario, config, args.log_every)
    if too_large is not None:  # before anything is written or allocated
        raise InputError(args.scenario, "time_limit", too_large)
    out = _output_dir(Path(args.out) if args.out else Path("runs") / scenario.name)
    con = rich_console(args.quiet)
    # The run folder is checked, and its staging folder made, before the simulation; it
    # replaces `out` as a whole once every file is written (see fuzzynav.runlog).
    with run_folder(out, overwrite=args.overwrite, field="--out", option="--overwrite") as folder:
        make_controller(args.controller, config)  # bad input fails here, before compiling
        prepare_kernels(  # says so if it compiles
            config, args.controller, quiet=args.quiet, pedestrians=bool(scenario.pedestrians)
        )
        bar = ProgressBar(
            scenario.name,
            enabled=not args.quiet,
            delay=1.0,
            amount="{task.completed:.1f}/{task.total:.0f} s simulated",
        )
        try:
            traj = run(
                scenario,
                config,
                seed=args.seed,
                controller=args.controller,
                progress=bar,
                log_every=args.log_every,
            )
        finally:
            bar.close()
        bar = ProgressBar(
            f"writing {out}",
            enabled=not args.quiet,
            delay=1.0,
            amount="{task.completed:.0f}/{task.total:.0f} files",
        )
        try:
            paths = write_run(traj, folder, progress=bar)
        finally:
            bar.close()
        figures: list[Path] = []
        notices: list[str] = []
        if not args.no_figures:
            figures, notices = _write_figures(traj, folder.write, args.quiet)
        if args.animate:
            figures.append(
                folder.write("run.gif", lambda p: _animate(traj, p, 20, 2.0, args.quiet))
            )
        if args.replay:
            figures.append(folder.write("replay.html", lambda p: _replay(traj, p)))
    metrics = traj.metrics() | {"controller": traj.controller}
    con.print(_outcome_table(metrics))
    for notice in notices:
        con.print(notice)
    con.print(f"{'success' if metrics['success'] else 'FAILED'}: files in {out}/")
    for p in [*paths.values(), *figures]:
        con.print(f"  {out / p.name}")
    return 0 if metrics["success"] else 1


def _animate(
    traj: Any,
    path: Path,
    fps: int,
    speed: float,
    quiet: bool,
    map_robot: str | None = None,
    source: str | None = None,
) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from fuzzynav.plot.animate import MapError, map_robot_index, save_animation

    if path.suffix.lower() not in (".gif", ".mp4"):
        raise InputError(str(path), "-o", "the animation must be a .gif or an .mp4 file")
    if map_robot is not None:
        try:
            map_robot_index(traj, map_robot)
        except MapError as err:
            raise InputError(source, "--map", str(err)) from None
    bar = ProgressBar(
        f"rendering {path.name}",
        enabled=not quiet,
        amount="{task.completed:.0f}/{task.total:.0f} frames",
    )
    try:
        return save_animation(traj, path, fps=fps, speed=speed, progress=bar, map_robot=map_robot)
    finally:
        bar.close()


def _replay(traj: Any, path: Path) -> int:
    from fuzzynav.replay import write_replay

    return write_replay(traj, path)


def cmd_animate(args: argparse.Namespace) -> int:
    from fuzzynav.runlog import load_run

    run_dir = Path(args.run_dir)
    traj = load_run(run_dir)
    out = Path(args.out) if args.out else run_dir / "run.gif"
    n = _animate(traj, out, args.fps, args.speed, args.quiet, args.map, str(run_dir))
    rich_console(args.quiet).print(f"wrote {out} ({n} frames at {args.fps} fps, {args.speed}x)")
    return 0


def cmd_frames(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from fuzzynav.atomic import atomic_write
    from fuzzynav.plot.animate import auto_times, frame_grid
    from fuzzynav.runlog import load_run

    run_dir = Path(args.run_dir)
    traj = load_run(run_dir)
    if args.auto or not args.times:
        times = auto_times(traj)
    else:
        times = args.times
        end = float(traj.t[-1])
        bad = [t for t in times if not 0.0 <= t <= end]
        if bad:
            raise InputError(None, "--times", f"{bad[0]} s is outside the run (0 to {end:.1f} s)")
    out = Path(args.out) if args.out else run_dir / "frames.png"
    fig = frame_grid(traj, times)
    atomic_write(out, lambda p: fig.savefig(p, dpi=110, format="png"))
    rich_console().print(
        f"wrote {out} ({len(times)} frames: {', '.join(f'{t:g}' for t in times)} s)"
    )
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from fuzzynav.runlog import load_run

    run_dir = Path(args.run_dir)
    traj = load_run(run_dir)
    out = Path(args.out) if args.out else run_dir / "replay.html"
    size = _replay(traj, out)
    rich_console().print(f"wrote {out} ({size / 1024:.0f} KiB, self-contained)")
    return 0


def _times(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected times in seconds like 5,10,15; got {text!r}"
        ) from None
    if not values or any(v != v for v in values):
        raise argparse.ArgumentTypeError(f"expected times in seconds like 5,10,15; got {text!r}")
    return values


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _fps(text: str) -> int:
    value = _seed(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def cmd_scenarios(args: argparse.Namespace) -> int:
    if args.scenarios_command == "families":
        return _cmd_families()
    if args.scenarios_command == "generate":
        return _cmd_generate(args)
    from fuzzynav.io import builtin_scenarios

    con = rich_console()
    for name, desc in builtin_scenarios().items():
        con.print(f"{name:22s} {desc}")
    return 0


def _cmd_families() -> int:
    from fuzzynav.families import family_description, family_names, family_parameters

    con = rich_console()
    for name in family_names():
        con.print(f"{name:12s} {family_description(name)}", soft_wrap=True)
        params = ", ".join(f"{k}={_yaml_scalar(v)}" for k, v in family_parameters(name).items())
        con.print(f"{'':12s}   {params}", soft_wrap=True)
    return 0


def _yaml_scalar(value: Any) -> str:
    import yaml

    return str(yaml.safe_dump(value, default_flow_style=True)).removesuffix("\n...\n").strip()


def _param(text: str) -> tuple[str, Any]:
    """``key=value`` of ``--param``; the value is read as a YAML scalar (8, 0.5, null)."""
    from fuzzynav.io import load_yaml

    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    try:
        value = load_yaml(raw) if raw.strip() else None  # the one strict YAML reader
    except InputError:
        raise argparse.ArgumentTypeError(f"{key}: not a YAML scalar: {raw!r}") from None
    if isinstance(value, list | dict):
        raise argparse.ArgumentTypeError(f"{key}: expected a single value, got {raw!r}")
    return key.strip(), value


def _cmd_generate(args: argparse.Namespace) -> int:
    from fuzzynav.atomic import atomic_write
    from fuzzynav.families import FamilyError, generate
    from fuzzynav.io import dump_scenario

    params: dict[str, Any] = {}
    for key, value in args.param or []:
        if key in params:
            raise InputError(args.family, f"--param {key}", "given twice")
        params[key] = value
    try:
        scenario = generate(args.family, args.seed, **params)
    except FamilyError as err:
        field = f"--param {err.param}" if err.param and err.param != "seed" else ""
        field = "--seed" if err.param == "seed" else field
        raise InputError(args.family, field, err.reason) from None
    text = dump_scenario(scenario)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if out.is_dir():
        raise InputError(str(out), "-o", "is a folder; give a file name, e.g. scenario.yaml")
    if not out.parent.is_dir():
        raise InputError(str(out), "-o", f"the folder {out.parent} does not exist")
    atomic_write(out, lambda p: p.write_text(text, encoding="utf-8"))
    rich_console().print(
        f"wrote {out}: {scenario.name} ({len(scenario.robots)} robots, "
        f"time limit {scenario.time_limit:.1f} s)"
    )
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from fuzzynav.io import load_scenario

    s = load_scenario(args.scenario)
    rich_console().print(
        f"{args.scenario}: ok: {len(s.robots)} robots, {len(s.static_obstacles)} static, "
        f"{len(s.moving_obstacles)} moving and {len(s.polygon_obstacles)} polygon obstacles, "
        f"{s.wall_kinds().count('wall')} walls"
        + (f", {len(s.pedestrians)} pedestrians" if s.pedestrians else "")
        + (f", {len(s.moving_polygons)} moving polygons" if s.moving_polygons else ""),
        soft_wrap=True,
    )
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from fuzzynav.runlog import load_run

    run_dir = Path(args.run_dir)
    traj = load_run(run_dir)
    out = _output_dir(Path(args.out) if args.out else run_dir)
    out.mkdir(parents=True, exist_ok=True)
    con = rich_console()
    con.print(f"{run_dir}: {traj.scenario.name}, controller {traj.controller}, seed {traj.seed}")
    written, notices = _write_figures(traj, _saver(out))
    for notice in notices:
        con.print(notice)
    for p in written:
        con.print(f"wrote {p}")
    return 0


def _load_controller(name: str) -> Any:
    """A fuzzy system by built-in name or YAML path; bad ones raise :class:`InputError`."""
    from fuzzynav.fuzzy.yaml_io import load_system

    try:
        return load_system(name)
    except FileNotFoundError:
        raise InputError(name, "", "no such file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(name, "", f"unreadable: {err}") from None
    except ValueError as err:
        # The messages of load_system start with the file when there is one.
        reason = str(err).removeprefix(f"{name}: ")
        raise InputError(name, "", reason) from None


def cmd_controllers(args: argparse.Namespace) -> int:
    from fuzzynav.fuzzy.yaml_io import dump_system

    if args.action in ("export", "import"):  # FLL / FCL files: fuzzynav/cli_interop.py
        from fuzzynav import cli_interop

        if args.action == "export":
            return cli_interop.cmd_export(args, _load_controller)
        return cli_interop.cmd_import(args)
    if args.format is not None:
        raise InputError(None, "--format", f"is for export and import, not {args.action}")
    names = args.names or ["oa_flc", "to_flc"]
    systems = [_load_controller(name) for name in names]  # every name checked first
    if args.action == "show":
        # Machine-readable: plain writes, never wrapped at the terminal's width; several
        # systems are one YAML stream of documents.
        sys.stdout.write("---\n".join(dump_system(system) for system in systems))
        return 0
    import matplotlib

    matplotlib.use("Agg")
    from fuzzynav.atomic import atomic_write
    from fuzzynav.plot.fuzzy import controller_figure

    con = rich_console()
    out = Path(args.out or ".")
    out.mkdir(parents=True, exist_ok=True)
    for system in systems:
        path = out / f"{system.name}.png"
        fig = controller_figure(system)
        atomic_write(path, _png(fig, dpi=120))
        con.print(f"wrote {path}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from fuzzynav.bench.command import bench

    return bench(args)


def cmd_tune(args: argparse.Namespace) -> int:
    from fuzzynav.tune.command import tune

    return tune(args)


def cmd_report(args: argparse.Namespace) -> int:
    from fuzzynav.bench.report import report_command

    return report_command(args.db, args.out, worst=args.worst)


_seed = int_at_least(0)
_log_every = int_at_least(0)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other error."""

    def error(self, message: str) -> Any:
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def _output_dir(path: Path) -> Path:
    if path.exists() and not path.is_dir():
        raise InputError(str(path), "--out", "exists and is not a folder")
    return path


def cmd_convert_irsim(args: argparse.Namespace) -> int:
    from fuzzynav.bridges.irsim import scenario_from_irsim
    from fuzzynav.io import dump_scenario

    given = {} if args.v_max is None else {"v_max": args.v_max}
    scenario = scenario_from_irsim(
        args.world, name=args.name, scale=args.scale, arena_walls=args.walls, **given
    )
    return _write_scenario(scenario, dump_scenario(scenario), args.out)


def _write_scenario(scenario: Any, text: str, out_arg: str | None) -> int:
    """Print ``text`` (a scenario's YAML) or write it atomically to ``out_arg``."""
    from fuzzynav.atomic import atomic_write

    if out_arg is None:
        sys.stdout.write(text)
        return 0
    out = Path(out_arg)
    if out.is_dir():
        raise InputError(str(out), "-o", "is a folder; give a file name, e.g. scenario.yaml")
    if not out.parent.is_dir():
        raise InputError(str(out), "-o", f"the folder {out.parent} does not exist")
    atomic_write(out, lambda p: p.write_text(text, encoding="utf-8"))
    rich_console().print(
        f"wrote {out}: {scenario.name} ({len(scenario.robots)} robots, "
        f"time limit {scenario.time_limit:.1f} s)"
    )
    return 0


def cmd_compile(args: argparse.Namespace) -> int:
    from fuzzynav.jit import main as compile_main

    return compile_main(["--quiet"] if args.quiet else [])


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="fuzzynav",
        description="Fuzzy-logic navigation of multiple mobile robots (Zhao & Lee, 2017).",
    )
    p.add_argument("--version", action="version", version=f"fuzzynav {__version__}")
    sub = p.add_subparsers(dest="command", required=True, help="what to do (COMMAND -h for more)")

    r = sub.add_parser("run", help="simulate a scenario and write its run directory")
    r.add_argument("scenario", help="built-in name (see `fuzzynav scenarios`) or YAML path")
    r.add_argument("--out", "-o", help="run directory (default: runs/SCENARIO_NAME)")
    r.add_argument("--seed", type=_seed, default=None, help="seed (default: the scenario's)")
    r.add_argument(
        "--config",
        default="default",
        help="built-in config (default, paper-literal, noisy, noisy-fix, continuous) or YAML path "
        "(default: %(default)s)",
    )
    r.add_argument(
        "--controller",
        default="fuzzy",
        help="fuzzy (the paper's navigator), fuzzy-plus (tracking, map, manners; "
        "fuzzy-plus-no-PART switches a part off), goal, apf, vfh, dwa, orca, orca-oracle "
        "(orca needs the orca extra: pip install 'fuzzynav[orca]') (default: %(default)s)",
    )
    r.add_argument(
        "--log-every",
        type=_log_every,
        default=1,
        metavar="K",
        help="log every K-th tick; 1 = every tick, 0 = outcomes only (first and final "
        "state; events are exact at every level) (default: %(default)s)",
    )
    r.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing run folder (as a whole, atomically)",
    )
    r.add_argument("--no-figures", action="store_true", help="write the log only")
    r.add_argument("--animate", action="store_true", help="also write run.gif (20 fps, 2x)")
    r.add_argument("--replay", action="store_true", help="also write replay.html")
    r.add_argument("--quiet", "-q", action="store_true", help="print nothing; use the exit status")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser(
        "scenarios", help="list the built-in scenarios, list or generate scenario families"
    )
    s.set_defaults(func=cmd_scenarios)
    ssub = s.add_subparsers(
        dest="scenarios_command", required=False, help="without one: list the built-in scenarios"
    )
    ssub.add_parser("families", help="list the scenario families and their parameters")
    gen = ssub.add_parser("generate", help="write a scenario of a family (YAML)")
    gen.add_argument("family", help="a family name (see `fuzzynav scenarios families`)")
    gen.add_argument("--seed", type=_seed, default=0, help="seed (default: %(default)s)")
    gen.add_argument(
        "--param", "-p", type=_param, action="append", metavar="KEY=VALUE",
        help="a family parameter (repeatable); the value is read as YAML, e.g. n=8",
    )  # fmt: skip
    gen.add_argument("--out", "-o", help="YAML file to write (default: standard output)")

    c = sub.add_parser("check", help="validate a scenario without running it")
    c.add_argument("scenario", help="built-in name (see `fuzzynav scenarios`) or YAML path")
    c.set_defaults(func=cmd_check)

    pl = sub.add_parser("plot", help="redraw the figures of a saved run")
    pl.add_argument("run_dir", help="a run directory written by `fuzzynav run`")
    pl.add_argument("--out", "-o", help="where to write the figures (default: RUN_DIR)")
    pl.set_defaults(func=cmd_plot)

    an = sub.add_parser("animate", help="animate a saved run (GIF or MP4)")
    an.add_argument("run_dir", help="a run directory written by `fuzzynav run`")
    an.add_argument(
        "--out",
        "-o",
        help="run.gif or run.mp4 (MP4 needs the mp4 extra: pip install 'fuzzynav[mp4]') "
        "(default: RUN_DIR/run.gif)",
    )
    an.add_argument(
        "--fps", type=_fps, default=20, help="frames per second, whole (default: %(default)s)"
    )
    an.add_argument(
        "--speed",
        type=_positive,
        default=1.0,
        help="simulated seconds per second of video (default: %(default)s)",
    )
    an.add_argument(
        "--map",
        metavar="ROBOT",
        help="draw this robot's occupancy map under the scene (the latest map its controller "
        "logged at or before each frame; e.g. fuzzy-plus)",
    )
    an.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    an.set_defaults(func=cmd_animate)

    fr = sub.add_parser("frames", help="a grid of snapshots of a saved run (Fig. 11 a-j)")
    fr.add_argument("run_dir", help="a run directory written by `fuzzynav run`")
    fr.add_argument("--times", type=_times, help="comma-separated times [s], e.g. 5,10,15")
    fr.add_argument("--auto", action="store_true", help="pick the moments robots enter OA")
    fr.add_argument("--out", "-o", help="PNG file (default: RUN_DIR/frames.png)")
    fr.set_defaults(func=cmd_frames)

    rp = sub.add_parser("replay", help="write a self-contained HTML replay of a saved run")
    rp.add_argument("run_dir", help="a run directory written by `fuzzynav run`")
    rp.add_argument("--out", "-o", help="HTML file (default: RUN_DIR/replay.html)")
    rp.set_defaults(func=cmd_replay)

    ct = sub.add_parser(
        "controllers", help="show, plot, export (FLL/FCL) or import the fuzzy controllers"
    )
    ct.add_argument(
        "action",
        choices=["show", "plot", "export", "import"],
        help="show: print the YAML; plot: membership functions and control surfaces; "
        "export NAME: one fuzzy system as fuzzylite FLL or IEC 61131-7 FCL; import FILE: an "
        "FLL/FCL file as fuzzynav YAML (docs/interop.md)",
    )
    ct.add_argument(
        "names",
        nargs="*",
        help="built-in names or YAML paths (show/plot default: oa_flc to_flc; export: one "
        "fuzzy system, not a navigator); import: one .fll or .fcl file",
    )
    ct.add_argument(
        "--out",
        "-o",
        help="plot: folder (default: .); export/import: output file (default: stdout)",
    )
    ct.add_argument(
        "--format",
        choices=["fll", "fcl"],
        help="export/import: the exchange format (default: from the file suffix)",
    )
    ct.set_defaults(func=cmd_controllers)

    from fuzzynav.bench import command as bc

    b = sub.add_parser("bench", help="run a benchmark suite into SQLite (resumes when rerun)")
    b.add_argument(
        "--suite",
        required=True,
        help="built-in suite (smoke, standard, standard-noisy, standard-noisy-fix, dev, tune, "
        "tune-plus) or YAML path",
    )
    b.add_argument("--planners", type=bc.planners_arg, help="e.g. fuzzy,apf (default: suite's)")
    b.add_argument("--seeds", type=bc.seeds_arg, help="N (0..N-1), A..B or 3,5,8 (default: suite)")
    b.add_argument("--workers", type=bc.workers_arg, help="local processes (default: all cores)")
    b.add_argument(
        "--batch",
        type=bc.batch_arg,
        default=None,
        help="worlds stepped together per work unit for batchable planners (fuzzy, goal, "
        "apf, vfh, dwa); same rows as one by one; default 1, each run alone (50 is about "
        "twice as fast)",
    )
    b.add_argument("--db", default="results.sqlite", help="results database (default: %(default)s)")
    b.add_argument(
        "--scheduler",
        help="address of an existing Dask scheduler, e.g. tcp://127.0.0.1:8786 (needs the dask "
        "extra; see docs/dask.md before connecting to one) (default: $FUZZYNAV_SCHEDULER, "
        "else local processes)",
    )
    b.add_argument("--retry-errors", action="store_true", help="rerun stored error/timeout runs")
    b.add_argument("--quiet", "-q", action="store_true", help="no progress bar; summary only")
    b.set_defaults(func=cmd_bench)

    from fuzzynav.tune import command as tc

    tu = sub.add_parser(
        "tune", help="tune a navigator's fuzzy controllers with CMA-ES (resumes when rerun)"
    )
    tc.add_arguments(tu)
    tu.set_defaults(func=cmd_tune)

    cv = sub.add_parser("convert", help="convert another simulator's world to a scenario")
    cvsub = cv.add_subparsers(dest="convert_from", required=True, help="the world's simulator")
    ci = cvsub.add_parser(
        "irsim", help="an IR-SIM world YAML (see docs/irsim.md for what is supported)"
    )
    ci.add_argument("world", help="the IR-SIM world YAML file")
    ci.add_argument("--out", "-o", help="scenario YAML to write (default: standard output)")
    ci.add_argument("--name", help="the scenario's name (default: the file name)")
    ci.add_argument(
        "--scale",
        type=_positive,
        help="units per metre (default: 4 / the first robot's radius, so that it becomes "
        "a robot of radius 4 units)",
    )
    ci.add_argument(
        "--v-max",
        type=_positive,
        help="the wheel speed limit [units/s] of the configuration you will run with; "
        "moving obstacles' speeds are written as multiples of it (default: the default "
        "configuration's robot.v_max, 4)",
    )
    ci.add_argument("--walls", action="store_true", help="make the world's four sides walls")
    ci.set_defaults(func=cmd_convert_irsim)

    cp = sub.add_parser("compile", help="compile the numba kernels now (else the first run does)")
    cp.add_argument(
        "--quiet", "-q", action="store_true", help="print nothing (no progress, no paths)"
    )
    cp.set_defaults(func=cmd_compile)

    rep = sub.add_parser("report", help="tables and plots of a benchmark's results database")
    rep.add_argument("db", help="results database written by `fuzzynav bench`")
    rep.add_argument("--out", "-o", help="also write report.md and PNG figures in this folder")
    rep.add_argument(
        "--worst",
        type=_seed,
        default=3,
        help="worst-case path graphs per family, with --out (default: %(default)s)",
    )
    rep.set_defaults(func=cmd_report)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fuzzynav`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except InputError as err:
        print(f"fuzzynav: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # e.g. an output folder that is a file, not writable, or full
        reason = err.strerror or str(err) or type(err).__name__
        where = f"{err.filename}: " if err.filename is not None else ""
        print(f"fuzzynav: error: {where}{reason}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fuzzynav: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
