"""Speech recognition: audio in through pocketsphinx, decoded into N-best lists.

The only module that imports pocketsphinx. Recognition listens with the house's JSGF grammar
(:mod:`.grammar` fills it with the scene's words). What the recogniser hears comes back as an
N-best list, best first, the form `Language.choose` and the trajectories' speech records take.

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
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..core.errors import VirbotError
from ..core.files import display, scene_dir
from ..core.vocabulary import Entry
from ..language.understanding import Language, load_language
from .audio import RATE_HZ, as_heard, read_wav, utterances
from .grammar import Grammar, build_grammar

if TYPE_CHECKING:
    from pocketsphinx import Decoder, Hypothesis

NBEST_SCAN = 60
"""How many raw N-best entries of a one-slot lattice (or of the open-vocabulary one) to look
through (most are the same word again, with or without an article)."""
SLOT_MARGIN_S = 0.15
"""Audio kept either side of a word's stretch when it is heard again (seconds): the best
hypothesis's word boundaries are only as good as its words."""
SLOT_ALTERNATIVES = 4
"""At most this many other words per slot."""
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
        self._decoder: Decoder | None = None
        self._slot_decoder: Decoder | None = None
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

    def _utterance(self, decoder: Decoder, samples: np.ndarray) -> Hypothesis | None:
        """One utterance decoded on its own: the feature extractor's noise estimate and the
        cepstral mean start afresh, so what came before cannot change what is heard."""
        d = decoder
        d.reinit_feat()
        d.set_cmn(self._cmn)
        d.start_utt()
        d.process_raw(np.asarray(samples, dtype="<i2").tobytes(), full_utt=True)
        d.end_utt()
        return d.hyp()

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


def recognise(path: Path | str, scene: str = "kitchen", open_vocabulary: bool = False,
              adapted: bool = True) -> Recognition:
    """Decode one WAV file as one utterance with the scene's grammar (or the open language
    model), the acoustic model adapted by the scene's enrollment unless ``adapted`` is False.
    A recogniser is built for the call: to decode many, keep one (a House's)."""
    return Recogniser(scene=scene, open_vocabulary=open_vocabulary, adapted=adapted).decode_file(path)


def recognise_utterances(path: Path | str, scene: str = "kitchen", open_vocabulary: bool = False,
                         adapted: bool = True) -> list[Heard]:
    """Decode a recording utterance by utterance (a long one holds many commands), with a
    recogniser built for the call."""
    return Recogniser(scene=scene, open_vocabulary=open_vocabulary, adapted=adapted).decode_utterances(path)


# ----------------------------------------------------------------------------- trajectories

def with_decoded_audio(record: object, base: Path | None, recogniser: Recogniser) -> object:
    """A speech record whose ``audio`` (a WAV path, relative to the trajectory's folder and
    confined to it, :func:`trajectory.audio_path`) is decoded into its N-best list; records
    with an N-best list already, or without audio, come back as they are."""
    from ..house.trajectory import SpeechRecord, audio_path

    if not isinstance(record, SpeechRecord) or not record.audio or record.nbest:
        return record
    samples = read_wav(audio_path(record.audio, base if base is not None else Path.cwd()))
    heard = recogniser.decode(samples)
    spans = utterances(samples)
    end = record.end if record.end is not None else \
        record.t + (spans[-1][1] if spans else len(samples)) / RATE_HZ  # the last word's end
    return SpeechRecord(record.t, heard.nbest, record.audio, round(end, 4))
