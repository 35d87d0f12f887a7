"""The ``virbot`` command. Argument parsing lives here, the work elsewhere, so tests call
``main([...])`` in-process. User mistakes (VirbotError) print one line and exit 2.

Conventions every command keeps: what it was asked for goes to standard output (CDs, events,
answers, tables; with ``--json`` one JSON object a line, schemas/); notes about the run go to
standard error through logging (``-q`` leaves only errors, ``-v`` adds timings); a command
that makes an event stream also writes it to ``--events FILE``, and its times never decrease.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .core.errors import VirbotError
from .core.files import png_path
from .core.vocabulary import USER

if TYPE_CHECKING:
    from .app.house import House
    from .app.session import SessionResult
    from .core.events import Event
    from .house.trajectory import Header

Command = Callable[[argparse.Namespace], int]
log = logging.getLogger("virbot")


class _Stream:
    """Where a command's events go as they come: printed (its lines, or JSON Lines with
    ``--json``; nothing with ``--quiet``) and into ``--events FILE``. ``print`` may be a
    progress bar's, which keeps the bar below the lines."""

    def __init__(self, args: argparse.Namespace, stack: ExitStack, print_line: Callable[[str], None] = print) -> None:
        from .core.events import EventsFile

        self.file = stack.enter_context(EventsFile(args.events)) if getattr(args, "events", None) else None
        self.json = bool(getattr(args, "json", False))
        self.quiet = bool(args.quiet)
        self.print_line = print_line

    def __call__(self, e: Event, show: bool = True) -> None:
        """``e`` into the file, and printed when ``show`` (a caller printing it its own way)."""
        from .core.events import json_line

        if self.file:
            self.file.write(e)
        if show and not self.quiet:
            self.print_line(json_line(e).rstrip("\n") if self.json else e.line())


def _understand(args: argparse.Namespace) -> int:
    from .app.house import House

    choice = House(args.scene).understand(args.hypotheses, args.speaker, args.context)
    if args.explain:
        for reading, verdict in zip(choice.readings, choice.verdicts):
            ignored = f" (ignored: {' '.join(reading.ignored)})" if reading.ignored else ""
            _note(args)(f"# {reading.hypothesis!r}: {verdict}{ignored}")
    for cd in choice.cds:
        print(json.dumps(cd.to_json()) if args.json else cd)
    return 0 if choice.chosen else 1


DEMO_QUESTIONS = ("Where is the newspaper?", "Who has the bread?", "Where is the food?",
                  "What is the mother doing?", "Did the mother use a glass for the milk?")
"""What the mother asks the robot once breakfast is served."""


class _Watchers:
    """What records a session besides its stream: ``--mcap``'s file and ``--plot``'s
    recorder. Each sees every event, and every frame through a wrapper round the house's
    simulation (stacked when both are asked for)."""

    def __init__(self, args: argparse.Namespace, house: House, stack: ExitStack, user: str,
                 header: Header | None, stem: str) -> None:
        """``header``: that of the recorded user the session replays, if any (it goes into the
        MCAP file); ``stem``: the plots' file names begin with it."""
        self.args = args
        self.stem = stem
        self.title = f"{stem}: {user} in the {house.scene.name}"
        self.mcap = self.plot = None
        if args.mcap:
            from .viewer.mcap_log import McapLog, header_metadata, session_metadata

            metadata = header_metadata(header) if header else session_metadata(house.scene.name, user)
            every = args.every if getattr(args, "snapshots", None) else None
            self.mcap = stack.enter_context(McapLog(args.mcap, house.scene, snapshots_every=every,
                                                    camera=getattr(args, "camera", "kitchen"),
                                                    size=getattr(args, "size", (640, 480)), metadata=metadata))
        if args.plot:
            from .viewer.plots import PlotRecorder

            self.plot = PlotRecorder()
        self.sim: Any = None
        if self.mcap or self.plot:
            self.sim = house.sim
            for watcher in (self.mcap, self.plot):
                if watcher:
                    self.sim = watcher.watch(self.sim)

    def on_event(self, e: Event) -> None:
        for watcher in (self.mcap, self.plot):
            if watcher:
                watcher.on_event(e)

    def finish(self) -> None:
        """Close the MCAP file and draw the plots; say where they went."""
        if self.mcap:
            done = self.mcap.close()
            log.info(f"# {done.path}: " + ", ".join(f"{n} {topic}" for topic, n in done.messages.items()))
        if self.plot:
            line, top = self.plot.write(self.args.plot, self.stem, self.title)
            log.info(f"# plots: {line} {top}")


def _note(args: argparse.Namespace) -> Callable[[str], None]:
    """How a command prints a comment line (``# ...``) beside its results: on standard output
    among them, but to standard error under ``--json``, which keeps standard output JSON."""
    return log.warning if args.json else print


def _demo(args: argparse.Namespace) -> int:
    """The main job: the bundled breakfast replayed in the SAPIEN house, understood, planned
    and carried out by the robot, then the mother's questions answered; the event stream
    (questions and answers too) and snapshots go to --out."""
    from .app.house import House
    from .app.session import answer
    from .house.sim import render_unavailable

    args.out.mkdir(parents=True, exist_ok=True)
    why = render_unavailable()
    if why:
        log.info(f"# no snapshots: {why}")
    args.events = args.out / "events.jsonl"
    replay = argparse.Namespace(trajectory="breakfast-mother", snapshots=None if why else args.out / "snapshots",
                                every=args.every, camera="kitchen", size=(640, 480), quiet=args.quiet, audio=None,
                                mcap=args.mcap, plot=args.out if args.plot else None)
    house = House(visual=not why)
    with ExitStack() as stack:
        stream = _Stream(args, stack)
        session, shots, watchers = _run_replay(replay, house, stream, stack)
        if not why:  # the robot works on after the user's trajectory ends: show how it left things
            from .core.images import save_png

            for camera in ("house", "robot"):
                save_png(house.sim.render(camera, 640, 480), replay.snapshots / f"{camera}-final.png")
            log.info(f"# {shots + 2} snapshots in {replay.snapshots}")
        replies = [answer(session.interface, session.end, "mother", q) for q in DEMO_QUESTIONS]
        for reply in replies:  # as `virbot ask` shows them; each event goes into the events file
            for e in reply.events:
                stream(e, show=args.json)
                watchers.on_event(e)
            if not (args.json or args.quiet):
                print("\n".join(reply.lines()))
        watchers.finish()
    log.info(f"# events in {args.events}")
    if session.dropped:
        log.error(f"virbot: {_dropped(len(session.dropped))}")
    return 1 if session.dropped or not all(r.answered for r in replies) else 0


def _check(args: argparse.Namespace) -> int:
    """The named files, each by its kind; without any, every data file the project ships."""
    from .app.check import check_all, check_files

    problems, checked = check_files(args.files, args.scene) if args.files else check_all()
    for p in problems:
        print(p, file=sys.stderr)
    what = "file" if args.files else "data file"
    print(f"checked {checked} {what}{'s' * (checked != 1)}: {len(problems) or 'no'} "
          f"problem{'s' * (len(problems) != 1)}")
    return 2 if problems else 0  # mistakes in the user's files, as everywhere


def _person(name: str) -> str:
    """A --speaker: a person of the house's vocabulary, or "user" for someone unknown."""
    from .core.vocabulary import load_vocabulary

    vocabulary = load_vocabulary()
    if name == "user" or vocabulary.kind(name) == "person":
        return name
    people = ", ".join(e.name for e in vocabulary.of_kind("person"))
    raise argparse.ArgumentTypeError(f"unknown person {name!r} (people: {people}, or user)")


def _size(text: str) -> tuple[int, int]:
    w, _, h = text.lower().partition("x")
    if not (w.isdigit() and h.isdigit() and 16 <= int(w) <= 4096 and 16 <= int(h) <= 4096):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 640x480, not {text!r}")
    return int(w), int(h)


def _seconds(positive: bool) -> Callable[[str], float]:
    """An argparse type: a finite number of seconds, above zero or at least zero."""
    def parse(text: str) -> float:
        v = _float(text)
        if not math.isfinite(v) or v < 0 or (positive and v == 0):
            raise argparse.ArgumentTypeError(f"expected a {'positive' if positive else 'non-negative'} number of "
                                             f"seconds, not {text!r}")
        return v
    return parse


def _float(text: str) -> float:
    """The number an argument spells, NaN when it spells none (the types then refuse it)."""
    try:
        return float(text)
    except ValueError:
        return math.nan


def _utterance(text: str) -> str:
    """An argparse type: something a person says to the robot (a sentence or a few, not a book)."""
    from .house.trajectory import MAX_UTTERANCE

    if len(text) > MAX_UTTERANCE:
        raise argparse.ArgumentTypeError(f"an utterance of {len(text)} characters: at most {MAX_UTTERANCE}")
    return text


def _folder(text: str) -> Path:
    """An argparse type: a folder that is there (--audio-dir)."""
    if not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"no such folder: {text!r}")
    return Path(text)


AUDIO_DIR_HELP = "speech records may also name audio files in this folder (else only in the trajectory's own)"


def _seed(text: str) -> int:
    """An argparse type: a random seed, a whole number from 0."""
    if not text.isdigit() or len(text) > 18:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0, not {text!r}")
    return int(text)


def _count(text: str) -> int:
    """An argparse type: how many commands, 1 or more."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"not a count of commands: {text!r} (1 or more)")
    return n


def _port(text: str) -> int:
    """An argparse type: a TCP port a user may listen on."""
    if not (text.isdigit() and 1024 <= int(text) <= 65535):
        raise argparse.ArgumentTypeError(f"expected a port from 1024 to 65535, not {text!r}")
    return int(text)


def _rate(text: str) -> float:
    """An argparse type: frames per second, as a trajectory header allows them."""
    from .house.trajectory import MAX_RATE_HZ

    v = _float(text)
    if not (math.isfinite(v) and 0 < v <= MAX_RATE_HZ):
        raise argparse.ArgumentTypeError(f"expected frames per second above 0 and up to {MAX_RATE_HZ:g}, not {text!r}")
    return v


def _replay(args: argparse.Namespace) -> int:
    """Replay a trajectory in the SAPIEN house; print (and save) the events as they come."""
    with ExitStack() as stack:
        bar = _progress(args, stack)
        stream = _Stream(args, stack, bar.write if bar else print)
        session, shots, watchers = _run_replay(args, None, stream, stack, bar)
        watchers.finish()
    if args.snapshots:
        log.info(f"# {shots} snapshots in {args.snapshots}")
    if session.dropped:
        log.error(f"virbot: {_dropped(len(session.dropped))}")
    return 1 if session.dropped else 0


def _progress(args: argparse.Namespace, stack: ExitStack) -> Any:
    """A progress bar over the trajectory's frames when a person watches (a terminal, not -q)."""
    if not sys.stdout.isatty() or args.quiet:
        return None
    from tqdm import tqdm

    from .house.trajectory import resolve

    with open(resolve(args.trajectory), "rb") as f:
        total = sum(1 for _ in f) - 1
    return stack.enter_context(tqdm(total=total, unit="frame", leave=False))


def _run_replay(args: argparse.Namespace, house: House | None, stream: _Stream, stack: ExitStack,
                bar: Any = None) -> tuple[SessionResult, int, _Watchers]:
    """The replay of `replay` and `demo` (in ``house``, else one built for the trajectory),
    its events into ``stream`` and the watchers (--mcap, --plot, finished by the caller, who
    may have more to show them): how the session ended, and how many snapshots it took."""
    from .app.house import House
    from .house.trajectory import open_trajectory, resolve

    path = resolve(args.trajectory)
    started = time.perf_counter()
    house = house or House.for_trajectory(path, visual=args.snapshots is not None)
    log.debug(f"# house built in {time.perf_counter() - started:.2f} s")
    with open_trajectory(path) as reader:
        header = reader.header
    watchers = _Watchers(args, house, stack, header.user, header, path.stem)
    replies = None
    if args.audio:
        from .speech.voices import ReplyRecorder

        replies = ReplyRecorder(args.audio)

    def on_event(e: Event) -> None:
        stream(e)
        watchers.on_event(e)
        if replies:
            replies(e)

    started = time.perf_counter()
    session = house.replay(path, on_event=on_event, snapshots=args.snapshots, every=args.every,
                           camera=args.camera, size=args.size, keep_events=False,
                           on_frame=(lambda t: bar.update()) if bar else None, sim=watchers.sim)
    assert session.replay is not None
    log.debug(f"# replayed {session.replay.duration:.1f} s of trajectory ({session.end:.1f} s with the robot's "
              f"work after it) in {time.perf_counter() - started:.2f} s")
    if replies:
        log.info(f"# {len(replies.written)} robot replies spoken into {args.audio}")
    return session, len(session.replay.snapshots), watchers


def _dropped(n: int) -> str:
    return f"the session ended with {n} goal{'s' * (n != 1)} not done (each a 'goal dropped' event)"


def _snapshot(args: argparse.Namespace) -> int:
    """Off-screen pictures from named cameras, at the start or into a trajectory: every
    camera at every time, from one scene build and one replay."""
    from .app.house import House
    from .app.replay import Shot
    from .house.trajectory import resolve

    if args.at and args.trajectory is None:
        raise VirbotError("--at needs --trajectory")
    if args.scene is not None and args.trajectory is not None:
        raise VirbotError("--scene or --trajectory, not both (a trajectory names its scene)")
    times: list[float | None] = list(dict.fromkeys(args.at)) if args.at else [None]
    asked = list(dict.fromkeys(args.camera or [None]))  # None: the scene's first fixed camera
    one = len(asked) == 1 and len(times) == 1
    if one and args.out.suffix.lower() != ".png":
        raise VirbotError(f"one picture is a PNG: name a .png file, not {str(args.out)!r}")
    if not one and args.out.suffix.lower() == ".png":
        raise VirbotError(f"{len(asked) * len(times)} pictures go into a folder: --out DIR, "
                          "not a .png file")
    trajectory = resolve(args.trajectory) if args.trajectory else None
    started = time.perf_counter()
    house = House.for_trajectory(trajectory, visual=True, shader=args.shader) if trajectory \
        else House(args.scene or "kitchen", visual=True, shader=args.shader)
    house.sim  # noqa: B018 -- built now, so the timings below say what the pictures cost
    log.debug(f"# {_since_start()}: the house built in {time.perf_counter() - started:.2f} s "
              "(scene files, SAPIEN scene, renderer)")
    cameras = [c or house.first_camera for c in asked]

    def name(camera: str, at: float | None) -> Path:
        return args.out / (f"{camera}-{at:07.2f}.png" if at is not None else
                           f"{camera}-end.png" if trajectory else f"{camera}.png")

    shots = [Shot(c, t, args.out if one else name(c, t)) for t in times for c in cameras]
    started = time.perf_counter()
    written = house.snapshots(shots, trajectory, args.size)
    log.debug(f"# {_since_start()}: {len(written)} picture{'s' * (len(written) != 1)} in "
              f"{time.perf_counter() - started:.2f} s")
    if not one:
        log.info(f"# {len(written)} pictures in {args.out}")
    return 0


_STARTED = time.perf_counter()
"""When this module was imported: for one-shot commands, about when the process began."""


def _since_start() -> str:
    return f"{time.perf_counter() - _STARTED:.2f} s"


def _simulate(args: argparse.Namespace) -> int:
    """Act a storyboard out into a trajectory file."""
    from .house.trajectory import save_trajectory
    from .house.usersim import load_story, simulate

    trajectory = simulate(load_story(args.story))
    save_trajectory(trajectory, args.out)
    print(f"{args.out}: {trajectory.summary()}")
    return 0


def _import_csv(args: argparse.Namespace) -> int:
    """A VR logger's CSV pose stream as a trajectory file."""
    from .house.trajectory import import_csv, save_trajectory

    trajectory = import_csv(args.csv, args.user, args.scene, args.rate)
    save_trajectory(trajectory, args.out)
    print(f"{args.out}: {trajectory.summary()}")
    return 0


def _import_bag(args: argparse.Namespace) -> int:
    """A VR user's ROS 2 bag (tf or PoseStamped poses, String speech) as a trajectory file."""
    from .house.rosbag import import_bag
    from .house.trajectory import save_trajectory

    trajectory = import_bag(args.bag, args.user, args.head, args.left, args.right, scene=args.scene,
                            speech=args.speech, grip_left=args.grip_left, grip_right=args.grip_right,
                            rate_hz=args.rate, world=args.world)
    save_trajectory(trajectory, args.out)
    print(f"{args.out}: {trajectory.summary()}")
    return 0


def _import_arena(args: argparse.Namespace) -> int:
    """A competition's published word lists as a scene's vocabulary (docs/gpsr.md) and, from
    its layout hint, its scene.toml (docs/arenas.md)."""
    from .house.arena_scene import import_arena_scene
    from .house.layout import LAYOUT
    from .house.loader import load_scene
    from .language.understanding import load_language

    done = import_arena_scene(args.folder, args.out, args.layout, args.seed)
    language = load_language(args.out)  # the vocabulary written must read back with the lexicon
    arena = done.arena
    words = (f"{len(arena.rooms)} rooms, {len(arena.locations)} locations "
             f"({sum('placement' in w.categories for w in arena.locations)} placements), {len(arena.names)} names, "
             f"{len(arena.classes)} object classes, {len(arena.objects)} objects")
    if done.layout is None:
        print(f"{args.out}/vocabulary.toml: {words}; no scene.toml (no layout hint {args.folder / LAYOUT}; "
              "give one with --layout)")
        return 0
    scene = load_scene(args.out, language.vocabulary)  # and the scene must load
    print(f"{args.out}/vocabulary.toml, scene.toml: {words}; {len(scene.walls)} walls, {len(scene.places)} places, "
          f"objects and {len(scene.people_facts)} people drawn with seed {args.seed}, from {done.layout.source}")
    for facts in scene.people_facts.values():  # the truth a GPSR answer is scored against
        print(f"  {facts.describe()}")
    return 0


def _gpsr(args: argparse.Namespace) -> int:
    """A scored GPSR run (issue 14, docs/arenas.md): each command from its own episode."""
    import tempfile

    from .trial.run import Episode, run

    def show(ep: Episode) -> None:
        if args.json:  # one JSON object an episode on standard output; the tables go to standard error
            print(json.dumps(ep.to_json(), sort_keys=True, separators=(",", ":")), flush=True)
        elif not args.quiet:
            print("\n".join(ep.lines()), flush=True)

    def watch(house: House, folder: Path) -> tuple[Any, Callable[[Event], None], Callable[[], None]]:
        """--mcap: each episode's session as OUT/NNN/episode.mcap."""
        from .viewer.mcap_log import McapLog, session_metadata

        mcap = McapLog(folder / "episode.mcap", house.scene,
                       metadata=session_metadata(house.scene.name, USER, "the episode's", {"command": folder.name}))

        def finish() -> None:
            mcap.close()

        return mcap.watch(house.sim), mcap.on_event, finish

    if args.mcap and not args.out:
        raise VirbotError("--mcap writes each episode's file into its folder: give --out DIR too")
    with tempfile.TemporaryDirectory(prefix="virbot-gpsr-") as tmp:
        work = args.out or Path(tmp)
        trial = run(args.scene, work, layout=args.layout, seed=args.seed, count=args.n, commands=args.commands,
                    on_episode=show, watch=watch if args.mcap else None)
    say = _note(args)  # under --json, to standard error
    say("\n".join(trial.table()))
    reasons = trial.reasons()
    if reasons:
        say("first miss of each command not carried out, counted:")
        say("\n".join(reasons))
    say(trial.set_up_line())
    say(trial.times())
    if args.plot:
        from .trial.plot import plot

        plot(trial, args.plot)
        say(f"plot: {args.plot}")
    if args.out:
        say(f"episodes (scene.toml, events.jsonl{', episode.mcap' if args.mcap else ''}): {args.out}/NNN")
    return 0


def _ask(args: argparse.Namespace) -> int:
    """Replay a trajectory silently, then answer questions about it."""
    from .app.house import House
    from .house.trajectory import resolve

    path = resolve(args.trajectory)
    house = House.for_trajectory(path)
    replies = house.ask(args.questions, args.speaker, trajectory=path)
    with ExitStack() as stack:
        stream = _Stream(args, stack)
        for reply in replies:
            for e in reply.events:
                stream(e, show=args.json)
            if not args.json:
                print("\n".join(reply.lines()))
    unanswered = sum(not r.answered for r in replies)
    if unanswered:
        log.error(f"virbot: {unanswered} of {len(replies)} question{'s' * (len(replies) != 1)} not answered")
    return 1 if unanswered else 0


def _listen(args: argparse.Namespace) -> int:
    """Decode a WAV file with pocketsphinx, then read its N-best list as `understand` does."""
    from .app.house import House

    house = House(args.scene)
    if args.context:
        house.script(args.context)  # an unknown script is refused before the audio is decoded
    parts = house.recogniser(args.open_vocabulary, not args.no_adaptation).decode_utterances(args.audio)
    understood = 0
    note = _note(args)
    for part in parts:  # a long recording: one result per utterance the voice detector finds
        heard = part.recognition
        if len(parts) > 1:
            note(f"# utterance at {part.start_s:.2f}-{part.end_s:.2f} s")
        note(f"# heard {heard.audio_s:.2f} s of audio in {heard.decode_s * 1000:.0f} ms "
             f"({heard.audio_s / heard.decode_s if heard.decode_s else 0:.0f}x faster than real time)"
             + ("; open vocabulary" if args.open_vocabulary else "")
             + ("; bundled acoustic model, not adapted" if args.no_adaptation else ""))
        for i, (h, p) in enumerate(heard.nbest, 1):
            note(f"# {i}. {h!r} {p:.2f}")
        if not heard.nbest:
            note("# nothing the grammar accepts")
        choice = house.understand(heard.hypotheses, args.speaker, args.context)
        for cd in choice.cds:
            print(json.dumps(cd.to_json()) if args.json else cd)
        understood += bool(choice.chosen)
    return 0 if understood == len(parts) else 1


EVALS = {"speech": "speech_eval.py", "context": "context.py", "pointing": "pointing.py",
         "replay": "replay_speed.py", "language": "language_speed.py", "gpsr": "gpsr_eval.py",
         "gpsr2018": "gpsr.py",
         "fusion": "fusion_cost.py", "render": "render_speed.py", "planning": "planning.py",
         "viewer": "viewer.py", "long-session": "long_session.py", "rule-engine": "rule_engine.py",
         "arenas": "arena_scenes.py", "gpsr-tasks": "gpsr_tasks.py", "dialogue": "dialogue.py",
         "scripts": "script_recognition.py", "deixis": "deixis.py", "batch-speed": "batch_speed.py"}
"""`virbot eval NAME` -> the benchmark script under benchmarks/ that gives its figures."""


def _eval(args: argparse.Namespace) -> int:
    """Run the benchmark scripts under benchmarks/ (not a package: loaded by path)."""
    import importlib.util

    from .core.files import project_root

    folder = project_root() / "benchmarks"
    names = list(EVALS) if args.benchmark == "all" else [args.benchmark]
    status = 0
    for name in names:
        path = folder / EVALS[name]
        if not path.exists():
            if args.benchmark != "all":
                raise VirbotError(f"no benchmark script {EVALS[name]} in {folder}")
            print(f"\n== {name}: {path.name} is not there yet, skipped")
            continue
        if len(names) > 1:
            print(f"\n== {name} ({path.name})", flush=True)
        spec = importlib.util.spec_from_file_location(f"virbot_benchmark_{path.stem}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses in a benchmark look their module up
        spec.loader.exec_module(module)
        program = sys.argv[0]
        sys.argv[0] = f"virbot eval {name}"  # argparse names a program after argv[0]: its usage and errors say so
        try:
            code = module.main(list(args.options) if len(names) == 1 else [])
        finally:
            sys.argv[0] = program
        status = max(status, int(code or 0))
    return status


def _say(args: argparse.Namespace) -> int:
    """One utterance from the scene's initial state: understood, planned, carried out."""
    from .app.house import House

    replies = None
    if args.audio:
        from .speech.voices import ReplyRecorder

        replies = ReplyRecorder(args.audio)

    house = House(args.scene)
    with ExitStack() as stack:
        stream = _Stream(args, stack)

        def on_event(e: Event) -> None:
            stream(e)
            if replies:
                replies(e)

        session = house.say(args.hypotheses, _speaker_in(house, args.speaker), args.context, on_event=on_event)
    if replies:
        log.info(f"# {len(replies.written)} robot replies spoken into {args.audio}")
    if session.dropped:
        log.error(f"virbot: {_dropped(len(session.dropped))}")
    return 0 if session.ok else 1


def _session(args: argparse.Namespace) -> int:
    """A multi-turn session: turns from a file, standard input, or a prompt, state kept."""
    from .app.dialogue import run_dialogue
    from .app.house import House
    from .house.pointer import PointingHabit
    from .house.trajectory import open_trajectory

    header = None
    if args.after:
        house = House.for_trajectory(args.after)
        with open_trajectory(args.after) as reader:
            header = reader.header
        speaker = args.speaker or header.user
    else:
        house = House(args.scene)
        speaker = _speaker_in(house, args.speaker)
    habit = None
    if args.pointing == "human":
        import numpy as np

        habit = PointingHabit.human(np.random.default_rng(args.seed))
    prompt = args.file in (None, "-") and sys.stdin.isatty()
    where = "<stdin>" if args.file in (None, "-") else args.file
    errors: list[VirbotError] = []

    def on_error(e: VirbotError) -> bool:  # at a prompt one types the line again; a file stops (exit 2)
        print(f"virbot: {e}", file=sys.stderr, flush=True)
        errors.append(e)
        return True

    def lines() -> Iterator[str]:
        if prompt:
            print("# one turn a line: words, point THING, point-at X Y Z, hold THING, put FURNITURE, walk PLACE, "
                  "wait [S], stop; Ctrl-D ends", file=sys.stderr)
            while True:
                try:
                    yield input("> ")
                except EOFError:
                    return
        elif args.file in (None, "-"):
            yield from sys.stdin
        else:
            with open(args.file, encoding="utf-8-sig") as f:
                try:
                    yield from f
                except UnicodeDecodeError:
                    raise VirbotError("not a text file (UTF-8): a session file is lines of text", args.file) from None

    with ExitStack() as stack:
        stream = _Stream(args, stack, lambda line: print(line, flush=True))
        stem = Path(args.file).stem if args.file not in (None, "-") else "session"
        watchers = _Watchers(args, house, stack, speaker, header, stem)

        def on_event(e: Event) -> None:
            stream(e)
            watchers.on_event(e)

        result = run_dialogue(house, lines(), speaker, where, on_event, habit, args.seed,
                              on_error if prompt else None, args.after, sim=watchers.sim)
        watchers.finish()
    if result.dropped:
        log.error(f"virbot: {_dropped(len(result.dropped))}")
    return 1 if errors or result.dropped else 0


def _speaker_in(house: House, name: str | None) -> str:
    """Who speaks in ``house``: a person of its vocabulary or "user"; by default the user
    when the scene places one (an arena's operator), else the kitchen's mother."""
    if name is None:
        return USER if USER in house.scene.start else "mother"
    vocabulary = house.language.vocabulary
    if name == USER or vocabulary.kind(name) == "person":
        return name
    people = ", ".join(e.name for e in vocabulary.of_kind("person"))
    raise VirbotError(f"unknown person {name!r} (people: {people}, or {USER})")


def _view(args: argparse.Namespace) -> int:
    """The session in meshcat: a live server on 127.0.0.1, or a static page with --html."""
    from .house.trajectory import resolve
    from .viewer.recorder import record_page
    from .viewer.server import serve

    path = resolve(args.trajectory)
    if args.html:
        html = record_page(path, args.html)
        print(f"wrote {args.html} ({len(html.encode()) / 1e6:.1f} MB): open it in a browser, no server needed")
        return 0
    serve(path, args.port, on_ready=lambda url: print(f"open {url}", flush=True))
    return 0


class _Commands:
    """The subcommands, each made with the options every command takes (-q, -v)."""

    def __init__(self, parser: argparse.ArgumentParser) -> None:
        self.sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
        self.common = argparse.ArgumentParser(add_help=False)
        talk = self.common.add_mutually_exclusive_group()
        talk.add_argument("-q", "--quiet", action="store_true",
                          help="only errors on standard error; no event lines (an --events file still gets them)")
        talk.add_argument("-v", "--verbose", action="store_true", help="also timings and what was loaded, on "
                                                                       "standard error")

    def add_parser(self, name: str, **options: Any) -> argparse.ArgumentParser:
        parser: argparse.ArgumentParser = self.sub.add_parser(name, parents=[self.common], **options)
        return parser


def _stream_options(p: argparse.ArgumentParser, events: bool = True) -> None:
    """--json and --events FILE, for a command that makes an event stream."""
    p.add_argument("--json", action="store_true",
                   help="the events as JSON Lines, one object a line (schemas/event.schema.json)")
    if events:
        p.add_argument("--events", type=Path, metavar="FILE", help="also write the events as JSON Lines")


def _recording_options(p: argparse.ArgumentParser, plot_here: bool = False) -> None:
    """--mcap FILE and --plot, for a command that runs a session in the house."""
    p.add_argument("--mcap", type=Path, metavar="FILE.mcap",
                   help="also write the session for Foxglove: poses (/tf), the house (/scene), events (/events), "
                        "replies (/replies), pictures with --snapshots (docs/formats.md)")
    if plot_here:
        p.add_argument("--plot", action="store_true", help="also draw the timeline and the paths into OUT")
    else:
        p.add_argument("--plot", type=Path, metavar="DIR",
                       help="also draw the session: DIR/NAME-timeline.png and DIR/NAME-paths.png")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="virbot", description="virbot-vr: speech and gestures to Conceptual Dependency, scripts, "
                                   "planning and a robot acting in a SAPIEN house (after Savage et al.)")
    parser.add_argument("--version", action="version", version=f"virbot-vr {__version__}")
    commands = _Commands(parser)
    _add_session_commands(commands)
    _add_tool_commands(commands)
    return parser


def _add_session_commands(sub: _Commands) -> None:
    """What the robot understands and does: understand, demo, check, replay, snapshot, say, ask."""
    p = sub.add_parser("understand", help="spoken or typed command(s) to CDs")
    p.add_argument("hypotheses", nargs="+", type=_utterance, metavar="HYPOTHESIS",
                   help="the N-best list of one utterance, best first")
    p.add_argument("--speaker", type=_person, default="user", help="who speaks (me = this person)")
    p.add_argument("--json", action="store_true", help="one JSON object per CD")
    p.add_argument("--explain", action="store_true", help="say why each hypothesis was kept or rejected")
    p.add_argument("--context", metavar="SCRIPT",
                   help="read the N-best list in this script's context (none: the house alone)")
    p.add_argument("--scene", default="kitchen", metavar="NAME|PATH",
                   help="the scene whose words to read with: a name under scenes/ or a folder "
                        "(e.g. one from import-arena)")
    p.set_defaults(func=_understand)

    p = sub.add_parser("demo", help="the main job: the bundled breakfast, end to end")
    p.add_argument("--out", type=Path, default=Path("out/breakfast"), help="where events and snapshots go")
    p.add_argument("--every", type=_seconds(True), default=10.0, metavar="SECONDS", help="seconds between snapshots")
    _stream_options(p, events=False)  # the events file is OUT/events.jsonl
    _recording_options(p, plot_here=True)
    p.set_defaults(func=_demo)

    p = sub.add_parser("check", help="validate data files (errors as file:line): the named ones, else all bundled")
    p.add_argument("files", nargs="*", type=Path, metavar="FILE",
                   help="a trajectory or events file (.jsonl), a VR pose CSV, a story, scene, vocabulary or "
                        "lexicon (.toml), a script (.cd), a rule file (.clp), a session file (other), or a "
                        "scene folder; each judged by its kind")
    p.add_argument("--scene", default="kitchen", metavar="NAME|PATH",
                   help="the scene whose words a file is read with when it does not name one (default: kitchen)")
    p.set_defaults(func=_check)

    p = sub.add_parser("replay", help="replay a user trajectory in the SAPIEN house and perceive")
    p.add_argument("trajectory", metavar="TRAJECTORY", help="a .jsonl file or a bundled name (breakfast-mother)")
    _stream_options(p)
    _recording_options(p)
    p.add_argument("--snapshots", type=Path, metavar="DIR", help="save pictures here while replaying")
    p.add_argument("--every", type=_seconds(True), default=1.0, metavar="SECONDS", help="seconds between snapshots")
    p.add_argument("--camera", default="kitchen", help="camera for --snapshots")
    p.add_argument("--size", type=_size, default=(640, 480), help="snapshot size, WIDTHxHEIGHT")
    p.add_argument("--audio", type=Path, metavar="DIR",
                   help="speak the robot's replies into WAV files here (espeak-ng)")
    p.add_argument("--audio-dir", type=_folder, action="append", metavar="DIR", help=AUDIO_DIR_HELP)
    p.set_defaults(func=_replay)

    p = sub.add_parser("snapshot", help="render the house off-screen from named cameras")
    p.add_argument("--trajectory", metavar="T", help="replay this trajectory first")
    p.add_argument("--at", type=_seconds(False), action="append", metavar="SECONDS",
                   help="how far into the trajectory (again for more times; default: its end)")
    p.add_argument("--scene", metavar="NAME|PATH",
                   help="the house to picture: a name under scenes/ or a folder (an arena from import-arena; "
                        "default: kitchen)")
    p.add_argument("--camera", action="append",
                   help="a camera of the scene (the kitchen's: kitchen, house, robot, user; an arena's: house, "
                        "overview, robot, user), again for more; default: the scene's first fixed camera")
    p.add_argument("--size", type=_size, default=(640, 480), help="WIDTHxHEIGHT")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.png|DIR",
                   help="the picture; for several (cameras x times), a folder: CAMERA-SECONDS.png each")
    p.add_argument("--shader", choices=("default", "trivial"), default="default",
                   help="default: lit, with shadows (its first picture costs seconds on a CPU renderer); "
                        "trivial: unlit, a first picture in a fraction of a second")
    p.add_argument("--audio-dir", type=_folder, action="append", metavar="DIR", help=AUDIO_DIR_HELP)
    p.set_defaults(func=_snapshot)

    p = sub.add_parser("say", help="one utterance from the initial state: understood, planned, carried out")
    p.add_argument("hypotheses", nargs="+", type=_utterance, metavar="HYPOTHESIS", help="the N-best list, best first")
    p.add_argument("--speaker", help="who speaks (default: the scene's user when it places one, an arena's "
                                     "operator; in the kitchen, the mother)")
    p.add_argument("--context", metavar="SCRIPT", help="read the N-best list in this script's context "
                                                       "(one of the scripts the scene names)")
    p.add_argument("--audio", type=Path, metavar="DIR",
                   help="speak the robot's replies into WAV files here (espeak-ng)")
    p.add_argument("--scene", default="kitchen", metavar="NAME|PATH",
                   help="the house to act in: a name under scenes/ or a folder (an arena from import-arena)")
    _stream_options(p)
    p.set_defaults(func=_say)

    p = sub.add_parser("session", help="a multi-turn session: words, gestures and waits, one a line, state kept")
    p.add_argument("file", nargs="?", metavar="FILE|-", help="the turns, one a line (default: standard input, "
                                                             "a prompt when it is a terminal); docs/formats.md")
    p.add_argument("--speaker", help="who speaks and acts (a person of the scene with an avatar; in the "
                                     "kitchen, the mother)")
    p.add_argument("--pointing", choices=("ideal", "human"), default="ideal",
                   help="how the user points: on target, or as a person does (own bias, jitter; --seed)")
    p.add_argument("--seed", type=_seed, default=0, help="draws the user's noise (the same seed, the same events)")
    p.add_argument("--scene", default="kitchen", metavar="NAME|PATH", help="the house to act in")
    p.add_argument("--after", metavar="T", help="first replay this recorded user (a .jsonl file or a bundled "
                                               "name); the turns go on where they stood, as them")
    _stream_options(p)
    _recording_options(p)
    p.set_defaults(func=_session)

    p = sub.add_parser("ask", help="replay a trajectory silently, then answer questions about it")
    p.add_argument("--trajectory", required=True, metavar="T", help="a .jsonl file or a bundled name")
    p.add_argument("--speaker", type=_person, help="who asks (default: the trajectory's user)")
    p.add_argument("questions", nargs="+", type=_utterance, metavar="QUESTION")
    p.add_argument("--audio-dir", type=_folder, action="append", metavar="DIR", help=AUDIO_DIR_HELP)
    _stream_options(p)
    p.set_defaults(func=_ask)


def _add_tool_commands(sub: _Commands) -> None:
    """Speech, benchmarks, test input and the viewer: listen, eval, simulate, view, import-csv."""
    p = sub.add_parser("listen", help="decode a WAV file (pocketsphinx) into an N-best list and CDs")
    p.add_argument("audio", type=Path, metavar="AUDIO.wav", help="16 kHz mono is best; others go through sox")
    p.add_argument("--context", metavar="SCRIPT", help="read the N-best list in this script's context")
    p.add_argument("--speaker", type=_person, default="user", help="who speaks (me = this person)")
    p.add_argument("--open-vocabulary", action="store_true",
                   help="decode with the bundled en-us language model instead of the house grammar")
    p.add_argument("--no-adaptation", action="store_true",
                   help="the bundled acoustic model as it is, without the scene's espeak-ng enrollment")
    p.add_argument("--json", action="store_true", help="one JSON object per CD")
    p.add_argument("--scene", default="kitchen", help=argparse.SUPPRESS)
    p.set_defaults(func=_listen)

    p = sub.add_parser("eval", help="run the benchmarks and print their figure tables")
    p.add_argument("benchmark", nargs="?", default="all", choices=[*EVALS, "all"],
                   help="which one (default: all, each with its default size)")
    p.add_argument("options", nargs=argparse.REMAINDER, metavar="...",
                   help="options for that benchmark (e.g. virbot eval speech --full)")
    p.set_defaults(func=_eval)

    p = sub.add_parser("simulate", help="act a storyboard out into a trajectory file")
    p.add_argument("story", metavar="STORY", help="a story .toml or a bundled name (breakfast-mother)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.jsonl")
    p.set_defaults(func=_simulate)

    p = sub.add_parser("view", help="watch a session in meshcat: live in a browser, or a static page")
    p.add_argument("--trajectory", default="breakfast-mother", metavar="T",
                   help="a .jsonl file or a bundled name (default: breakfast-mother)")
    p.add_argument("--port", type=_port, metavar="N", help="web port on 127.0.0.1 (default: the first free from 7000)")
    p.add_argument("--html", type=Path, metavar="FILE", help="write a self-contained page of the whole replay instead")
    p.add_argument("--audio-dir", type=_folder, action="append", metavar="DIR", help=AUDIO_DIR_HELP)
    p.set_defaults(func=_view)

    p = sub.add_parser("import-csv", help="a CSV pose stream (t, head, left, right, grips) as a trajectory")
    p.add_argument("csv", type=Path, metavar="FILE.csv")
    p.add_argument("--user", required=True, help="who wore the headset (a person of the scene)")
    p.add_argument("--scene", default="kitchen")
    p.add_argument("--rate", type=_rate, metavar="HZ", help="frames per second (default: from the times)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.jsonl")
    p.set_defaults(func=_import_csv)

    p = sub.add_parser("import-bag", help="a ROS 2 bag (tf or PoseStamped poses, String speech) as a trajectory")
    p.add_argument("bag", type=Path, metavar="BAG", help="the bag's folder, or one .db3 or .mcap file")
    p.add_argument("--user", required=True, help="who wore the headset (a person of the scene)")
    for part in ("head", "left", "right"):
        p.add_argument(f"--{part}", required=True, metavar="FRAME",
                       help=f"the {part}'s tf frame in /tf, or its geometry_msgs/PoseStamped topic (/name)")
    p.add_argument("--speech", metavar="TOPIC", help="a std_msgs/String topic of recognised words")
    p.add_argument("--grip-left", metavar="TOPIC", help="a std_msgs/Float32 topic, 0 open .. 1 closed (default: open)")
    p.add_argument("--grip-right", metavar="TOPIC", help="a std_msgs/Float32 topic, 0 open .. 1 closed (default: open)")
    p.add_argument("--world", default="world", metavar="FRAME", help="the frame poses are given in (default: world)")
    p.add_argument("--scene", default="kitchen")
    p.add_argument("--rate", type=_rate, metavar="HZ", help="frames per second (default: from the head's stamps)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.jsonl")
    p.set_defaults(func=_import_bag)

    p = sub.add_parser("import-arena", help="a RoboCup@Home arena's published word lists as a scene's vocabulary")
    p.add_argument("folder", type=Path, metavar="FOLDER",
                   help="a competition repository's folder (maps/, names/, objects/ as published)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="the scene folder to write (e.g. scenes/eindhoven)")
    p.add_argument("--layout", type=Path, metavar="FILE",
                   help="the layout hint (default: FOLDER/maps/layout.toml; without one only the vocabulary "
                        "is written)")
    p.add_argument("--seed", type=_seed, default=0, metavar="N", help="where the objects are put (default: 0)")
    p.set_defaults(func=_import_arena)

    p = sub.add_parser("gpsr", help="a scored GPSR run: commands carried out in an arena, each from its own episode")
    p.add_argument("--scene", type=_folder, required=True, metavar="ARENA",
                   help="an arena folder (maps/, names/, objects/ as published)")
    p.add_argument("--layout", type=Path, metavar="FILE", help="its layout hint (default: ARENA/maps/layout.toml)")
    p.add_argument("--seed", type=_seed, default=0, metavar="S",
                   help="the commands' draw; episode i is laid out with S + i (default: 0)")
    p.add_argument("-n", type=_count, default=20, metavar="N", help="how many commands (default: 20)")
    p.add_argument("--commands", type=Path, metavar="FILE",
                   help="a labelled command file (docs/gpsr.md) instead of the generator")
    p.add_argument("--out", type=Path, metavar="DIR", help="keep each episode's scene and events in DIR/NNN")
    p.add_argument("--plot", type=png_path, metavar="FILE.png", help="a bar plot per command kind")
    p.add_argument("--json", action="store_true",
                   help="each episode as one JSON object a line (schemas/gpsr-episode.schema.json); the tables "
                        "on standard error")
    p.add_argument("--mcap", action="store_true", help="also write each episode for Foxglove, as OUT/NNN/episode.mcap "
                                                       "(with --out)")
    p.set_defaults(func=_gpsr)


def _logging(args: argparse.Namespace) -> None:
    """Notes to standard error as bare lines, as many as -q or -v ask for."""
    level = logging.ERROR if args.quiet else logging.DEBUG if args.verbose else logging.INFO
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    log.handlers[:] = [handler]  # main() may run many times in one process (the tests)
    log.setLevel(level)
    log.propagate = False


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)  # --speaker reads the vocabulary, which may be broken
        _logging(args)
        if getattr(args, "audio_dir", None):
            from .house.trajectory import audio_folders

            with audio_folders(args.audio_dir):
                return args.func(args)
        return args.func(args)
    except VirbotError as e:
        print(f"virbot: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `virbot replay T | head`: the reader has all it wanted
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so the exit's flush cannot fail again
        return 141  # as a shell reports a process that SIGPIPE ended
    except OSError as e:  # a file the user named cannot be read or written (a folder, no such folder, ...)
        print(f"virbot: {e.filename}: {e.strerror}" if e.filename and e.strerror else f"virbot: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: what was written so far stays (events files are whole lines)
        print("virbot: interrupted", file=sys.stderr)
        return 130


def entry() -> None:
    import signal

    interrupted = False

    def on_sigint(signum: int, frame: object) -> None:
        nonlocal interrupted
        interrupted = True
        raise KeyboardInterrupt

    # Installed whatever the start-up disposition: Python makes Ctrl-C a KeyboardInterrupt only
    # when SIGINT was not ignored at start-up, and a process started in the background of a
    # script (or under nohup, or by a CI runner) inherits it ignored: `virbot view` would then
    # never stop. The flag, because an interrupt raised while a C extension converts its
    # arguments (SAPIEN's pybind11) comes out as that call's TypeError instead.
    signal.signal(signal.SIGINT, on_sigint)
    try:
        code = main()
    except BaseException:
        if not interrupted:
            raise
        print("virbot: interrupted", file=sys.stderr)
        code = 130
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # done: a late Ctrl-C must not break the exit
    sys.exit(code)
