"""Real speech: espeak-ng says commands, pocketsphinx hears them, language reads the CDs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core.cd import parse
from virbot_vr.core.errors import VirbotError
from virbot_vr.language.understanding import Language
from virbot_vr.speech.audio import noise_pool, speech_power, with_noise, write_wav
from virbot_vr.speech.grammar import build_grammar
from virbot_vr.speech.recogniser import Recogniser, check_parameters
from virbot_vr.speech.voices import Voice, reply_text, speak_to_file, synthesize


@pytest.fixture(scope="module")
def recogniser() -> Recogniser:
    return Recogniser()


@pytest.mark.parametrize("said, voice, meant", [
    ("robot, go to the kitchen", Voice("en-us", 160), "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))"),
    ("give the newspaper to the father", Voice("en-us+f3", 140),
     "(ATRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO father))"),
    ("where is the mail", Voice("en-gb", 170), "(LOC (OBJECT mail) (AT ?))"),
])
def test_spoken_commands_give_their_cds(recogniser: Recogniser, language: Language, said: str, voice: Voice,
                                        meant: str) -> None:
    heard = recogniser.decode(synthesize(said, voice))
    assert heard.nbest, "the grammar accepted nothing"
    assert len(set(heard.hypotheses)) == len(heard.hypotheses)  # de-duplicated
    assert abs(sum(p for _, p in heard.nbest) - 1.0) < 0.01
    assert language.choose(heard.hypotheses, "mother").cds == (parse(meant),)
    assert heard.real_time_factor < 1.0


def test_grammar_covers_every_object_place_and_person(language: Language) -> None:
    text = build_grammar(language).text
    rules = dict(re.findall(r"^<(\w+)> = (.*);$", text, re.M))
    said = {kind: {w.strip(" ()") for w in rules[rule].split("|")}
            for kind, rule in (("object", "object"), ("room", "place_name"), ("furniture", "place_name"),
                               ("person", "person_name"))}
    for entry in language.vocabulary:
        if entry.kind in said:
            assert entry.name.replace("-", " ") in said[entry.kind], entry.name
    # the verbs it listens for are the lexicon's words, put in by the template's {verb ...} fields
    assert "(give | hand)" in text and "(bring) [me]" in text and "(fetch me)" in text and "{" not in text


def test_a_bad_template_field_names_file_and_line(tmp_path: Path, language: Language) -> None:
    bad = tmp_path / "grammar.jsgf.in"
    bad.write_text("#JSGF V1.0;\ngrammar g;\npublic <s> = {verb go: go | fly} home;\n")
    with pytest.raises(VirbotError, match=r"'fly' is not a word of \[verbs.go\]") as e:
        build_grammar(language, bad)
    assert e.value.line == 3


def test_a_context_grammar_only_listens_for_likely_things(language: Language) -> None:
    r = Recogniser(language, nbest=1)
    r.add_context("food", lambda e: e.kind != "object" or "food" in e.categories)
    objects = re.search(r"^<object> = (.*);$", r.contexts["food"].text, re.M).group(1)
    assert "milk" in objects and "mail" not in objects and "newspaper" not in objects


def test_an_utterance_is_heard_the_same_whatever_came_before(recogniser: Recogniser) -> None:
    milk = with_noise(synthesize("robot, bring me the milk", Voice("en-us", 160)), 6, 1)
    other = with_noise(synthesize("go to the bathroom", Voice("en-gb", 170)), 3, 2)
    first = recogniser.decode(milk).nbest
    recogniser.decode(other)
    recogniser.decode(np.zeros(8000, dtype="<i2"))
    assert recogniser.decode(milk).nbest == first


def test_the_nbest_list_offers_other_things_for_each_slot(recogniser: Recogniser, language: Language) -> None:
    heard = recogniser.decode(with_noise(synthesize("give the milk to the father", Voice("en-us", 160)), 6, 4))
    assert len(heard.nbest) > 1 and heard.denoised
    readings = [language.read(h, "mother") for h in heard.hypotheses]
    assert all(r.ok for r in readings)  # every swap stays inside the grammar
    assert len({r.cds for r in readings}) == len(readings)  # each one means something else
    assert heard.real_time_factor > 0  # measured; how fast is benchmarks/speech_eval.py's goal, not a unit test's


def test_noise_still_gives_a_command_or_a_repeat_request(recogniser: Recogniser, language: Language) -> None:
    speech = synthesize("robot, bring me the milk", Voice("en-us", 160))
    rng = np.random.default_rng(3)
    loud = np.clip(speech + rng.standard_normal(len(speech)) * speech.std() * 2, -32768, 32767).astype("<i2")
    heard = recogniser.decode(loud)
    choice = language.choose(heard.hypotheses, "mother")
    assert choice.cds  # something to do, or the robot asks again
    if choice.chosen is None:
        assert choice.cds[0].primitive == "SPEAK" and choice.cds[0].get("ACTOR") == "robot"
    silence = recogniser.decode(np.zeros(16000, dtype="<i2"))
    assert language.choose(silence.hypotheses, "mother").chosen is None


def test_virbot_listen(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    wav = speak_to_file("robot, bring me the milk please", tmp_path / "milk.wav", Voice("en-us+f3", 140))
    assert main(["listen", str(wav), "--context", "making-breakfast", "--speaker", "mother"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert any(line.startswith("# 1. ") for line in out)
    assert out[-1] == "(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))"


def test_listen_without_adaptation_uses_the_bundled_model(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    wav = speak_to_file("robot please give the spoon to the mother please", tmp_path / "spoon.wav", Voice("en-gb", 170))
    main(["listen", str(wav), "--no-adaptation"])
    bundled = capsys.readouterr().out
    assert main(["listen", str(wav)]) == 0
    adapted = capsys.readouterr().out
    assert "not adapted" in bundled and "not adapted" not in adapted
    assert adapted.splitlines()[-1] == "(ATRANS (ACTOR robot) (OBJECT spoon) (FROM NIL) (TO mother))"
    assert "(OBJECT spoon)" not in bundled.splitlines()[-1]


def test_listen_resamples_other_rates(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    import subprocess

    src = speak_to_file("go to the kitchen", tmp_path / "a.wav")
    stereo = tmp_path / "stereo44k.wav"
    subprocess.run(["sox", str(src), "-r", "44100", "-c", "2", str(stereo)], check=True)
    assert main(["listen", str(stereo), "--json"]) == 0
    cd = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert "kitchen" in json.dumps(cd)


@pytest.mark.parametrize("content, message", [(None, "no such audio file"), (b"hello", "not a WAV file")])
def test_bad_audio_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture, content: bytes | None,
                                          message: str) -> None:
    path = tmp_path / "x.wav"
    if content is not None:
        path.write_bytes(content)
    assert main(["listen", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and err.startswith("virbot: ")


def test_a_wav_without_samples_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    import wave

    path = tmp_path / "empty.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(16000)
    assert main(["listen", str(path)]) == 2
    assert capsys.readouterr().err == f"virbot: {path}: no audio in it (0 samples)\n"


def test_robot_replies_are_spoken(tmp_path: Path, language: Language) -> None:
    from virbot_vr.core.events import Event
    from virbot_vr.speech.voices import ReplyRecorder

    repeat = language.repeat_request("mother")
    assert reply_text(Event(1.0, "language", repeat)) == language.lexicon.repeat
    assert reply_text(Event(1.0, "language", parse("(PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))"))) is None
    assert reply_text(Event(1.0, "answer", None, "The milk is at the fridge")) == "The milk is at the fridge"
    record = ReplyRecorder(tmp_path / "replies")
    path = record(Event(2.5, "language", repeat))
    assert path is not None and path.stat().st_size > 10_000


def test_a_trajectory_speech_record_may_carry_audio(house: House, tmp_path: Path) -> None:
    """The replay decodes `"audio": "file.wav"` (relative to the trajectory) before the
    interface reads it."""
    from virbot_vr.core.files import data_path

    bundled = data_path("scenes", "kitchen", "trajectories", "breakfast-mother.jsonl")
    lines = bundled.read_text().splitlines()
    header, poses = lines[0], [line for line in lines[1:] if '"speech"' not in line][:20]
    t = json.loads(poses[-1])["t"]
    speak_to_file("robot, go to the kitchen", tmp_path / "sounds" / "go.wav")
    path = tmp_path / "spoken.jsonl"
    speech = json.dumps({"t": t, "speech": {"audio": "sounds/go.wav"}})
    path.write_text("\n".join([header, *poses, speech]) + "\n")
    session = house.replay(path)
    heard = next(e for e in session.events if e.source == "speech")
    assert heard.data["audio"] == "sounds/go.wav" and heard.data["nbest"]
    assert any(e.source == "language" and e.cd == parse("(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))")
               for e in session.events)


def test_write_wav_round_trips(tmp_path: Path) -> None:
    from virbot_vr.speech.audio import read_wav

    x = (np.sin(np.arange(1600) / 5) * 1000).astype("<i2")
    assert np.array_equal(read_wav(write_wav(x, tmp_path / "s.wav")), x)


@pytest.fixture(scope="module")
def speech_eval():
    """benchmarks/speech_eval.py as a module (benchmarks/ is not a package)."""
    import importlib.util
    import sys

    from virbot_vr.core.files import project_root

    path = project_root() / "benchmarks" / "speech_eval.py"
    spec = importlib.util.spec_from_file_location("virbot_benchmark_speech_eval", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_the_speech_benchmark_runs_seeded(capsys: pytest.CaptureFixture, language: Language, speech_eval) -> None:
    first = speech_eval.make_corpus(language, 7, 3)
    assert first == speech_eval.make_corpus(language, 7, 3) and not speech_eval.check_corpus(language, first)
    assert {c.kind for c in first} == {"go with X", "go to P", "give X to Y", "where is X", "bring X",
                                       "bring X to Y", "put X on P"}
    assert main(["eval", "speech", "--commands", "1", "--snr", "10", "--no-plot", "--jobs", "1", "--nbest", "1",
                 "--noise", "pink"]) == 0
    out = capsys.readouterr().out
    assert "(a)lit" in out and "pink noise" in out
    assert "clean" in out and "10 dB" in out
    assert re.search(r"alone on one core .* RTF 0\.\d+ \(\d+x faster", out)


@pytest.mark.parametrize("colour, slope", [("white", 0.0), ("pink", -3.0), ("brown", -6.0)])
def test_noise_is_sox_s_colour_at_the_asked_snr(colour: str, slope: float) -> None:
    speech = synthesize("bring me the milk", Voice("en-us", 160))
    mixed = with_noise(speech, 5.0, 11, colour)
    assert np.array_equal(mixed, with_noise(speech, 5.0, 11, colour))  # seeded
    assert not np.array_equal(mixed, with_noise(speech, 5.0, 12, colour))  # another stretch
    noise = mixed.astype(np.float64) - speech
    snr = 10 * np.log10(speech_power(speech) / (noise ** 2).mean())
    assert snr == pytest.approx(5.0, abs=0.3)
    # dB per octave of the noise's spectrum between 250 Hz and 4 kHz
    power = np.abs(np.fft.rfft(noise_pool(colour)[: 2 ** 18])) ** 2
    freq = np.fft.rfftfreq(2 ** 18, 1 / 16000)
    band = [10 * np.log10(power[(freq >= f) & (freq < 2 * f)].mean()) for f in (250, 500, 1000, 2000)]
    assert np.diff(band).mean() == pytest.approx(slope, abs=1.0)


def test_noise_for_audio_longer_than_the_pool_comes_round_again() -> None:
    long = (3000 * np.sin(np.arange(int(16000 * 130)) * 0.05)).astype("<i2")  # 130 s, the pool is 120 s
    mixed = with_noise(long, 10.0, 3)
    noise = mixed.astype(np.float64) - long
    assert len(mixed) == len(long)
    assert 10 * np.log10(speech_power(long) / (noise ** 2).mean()) == pytest.approx(10.0, abs=0.3)


def test_sox_failing_is_one_line() -> None:
    with pytest.raises(VirbotError, match="^sox could not make purple noise: .+"):
        noise_pool("purple")  # sox has no such generator


def test_the_scene_s_parameters_adapt_the_model_to_espeak_voices(language: Language) -> None:
    from virbot_vr.speech.recogniser import adapted_parameters

    adapted_folder = adapted_parameters("kitchen")
    assert adapted_folder is not None and adapted_folder.name == "en-us-espeak"
    adapted, bundled = Recogniser(language, nbest=1), Recogniser(language, nbest=1, adapted=False)
    assert adapted.adaptation == adapted_folder and bundled.adaptation is None
    # A British voice the enrollment never used: the bundled model hears "food" for "spoon".
    audio = synthesize("robot please give the spoon to the mother please", Voice("en-gb", 170))
    assert "spoon" in adapted.decode(audio).hypotheses[0]
    assert "spoon" not in bundled.decode(audio).hypotheses[0]


@pytest.mark.parametrize("change, line, message", [
    (lambda b: b[:-4], None, "another model's shape"),
    (lambda b: b + b"\0\0\0\0", None, "another model's shape"),
    (lambda b: b"s4" + b[2:], 1, "no s3 header"),
])
def test_a_bad_parameter_file_names_the_file(tmp_path: Path, change, line: int | None, message: str) -> None:
    from virbot_vr.speech.recogniser import adapted_parameters

    good = adapted_parameters("kitchen")
    assert good is not None
    means = (good / "means").read_bytes()
    bad = tmp_path / "means"
    bad.write_bytes(change(means))
    with pytest.raises(VirbotError) as e:
        check_parameters(bad, len(means))
    assert e.value.line == line and e.value.source is not None and e.value.source.endswith("means")
    assert message in e.value.message


def test_enrollment_shares_no_voice_or_house_word_with_the_benchmark(language: Language, speech_eval) -> None:
    import tomllib

    from virbot_vr.core.files import scene_dir

    spec = tomllib.loads((scene_dir("kitchen") / "speech" / "enrollment.toml").read_text())
    variant = lambda name: name.split("+")[1] if "+" in name else ""  # noqa: E731
    tested = {v.name for v in speech_eval.FULL_VOICES}
    assert not {v["name"] for v in spec["voices"]} & tested
    assert not {variant(v["name"]) for v in spec["voices"]} & {variant(n) for n in tested} - {""}
    house = {w for e in language.vocabulary.entries.values() if e.kind != "verb"
             for alias in (e.name, *e.aliases) for w in alias.replace("-", " ").split()} - {"the", "a", "of", "my"}
    said = {w for s in spec["sentences"] for w in s.split()}
    assert len(spec["sentences"]) >= 30 and not said & house, said & house


@pytest.fixture(scope="module")
def enroll_tool():
    """tools/enroll_speech.py as a module."""
    import importlib.util

    from virbot_vr.core.files import project_root

    spec = importlib.util.spec_from_file_location("virbot_enroll_speech", project_root() / "tools" / "enroll_speech.py")
    assert spec is not None and spec.loader is not None
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


def test_sendump_unpacks_to_mixture_weights(tmp_path: Path, enroll_tool) -> None:
    from virbot_vr.speech.recogniser import bundled_model

    out = tmp_path / "mixture_weights"
    assert enroll_tool.mixture_weights(bundled_model() / "sendump", out) == (5126, 3, 128)
    data = out.read_bytes()
    start = data.index(b"endhdr\n") + 7 + 4 + 16
    weights = np.frombuffer(data, "<f4", offset=start).reshape(5126, 3, 128)
    assert np.allclose(weights.sum(axis=2), 1.0, atol=0.1)  # each senone's densities, per stream


@pytest.mark.parametrize("text, line, message", [
    ('seed = 5\nsnrs = [15, "loud"]\nvoices = []\nsentences = []\n', 2, "a bad snrs"),
    ('seed = 5\nsnrs = []\nvoices = [{ name = "en-us" }]\nsentences = []\n', 3, "a bad voices"),
    ('seed = 5\nsnrs = []\nvoices = []\n', None, "no sentences"),
    ('seed = 5\nsnrs = [1,, 2]\n', 2, "TOML syntax"),
])
def test_a_bad_enrollment_file_names_file_and_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, enroll_tool,
                                                   text: str, line: int | None, message: str) -> None:
    (tmp_path / "speech").mkdir()
    (tmp_path / "speech" / "enrollment.toml").write_text(text)
    monkeypatch.setattr(enroll_tool, "scene_dir", lambda scene: tmp_path)
    with pytest.raises(VirbotError) as e:
        enroll_tool.enrollment("house")
    assert e.value.source is not None and e.value.source.endswith("enrollment.toml")
    assert e.value.line == line and message in e.value.message
