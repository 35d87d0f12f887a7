"""Real speech: audio in through pocketsphinx, audio out through espeak-ng.

The only module that imports pocketsphinx. Recognition listens with a JSGF grammar that
``scenes/<scene>/grammar.jsgf.in`` spells out and this module fills with the scene's words
(every alias of the vocabulary, the lexicon's verb words), so a researcher who adds a thing
to the house can say it at once. What the recogniser hears comes back as an N-best list,
best first, the form `Language.choose` and the trajectories' speech records take.

Measured facts this follows (notes/stack-on-cpu.md section 5, benchmarks/speech_eval.py):
decode with ``bestpath=False`` (the lattice rescoring can end a sentence halfway through the
grammar); keep only hypotheses the grammar accepts; a little silence around the speech keeps
the last word from being swallowed; and pocketsphinx carries its noise estimate from one
utterance to the next, so each utterance starts afresh (else the same audio decodes
differently after other audio).

The N-best list is not pocketsphinx's: its lattice N-best costs 5-8 times the decoding and
holds mostly the same words under other segmentations. Instead each thing, place or person of
the best hypothesis is heard again: its stretch of audio is decoded against a one-slot grammar
(every word of that kind), whose short lattice gives the other words it could have been with
their acoustic scores; the N-best list is the best hypothesis with one or two of those words
swapped in, ordered by what each swap loses. In heavy noise the audio is Wiener-filtered first.

The household speaks through espeak-ng, whose formant voices the bundled en-us model (trained
on people) hears poorly: "spoon" as "food" in a clean British voice. The scene's adapted
parameters (``speech/en-us-espeak/``: MAP estimates of the model's means, variances and
transition matrices) take their place; tools/enroll_speech.py makes them from enrollment
sentences and voices the speech benchmark does not use. Measured with the benchmark (seed
7, --full): see benchmarks/speech_eval.py.

The open-vocabulary mode decodes with the bundled en-us language model instead, to show
what the robot would hear without the house's grammar.
"""

from __future__ import annotations

import atexit
import math
import re
import shutil
import subprocess
import tempfile
import time
import wave
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..core.errors import VirbotError
from ..core.files import display, read_text, scene_dir
from ..language.understanding import Language, load_language
from ..core.vocabulary import Entry, words

RATE_HZ = 16000
"""The sample rate the acoustic model wants (mono, 16-bit)."""
PAD_S = 0.3
"""Silence put before and after synthesized speech (seconds)."""
NBEST_SCAN = 60
"""How many raw N-best entries of a one-slot lattice (or of the open-vocabulary one) to look
through (most are the same word again, with or without an article)."""
SLOT_MARGIN_S = 0.15
"""Audio kept either side of a word's stretch when it is heard again (seconds): the best
hypothesis's word boundaries are only as good as its words."""
SLOT_ALTERNATIVES = 4
"""At most this many other words per slot."""
DENOISE_BELOW_DB = 30.0
"""Wiener-filter the audio before decoding when its estimated signal-to-noise ratio
(:func:`estimated_snr_db`) is below this (dB), i.e. whenever there is noise to speak of
(espeak's clean speech estimates at over 100 dB). Measured with the speech benchmark on seed
101, not the reported seed 7: commands right with CDs and context at 20/15/10/7/5 dB went
from 74/64/62/62/60% to 86/74/71/62/60% (10 dB and 7 dB were filtered in both runs)."""
SEARCH = {"topn": 6, "beam": 1e-40, "pbeam": 1e-35, "wbeam": 1e-25}
"""pocketsphinx's search settings for the grammars (its defaults: topn 4, beams 1e-48, 1e-48,
7e-29): more Gaussians per frame hear noisy speech better, narrower beams pay for them. Tuned
with the speech benchmark on seed 101, not the reported seed 7: commands right with CDs and
context at clean/15/10/7/5 dB went from 90/74/71/62/60% to 93/76/69/67/57%, decoding about 4%
faster (topn 8 gave 93/79/71/67/62% but about 7% slower, too near 20x real time)."""
ADAPTED = "en-us-espeak"
"""The folder, in a scene's speech/ folder, of the acoustic model's parameters adapted to the
household's voices (MAP estimates of the means, variances and transition matrices, made by
tools/enroll_speech.py); the model's other files are the bundled ones."""
ADAPTED_FILES = ("means", "variances", "transition_matrices")
ACOUSTIC_SCALE = 10.0
"""Log-likelihood differences are divided by this before they become the posterior-like
scores of the N-best list (the usual acoustic weight; the order does not depend on it)."""
MAX_WAV_S = 3600.0
"""The longest audio file read (seconds): an hour, a whole session's recording. Longer is
refused from the WAV header before a sample is read (a 2 GB file would need 4 GB as samples);
an hour at 16 kHz is 115 MB of samples, cut into utterances (:func:`utterances`) before decoding."""
MAX_WAV_BYTES = int(MAX_WAV_S * 48_000 * 2 * 4) + 1_000_000
"""The largest audio file opened at all: an hour of 48 kHz stereo 32-bit samples (and room
for the header's chunks), so a file whose header lies about its length is still refused."""
VAD_FRAME_S = 0.02
"""The voice-activity detector's frame (seconds): 20 ms, the usual speech frame."""
VAD_ABOVE_DB = 15.0
"""A frame is speech when its energy is this far (dB) above the recording's noise floor (its
quietest tenth of frames): well above breathing and hum, well below a word's vowels."""
VAD_GAP_S = 0.6
"""Silence at least this long ends an utterance: the pauses inside a command ("robot, ...
bring the milk") are shorter, those between commands longer."""
VAD_MIN_S = 0.2
"""Speech shorter than this is a click or a cough, not an utterance."""
MAX_UTTERANCE_S = 30.0
"""An utterance longer than this is cut (at its quietest frame): nobody speaks one command
for half a minute, and the decoder's cost and memory grow with the utterance."""
_FIELD = re.compile(r"\{([a-z]+)(?:\s+([a-z][a-z0-9-]*))?(?:\s*:\s*([^{}]*))?\}")


# ----------------------------------------------------------------------------- the grammar

@lru_cache(maxsize=1)
def dictionary_words() -> frozenset[str]:
    """The words the bundled pronouncing dictionary can say (alternates like read(2) folded)."""
    path = bundled_model().parent / "cmudict-en-us.dict"
    with open(path, encoding="utf-8") as f:
        return frozenset(line.split(" ", 1)[0].split("(", 1)[0] for line in f if line.strip())


@dataclass(frozen=True)
class Grammar:
    """A filled-in grammar: the JSGF text and what went into it."""

    text: str
    aliases: dict[str, tuple[str, ...]]
    """Field (objects, places, people, robot) -> the aliases written into the grammar."""
    left_out: tuple[str, ...]
    """Aliases the pronouncing dictionary cannot say ("tpr8"), so the grammar lacks them."""
    slots: dict[str, tuple[str, ...]]
    """Field (objects, places, people) -> every name or alias of that kind the filled grammar
    says (the template may write some itself: "| dad | mom"): the words one slot can be."""


def build_grammar(language: Language, template: Path | None = None, scene: str = "kitchen",
                  keep: Callable[[Entry], bool] | None = None) -> Grammar:
    """Fill the scene's grammar template with its vocabulary and lexicon; every mistake of the
    template names its file and line. ``keep`` leaves out the things it says no to (a
    script's context grammar: only the objects the script makes likely)."""
    template = template or scene_dir(scene) / "grammar.jsgf.in"
    where = display(template)
    known = dictionary_words()
    vocabulary, lexicon = language.vocabulary, language.lexicon
    kinds = {"objects": ("object",), "places": ("room", "furniture"), "furniture": ("furniture",),
             "people": ("person",), "robot": ("robot",)}
    aliases: dict[str, tuple[str, ...]] = {}
    left_out: list[str] = []
    for field, ks in kinds.items():
        said: dict[str, None] = {}
        for entry in vocabulary:
            if entry.kind not in ks or (keep is not None and not keep(entry)):
                continue
            for alias in entry.aliases:
                alias = alias[4:] if alias.startswith("the ") else alias
                if all(w in known for w in alias.split()):
                    said.setdefault(alias)
                else:
                    left_out.append(alias)
        aliases[field] = tuple(said)

    def fill(m: re.Match[str], line: int) -> str:
        kind, name, chosen = m.group(1), m.group(2), m.group(3)
        if kind in kinds and name == "names" and chosen is None:
            said = [e.name.replace("-", " ") for e in vocabulary if e.kind in kinds[kind]
                    and (keep is None or keep(e)) and all(w in known for w in e.name.split("-"))]
            if not said:
                raise VirbotError(f"{{{kind} names}}: nothing of that kind to say", where, line)
            return "(" + " | ".join(said) + ")"
        if kind in kinds and name is None and chosen is None:
            if not aliases[kind]:
                raise VirbotError(f"{{{kind}}}: the vocabulary has nothing to say for it", where, line)
            return "(" + " | ".join(aliases[kind]) + ")"
        if kind == "verb" and name:
            verb_words = [" ".join(k) for k, v in lexicon.phrases.items() if v == ("verb", name)]
            if not verb_words:
                raise VirbotError(f"{{verb {name}}}: the lexicon has no verb {name!r}", where, line)
            return "(" + " | ".join(_pick(verb_words, chosen, f"a word of [verbs.{name}]", where, line, known)) + ")"
        if kind == "ignore" and name is None and chosen is not None:
            ignored = [" ".join(k) for k, v in lexicon.phrases.items() if v[0] == "ignore"]
            return "(" + " | ".join(_pick(ignored, chosen, "in the lexicon's ignore list", where, line, known)) + ")"
        raise VirbotError(f"unknown field {m.group(0)!r} (fields: {{objects}} {{places}} {{furniture}} "
                          "{people} {robot}, each also as {objects names}; {verb NAME} {verb NAME: w | w} "
                          "{ignore: w | w})", where, line)

    out: list[str] = []
    for i, raw in enumerate(read_text(template).splitlines(), 1):
        if raw.lstrip().startswith("//"):
            continue
        out.append(_FIELD.sub(lambda m: fill(m, i), raw))
    text = "\n".join(out) + "\n"
    if not text.startswith("#JSGF"):
        raise VirbotError("a JSGF grammar must start with #JSGF V1.0;", where, 1)
    unsayable = sorted({w for w in re.findall(r"(?<![<\w])[a-z][a-z']*(?![\w>])", _jsgf_body(text))
                        if w not in known})
    if unsayable:
        raise VirbotError(f"the pronouncing dictionary cannot say {unsayable[0]!r}", where,
                          _line_with(template, unsayable[0]))
    body = " " + " ".join(re.findall(r"[a-z][a-z']*", _jsgf_body(text))) + " "
    slots = {}
    for field, ks in kinds.items():
        if field == "robot":
            continue
        said = {}
        for entry in vocabulary:
            if entry.kind in ks and (keep is None or keep(entry)):
                for phrase in (entry.name.replace("-", " "), *entry.aliases):
                    phrase = phrase[4:] if phrase.startswith("the ") else phrase
                    if f" {phrase} " in body:
                        said.setdefault(phrase)
        slots[field] = tuple(said)
    return Grammar(text, aliases, tuple(dict.fromkeys(left_out)), slots)


def _jsgf_body(text: str) -> str:
    """The rule bodies (right of =), where the spoken words are."""
    return "\n".join(part.split("=", 1)[1] for part in text.split(";") if "=" in part)


def _line_with(path: Path, word: str) -> int | None:
    for i, line in enumerate(read_text(path).splitlines(), 1):
        if re.search(rf"\b{re.escape(word)}\b", line):
            return i
    return None


def _pick(allowed: Sequence[str], chosen: str | None, what: str, where: str, line: int,
          known: frozenset[str]) -> list[str]:
    if chosen is None:
        return [w for w in allowed if all(x in known for x in w.split())]
    picked = [words(w) for w in chosen.split("|") if w.strip()]
    for w in picked:
        if w not in allowed:
            raise VirbotError(f"{w!r} is not {what}", where, line)
    return picked


# ----------------------------------------------------------------------------- audio files

def read_wav(path: Path | str) -> np.ndarray:
    """The samples of a WAV file as 16 kHz mono int16 (resampled with sox when it is not);
    longer than :data:`MAX_WAV_S` is refused by its header, before the samples are read."""
    path = Path(path)
    where = display(path)
    if not path.is_file():
        raise VirbotError("no such audio file" if not path.exists() else "not a file", where)
    size = path.stat().st_size
    if size > MAX_WAV_BYTES:
        raise VirbotError(f"{size / 1e6:.0f} MB of audio: at most {MAX_WAV_S:g} s ({MAX_WAV_BYTES / 1e6:.0f} MB) "
                          "is read", where)
    try:
        with wave.open(str(path), "rb") as w:
            rate, channels, width, n = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
            _check_length(n / rate if rate else 0.0, where)
            data = w.readframes(n)
    except (wave.Error, EOFError, RuntimeError, ValueError, OverflowError) as e:  # a header the module cannot take
        if not _sox_reads(path):
            raise VirbotError(f"not a WAV file ({str(e) or 'too short for a header'})", where) from None
        rate, channels, width, data = 0, 0, 0, b""
    except OSError as e:
        raise VirbotError(e.strerror or str(e), where) from None
    whole = len(data) // 2 * 2  # a file cut inside its last sample
    samples = np.frombuffer(data[:whole], dtype="<i2").copy() if (rate, channels, width) == (RATE_HZ, 1, 2) \
        else _resampled(path)
    if not len(samples):
        raise VirbotError("no audio in it (0 samples)", where)
    return samples


def _check_length(seconds: float, where: str) -> None:
    if seconds > MAX_WAV_S:
        raise VirbotError(f"{seconds:.0f} s of audio: at most {MAX_WAV_S:g} s is read", where)


def _sox_reads(path: Path) -> bool:
    """sox can read some WAVs the wave module cannot (float samples, extensible headers);
    their length is checked from the header too."""
    if shutil.which("sox") is None or path.suffix.lower() != ".wav":
        return False
    r = subprocess.run(["soxi", "-D", str(path)], capture_output=True, text=True)
    if r.returncode != 0:
        return False
    try:
        seconds = float(r.stdout.strip())
    except ValueError:
        return False
    _check_length(seconds, display(path))
    return True


def _resampled(path: Path) -> np.ndarray:
    if shutil.which("sox") is None:
        raise VirbotError("the audio is not 16 kHz mono 16-bit, and sox (to convert it) is not installed",
                          display(path))
    # -R: sox's dither (which it adds when it writes 16 bits) repeatable, so the same file
    # always gives the same samples and the speech benchmark is reproducible. Not -D: without
    # dither espeak's digital silences leave pocketsphinx hearing nothing at all.
    r = subprocess.run(["sox", "-R", str(path), "-t", "raw", "-r", str(RATE_HZ), "-c", "1", "-b", "16",
                        "-e", "signed-integer", "-L", "-"], capture_output=True)
    if r.returncode != 0:
        msg = r.stderr.decode(errors="replace").strip().splitlines()
        raise VirbotError(f"sox cannot convert it: {msg[-1] if msg else 'unknown error'}", display(path))
    return np.frombuffer(r.stdout, dtype="<i2").copy()


def utterances(samples: np.ndarray) -> list[tuple[int, int]]:
    """Where the utterances of a recording are, as (start, end) sample indices: an energy
    voice-activity detector (20 ms frames against the noise floor, pauses of
    :data:`VAD_GAP_S` between utterances), each padded with :data:`PAD_S` of what is around
    it (the decoder needs a little silence either side). A recording without pauses is one
    utterance: ``[(0, len(samples))]``."""
    frame = int(VAD_FRAME_S * RATE_HZ)
    n = len(samples) // frame
    if n < 2:
        return [(0, len(samples))]
    power = np.empty(n)
    for a in range(0, n, 100_000):  # in chunks: an hour as float64 at once would be 460 MB
        b = min(n, a + 100_000)
        x = samples[a * frame: b * frame].astype(np.float64).reshape(b - a, frame)
        power[a:b] = (x * x).mean(axis=1)
    db = 10 * np.log10(power + 1.0)
    floor = float(np.sort(db)[: max(1, n // 10)].mean())
    loud = db > floor + VAD_ABOVE_DB
    spans: list[list[int]] = []  # [first, end) frames
    gap, least = int(round(VAD_GAP_S / VAD_FRAME_S)), int(round(VAD_MIN_S / VAD_FRAME_S))
    for i in np.flatnonzero(loud):
        if spans and i - spans[-1][1] < gap:
            spans[-1][1] = int(i) + 1
        else:
            spans.append([int(i), int(i) + 1])
    spans = [s for s in spans if s[1] - s[0] >= least]
    longest = int(MAX_UTTERANCE_S / VAD_FRAME_S)
    cut: list[list[int]] = []
    while spans:
        a, b = spans.pop(0)
        if b - a <= longest:
            cut.append([a, b])
            continue
        inner = db[a + longest // 2: a + longest]  # the quietest frame of its second quarter
        at = a + longest // 2 + int(np.argmin(inner))
        cut.append([a, at])
        spans.insert(0, [at, b])
    if len(cut) <= 1:
        return [(0, len(samples))]
    pad = int(PAD_S * RATE_HZ)
    return [(max(0, a * frame - pad), min(len(samples), b * frame + pad)) for a, b in cut]


def write_wav(samples: np.ndarray, path: Path | str) -> Path:
    """16 kHz mono 16-bit WAV."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE_HZ)
        w.writeframes(np.asarray(samples, dtype="<i2").tobytes())
    return path


# ----------------------------------------------------------------------------- noise

def estimated_snr_db(samples: np.ndarray, frame: int = 512) -> float:
    """The signal-to-noise ratio as the audio itself shows it (dB): the louder half of its
    frames against the quietest tenth (the pauses, where only the noise is)."""
    x = np.asarray(samples, dtype=np.float64)
    n = len(x) // frame
    if n < 10:
        return math.inf
    power = np.sort((x[: n * frame].reshape(n, frame) ** 2).mean(axis=1))
    quiet, loud = power[: n // 10].mean(), power[n // 2:].mean()
    return math.inf if quiet <= 1e-9 else float(10 * math.log10(max(loud, 1e-9) / quiet))


def as_heard(samples: np.ndarray) -> tuple[np.ndarray, bool]:
    """The audio as the recogniser decodes it, and whether it was noisy enough to filter
    (the enrollment audio of tools/enroll_speech.py goes through the same)."""
    noisy = estimated_snr_db(samples) < DENOISE_BELOW_DB
    return (denoised(samples) if noisy else samples), noisy


def denoised(samples: np.ndarray, n_fft: int = 512, hop: int = 256, quiet: float = 0.1,
             smoothing: float = 0.98, floor: float = 0.1) -> np.ndarray:
    """A Wiener filter (decision-directed a-priori SNR, Ephraim and Malah) with the noise's
    spectrum taken from the quietest ``quiet`` share of frames: pocketsphinx's own noise
    removal is not enough for the en-us model in heavy white noise (``hop`` must divide
    ``n_fft``). ``floor`` keeps a little
    of every bin (less of it leaves "musical" noise that the model hears as words)."""
    x = np.asarray(samples, dtype=np.float64)
    window = np.hanning(n_fft + 1)[:-1]
    padded = np.concatenate([np.zeros(n_fft), x, np.zeros(n_fft)])
    frames = 1 + (len(padded) - n_fft) // hop
    at = np.arange(n_fft)[None, :] + hop * np.arange(frames)[:, None]
    spectrum = np.fft.rfft(padded[at] * window, axis=1)
    power = np.abs(spectrum) ** 2
    quietest = np.argsort(power.sum(axis=1))[: max(1, int(frames * quiet))]
    noise = np.maximum(power[quietest].mean(axis=0), 1e-3 * n_fft)
    gains = np.empty_like(power)
    previous = np.zeros(power.shape[1])
    for t in range(frames):
        prior = smoothing * previous / noise + (1 - smoothing) * np.maximum(power[t] / noise - 1, 0)
        gains[t] = np.maximum(prior / (1 + prior), floor)
        previous = gains[t] ** 2 * power[t]
    pieces = np.fft.irfft(spectrum * gains, n=n_fft, axis=1) * window
    out, weight = np.zeros(len(padded) + n_fft), np.zeros(len(padded) + n_fft)
    for k in range(0, n_fft, hop):  # overlap-add, one hop-wide column of frames at a time
        part = slice(k, k + frames * hop)
        out[part] += pieces[:, k: k + hop].ravel()
        weight[part] += np.tile(window[k: k + hop] ** 2, frames)
    out = (out / np.maximum(weight, 1e-8))[n_fft: n_fft + len(x)]
    return np.clip(np.round(out), -32768, 32767).astype("<i2")


# ----------------------------------------------------------------------------- recognition

@dataclass(frozen=True)
class Recognition:
    """What the recogniser heard in one utterance."""

    nbest: tuple[tuple[str, float], ...]
    """Distinct hypotheses, best first, each with a posterior-like score (they sum to 1)."""
    audio_s: float
    """Seconds of audio decoded."""
    decode_s: float
    """Wall seconds the best hypothesis took (the noise filter, when used, included)."""
    nbest_s: float = 0.0
    """Wall seconds the N-best list took on top (its slots heard again)."""
    denoised: bool = False
    """Whether the audio was noisy enough to be filtered first."""

    @property
    def hypotheses(self) -> list[str]:
        return [h for h, _ in self.nbest]

    @property
    def real_time_factor(self) -> float:
        """Seconds of computing per second of audio, N-best search included."""
        return (self.decode_s + self.nbest_s) / self.audio_s if self.audio_s else 0.0


@dataclass(frozen=True)
class Heard:
    """One utterance of a longer recording and what was heard in it."""

    start_s: float
    end_s: float
    """Where in the recording (seconds), padding included."""
    recognition: Recognition


@dataclass(frozen=True)
class _Slot:
    """A thing, place or person in the best hypothesis: which words, and the audio it was
    heard in (sample indices)."""

    first: int
    end: int
    """Word positions: words[first:end] is the slot's phrase."""
    start_sample: int
    end_sample: int


def adapted_parameters(scene: str = "kitchen") -> Path | None:
    """The scene's adapted acoustic parameters (``speech/en-us-espeak/``), checked; None when
    the scene has none."""
    folder = scene_dir(scene) / "speech" / ADAPTED
    if not folder.is_dir():
        return None
    bundled = bundled_model()
    for name in ADAPTED_FILES:
        check_parameters(folder / name, (bundled / name).stat().st_size)
    return folder


def bundled_model() -> Path:
    """pocketsphinx's en-us acoustic model folder."""
    from pocketsphinx import get_model_path

    return Path(get_model_path()) / "en-us" / "en-us"


def check_parameters(path: Path, size: int) -> None:
    """A SphinxTrain parameter file of the bundled model's shape (its size), or a one-line
    error naming the file: pocketsphinx aborts the process on a bad one."""
    try:
        with path.open("rb") as f:
            head = f.read(256)
        length = path.stat().st_size
    except OSError as e:
        raise VirbotError(e.strerror or str(e), display(path)) from None
    if not head.startswith(b"s3\n") or b"endhdr\n" not in head:
        raise VirbotError("not a SphinxTrain parameter file (no s3 header)", display(path), 1)
    if length != size:
        raise VirbotError(f"{length} bytes, but the bundled model's file has {size}: another model's shape",
                          display(path))


@lru_cache(maxsize=4)
def _model_folder(adapted: Path) -> Path:
    """The bundled model with the adapted parameters in place of its own (a folder of links
    that lives as long as the process)."""
    folder = Path(tempfile.mkdtemp(prefix="virbot-model-"))
    atexit.register(shutil.rmtree, folder, True)
    for f in bundled_model().iterdir():
        (folder / f.name).symlink_to(adapted / f.name if f.name in ADAPTED_FILES else f)
    return folder


class Recogniser:
    """A pocketsphinx decoder for one scene's grammar (or the open language model); build it
    once, then decode many utterances. Context grammars (:meth:`add_context`) share its
    acoustic model: decoding in a context switches the search, nothing is reloaded. A second
    decoder hears the slots again for the N-best list (its own, so its short utterances never
    disturb the first one's searches)."""

    def __init__(self, language: Language | None = None, scene: str = "kitchen", *,
                 open_vocabulary: bool = False, grammar: Grammar | None = None, nbest: int = 5,
                 adapted: bool = True) -> None:
        self.language = language or load_language(scene)
        self.scene = scene
        self.adaptation = adapted_parameters(scene) if adapted else None
        """The adapted acoustic parameters (None: the bundled model as it is)."""
        self.open_vocabulary = open_vocabulary
        self.size = nbest
        """How many distinct hypotheses to return (1: the best only, no N-best search)."""
        self.grammar = None if open_vocabulary else grammar or build_grammar(self.language, scene=scene)
        self.contexts: dict[str, Grammar] = {}
        self._decoder = None
        self._slot_decoder = None
        self._slot_searches: dict[tuple[str, ...], str] = {}
        self._fsgs: dict[str, object] = {}
        self._active = "house"

    def setup(self) -> None:
        """Start the decoders (about 0.2 s each: the acoustic model and the dictionary)."""
        if self._decoder is not None:
            return
        from pocketsphinx import Decoder

        acoustic = {} if self.adaptation is None else {"hmm": str(_model_folder(self.adaptation.resolve()))}
        if self.grammar is None:
            self._decoder = Decoder(loglevel="FATAL", **acoustic)
            self._cmn = self._decoder.get_cmn()  # each utterance starts from it (see _utterance)
            return
        with tempfile.TemporaryDirectory(prefix="virbot-jsgf-") as tmp:
            path = Path(tmp) / "virbot.jsgf"
            path.write_text(self.grammar.text, encoding="utf-8")
            try:
                self._decoder = Decoder(jsgf=str(path), bestpath=False, loglevel="FATAL", **SEARCH, **acoustic)
                if self.size > 1:
                    self._slot_decoder = Decoder(jsgf=str(path), bestpath=False, loglevel="FATAL", **SEARCH,
                                                 **acoustic)
            except RuntimeError as e:
                raise VirbotError(f"pocketsphinx rejects the grammar: {e}", "grammar.jsgf.in") from None
        self._cmn = self._decoder.get_cmn()
        self._fsgs["house"] = self._decoder.get_fsg()
        self._active = "house"
        for name, grammar in self.contexts.items():
            self._add_search(name, grammar)

    def add_context(self, name: str, keep: Callable[[Entry], bool]) -> None:
        """A second grammar, the house's with only the things ``keep`` says yes to: what the
        paper's scripts do to recognition ("it rejects words that do not fit into the
        currently active script"). Decode in it with ``decode(..., context=name)``."""
        if self.grammar is None:
            raise VirbotError("the open-vocabulary recogniser has no grammar to restrict")
        grammar = build_grammar(self.language, scene=self.scene, keep=keep)
        self.contexts[name] = grammar
        if self._decoder is not None:
            self._add_search(name, grammar)

    def _add_search(self, name: str, grammar: Grammar) -> None:
        d = self._decoder
        assert d is not None
        d.add_jsgf_string(f"ctx-{name}", grammar.text)
        d.activate_search(f"ctx-{name}")
        self._fsgs[name] = d.get_fsg()
        d.activate_search(self._search_name("house"))
        self._active = "house"

    def _search_name(self, name: str) -> str:
        return "_default" if name == "house" else f"ctx-{name}"

    def decode_file(self, path: Path | str, context: str | None = None) -> Recognition:
        return self.decode(read_wav(path), context)

    def decode_utterances(self, path: Path | str, context: str | None = None) -> list[Heard]:
        """Each utterance of a recording (:func:`utterances`) decoded on its own, in order."""
        samples = read_wav(path)
        return [Heard(a / RATE_HZ, b / RATE_HZ, self.decode(samples[a:b], context)) for a, b in utterances(samples)]

    def decode(self, samples: np.ndarray, context: str | None = None) -> Recognition:
        """Decode 16 kHz mono int16 samples into a de-duplicated N-best list (in a context
        grammar when ``context`` names one)."""
        self.setup()
        d = self._decoder
        assert d is not None
        name = context or "house"
        if context is not None and context not in self.contexts:
            raise VirbotError(f"no context grammar {context!r} (known: {', '.join(self.contexts) or 'none'})")
        if self.grammar is not None and name != self._active:
            d.activate_search(self._search_name(name))
            self._active = name
        fsg = self._fsgs.get(name) if self.grammar is not None else None
        t0 = time.perf_counter()
        samples, noisy = as_heard(samples)
        best = self._utterance(d, samples)
        t1 = time.perf_counter()
        scored: dict[str, float] = {}
        lmath = d.get_logmath()
        if best is not None:
            # With a grammar the swaps' scores are losses against the best: it scores 0.
            self._keep(scored, fsg, best.hypstr, float(lmath.log(best.best_score)) if fsg is None else 0.0)
        if self.size > 1 and fsg is None:
            for i, entry in enumerate(d.nbest()):
                if i >= NBEST_SCAN or len(scored) >= self.size:
                    break
                if entry is not None:
                    self._keep(scored, fsg, entry.hypstr, float(lmath.log(entry.score)))
        elif self.size > 1 and scored:
            grammar = self.grammar if context is None else self.contexts[context]
            assert grammar is not None
            for text, loss in self._swaps(samples, next(iter(scored)), grammar, fsg):
                self._keep(scored, fsg, text, -loss)
                if len(scored) >= self.size:
                    break
        t2 = time.perf_counter()
        ranked = _ranked(scored)
        return Recognition(tuple(ranked[: self.size]), len(samples) / RATE_HZ, t1 - t0, t2 - t1, noisy)

    def _utterance(self, decoder: object, samples: np.ndarray) -> object:
        """One utterance decoded on its own: the feature extractor's noise estimate and the
        cepstral mean start afresh, so what came before cannot change what is heard."""
        d = decoder
        d.reinit_feat()  # type: ignore[attr-defined]
        d.set_cmn(self._cmn)  # type: ignore[attr-defined]
        d.start_utt()  # type: ignore[attr-defined]
        d.process_raw(np.asarray(samples, dtype="<i2").tobytes(), full_utt=True)  # type: ignore[attr-defined]
        d.end_utt()  # type: ignore[attr-defined]
        return d.hyp()  # type: ignore[attr-defined]

    def _slots(self, words: Sequence[str], grammar: Grammar, samples: np.ndarray) -> list[_Slot]:
        """The things, places and people of the best hypothesis (longest phrase first) and
        where in the audio each was heard, from the decoder's word segmentation."""
        d = self._decoder
        assert d is not None
        owner: list[tuple[int, int]] = []
        for seg in d.seg():
            if seg.word[:1] in "<[+":  # silence and noise fillers
                continue
            # A grammar word may be several spoken ones ("could you"), or an alternate "the(2)".
            owner += [(seg.start_frame, seg.end_frame)] * len(seg.word.split("(", 1)[0].split())
        if len(owner) != len(words):
            return []
        phrases = sorted({tuple(p.split()) for ps in grammar.slots.values() for p in ps}, key=lambda p: -len(p))
        frame_s = 1 / float(d.config["frate"])
        out, i = [], 0
        while i < len(words):
            for phrase in phrases:
                if tuple(words[i: i + len(phrase)]) == phrase:
                    j = i + len(phrase)
                    a = max(0, int((owner[i][0] * frame_s - SLOT_MARGIN_S) * RATE_HZ))
                    b = min(len(samples), int(((owner[j - 1][1] + 1) * frame_s + SLOT_MARGIN_S) * RATE_HZ))
                    out.append(_Slot(i, j, a, b))
                    i = j
                    break
            else:
                i += 1
        return out

    def _heard_again(self, samples: np.ndarray, slot: _Slot, choices: tuple[str, ...]) -> dict[str, float]:
        """The words ``slot`` could be (of ``choices``), each with its log acoustic score on the
        slot's audio, from the lattice of a one-slot grammar."""
        d = self._slot_decoder
        assert d is not None
        search = self._slot_searches.get(choices)
        if search is None:
            search = f"slot-{len(self._slot_searches)}"
            d.add_jsgf_string(search, f"#JSGF V1.0;\ngrammar slot;\npublic <slot> = [the | a | my] "
                                      f"({' | '.join(choices)});\n")
            self._slot_searches[choices] = search
        if d.current_search() != search:
            d.activate_search(search)
        if self._utterance(d, samples[slot.start_sample: slot.end_sample]) is None:
            return {}
        lmath = d.get_logmath()
        heard: dict[str, float] = {}
        for i, entry in enumerate(d.nbest()):
            if i >= NBEST_SCAN or len(heard) > SLOT_ALTERNATIVES:
                break
            if entry is None:
                continue
            said = entry.hypstr.split()
            word = " ".join(said[1:] if said[:1] in (["the"], ["a"], ["my"]) else said)
            if word and word not in heard:
                heard[word] = float(lmath.log(entry.score))
        return heard

    def _swaps(self, samples: np.ndarray, best: str, grammar: Grammar, fsg: object) -> list[tuple[str, float]]:
        """The best hypothesis with one or two slots' words swapped for what the slot may also
        have been (the words the grammar allows there), each with the log score it loses,
        least first."""
        words = best.split()
        swaps: list[list[tuple[_Slot, str, float]]] = []
        for slot in self._slots(words, grammar, samples):
            own = " ".join(words[slot.first: slot.end])
            fields = [f for f, ps in grammar.slots.items() if own in ps]
            said = dict.fromkeys(p for f in fields for p in grammar.slots[f])
            choices = tuple(p for p in said if p == own or fsg.accept(  # type: ignore[attr-defined]
                " ".join([*words[: slot.first], p, *words[slot.end:]])))
            if len(choices) < 2:
                continue
            heard = self._heard_again(samples, slot, choices)
            if not heard:
                continue
            # A word the slot's own decoding prefers loses less than nothing.
            score = heard.get(own, max(heard.values()))
            swaps.append([(slot, w, score - s) for w, s in heard.items() if w != own])

        def swapped(*changes: tuple[_Slot, str, float]) -> tuple[str, float]:
            out = list(words)
            for slot, word, _ in sorted(changes, key=lambda c: -c[0].first):
                out[slot.first: slot.end] = word.split()
            return " ".join(out), sum(c[2] for c in changes)

        found = [swapped(c) for options in swaps for c in options]
        for i, first in enumerate(swaps):
            for second in swaps[i + 1:]:
                found += [swapped(a, b) for a in first for b in second]
        return sorted(found, key=lambda tl: tl[1])

    @staticmethod
    def _keep(scored: dict[str, float], fsg: object, hyp: str, log_score: float) -> None:
        text = " ".join(hyp.split())
        if not text or (fsg is not None and not fsg.accept(text)):  # type: ignore[attr-defined]
            return
        if text not in scored or log_score > scored[text]:
            scored[text] = log_score


def _ranked(scored: dict[str, float]) -> list[tuple[str, float]]:
    """Best first (the decoder's own best hypothesis stays first), scores as posteriors."""
    if not scored:
        return []
    items = list(scored.items())
    first = items[0][0]
    items.sort(key=lambda hs: (hs[0] != first, -hs[1]))
    top = max(s for _, s in items)
    base = math.log(1.0001) / ACOUSTIC_SCALE
    weights = [math.exp((s - top) * base) for _, s in items]
    total = sum(weights)
    return [(h, round(w / total, 4)) for (h, _), w in zip(items, weights)]


@lru_cache(maxsize=4)
def shared_recogniser(scene: str = "kitchen", open_vocabulary: bool = False, adapted: bool = True) -> Recogniser:
    """One recogniser per scene and mode for the process (the decoder takes a while to start)."""
    return Recogniser(scene=scene, open_vocabulary=open_vocabulary, adapted=adapted)


def recognise(path: Path | str, scene: str = "kitchen", open_vocabulary: bool = False,
              adapted: bool = True) -> Recognition:
    """Decode one WAV file as one utterance with the scene's grammar (or the open language
    model), the acoustic model adapted by the scene's enrollment unless ``adapted`` is False."""
    return shared_recogniser(scene, open_vocabulary, adapted).decode_file(path)


def recognise_utterances(path: Path | str, scene: str = "kitchen", open_vocabulary: bool = False,
                         adapted: bool = True) -> list[Heard]:
    """Decode a recording utterance by utterance (a long one holds many commands)."""
    return shared_recogniser(scene, open_vocabulary, adapted).decode_utterances(path)


# ----------------------------------------------------------------------------- synthesis

@dataclass(frozen=True)
class Voice:
    """An espeak-ng voice: ``-v name -s words-per-minute -p pitch``."""

    name: str = "en-us"
    speed: int = 160
    """Words per minute."""
    pitch: int = 50
    """0..99."""

    def label(self) -> str:
        return f"{self.name}@{self.speed}"


def synthesize(text: str, voice: Voice = Voice(), pad_s: float = PAD_S) -> np.ndarray:
    """Speak ``text`` with espeak-ng: 16 kHz mono int16 samples with ``pad_s`` of silence at
    each end (espeak's own rate is resampled with sox)."""
    if shutil.which("espeak-ng") is None:
        raise VirbotError("espeak-ng is not installed (apt-get install espeak-ng)")
    with tempfile.TemporaryDirectory(prefix="virbot-tts-") as tmp:
        raw = Path(tmp) / "espeak.wav"
        r = subprocess.run(["espeak-ng", "-v", voice.name, "-s", str(voice.speed), "-p", str(voice.pitch),
                            "-w", str(raw), "--", text], capture_output=True)
        if r.returncode != 0 or not raw.exists():
            msg = r.stderr.decode(errors="replace").strip() or f"exit status {r.returncode}"
            raise VirbotError(f"espeak-ng failed for voice {voice.name!r}: {msg.splitlines()[0]}")
        samples = read_wav(raw)
    pad = np.zeros(int(pad_s * RATE_HZ), dtype="<i2")
    return np.concatenate([pad, samples, pad])


def speech_power(samples: np.ndarray) -> float:
    """Mean power over the samples that are speech (20 ms frames within 30 dB of the loudest)."""
    x = samples.astype(np.float64)
    frame = RATE_HZ // 50
    frames = x[: len(x) // frame * frame].reshape(-1, frame)
    power = (frames ** 2).mean(axis=1)
    loud = power[power > power.max() * 10 ** (-30 / 10)]
    return float(loud.mean()) if len(loud) else 0.0


COLOURS = ("white", "pink", "brown")
"""sox's noise generators: white (flat, the hardest on the recogniser), pink (an even share
of power per octave, like a fan or a running tap) and brown (most of it low, like a fridge's
hum or traffic)."""
NOISE_POOL_S = 120.0


@lru_cache(maxsize=len(COLOURS))
def noise_pool(colour: str) -> np.ndarray:
    """Two minutes of sox's ``colour`` noise at 16 kHz, unit power; sox -R makes it the same
    on every run and machine, and each utterance takes its own seeded stretch of it."""
    if shutil.which("sox") is None:
        raise VirbotError("making noise needs sox (apt-get install sox)")
    with tempfile.TemporaryDirectory(prefix="virbot-noise-") as tmp:
        path = Path(tmp) / f"{colour}.wav"
        done = subprocess.run(["sox", "-R", "-n", "-r", str(RATE_HZ), "-b", "16", "-c", "1", str(path), "synth",
                               str(NOISE_POOL_S), f"{colour}noise"], capture_output=True, text=True)
        if done.returncode != 0:
            why = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
            raise VirbotError(f"sox could not make {colour} noise: {why}")
        pool = read_wav(path).astype(np.float64)
    pool -= pool.mean()
    return pool / np.sqrt((pool ** 2).mean())


def with_noise(samples: np.ndarray, snr_db: float | None, seed: int, colour: str = "white") -> np.ndarray:
    """The samples with ``colour`` noise at ``snr_db`` (None: clean)."""
    if snr_db is None:
        return samples
    pool = noise_pool(colour)
    if len(samples) >= len(pool):  # longer than the pool: it comes round again
        pool = np.tile(pool, len(samples) // len(pool) + 2)
    start = int(np.random.default_rng(seed).integers(len(pool) - len(samples)))
    noise = pool[start: start + len(samples)] * np.sqrt(speech_power(samples) / 10 ** (snr_db / 10))
    return np.clip(samples + noise, -32768, 32767).astype("<i2")


def speak_to_file(text: str, path: Path | str, voice: Voice = Voice()) -> Path:
    """Speak ``text`` into a 16 kHz WAV file."""
    return write_wav(synthesize(text, voice), path)


def speak_cd_text(cd: object) -> str | None:
    """What a robot SPEAK CD says aloud: its quoted OBJECT (None for other CDs, for another
    speaker, or for an answer not known yet)."""
    from ..core.cd import CD, Quote

    if not isinstance(cd, CD) or cd.primitive != "SPEAK" or cd.get("ACTOR") != "robot":
        return None
    said = cd.get("OBJECT")
    if isinstance(said, Quote) and said.text.strip():
        return said.text
    return None


# ----------------------------------------------------------------------------- trajectories

def with_decoded_audio(record: object, base: Path | None, scene: str = "kitchen") -> object:
    """A speech record whose ``audio`` (a WAV path, relative to the trajectory's folder and
    confined to it, :func:`trajectory.audio_path`) is decoded into its N-best list; records with an N-best list already, or without audio,
    come back as they are."""
    from ..house.trajectory import SpeechRecord, audio_path

    if not isinstance(record, SpeechRecord) or not record.audio or record.nbest:
        return record
    heard = recognise(audio_path(record.audio, base if base is not None else Path.cwd()), scene)
    return SpeechRecord(record.t, heard.nbest, record.audio)


# ----------------------------------------------------------------------------- replies aloud

def reply_text(event: object) -> str | None:
    """What the robot says aloud at an event: a language, fusion or planner (say) event whose
    CD is a robot SPEAK with quoted words ("Sorry, I did not understand...", "Here is the
    milk."), or an answer's text."""
    from ..core.events import Event

    if not isinstance(event, Event):
        return None
    if event.source == "answer" and event.text:
        return event.text
    if event.source in ("language", "fusion", "say"):  # say: the planner's words ("Here is the milk.")
        return speak_cd_text(event.cd)
    return None


class ReplyRecorder:
    """Writes each robot reply of an event stream to ``folder/NNN-T.wav`` (``virbot replay
    --audio DIR``)."""

    def __init__(self, folder: Path, voice: Voice = Voice("en-us+m3", 165)) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)  # now: a folder that cannot be made fails before the work
        self.voice = voice
        self.written: list[Path] = []

    def __call__(self, event: object) -> Path | None:
        text = reply_text(event)
        if text is None:
            return None
        path = self.folder / f"{len(self.written) + 1:03d}-{event.t:07.2f}s.wav"  # type: ignore[attr-defined]
        speak_to_file(text, path, self.voice)
        self.written.append(path)
        return path
