"""``wip-pin replay``: a trajectory file in Meshcat, live or as one standalone HTML file."""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
import webbrowser
from typing import TYPE_CHECKING

from wip_pin.atomic import atomic_output
from wip_pin.cli.common import add_robot_options, check_output_path, load_robot
from wip_pin.exceptions import OutputError, StateError
from wip_pin.simulation.trajectory import load_trajectory
from wip_pin.viewer.defaults import DEFAULT_EXPORT_FPS, DEFAULT_LIVE_FPS, LOOPBACK_HOST

if TYPE_CHECKING:
    from wip_pin.viewer.options import SceneOptions

#: Default time to wait for a browser before playing anyway [s].
DEFAULT_WAIT = 30.0
#: How often the kept-alive viewer checks that its server still runs [s].
KEEP_POLL_PERIOD = 0.5

_LIVE_ONLY = ("host", "port", "allow_remote", "keep", "wait", "no_open")


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "replay",
        help="replay a trajectory file in Meshcat (live, or as a standalone HTML file)",
        description=(
            "Replay a trajectory file (.npz, from 'wip-pin simulate') in Meshcat. Live (default): start a "
            "Meshcat server on 127.0.0.1 only, print its URL, wait for a browser, play the motion at real "
            "time (or --speed), then stop the server (or keep serving with --keep until Ctrl-C). "
            "Standalone (--html OUT): write one self-contained HTML file that plays from file:// with no "
            "server and no network request, with play/pause/seek controls; no server is started. "
            "Drawn: the robot (its URDF visuals, as Pinocchio loads them), the ground, the axle midpoint's "
            "path, the wheel contact points, the centre of mass and velocity arrows; the camera frames "
            "the whole motion, seen from the right of the direction of travel. By default the robot "
            "stored in the file is replayed; --params/--urdf name a robot the file must have been written for. "
            "A run of another rolling model (an .npz with t, q, urdf and root, such as 'wip-pin bicycle "
            "--simulate --out run.npz' writes) replays with its own URDF's visuals on the ground."
        ),
        epilog=(
            "examples: wip-pin replay run.npz | wip-pin replay run.npz --speed 0.5 --keep | "
            "wip-pin replay run.npz --html run.html"
        ),
    )
    parser.add_argument(
        "trajectory", metavar="FILE", help="trajectory file (.npz) of 'wip-pin simulate' or of a rolling model's run"
    )
    parser.add_argument("--html", metavar="OUT", help="write a standalone HTML replay to OUT instead of serving it")
    parser.add_argument(
        "--fps",
        type=float,
        default=None,
        help=f"frames per second (default {DEFAULT_LIVE_FPS:g} live, {DEFAULT_EXPORT_FPS:g} in the HTML file)",
    )
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed factor, 1 = real time (default 1)")
    parser.add_argument("--no-com", action="store_true", help="do not draw the centre of mass")
    parser.add_argument("--no-velocity", action="store_true", help="do not draw the velocity arrows")
    parser.add_argument(
        "--follow",
        action="store_true",
        help="keep the robot in the middle of the view at its own size (for long runs, where a view of the whole "
        "path shows it a few pixels tall)",
    )
    add_robot_options(parser)
    live = parser.add_argument_group("live viewer")
    live.add_argument(
        "--host",
        default=LOOPBACK_HOST,
        help="address the viewer listens on (default 127.0.0.1; any other needs --allow-remote)",
    )
    live.add_argument("--port", type=int, default=None, help="HTTP port (default: the first free one from 7000)")
    live.add_argument(
        "--allow-remote",
        action="store_true",
        help="allow a non-loopback --host: other machines can then open the viewer",
    )
    live.add_argument("--no-open", action="store_true", help="do not open a web browser")
    live.add_argument(
        "--wait",
        type=float,
        default=DEFAULT_WAIT,
        metavar="SECONDS",
        help=f"wait this long for a browser before playing anyway (default {DEFAULT_WAIT:g}; 0: do not wait)",
    )
    live.add_argument("--keep", action="store_true", help="after playing, keep serving until Ctrl-C")
    parser.set_defaults(func=run)


def _check_options(args: argparse.Namespace) -> SceneOptions:
    from wip_pin.viewer.options import SceneOptions, check_speed
    from wip_pin.viewer.sampling import check_frame_rate

    if args.html is not None:
        defaults = {"host": LOOPBACK_HOST, "port": None, "allow_remote": False, "keep": False, "wait": DEFAULT_WAIT}
        given = [f"--{name.replace('_', '-')}" for name, default in defaults.items() if getattr(args, name) != default]
        if given:
            raise StateError(given[0], getattr(args, given[0][2:].replace("-", "_")), "live replay only (drop --html)")
    if args.fps is not None:
        check_frame_rate(args.fps)
    check_speed(args.speed)
    if not (args.wait >= 0.0 and args.wait != float("inf")):
        raise StateError("--wait", args.wait, "a number of seconds >= 0")
    return SceneOptions(com=not args.no_com, velocity=not args.no_velocity, follow=args.follow)


def run(args: argparse.Namespace) -> int:
    from wip_pin.viewer.robot_check import load_trajectory_robot
    from wip_pin.viewer.run_kind import is_rolling_run

    # options, the trajectory and its robot are checked before the viewer's modules (meshcat,
    # Pinocchio's visualizers) are imported: a bad input is refused at once
    options = _check_options(args)
    for directory in args.package_dir or []:
        if not os.path.isdir(directory):
            raise StateError("--package-dir", directory, "an existing directory")
    if is_rolling_run(args.trajectory):
        return _run_rolling(args)
    trajectory = load_trajectory(args.trajectory)
    given = load_robot(args) if (args.params or args.urdf) else None
    wip = load_trajectory_robot(trajectory, args.trajectory, given, package_dirs=args.package_dir)
    if args.html is not None:
        if args.html == "-":
            raise OutputError("-", "--html writes a file and cannot write to standard output; give a file name")
        out = check_output_path(args, args.html)
        from wip_pin.viewer.export import export_html

        fps = args.fps if args.fps is not None else DEFAULT_EXPORT_FPS
        start = time.perf_counter()
        export_html(trajectory, out, fps=fps, speed=args.speed, options=options, wip=wip)
        size = os.path.getsize(out) / 1e6
        print(
            f"wrote {out} ({size:.2f} MB, {trajectory.duration:.2f} s at {fps:g} fps, "
            f"{time.perf_counter() - start:.2f} s): open it in a browser, no server needed",
            file=sys.stderr,
        )
        return 0
    return _run_live(
        args, lambda viewer, fps: viewer.show(trajectory, fps=fps, speed=args.speed, options=options, wip=wip)
    )


def _run_rolling(args: argparse.Namespace) -> int:
    """A run of any rolling model (the bicycle's, the engine's): its URDF's visuals and the ground."""
    from wip_pin.viewer.rolling_scene import build_rolling_html, load_rolling_run, show_rolling_run

    if args.params or args.urdf:
        raise StateError("--params/--urdf", args.params or args.urdf, "nothing: a rolling run file holds its URDF")
    run = load_rolling_run(args.trajectory, package_dirs=args.package_dir or ())
    if args.html is not None:
        out = check_output_path(args, args.html)

        fps = args.fps if args.fps is not None else DEFAULT_EXPORT_FPS
        text = build_rolling_html(run, fps=fps, speed=args.speed, title=f"Rolling replay: {os.path.basename(out)}")
        with atomic_output(out) as stream:
            stream.write(text.encode("utf-8"))
        size = os.path.getsize(out) / 1e6
        print(
            f"wrote {out} ({size:.2f} MB, {run.duration:.2f} s at {fps:g} fps): open it in a browser", file=sys.stderr
        )
        return 0
    return _run_live(args, lambda viewer, fps: show_rolling_run(viewer, run, fps=fps, speed=args.speed))


def _progress_printer(stream):
    """A ``progress(t, duration)`` callback that redraws one line on a terminal."""
    last = [-1.0]

    def progress(played: float, duration: float) -> None:
        if played - last[0] >= 0.25 or played >= duration:
            last[0] = played
            print(f"\rplaying {played:6.2f} / {duration:.2f} s", end="", file=stream, flush=True)

    return progress


def _run_live(args, show) -> int:
    """Serve, show the scene (``show(viewer, fps)``), wait for a browser, play, and keep serving if asked."""
    from wip_pin.viewer.live import LiveViewer
    from wip_pin.viewer.server import RemoteViewerWarning, check_host

    remote = check_host(args.host, args.allow_remote)
    if remote:
        print(
            f"wip-pin replay: warning: listening on {args.host}: other machines on the network can open the viewer",
            file=sys.stderr,
        )
    fps = args.fps if args.fps is not None else DEFAULT_LIVE_FPS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RemoteViewerWarning)  # warned above, in one line
        viewer = LiveViewer(args.host, args.port, allow_remote=args.allow_remote)
    with viewer:
        print(f"meshcat viewer: {viewer.url}", flush=True)
        show(viewer, fps)
        if not args.no_open:
            _open_browser(viewer.url)
        if args.wait > 0 and viewer.client_count() == 0:
            print(f"waiting up to {args.wait:g} s for a browser at {viewer.url} ...", file=sys.stderr, flush=True)
            if not viewer.wait_for_browser(args.wait):
                print("no browser connected: playing anyway", file=sys.stderr, flush=True)
        progress = _progress_printer(sys.stderr) if sys.stderr.isatty() else None
        report = viewer.play(speed=args.speed, controls=args.keep, progress=progress)
        if progress is not None:
            print(file=sys.stderr)
        print(
            f"played {report.duration:.2f} s in {report.wall_time:.2f} s "
            f"({report.shown} frames shown, {report.dropped} skipped to keep up)",
            flush=True,
        )
        if args.keep:
            print(f"serving {viewer.url} until Ctrl-C (the page's Controls > Animations replay it)", flush=True)
            try:
                while viewer.server.running:
                    time.sleep(KEEP_POLL_PERIOD)
            except KeyboardInterrupt:
                print("stopped the viewer", file=sys.stderr)
                return 0
            print("wip-pin replay: error: the meshcat server stopped", file=sys.stderr)
            return 2
    return 0


def _open_browser(url: str) -> None:
    """Open ``url`` in a browser when there is a display to show it on."""
    has_display = sys.platform in ("darwin", "win32") or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if not has_display:
        print(f"no display: open {url} in a browser", file=sys.stderr, flush=True)
        return
    try:
        webbrowser.open(url, new=2)
    except webbrowser.Error as exc:
        print(f"could not open a browser ({exc}): open {url}", file=sys.stderr, flush=True)
