"""Adapt the bundled en-us acoustic model to a household's voices: speak the scene's
enrollment sentences (scenes/<scene>/speech/enrollment.toml) with espeak-ng, clean and in
noise, collect Baum-Welch statistics over them with SphinxTrain and take MAP estimates of the
model's means, variances and transition matrices, written to
scenes/<scene>/speech/en-us-espeak/, which the recogniser loads in place of the bundled ones.

The parameters are committed; this script is only needed to make them again. It needs Debian's
sphinxtrain (bw, map_adapt), sphinxbase-utils (sphinx_fe) and pocketsphinx
(pocketsphinx_mdef_convert) packages, besides espeak-ng and sox. The model's mixture weights
ship only in pocketsphinx's compressed form (sendump); bw wants them plain, so they are
unpacked here first.

    .venv/bin/python tools/enroll_speech.py [--scene kitchen]
"""

from __future__ import annotations

import argparse
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.core.errors import VirbotError  # noqa: E402
from virbot_vr.core.files import display, line_of, load_toml, read_text, scene_dir  # noqa: E402
from virbot_vr.speech.audio import as_heard, with_noise, write_wav  # noqa: E402
from virbot_vr.speech.recogniser import ADAPTED, adapted_parameters, bundled_model  # noqa: E402
from virbot_vr.speech.voices import Voice, synthesize  # noqa: E402

BW = Path("/usr/lib/sphinxtrain/bw")
MAP_ADAPT = Path("/usr/lib/sphinxtrain/map_adapt")


def mixture_weights(sendump: Path, out: Path) -> tuple[int, int, int]:
    """pocketsphinx's 8-bit sendump as a SphinxTrain mixture_weights file (senones x streams
    x densities, float32); returns that shape."""
    data = sendump.read_bytes()
    fmt = "<I" if struct.unpack("<I", data[:4])[0] <= 65536 else ">I"
    at, header = 0, {}

    def string() -> str | None:
        nonlocal at
        n = struct.unpack(fmt, data[at: at + 4])[0]
        at += 4
        if n == 0:
            return None
        text = data[at: at + n - 1].decode("ascii", "replace")
        at += n
        return text

    string()  # the format description
    while (line := string()) is not None:
        key, *value = line.split()
        header[key] = value[0] if value else ""
    shift, streams = int(header.get("mixw_shift", 10)), int(header["feature_count"])
    if int(header.get("cluster_count", 0)) != 0:
        raise VirbotError("a clustered sendump is not supported", display(sendump))
    densities, senones = struct.unpack(fmt[0] + "II", data[at: at + 8])
    at += 8
    quantised = np.frombuffer(data, np.uint8, streams * densities * senones, at).reshape(streams, densities, senones)
    weights = np.power(1.0001, -(quantised.astype(np.float64) * 2 ** shift)).transpose(2, 0, 1)
    head = b"s3\nversion 1.0\n"
    pad = (len(head) + len(b"endhdr\n")) & 3
    head += (b" " * (4 - pad) if pad else b"") + b"endhdr\n"
    with out.open("wb") as f:
        f.write(head + struct.pack("=i", 0x11223344) + struct.pack("=IIII", *weights.shape, weights.size))
        weights.astype("<f4").tofile(f)
    return weights.shape


def enrollment(scene: str) -> tuple[list[Voice], list[str], list[float | None], int]:
    path = scene_dir(scene) / "speech" / "enrollment.toml"
    spec, lines = load_toml(path)
    key = "seed"
    try:
        seed = int(spec["seed"])
        key = "snrs"
        snrs = [None, *(float(s) for s in spec["snrs"])]
        key = "voices"
        voices = [Voice(str(v["name"]), int(v["speed"])) for v in spec["voices"]]
        key = "sentences"
        sentences = [str(s) for s in spec["sentences"]]
    except (KeyError, TypeError, ValueError) as e:
        what = f"no {key}" if isinstance(e, KeyError) and str(e).strip("'\"") == key else f"a bad {key} ({e})"
        raise VirbotError(f"{what}: the file wants seed, snrs, voices (name, speed) and sentences",
                          display(path), line_of(lines, key)) from None
    return voices, sentences, snrs, seed


def run(cmd: list[str], log: Path) -> None:
    with log.open("w") as f:
        if subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode != 0:
            raise VirbotError(f"{Path(cmd[0]).name} failed; see its log", str(log))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default="kitchen")
    args = ap.parse_args(argv)
    try:
        for tool in ("sphinx_fe", "pocketsphinx_mdef_convert", str(BW), str(MAP_ADAPT)):
            if shutil.which(tool) is None:
                raise VirbotError(f"{tool} is missing (apt-get install sphinxtrain sphinxbase-utils pocketsphinx)")
        voices, sentences, snrs, seed = enrollment(args.scene)
        work = Path(tempfile.mkdtemp(prefix="virbot-enroll-"))
        hmm = work / "hmm"
        shutil.copytree(bundled_model(), hmm)
        shape = mixture_weights(hmm / "sendump", hmm / "mixture_weights")
        run(["pocketsphinx_mdef_convert", "-text", str(hmm / "mdef"), str(hmm / "mdef.txt")], work / "mdef.log")
        ids, lines = [], []
        for vi, voice in enumerate(voices):
            for si, sentence in enumerate(sentences):
                clean = synthesize(sentence, voice)
                for li, snr in enumerate(snrs):
                    audio, _ = as_heard(with_noise(clean, snr, seed * 1_000_003 + vi * 10_007 + si * 101 + li))
                    name = f"v{vi}-s{si:02d}-{li}"
                    write_wav(audio, work / f"{name}.wav")
                    ids.append(name)
                    lines.append(f"<s> {sentence} </s> ({name})")
        (work / "fileids").write_text("\n".join(ids) + "\n")
        (work / "transcription").write_text("\n".join(lines) + "\n")
        run(["sphinx_fe", "-argfile", str(hmm / "feat.params"), "-samprate", "16000", "-c", str(work / "fileids"),
             "-di", str(work), "-do", str(work), "-ei", "wav", "-eo", "mfc", "-mswav", "yes"], work / "fe.log")
        (work / "accum").mkdir()
        run([str(BW), "-hmmdir", str(hmm), "-moddeffn", str(hmm / "mdef.txt"), "-ts2cbfn", ".ptm.",
             "-feat", "1s_c_d_dd", "-svspec", "0-12/13-25/26-38", "-cmn", "batch", "-agc", "none",
             "-dictfn", str(bundled_model().parent / "cmudict-en-us.dict"), "-fdictfn", str(hmm / "noisedict"),
             "-ctlfn", str(work / "fileids"), "-lsnfn", str(work / "transcription"), "-cepdir", str(work),
             "-accumdir", str(work / "accum")], work / "bw.log")
        out = scene_dir(args.scene) / "speech" / ADAPTED
        out.mkdir(parents=True, exist_ok=True)
        run([str(MAP_ADAPT), "-moddeffn", str(hmm / "mdef.txt"), "-ts2cbfn", ".ptm.",
             "-meanfn", str(hmm / "means"), "-varfn", str(hmm / "variances"),
             "-mixwfn", str(hmm / "mixture_weights"), "-tmatfn", str(hmm / "transition_matrices"),
             "-accumdir", str(work / "accum"), "-mapmeanfn", str(out / "means"), "-mapvarfn", str(out / "variances"),
             "-mapmixwfn", str(work / "mixture_weights"), "-maptmatfn", str(out / "transition_matrices")],
            work / "map.log")
        adapted_parameters(args.scene)  # checked as the recogniser checks it
    except VirbotError as e:
        print(f"enroll_speech: {e}", file=sys.stderr)
        return 2
    log = read_text(work / "bw.log")
    aligned = log.count("utt>") - log.count(" ignored")
    print(f"{len(ids)} enrollment utterances ({len(voices)} voices x {len(sentences)} sentences x "
          f"{len(snrs)} conditions, {aligned} aligned; mixture weights {shape[0]}x{shape[1]}x{shape[2]}) -> "
          f"{display(out)}")
    shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
