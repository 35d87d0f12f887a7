"""Audio as samples: WAV files in and out, the voice-activity detector, the noise filter and
sox's noise.

Everything is 16 kHz mono int16 (:data:`RATE_HZ`, what the acoustic model wants); other WAVs
are resampled with sox. Audio files are bounded before a sample is read (:data:`MAX_WAV_S`).
A long recording is cut into utterances (:func:`utterances`) before decoding; noisy audio is
Wiener-filtered (:func:`as_heard`) before the recogniser hears it; the speech benchmark adds
sox's seeded noise (:func:`with_noise`) at a chosen signal-to-noise ratio.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import tempfile
import wave
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..core.errors import VirbotError
from ..core.files import display

RATE_HZ = 16000
"""The sample rate the acoustic model wants (mono, 16-bit)."""
PAD_S = 0.3
"""Silence put before and after synthesized speech (seconds)."""
DENOISE_BELOW_DB = 30.0
"""Wiener-filter the audio before decoding when its estimated signal-to-noise ratio
(:func:`estimated_snr_db`) is below this (dB), i.e. whenever there is noise to speak of
(espeak's clean speech estimates at over 100 dB). Measured with the speech benchmark on seed
101, not the reported seed 7: commands right with CDs and context at 20/15/10/7/5 dB went
from 74/64/62/62/60% to 86/74/71/62/60% (10 dB and 7 dB were filtered in both runs)."""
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


def speech_power(samples: np.ndarray) -> float:
    """Mean power over the samples that are speech (20 ms frames within 30 dB of the loudest)."""
    x = samples.astype(np.float64)
    frame = RATE_HZ // 50
    frames = x[: len(x) // frame * frame].reshape(-1, frame)
    power = (frames ** 2).mean(axis=1)
    loud = power[power > np.max(power) * 10 ** (-30 / 10)]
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
