"""Spoken commands in noise: the paper's experiment (section 5) with a real recogniser.

A seeded corpus of commands over the house vocabulary (data/speech_commands.toml: go with X,
go to P, give X to Y, where is X, bring, put), each said by the actor of one script and with
its intended CD sequence, is spoken by espeak-ng in several voices and speeds, mixed with
sox's noise (white by default; --noise pink or brown) at several signal-to-noise ratios
(measured over the speech, not the padding; each utterance takes its own seeded stretch of
two minutes of sox -R noise) and decoded by pocketsphinx with the house grammar
(virbot_vr.speech.recogniser), its acoustic model adapted to espeak-ng speech by the scene's enrollment
(MAP estimates made with other voices and sentences; --no-adaptation: the bundled model).

For each SNR it prints, as the paper's table does, the share of actors, objects, recipients,
verbs and questions of the sentence found in the top hypothesis, the share of utterances
whose top hypothesis holds words that were not said (insertions and substitutions), and the
share of commands carried out correctly, i.e. whose final CDs equal the intended ones:

- (a) literal: the top hypothesis taken literally; it must be the words said (normalised:
  lower case, punctuation dropped), or the robot does not do the right thing;
- (b) CDs: `Language.choose` over the N-best list, without context;
- (c) CDs + context: `Language.choose` with the context the robot uses in a replay
  (`scripts.context_for`, as `Interface.speech` gets it): the objects the command's script
  makes likely, the world state (a person the command hands something to or goes with must
  be in the house, a thing must be somewhere in it) and who speaks (the mother asks for
  something for "me", not for "the mother").

"asks" columns give the share where the robot asks to repeat instead (not counted correct,
but better than doing the wrong thing); "nbest" the share whose N-best list holds the
intended CDs at all, the most any context could choose. A plot of (a)-(d) against SNR goes
to docs/speech-eval.png for --full, out/speech-eval.png otherwise. Each utterance is decoded
on its own (pocketsphinx's noise estimate and cepstral mean reset) and its noise is seeded
by its command, voice and level, so the figures do not depend on the order or the
--workers (each process, or Ray task, decodes a shard of them: virbot_vr.trial.batch).

(d) is one step further, the paper's other use of scripts ("it rejects words that do not fit
into the currently active script"): the same audio decoded again with the script's context
grammar (the house grammar with only the objects the script makes likely and only the people
in the house), then read as (c). The corpus draws its objects from the script's likely kinds,
so (d) never meets a command it cannot hear; a user asking for the mail while making
breakfast would be heard as something else.

Speed: the real-time factor of decoding (noise filter and N-best list included) is measured
twice: over the whole run, with --workers processes side by side, and with this process decoding
alone on one core (an even sample of 24 of the run's utterances, the median of three passes),
which is what the goal (20x faster than real time on one core) asks.

The default run (14 commands, 3 voices, 6 noise levels: 252 utterances, two decodings each)
takes about 40 seconds on 2 cores; ``--full`` (56 commands, 6 voices, 13 levels: 4,368
utterances) about 9 minutes. The plot in docs/ is the --full run's (``--plot docs/speech-eval.png``).

Measured, --full, seed 7, white noise, 336 utterances a level (a 95% interval of about +-5
points); commands carried out correctly by (a)/(b)/(c)/(d), then the N-best ceiling:

- adapted (the default): clean 85/100/100/100/100%, 20 dB 90/99/99/99/100%, 15 dB
  85/96/97/97/99%, 12 dB 80/95/95/95/96%, 10 dB 78/93/95/95/96%, 8 dB 72/93/94/94/97%, 5 dB
  66/83/86/87/94%, 3 dB 64/81/83/85/92%, 0 dB 56/70/73/73/85%, -3 dB 29/44/48/52/56%; below
  the range (--snr -4 -6), -4 dB 20/38/43/48/47%, -6 dB 6/17/23/24/26%. RTF alone 0.029 for
  the best hypothesis and 0.035 (28.7x) with the 5-best list, 0.043 with two processes side
  by side; at -4 and -6 dB decoding slows to 0.056 (17.9x).
- bundled model (--no-adaptation; 12 levels, without -3 dB): clean 62/91/92/93/94%, 20 dB
  36/80/86/89/90%, 15 dB 31/76/85/85/90%, 10 dB 31/69/75/78/82%, 8 dB 29/65/71/72/79%, 5 dB
  30/59/62/64/70%, 3 dB 31/56/60/60/68%, 0 dB 20/41/43/44/52%. RTF alone 0.041 (24.4x).

The goal, (c) >= 95% where (a) is near the paper's 30%, is missed either way. With the
bundled model (a) is flat, within 3 points of 30% from 15 dB down to 3 dB (the noise filter
leaves short sounds heard as "the", "my", "uh"), and (c) there is 85% at best. Adapted, (c)
is 95% or more down to 10 dB (94% at 8 dB), but (a) rises with it (72% at 8 dB) and falls to
30% only at -3 dB, where (c) is 48% and the N-best list holds the intended CDs in 56%: the
better the recogniser, the heavier the noise the yardstick moves to. In every condition (c)
is within a few points of the N-best ceiling: the rest is for the recogniser. Pink and brown
noise are easier (bundled model, --full white/pink: (c) 71/85% at 8 dB, 62/76% at 5 dB).
The decoder settings, the noise filter and the enrollment were tuned on seed 101, never on
seed 7.

    .venv/bin/python benchmarks/speech_eval.py [--full] [--seed N] [--commands N] [--nbest N]
        [--snr 20 10 5 ...] [--noise white|pink|brown] [--no-adaptation] [--workers N]
        [--ray auto|local|ADDRESS]
        [--plot FILE.png] [--misses] [--by-voice]
    virbot eval speech [the same options]
"""

from __future__ import annotations

import argparse
import difflib
import os
import random
import statistics
import sys
import time
import tomllib
from collections import defaultdict
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TypeVar

import numpy as np

from virbot_vr.core.cd import CD, parse_all
from virbot_vr.core.files import display
from virbot_vr.house.loader import load_scene
from virbot_vr.language.understanding import Language, Reading, Refusal, Unlikely, load_language, normalise
from virbot_vr.mind.scripts import context_for, load_scripts
from virbot_vr.speech.audio import COLOURS, with_noise
from virbot_vr.speech.recogniser import Recogniser, Recognition, adapted_parameters
from virbot_vr.speech.voices import Voice, synthesize
from virbot_vr.trial.batch import run_items

DATA = Path(__file__).resolve().parent / "data" / "speech_commands.toml"
PLOT = Path("out") / "speech-eval.png"
"""Where the plot goes unless --plot says: under the current folder, never into the package
(the one in docs/ is a --full run's, written with --plot docs/speech-eval.png)."""
CLEAN = None
SMALL_SNRS: tuple[float | None, ...] = (CLEAN, 15, 10, 5, 0, -3)
FULL_SNRS: tuple[float | None, ...] = (CLEAN, 20, 15, 12, 10, 8, 7, 6, 5, 4, 3, 0, -3)
SMALL_VOICES = (Voice("en-us", 160), Voice("en-us+f3", 140), Voice("en-gb", 170))
FULL_VOICES = (*SMALL_VOICES, Voice("en-us+m3", 190), Voice("en-gb+f4", 150), Voice("en-us", 130))
WAYS = ("literal", "CDs", "CDs+context", "context grammar")
CEILING = "in N-best"
"""The share whose N-best list (house grammar) holds a hypothesis meaning the intended CDs:
the most any choice among those hypotheses, with whatever context, can carry out."""
CATEGORIES = ("actors", "objects", "recipients", "places", "verbs", "questions")
PAPER = {"actors": 0.94, "objects": 0.90, "recipients": 0.73, "verbs": 0.83, "questions": 0.86,
         "inserted": 0.70, "literal": 0.30, "CDs+context": 0.75}
"""The paper's figures (section 5), "under noise conditions"; places it does not give."""
NEAR = 0.03
"""How near the paper's 30% the literal column must be for a level to count as the paper's
condition (336 utterances a level in --full: a 95% interval of about +-5 points)."""


# ----------------------------------------------------------------------------- the corpus

@dataclass(frozen=True)
class Command:
    index: int
    kind: str
    script: str
    speaker: str
    said: str
    """The words espeak-ng speaks."""
    cds: tuple[CD, ...]
    """The intended CD sequence."""


def make_corpus(language: Language, n: int, seed: int, data: Path = DATA) -> list[Command]:
    """``n`` commands, the kinds in turn, slots and wrappers drawn with ``seed``."""
    spec = tomllib.loads(data.read_text(encoding="utf-8"))
    scripts = load_scripts(language)
    vocabulary = language.vocabulary
    rng = random.Random(seed)
    rooms = [e.name for e in vocabulary.of_kind("room")]
    surfaces = [e.name for e in vocabulary.of_kind("furniture") if "surface" in e.categories]
    people = ("father", "mother")
    out = []
    for i in range(n):
        template = spec["command"][i % len(spec["command"])]
        script = sorted(spec["speakers"])[rng.randrange(len(spec["speakers"]))]
        speaker = spec["speakers"][script]
        likely = scripts[script].likely
        objects = [e.name for e in vocabulary.of_kind("object") if e.categories & likely]
        slots = {"object": rng.choice(objects), "room": rng.choice(rooms), "surface": rng.choice(surfaces),
                 "person": next(p for p in people if p != speaker), "speaker": speaker}
        words = {k: v.replace("-", " ") for k, v in slots.items()}
        question = template["cd"].startswith("(LOC")
        before = rng.choice(spec["wrap"]["ask" if question else "before"])
        after = "" if question else rng.choice(spec["wrap"]["after"])
        said = " ".join(p for p in (before, template["say"].format(**words), after) if p)
        cds = tuple(parse_all(template["cd"].format(**slots), str(data)))
        out.append(Command(i, template["kind"], script, speaker, said, cds))
    return out


def check_corpus(language: Language, corpus: Sequence[Command]) -> list[str]:
    """Each command read from its own words must give its intended CDs (else the corpus or
    the lexicon is wrong, and the speech figures would mean nothing)."""
    bad = []
    for c in corpus:
        got = language.read(c.said, c.speaker).cds
        if got != c.cds:
            bad.append(f"{c.said!r}: reads as {' '.join(map(str, got)) or 'nothing'}, "
                       f"meant {' '.join(map(str, c.cds))}")
    return bad


# ----------------------------------------------------------------------------- audio

# ----------------------------------------------------------------------------- scoring

@dataclass
class Outcome:
    command: Command
    voice: str
    snr: float | None
    nbest: tuple[str, ...]
    found: dict[str, tuple[int, int]]
    """Category -> (recognised, present) in this utterance."""
    inserted: bool
    right: dict[str, bool]
    asked: dict[str, bool]
    got: dict[str, tuple[CD, ...]]
    audio_s: float
    decode_s: float
    """The best hypothesis's search (house grammar), seconds."""
    nbest_s: float
    """The N-best search on top, seconds."""


def _categories(language: Language, words: list[str], speaker: str) -> dict[str, list[tuple[str, str]]]:
    vocabulary = language.vocabulary
    out: dict[str, list[tuple[str, str]]] = defaultdict(list)
    for t in language.tokens(words):
        key = (t.kind, t.value)
        kind = vocabulary.kind(t.value) if t.kind == "entity" else None
        if kind == "robot":
            out["actors"].append(key)
        elif kind == "object":
            out["objects"].append(key)
        elif kind == "person" or t.kind == "speaker":
            out["recipients"].append(key)
        elif kind in ("room", "furniture"):
            out["places"].append(key)
        elif t.kind == "verb":
            out["questions" if t.value.startswith(("where", "who")) else "verbs"].append(key)
    return out


def _said_words_found(language: Language, said: str, heard: str, speaker: str) -> dict[str, tuple[int, int]]:
    want = _categories(language, normalise(said), speaker)
    have = _categories(language, normalise(heard), speaker)
    found = {}
    for cat in CATEGORIES:
        pool = list(have.get(cat, []))
        hits = 0
        for key in want.get(cat, []):
            if key in pool:
                pool.remove(key)
                hits += 1
        found[cat] = (hits, len(want.get(cat, [])))
    return found


def _inserted(said: str, heard: str) -> bool:
    """Whether the hypothesis holds a word that is not in the words said, in order."""
    a, b = normalise(said), normalise(heard)
    matched = sum(m.size for m in difflib.SequenceMatcher(a=a, b=b, autojunk=False).get_matching_blocks())
    return matched < len(b)


def score(language: Language, command: Command, voice: str, snr: float | None, nbest: tuple[str, ...],
          nbest_in_context: tuple[str, ...], context, heard: Recognition) -> Outcome:
    top = nbest[0] if nbest else ""
    right, asked, got = {}, {}, {}
    literal = bool(top) and normalise(top) == normalise(command.said)
    right["literal"], asked["literal"], got["literal"] = literal, not top, command.cds if literal else ()
    in_context = replace(context, speaker=command.speaker)
    for way, hyps, accept in (("CDs", nbest, None), ("CDs+context", nbest, in_context),
                              ("context grammar", nbest_in_context, in_context)):
        choice = language.choose(hyps, command.speaker, accept)
        got[way] = choice.chosen.cds if choice.chosen else ()
        asked[way] = choice.chosen is None
        right[way] = choice.chosen is not None and choice.chosen.cds == command.cds
        if way == "CDs":  # every hypothesis of the house grammar's list, read
            right[CEILING] = any(r.cds == command.cds for r in choice.readings)
    return Outcome(command, voice, snr, nbest, _said_words_found(language, command.said, top, command.speaker),
                   _inserted(command.said, top) if top else False, right, asked, got, heard.audio_s,
                   heard.decode_s, heard.nbest_s)


# ----------------------------------------------------------------------------- the run

@dataclass(frozen=True)
class _Worker:
    """What one worker process decodes with (:func:`_setup` makes it)."""

    language: Language
    recogniser: Recogniser
    accept: dict[str, Callable[[Reading], str | Refusal | Unlikely]]
    """Script -> its context (:func:`context_for`, with the house's world)."""
    seed: int
    snrs: tuple[float | None, ...]
    voices: tuple[Voice, ...]
    colour: str


_STATE: dict[str, _Worker] = {}
"""The worker's state, under "worker" (set in each process of the pool)."""


def _setup(seed: int, snrs: Sequence[float | None], voices: Sequence[Voice], nbest: int, colour: str = "white",
           adapted: bool = True) -> None:
    """One worker's recogniser (the house grammar plus one context grammar per script)."""
    language = load_language()
    world = load_scene("kitchen").initial_world()
    recogniser = Recogniser(language, nbest=nbest, adapted=adapted)
    scripts = load_scripts(language)
    accept: dict[str, Callable[[Reading], str | Refusal | Unlikely]] = {}
    for name, script in scripts.items():
        def keep(entry, likely=script.likely):
            if entry.kind == "object":
                return bool(entry.categories & likely)
            if entry.kind == "person":
                return entry.name in world.agents
            return True
        recogniser.add_context(name, keep)
        accept[name] = replace(context_for(name, language), world=world)
    recogniser.setup()
    _STATE["worker"] = _Worker(language=language, recogniser=recogniser, accept=accept, seed=seed,
                               snrs=tuple(snrs), voices=tuple(voices), colour=colour)


def _noise_seed(seed: int, command: Command, voice: int, level: int) -> int:
    return seed * 1_000_003 + command.index * 1009 + voice * 101 + level


def _utterances(item: tuple[int, Command]) -> list[Outcome]:
    """Every noise level of one command in one voice."""
    vi, c = item
    worker = _STATE["worker"]
    language = worker.language
    recogniser = worker.recogniser
    voice = worker.voices[vi]
    clean = synthesize(c.said, voice)
    out = []
    for si, snr in enumerate(worker.snrs):
        audio = with_noise(clean, snr, _noise_seed(int(worker.seed), c, vi, si), str(worker.colour))
        heard = recogniser.decode(audio)
        in_context = recogniser.decode(audio, c.script)
        out.append(score(language, c, voice.label(), snr, tuple(heard.hypotheses), tuple(in_context.hypotheses),
                         worker.accept[c.script], heard))
    return out


def run(corpus: Sequence[Command], voices: Sequence[Voice], snrs: Sequence[float | None], seed: int,
        workers: int = 1, nbest: int = 5, colour: str = "white", adapted: bool = True,
        ray: str | None = None) -> list[Outcome]:
    """Every command in every voice at every level, in ``workers`` shards (:func:`run_items`:
    here for 1, else local processes or Ray tasks); the outcomes in the same order however
    many, since each utterance's noise is seeded by its command, voice and level."""
    items = [(vi, c) for vi in range(len(voices)) for c in corpus]
    t0 = time.perf_counter()

    def progress(done: int, total: int) -> None:
        if sys.stderr.isatty():
            print(f"\r{done * len(snrs)}/{total * len(snrs)} utterances decoded "
                  f"({time.perf_counter() - t0:.0f} s)", end="", file=sys.stderr, flush=True)

    got = run_items(_utterances, items, workers=workers, ray=ray, initializer=_setup,
                    initargs=(seed, tuple(snrs), tuple(voices), nbest, colour, adapted), progress=progress)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    return [o for outcomes in got for o in outcomes]


def one_core_speed(corpus: Sequence[Command], voices: Sequence[Voice], snrs: Sequence[float | None], seed: int,
                   nbest: int, colour: str, adapted: bool = True, utterances: int = 24,
                   rounds: int = 3) -> tuple[float, float]:
    """The real-time factors of the best hypothesis and of the whole N-best list with this
    process decoding alone (the goal is per core; in the run, the workers share the machine's
    caches and memory): an even sample of the run's utterances, the median of ``rounds``."""
    pairs = [(vi, c) for vi in range(len(voices)) for c in corpus]
    # Every noise level in turn, each with other commands and voices (7919 is prime).
    sample = [(*pairs[k * 7919 % len(pairs)], k % len(snrs)) for k in range(min(utterances, len(pairs) * len(snrs)))]
    clean = {(vi, c.index): synthesize(c.said, voices[vi]) for vi, c, _ in sample}
    audio = [with_noise(clean[vi, c.index], snrs[si], _noise_seed(seed, c, vi, si), colour) for vi, c, si in sample]
    recogniser = Recogniser(load_language(), nbest=nbest, adapted=adapted)
    recogniser.decode(audio[0])  # the first decode of a process warms its caches
    best, whole = [], []
    for _ in range(rounds):
        heard = [recogniser.decode(a) for a in audio]
        seconds = sum(h.audio_s for h in heard)
        best.append(sum(h.decode_s for h in heard) / seconds)
        whole.append(sum(h.decode_s + h.nbest_s for h in heard) / seconds)
    return statistics.median(best), statistics.median(whole)


def _workers(n: int, ray: str | None) -> str:
    if n == 0:
        return f"one {'Ray task' if ray else 'process'} per CPU"
    return f"{n} {'Ray task' if ray else 'process'}{'s' * (n > 1)}"


def snr_label(snr: float | None) -> str:
    return "clean" if snr is None else f"{snr:g} dB"


@dataclass
class Row:
    label: str
    n: int = 0
    found: dict[str, list[int]] = field(default_factory=lambda: {c: [0, 0] for c in CATEGORIES})
    inserted: int = 0
    right: dict[str, int] = field(default_factory=lambda: dict.fromkeys((*WAYS, CEILING), 0))
    asked: dict[str, int] = field(default_factory=lambda: dict.fromkeys(WAYS, 0))

    def add(self, o: Outcome) -> None:
        self.n += 1
        for cat, (hits, present) in o.found.items():
            self.found[cat][0] += hits
            self.found[cat][1] += present
        self.inserted += o.inserted
        for w in WAYS:
            self.right[w] += o.right[w]
            self.asked[w] += o.asked[w]
        self.right[CEILING] += o.right[CEILING]

    def share(self, way: str) -> float:
        return self.right[way] / self.n if self.n else float("nan")


_Key = TypeVar("_Key", bound=Hashable)


def tally(outcomes: Sequence[Outcome], key: Callable[[Outcome], _Key]) -> dict[_Key, Row]:
    rows: dict[_Key, Row] = {}
    for o in outcomes:
        k = key(o)
        rows.setdefault(k, Row(str(k))).add(o)
    return rows


def _pct(a: int, b: int) -> str:
    return f"{100 * a / b:5.0f}%" if b else "    - "


def print_table(rows: Mapping[str, Row], first: str = "SNR") -> None:
    heads = ["actors", "objects", "recip.", "places", "verbs", "quest.", "insert", "(a)lit", "(b)CDs",
             "(c)ctx", "(d)gram", "nbest", "asks b", "asks c", "asks d"]
    print(f"{first:>18} {'n':>4} " + " ".join(f"{h:>6}" for h in heads))
    for label, r in rows.items():
        cells = [_pct(*r.found[c]) for c in CATEGORIES] + [_pct(r.inserted, r.n)]
        cells += [_pct(r.right[w], r.n) for w in (*WAYS, CEILING)] + [_pct(r.asked[w], r.n) for w in WAYS[1:]]
        print(f"{label:>18} {r.n:>4} " + " ".join(cells))
    print(f"{'paper (noisy)':>18} {'':>4} " + " ".join(
        f"{100 * PAPER[k]:5.0f}%" if k in PAPER else "    - "
        for k in ("actors", "objects", "recipients", "places", "verbs", "questions", "inserted",
                  "literal", "CDs", "CDs+context", "context grammar", CEILING)))


# ----------------------------------------------------------------------------- the plot

def plot(rows: dict[float | None, Row], path: Path, title: str) -> Path:
    """(a), (b), (c) against SNR, drawn with OpenCV (clean at the right end)."""
    import cv2

    w, h, left, right, top, bottom = 960, 560, 80, 240, 50, 70
    img = np.full((h, w, 3), 255, np.uint8)
    snrs = [s for s in rows if s is not None]
    xs_db = sorted(snrs)
    has_clean = CLEAN in rows
    lo, hi = (min(xs_db), max(xs_db)) if xs_db else (0.0, 1.0)
    span = max(hi - lo, 1.0)
    clean_at = hi + span * 0.15

    def x_of(snr: float | None) -> int:
        v = clean_at if snr is None else snr
        return int(left + (v - lo) / (clean_at - lo if has_clean else span) * (w - left - right))

    def y_of(share: float) -> int:
        return int(top + (1 - share) * (h - top - bottom))

    font = cv2.FONT_HERSHEY_SIMPLEX
    for pct in range(0, 101, 10):
        y = y_of(pct / 100)
        cv2.line(img, (left, y), (w - right, y), (225, 225, 225), 1)
        cv2.putText(img, f"{pct}%", (left - 55, y + 5), font, 0.45, (60, 60, 60), 1, cv2.LINE_AA)
    for s in [*xs_db, *([CLEAN] if has_clean else [])]:
        x = x_of(s)
        cv2.line(img, (x, h - bottom), (x, h - bottom + 6), (60, 60, 60), 1)
        label = "clean" if s is None else f"{s:g}"
        cv2.putText(img, label, (x - 4 * len(label), h - bottom + 22), font, 0.45, (60, 60, 60), 1, cv2.LINE_AA)
    cv2.rectangle(img, (left, top), (w - right, h - bottom), (60, 60, 60), 1)
    cv2.putText(img, "signal-to-noise ratio (dB)", (left + 200, h - 20), font, 0.55, (30, 30, 30), 1, cv2.LINE_AA)
    cv2.putText(img, title, (left, 30), font, 0.55, (30, 30, 30), 1, cv2.LINE_AA)
    colours = {"literal": (40, 40, 220), "CDs": (0, 150, 230), "CDs+context": (30, 150, 30),
               "context grammar": (170, 60, 120)}
    names = {"literal": "(a) literal", "CDs": "(b) CDs", "CDs+context": "(c) CDs + context",
             "context grammar": "(d) + context grammar"}
    order = [*xs_db, *([CLEAN] if has_clean else [])]
    for i, way in enumerate(WAYS):
        pts = [(x_of(s), y_of(rows[s].share(way))) for s in order]
        for a, b in zip(pts, pts[1:]):
            cv2.line(img, a, b, colours[way], 2, cv2.LINE_AA)
        for p in pts:
            cv2.circle(img, p, 4, colours[way], -1, cv2.LINE_AA)
        y = top + 20 + 26 * i
        cv2.line(img, (w - right + 15, y), (w - right + 45, y), colours[way], 2, cv2.LINE_AA)
        cv2.putText(img, names[way], (w - right + 52, y + 5), font, 0.45, (30, 30, 30), 1, cv2.LINE_AA)
    for y_share, colour in ((PAPER["literal"], colours["literal"]),
                            (PAPER["CDs+context"], colours["CDs+context"])):
        y = y_of(y_share)
        for x in range(left, w - right, 12):
            cv2.line(img, (x, y), (min(x + 5, w - right), y), colour, 1)
    y = top + 20 + 26 * len(WAYS)
    cv2.putText(img, "dashed: the paper", (w - right + 15, y + 5), font, 0.42, (30, 30, 30), 1, cv2.LINE_AA)
    cv2.putText(img, "(30% / 75%)", (w - right + 15, y + 24), font, 0.42, (30, 30, 30), 1, cv2.LINE_AA)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"cannot write {path}")
    return path


# ----------------------------------------------------------------------------- main

def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--full", action="store_true", help="the big run: more commands, voices and SNRs")
    ap.add_argument("--seed", type=int, default=7, help="corpus and noise seed")
    ap.add_argument("--commands", type=int, help="how many commands (default 14; 56 with --full)")
    ap.add_argument("--snr", type=float, nargs="+", metavar="DB", help="SNRs to test (clean is always added)")
    ap.add_argument("--nbest", type=int, default=5, help="N-best size (1: the best hypothesis only)")
    ap.add_argument("--noise", choices=COLOURS, default="white", help="the colour of sox's noise (default white)")
    ap.add_argument("--no-adaptation", action="store_true",
                    help="the bundled acoustic model as it is, without the scene's enrollment")
    ap.add_argument("--workers", "--jobs", dest="workers", type=int, metavar="N",
                    help="shards decoded side by side (default: 2 processes here, or as many as the Ray "
                         "cluster has CPUs; 0: one per CPU); the tables are the same for any N")
    ap.add_argument("--ray", metavar="ADDRESS", help="decode the shards as Ray tasks: auto (the cluster `ray start` "
                                                     "made), local (a fresh one here) or ADDRESS")
    ap.add_argument("--plot", type=Path, default=PLOT, help=f"where the PNG goes (default: {PLOT})")
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--misses", action="store_true", help="list what (c) gets wrong")
    ap.add_argument("--by-voice", action="store_true", help="one table row per voice too")
    args = ap.parse_args(argv)
    language = load_language()
    n = args.commands or (56 if args.full else 14)
    voices = FULL_VOICES if args.full else SMALL_VOICES
    snrs: tuple[float | None, ...] = (CLEAN, *sorted(args.snr, reverse=True)) if args.snr else (
        FULL_SNRS if args.full else SMALL_SNRS)
    corpus = make_corpus(language, n, args.seed)
    bad = check_corpus(language, corpus)
    if bad:
        print("the corpus does not read as intended:\n  " + "\n  ".join(bad), file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    adapted = not args.no_adaptation
    workers = args.workers if args.workers is not None else (0 if args.ray else min(2, os.cpu_count() or 1))
    outcomes = run(corpus, voices, snrs, args.seed, workers, args.nbest, args.noise, adapted, args.ray)
    wall = time.perf_counter() - t0
    kinds = sorted({c.kind for c in corpus})
    print(f"speech benchmark: {len(corpus)} commands (seed {args.seed}; {', '.join(kinds)}) x "
          f"{len(voices)} espeak-ng voices ({', '.join(v.label() for v in voices)}) x {len(snrs)} levels of "
          f"{args.noise} noise = {len(outcomes)} utterances, decoded by pocketsphinx in {wall:.0f} s "
          f"({_workers(workers, args.ray)})")
    enrolled = adapted_parameters() if adapted else None
    print("acoustic model: pocketsphinx's en-us, " + (
        f"adapted to espeak-ng speech by {display(enrolled)}/ (enrolled with other voices and sentences: "
        "tools/enroll_speech.py)" if enrolled else "as bundled (no adaptation)"))
    print("columns: share of the sentence's actors/objects/recipients/places/verbs/questions found in the top "
          "hypothesis; utterances whose top hypothesis has words not said; commands carried out correctly by "
          "(a) the top hypothesis taken literally, (b) CDs over the N-best list, (c) CDs with script context and "
          "world state, (d) as (c), decoded with the script's context grammar (only the objects it makes likely, "
          "only people in the house); nbest: the N-best list holds the intended CDs at all (the most any "
          "context can choose); asks: the robot asks to repeat")
    rows = tally(outcomes, lambda o: o.snr)
    print_table({snr_label(k): r for k, r in rows.items()})
    if args.by_voice:
        print()
        print_table({f"{o_key[0]} {snr_label(o_key[1])}": r
                     for o_key, r in tally(outcomes, lambda o: (o.voice, o.snr)).items()}, "voice, SNR")
    print()
    print_table({k: r for k, r in tally(outcomes, lambda o: o.command.kind).items()}, "kind (all SNRs)")
    # Where the literal reading is near the paper's 30%: within NEAR of it (the literal column
    # is flat over a wide range of noise, so one level would be an arbitrary pick).
    noisy_rows = {k: r for k, r in rows.items() if k is not None}
    off = {k: abs(r.share("literal") - PAPER["literal"]) for k, r in noisy_rows.items()}
    near = [k for k, d in off.items() if d <= NEAR] or ([min(off, key=off.__getitem__)] if off else [])
    if near:
        best_at = max(near, key=lambda k: (noisy_rows[k].share("CDs+context"), k))
        r = noisy_rows[best_at]
        there = ", ".join(f"{noisy_rows[k].share('CDs+context'):.0%}" for k in near)
        where = (f"within {NEAR:.0%} of the paper's 30% at" if off[near[0]] <= NEAR else
                 f"not within {NEAR:.0%} of the paper's 30% at any level tested; nearest at")
        print(f"\n(a) literal is {where} {', '.join(snr_label(k) for k in near)}; "
              f"there (c) CDs + context carries out {there} (the paper: 75%). Goal (c) >= 95% there: "
              f"{'met' if r.share('CDs+context') >= 0.95 else 'MISSED'}; the best is {snr_label(best_at)}: (a) "
              f"{r.share('literal'):.0%}, (b) {r.share('CDs'):.0%}, (c) {r.share('CDs+context'):.0%}, (d) "
              f"{r.share('context grammar'):.0%}, and the N-best list holds the intended CDs in {r.share(CEILING):.0%}")
    audio = sum(o.audio_s for o in outcomes)
    shared = sum(o.decode_s + o.nbest_s for o in outcomes) / audio
    worst = max((o.decode_s + o.nbest_s) / o.audio_s for o in outcomes)
    best, with_nbest = one_core_speed(corpus, voices, snrs, args.seed, args.nbest, args.noise, adapted)
    print(f"decoding alone on one core (house grammar, noise filter included): best hypothesis RTF {best:.3f} "
          f"({1 / best:.0f}x faster than real time); with the {args.nbest}-best list (slots heard again) RTF "
          f"{with_nbest:.3f} ({1 / with_nbest:.1f}x); goal >= 20x: best hypothesis "
          f"{'met' if 1 / best >= 20 else 'MISSED'}, with N-best {'met' if 1 / with_nbest >= 20 else 'MISSED'}. "
          f"In the run ({_workers(workers, args.ray)}{' side by side' if workers != 1 else ''}): RTF {shared:.3f} "
          f"({1 / shared:.1f}x), worst utterance {worst:.2f}")
    if not args.no_plot:
        path = plot(rows, args.plot,
                    f"{len(corpus)} commands x {len(voices)} voices, seed {args.seed}, {args.noise} noise, "
                    f"{'adapted' if enrolled else 'bundled'} model: commands carried out correctly")
        print(f"plot: {path}")
    if args.misses:
        print("\n(c) wrong:")
        for o in outcomes:
            if not o.right["CDs+context"]:
                got = " ".join(map(str, o.got["CDs+context"])) or "asks to repeat"
                print(f"  [{snr_label(o.snr)} {o.voice} {o.command.script}] said {o.command.said!r}; "
                      f"heard {' | '.join(o.nbest) or 'nothing'}; got {got}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
