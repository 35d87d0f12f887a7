"""The household's voices and the robot's replies aloud, through espeak-ng.

:func:`synthesize` speaks a sentence as 16 kHz samples (the speech benchmark's and the
enrollment's input); :class:`ReplyRecorder` writes each robot reply of an event stream to a WAV
file (``virbot replay --audio DIR``).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import VirbotError
from .audio import PAD_S, RATE_HZ, read_wav, write_wav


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
