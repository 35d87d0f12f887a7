"""Recorded user trajectories: JSON Lines, one record a line.

Line 1 is the header ``{"format": "virbot-trajectory", "version": 1, "scene": "kitchen",
"user": "mother", "rate_hz": 90}``; every later line is a pose record ``{"t": 0.011,
"head": [x, y, z, qw, qx, qy, qz], "left": [...], "right": [...], "grip": {"left": 0.0,
"right": 0.9}}`` or a speech record ``{"t": 3.2, "end": 4.6, "speech": {"nbest": [["robot
bring the mail", 0.61], ...]}}`` (``t`` when the words began, ``end``, optional, when they
ended). Frame: world, z up, metres; hand +x along the index finger; grip 0
open .. 1 closed. Readers check every record and name a bad one as file:line, lazily, so a
replay keeps what it perceived before the bad line.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import IO, Any

from ..core.errors import VirbotError
from ..core.files import confined, data_path, display, finite_number, is_plain_name, scene_dir
from ..core.geometry import Pose
from ..core.vocabulary import load_vocabulary
from .loader import house_extent

FORMAT = "virbot-trajectory"
VERSION = 1
HANDS = ("left", "right")
QUAT_TOLERANCE = 0.01
"""How far from 1 a quaternion's norm may be (rounding in files, VR logger jitter)."""
MAX_COORDINATE_M = 10_000.0
"""Farther from the origin than this a pose is a mistake (a house is metres across)."""
MAX_RATE_HZ = 10_000.0
HOUSE_MARGIN_M = 1.0
"""How far outside the house (its floor from [0, 0] to its size, up to its walls' height) a
head or hand may be: an arm's length, for a hand through a door gap or over a wall and for
tracking drift; farther is a pose in the wrong frame or units (a user 50 m out)."""
RATE_TOLERANCE = 0.25
"""How far (relative) the poses' own rate may be from the header's ``rate_hz``: loggers jitter
by a few per cent, and 72, 90 and 120 Hz headsets are 25% or more apart. The replay steps the
physics at the header's rate, so a wrong one moves the hands too fast or too slow (objects
thrown out of the house)."""
RATE_SAMPLE = 20
"""The rate is measured over the first this many pose intervals (their median), so a long
file is judged early, before a replay has done much with it."""
RATE_LEAST = 5
"""Fewer pose intervals than this in the whole file say nothing about its rate: not checked."""
MAX_UTTERANCE = 1000
"""The most characters one hypothesis may have: a command or a few, not a pasted text (each
clause becomes a command the robot carries out)."""
MAX_UTTERANCE_S = 60.0
"""The longest one speech record may last: a few commands said together, not a speech."""
_POSE_KEYS = {"t", "head", "left", "right", "grip"}


@dataclass(frozen=True)
class Header:
    scene: str
    user: str
    rate_hz: float
    """Frames per second the poses were recorded at."""
    extra: Mapping[str, Any] = field(default_factory=dict, compare=False)
    """Other header fields (source, story, seed), kept as written."""

    def to_json(self) -> dict[str, Any]:
        return {"format": FORMAT, "version": VERSION, "scene": self.scene, "user": self.user,
                "rate_hz": self.rate_hz, **self.extra}


@dataclass(frozen=True)
class PoseRecord:
    """The user's head and hands at one instant."""

    t: float
    """Seconds since the start of the trajectory."""
    head: Pose
    """Head frame: +x is the gaze direction, z up."""
    hands: Mapping[str, Pose]
    grips: Mapping[str, float]
    """0 open .. 1 closed, per hand."""

    def to_json(self) -> dict[str, Any]:
        return {"t": round(self.t, 4), "head": self.head.to_list(), "left": self.hands["left"].to_list(),
                "right": self.hands["right"].to_list(),
                "grip": {h: round(self.grips[h], 3) for h in HANDS}}


@dataclass(frozen=True)
class SpeechRecord:
    """What the recogniser heard: its N-best list, best first."""

    t: float
    """When the words began."""
    nbest: tuple[tuple[str, float], ...]
    audio: str = ""
    end: float | None = None
    """When they ended, where the recorder knew (a recogniser's end point, a simulated
    speaker's last word); a gesture just after the words is fused with them."""

    def to_json(self) -> dict[str, Any]:
        speech: dict[str, Any] = {"nbest": [[s, round(p, 4)] for s, p in self.nbest]}
        if self.audio:
            speech["audio"] = self.audio
        ends = {} if self.end is None else {"end": round(self.end, 4)}
        return {"t": round(self.t, 4), **ends, "speech": speech}


Record = PoseRecord | SpeechRecord


@dataclass(frozen=True)
class Trajectory:
    header: Header
    records: tuple[Record, ...]
    source: str = ""

    @property
    def duration(self) -> float:
        return self.records[-1].t if self.records else 0.0

    @property
    def poses(self) -> tuple[PoseRecord, ...]:
        return tuple(r for r in self.records if isinstance(r, PoseRecord))

    def summary(self) -> str:
        """One line on what it holds, for a command that wrote it."""
        poses = len(self.poses)
        speech = len(self.records) - poses
        h = self.header
        return (f"{poses} pose record{'s' * (poses != 1)} at {h.rate_hz:g} Hz and {speech} speech "
                f"record{'s' * (speech != 1)} over {self.duration:.2f} s; {h.user} in the {h.scene}")


# ------------------------------------------------------------------------------- reading

_audio_folders: tuple[Path, ...] = ()


@contextmanager
def audio_folders(folders: Sequence[Path]) -> Iterator[None]:
    """While it lasts, speech records may also name audio inside ``folders`` (the user's
    ``--audio-dir``), not only inside their trajectory's own folder. Process-wide, not per
    thread: the viewer's server thread reads the trajectory too."""
    global _audio_folders
    before = _audio_folders
    _audio_folders = (*before, *(Path(f) for f in folders))
    try:
        yield
    finally:
        _audio_folders = before


def audio_path(name: str, folder: Path) -> Path:
    """The audio file a speech record of a trajectory in ``folder`` names: relative to that
    folder (or to an :func:`audio_folders` folder), and refused unless it lies inside one."""
    return confined(name, (folder, *_audio_folders),
                    "audio must lie in the trajectory's folder, or in a folder given with --audio-dir")


def resolve(name_or_path: str | Path, scene: str = "kitchen") -> Path:
    """A trajectory file: a path, or the name of a bundled one (``breakfast-mother``)."""
    path = Path(name_or_path)
    if path.suffix == ".csv":
        raise VirbotError("a CSV pose stream is no trajectory file: `virbot import-csv` makes one of it", str(path))
    if path.exists() or path.suffix == ".jsonl" or "/" in str(name_or_path):
        return path
    bundled = data_path("scenes", scene, "trajectories", f"{name_or_path}.jsonl")
    if bundled.exists():
        return bundled
    known = sorted(p.stem for p in bundled.parent.glob("*.jsonl")) if bundled.parent.is_dir() else []
    raise VirbotError(f"no trajectory file or bundled trajectory {str(name_or_path)!r} "
                      f"(bundled: {', '.join(known) or 'none'})")


class TrajectoryReader:
    """Reads a trajectory file record by record; ``header`` is checked on opening."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.where = display(path)
        try:
            self._file: IO[bytes] = open(path, "rb")  # decoded line by line, so a bad byte has a line
        except FileNotFoundError:
            raise VirbotError("no such file", self.where) from None
        except OSError as e:
            raise VirbotError(e.strerror or str(e), self.where) from None
        self.line = 0
        first = self._read_line()
        if first is None:
            self._file.close()
            raise VirbotError("empty file: expected a header line", self.where, 1)
        try:
            self.header = parse_header(first, self.where)
        except VirbotError:
            self._file.close()
            raise
        self.line = 1

    def _read_line(self) -> str | None:
        data = self._file.readline()
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            raise VirbotError(f"not UTF-8 text ({e.reason})", self.where, self.line + 1, e.start + 1) from None
        return text if text else None

    def __enter__(self) -> TrajectoryReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self._file.close()

    def __iter__(self) -> Iterator[Record]:
        check = _Checker(self.where, self.path.parent, house_extent(self.header.scene), self.header.rate_hz)
        while (text := self._read_line()) is not None:
            self.line += 1
            if not text.strip():
                if self._file.read(1):
                    raise VirbotError("empty line inside the trajectory", self.where, self.line)
                break
            yield check.record(text, self.line)
        check.finish()


def open_trajectory(name_or_path: str | Path) -> TrajectoryReader:
    return TrajectoryReader(resolve(name_or_path))


def load_trajectory(name_or_path: str | Path) -> Trajectory:
    """The whole trajectory, every record checked."""
    with open_trajectory(name_or_path) as r:
        return Trajectory(r.header, tuple(r), r.where)


def parse_header(text: str, where: str) -> Header:
    obj = _json(text, where, 1)
    if obj.get("format") != FORMAT:
        raise VirbotError(f'not a trajectory: the first line must have "format": "{FORMAT}"', where, 1)
    if obj.get("version") != VERSION:
        raise VirbotError(f"unsupported trajectory version {obj.get('version')!r} (this reads {VERSION})", where, 1)
    scene, user, rate = obj.get("scene"), obj.get("user"), obj.get("rate_hz")
    if not isinstance(scene, str) or not is_plain_name(scene):
        raise VirbotError("the header must name the scene (a folder of scenes/)", where, 1)
    try:
        folder = scene_dir(scene)
    except VirbotError as e:
        raise VirbotError(e.message, where, 1) from None
    vocab = load_vocabulary(folder / "vocabulary.toml")
    if not isinstance(user, str) or vocab.kind(user) != "person":
        people = ", ".join(e.name for e in vocab.of_kind("person"))
        raise VirbotError(f"unknown user {user!r} (people of {scene}: {people})", where, 1)
    if rate is None or not finite_number(rate) or not 0 < rate <= MAX_RATE_HZ:
        raise VirbotError(f"rate_hz must be a positive number up to {MAX_RATE_HZ:g}", where, 1)
    extra = {k: v for k, v in obj.items() if k not in ("format", "version", "scene", "user", "rate_hz")}
    return Header(scene, user, float(rate), MappingProxyType(extra))


def _json(text: str, where: str, line: int) -> dict[str, Any]:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise VirbotError(f"not JSON: {e.msg}", where, line, e.colno) from None
    except RecursionError:
        raise VirbotError("JSON nested too deep", where, line) from None
    except ValueError:  # an integer of over 4,300 digits
        raise VirbotError("a number of more than 4300 digits", where, line) from None
    if not isinstance(obj, dict):
        raise VirbotError("a record must be a JSON object", where, line)
    return obj


_REAL = frozenset((int, float))
"""The types of a JSON number (not bool, whose type is its own)."""


class _Checker:
    """Checks records in order (time must not run backwards, poses inside the house and at
    the stated rate); ``rate_hz`` None: the rate is not known, so not checked."""

    def __init__(self, where: str, folder: Path, house: tuple[float, float, float], rate_hz: float | None,
                 rate_line: int | None = 1) -> None:
        self.where = where
        self.folder = folder
        self.last_t = -math.inf
        self.last_pose_t = -math.inf
        m = HOUSE_MARGIN_M
        self.lo = (-m, -m, -m)
        self.hi = (house[0] + m, house[1] + m, house[2] + m)
        self.rate_hz = rate_hz
        self.rate_line = rate_line
        self.intervals: list[float] = []
        self.first_pose_line: int | None = None
        self.last_pose_line = 0

    def finish(self) -> None:
        """The checks only the whole file can do (the rate of a short one)."""
        if len(self.intervals) < RATE_SAMPLE and len(self.intervals) >= RATE_LEAST:
            self._check_rate()

    def _check_rate(self) -> None:
        if self.rate_hz is None:
            return
        gaps = sorted(self.intervals)
        measured = 1.0 / gaps[len(gaps) // 2]
        if abs(measured / self.rate_hz - 1.0) > RATE_TOLERANCE:
            raise self.fail(f"rate_hz is {self.rate_hz:g}, but the poses of lines {self.first_pose_line}-"
                            f"{self.last_pose_line} come {measured:.4g} times a second (median spacing "
                            f"{gaps[len(gaps) // 2]:.4g} s)", self.rate_line or self.last_pose_line)

    def fail(self, msg: str, line: int) -> VirbotError:
        return VirbotError(msg, self.where, line)

    def record(self, text: str, line: int) -> Record:
        obj = _json(text, self.where, line)
        t = obj.get("t")
        if t is None or not finite_number(t) or t < 0:
            raise self.fail("t must be a finite number of seconds from the start, 0 or more", line)
        if t < self.last_t:
            raise self.fail(f"time runs backwards: t = {t} after t = {self.last_t}", line)
        if "speech" in obj:
            return self.speech(obj, float(t), line)
        if t <= self.last_pose_t:
            raise self.fail(f"time must increase between pose records: t = {t} after t = {self.last_pose_t}", line)
        extra = sorted(set(obj) - _POSE_KEYS)
        if extra:
            raise self.fail(f"unknown field {extra[0]!r} (a pose record has {', '.join(sorted(_POSE_KEYS))})", line)
        poses = {k: self.pose(obj.get(k), k, line) for k in ("head", *HANDS)}
        grip = obj.get("grip", {})
        if not isinstance(grip, dict) or set(grip) - set(HANDS):
            raise self.fail('grip must be {"left": 0..1, "right": 0..1}', line)
        grips = {}
        for h in HANDS:
            g = grip.get(h, 0.0)
            if not finite_number(g) or not 0.0 <= g <= 1.0:
                raise self.fail(f"grip {h} must be a number from 0 (open) to 1 (closed)", line)
            grips[h] = float(g)
        if len(self.intervals) < RATE_SAMPLE and self.last_pose_t > -math.inf:
            self.intervals.append(float(t) - self.last_pose_t)
            self.last_pose_line = line
            if len(self.intervals) == RATE_SAMPLE:
                self._check_rate()
        if self.first_pose_line is None:
            self.first_pose_line = line
        self.last_t = self.last_pose_t = float(t)
        return PoseRecord(float(t), poses["head"], MappingProxyType({h: poses[h] for h in HANDS}),
                          MappingProxyType(grips))

    def pose(self, v: object, what: str, line: int) -> Pose:
        if not isinstance(v, list) or len(v) != 7:
            raise self.fail(f"{what} must be [x, y, z, qw, qx, qy, qz]", line)
        try:
            x, y, z, qw, qx, qy, qz = map(float, v)  # as written (rounded), so files round-trip byte for byte
            finite = _REAL.issuperset(map(type, v)) and math.isfinite(x + y + z + qw + qx + qy + qz)
        except (OverflowError, TypeError, ValueError):
            finite = False
        if not finite:
            raise self.fail(f"{what} holds a value that is not a finite number", line)
        if max(abs(x), abs(y), abs(z)) > MAX_COORDINATE_M:
            raise self.fail(f"{what} is more than {MAX_COORDINATE_M:g} m from the scene's origin", line)
        lo, hi = self.lo, self.hi
        if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1] and lo[2] <= z <= hi[2]):
            m = HOUSE_MARGIN_M
            raise self.fail(f"{what} at [{x:g}, {y:g}, {z:g}] is outside the house (x {-m:g}..{hi[0]:g}, "
                            f"y {-m:g}..{hi[1]:g}, z {-m:g}..{hi[2]:g} m: its size and walls, {m:g} m round)", line)
        n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        if abs(n - 1.0) > QUAT_TOLERANCE:
            raise self.fail(f"{what} quaternion is not a unit quaternion (norm {n:.4f})", line)
        return Pose((x, y, z), (qw, qx, qy, qz))

    def speech(self, obj: dict[str, Any], t: float, line: int) -> SpeechRecord:
        if set(obj) - {"end"} != {"t", "speech"}:
            raise self.fail("a speech record has only t, end and speech", line)
        end = obj.get("end")
        if end is not None and (not finite_number(end) or not t <= end <= t + MAX_UTTERANCE_S):
            raise self.fail(f"end must be a finite number of seconds from t to {MAX_UTTERANCE_S:g} s after it",
                            line)
        sp = obj["speech"]
        if not isinstance(sp, dict) or set(sp) - {"nbest", "audio"} or not sp:
            raise self.fail('speech must be {"nbest": [[text, score], ...]} (or "audio": file)', line)
        nbest = []
        if not isinstance(sp.get("nbest", []), list):
            raise self.fail("each N-best entry is [text, score]", line)
        for item in sp.get("nbest", []):
            if (not isinstance(item, list) or len(item) != 2 or not isinstance(item[0], str)
                    or not item[0].strip() or not finite_number(item[1])):
                raise self.fail("each N-best entry is [text, score]", line)
            if len(item[0]) > MAX_UTTERANCE:
                raise self.fail(f"an N-best entry of {len(item[0])} characters: at most {MAX_UTTERANCE}", line)
            nbest.append((item[0], float(item[1])))
        audio = sp.get("audio", "")
        if not isinstance(audio, str):
            raise self.fail("audio must name a file", line)
        if audio:  # checked with an N-best list too: whatever reads the record later must not be led out
            try:
                audio_path(audio, self.folder)
            except VirbotError as e:
                raise self.fail(f"audio {e.message}", line) from None
        if not nbest and not audio:
            raise self.fail("speech needs an N-best list or an audio file", line)
        self.last_t = t
        return SpeechRecord(t, tuple(nbest), audio, None if end is None else float(end))


# ------------------------------------------------------------------------------- writing

def dumps(record: Record | Header) -> str:
    """One line of a trajectory file (fixed key order, so equal trajectories are equal bytes)."""
    return json.dumps(record.to_json(), separators=(",", ":"))


def write_trajectory(header: Header, records: Iterable[Record], out: IO[str]) -> None:
    out.write(dumps(header) + "\n")
    for r in records:
        out.write(dumps(r) + "\n")


def save_trajectory(trajectory: Trajectory, path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            write_trajectory(trajectory.header, trajectory.records, f)
    except OSError as e:
        raise VirbotError(f"cannot write the trajectory: {e.strerror or e}", display(path)) from None


# ------------------------------------------------------------------------------- CSV

CSV_COLUMNS = ("t", *(f"{part}_{c}" for part in ("head", *HANDS) for c in ("x", "y", "z", "qw", "qx", "qy", "qz")),
               "left_grip", "right_grip")
"""What VR loggers write: time, then head, left and right hand poses, then the grips."""


def import_csv(path: Path, user: str, scene: str = "kitchen", rate_hz: float | None = None) -> Trajectory:
    """A pose stream from CSV (columns :data:`CSV_COLUMNS`, grips optional), checked like a
    trajectory file (a ``rate_hz`` given must agree with the rows' times); errors name the
    CSV's line."""
    where = display(path)
    header = parse_header(json.dumps({"format": FORMAT, "version": VERSION, "scene": scene, "user": user,
                                      "rate_hz": rate_hz or 1.0}), where)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise VirbotError(e.strerror or str(e), where) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise VirbotError(f"not UTF-8 text ({e.reason})", where, data.count(b"\n", 0, e.start) + 1) from None
    rows = csv.reader(io.StringIO(text, newline=""))
    records: list[Record] = []
    try:
        names = [c.strip() for c in next(rows, [])]
        twice = sorted({n for n in names if names.count(n) > 1 and n})
        if twice:
            raise VirbotError(f"column {twice[0]!r} appears twice", where, 1)
        missing = [c for c in CSV_COLUMNS[:-2] if c not in names]
        if missing:
            raise VirbotError(f"missing column {missing[0]!r} (columns: {', '.join(CSV_COLUMNS)})", where, 1)
        col = {n: i for i, n in enumerate(names)}
        check = _Checker(where, path.parent, house_extent(header.scene), rate_hz, None)
        for line, row in enumerate(rows, 2):
            if not row:
                continue
            try:
                vals = {n: float(row[col[n]]) for n in CSV_COLUMNS if n in col}
            except (ValueError, IndexError):
                raise VirbotError("every column must hold a number", where, line) from None
            obj: dict[str, Any] = {"t": vals["t"]}
            for part in ("head", *HANDS):
                obj[part] = [vals[f"{part}_{c}"] for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
            obj["grip"] = {h: vals.get(f"{h}_grip", 0.0) for h in HANDS}
            records.append(check.record(json.dumps(obj), line))
        check.finish()
    except csv.Error as e:
        raise VirbotError(f"not CSV: {e}", where, rows.line_num) from None
    if not records:
        raise VirbotError("no pose rows", where, 2)
    if rate_hz is None:
        dts = sorted(b.t - a.t for a, b in zip(records, records[1:]))
        rate_hz = round(1.0 / dts[len(dts) // 2], 3) if dts and dts[len(dts) // 2] > 0 else 1.0
    return Trajectory(Header(header.scene, header.user, rate_hz, MappingProxyType({"source": path.name})),
                      tuple(records), where)
