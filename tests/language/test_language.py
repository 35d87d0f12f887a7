"""Language understanding: the paper's sentences, robustness, N-best choice, the data files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from virbot_vr.cli import main
from virbot_vr.core.cd import parse, parse_all
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path
from virbot_vr.core.vocabulary import load_vocabulary
from virbot_vr.language.lexicon import load_lexicon
from virbot_vr.language.understanding import Language, normalise

PHRASINGS = Path(__file__).parents[1] / "data" / "phrasings.txt"


def read_set(path: Path) -> list[tuple[str, list]]:
    cases = []
    for line in path.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            sentence, cds = line.split("=>")
            cases.append((sentence.strip(), parse_all(cds)))
    return cases


# The paper's sections 2.3 and 3.1; FROM stays NIL until world state fills it.
@pytest.mark.parametrize("sentence, cd", [
    ("Robot, go to the kitchen", "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))"),
    ("Please Robot, go to the kitchen now, as fast as you can",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))"),
    ("John gave the book to Mary", "(ATRANS (ACTOR john) (OBJECT book) (FROM john) (TO mary))"),
    ("Put the newspaper over there", "(PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO NIL))"),
    ("Robot, give the newspaper to the Father.",
     "(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM NIL))"),
    ("Robot, bring the milk", "(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO user))"),
    ("Robot, go with the Father", "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO father))"),
    ("Robot, give the newspaper to the Mother",
     "(ATRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO mother))"),
    ("Robot, where is the newspaper?", "(LOC (OBJECT newspaper) (AT ?))"),
])
def test_the_papers_sentences(language: Language, sentence: str, cd: str) -> None:
    reading = language.read(sentence)
    assert reading.ok, reading.problem
    assert reading.cds == (parse(cd),)


def test_the_two_kitchen_commands_are_the_same_cd(language: Language) -> None:
    plain = language.read("Robot, go to the kitchen").cds
    assert language.read("Please Robot, go to the kitchen now, as fast as you can").cds == plain
    assert str(plain[0]) == "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))"


def test_phrasing_set_is_understood_exactly(language: Language) -> None:
    cases = read_set(PHRASINGS)
    assert len(cases) >= 60
    wrong = [(s, [str(c) for c in language.read(s, "mother").cds]) for s, want in cases
             if list(language.read(s, "mother").cds) != want]
    assert len(wrong) <= 0.05 * len(cases), wrong
    assert wrong == []  # today every phrasing is right; keep it so


def test_speaker_fills_me_and_bring(language: Language) -> None:
    assert language.read("bring me the milk", "father").cds[0].get("TO") == "father"
    assert language.read("bring the milk").cds[0].get("TO") == "user"


def test_deictic_words_leave_nil_for_fusion(language: Language) -> None:
    cd = language.read("put that over there").cds[0]
    assert (cd.primitive, cd.get("OBJECT"), cd.get("TO")) == ("PTRANS", "NIL", "NIL")
    assert language.read("bring me that", "mother").cds[0] == parse(
        "(ATRANS (ACTOR robot) (OBJECT NIL) (TO mother))")


def test_and_then_gives_cds_in_order_with_it_resolved(language: Language) -> None:
    cds = language.read("grab the milk and then put it on the counter").cds
    assert [str(c) for c in cds] == [
        "(GRASP (ACTOR robot) (OBJECT milk) (FROM NIL) (TO robot-hand))",
        "(PTRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO counter))"]


def test_nonsense_is_rejected_with_a_reason(language: Language) -> None:
    for sentence, reason in [("robot bring the", "'bring' needs"), ("bring the kitchen", "not a thing to carry"),
                             ("the weather is nice", "no verb"), ("", "no verb")]:
        reading = language.read(sentence)
        assert not reading.ok and reason in reading.problem, (sentence, reading)
    assert language.read("robot bring the flurb").ignored == ("flurb",)


def test_an_unknown_name_makes_a_hypothesis_senseless(language: Language) -> None:
    """A misheard name ("the further") must not quietly become "bring it to me"."""
    reading = language.read("bring the milk to the further", "mother")
    assert not reading.ok and reading.problem == "'further' names nothing in the house"
    assert language.read("bring the red cup", "mother").cds[0].get("OBJECT") == "cup"  # an adjective
    assert language.read("tell dad the weather is nice").ok  # a message may say anything
    choice = language.choose(["bring the milk to the further", "bring the milk to the father"], "mother")
    assert choice.chosen.cds[0].get("TO") == "father"
    # one letter from one name is a slip of the keys for it
    assert language.read("bring the milk to the farther", "mother").cds[0].get("TO") == "father"


def test_nbest_takes_the_first_that_makes_sense(language: Language) -> None:
    choice = language.choose(["robot bring the", "robot bring the mail", "robot bring the milk"], "mother")
    assert choice.chosen is not None and choice.chosen.hypothesis == "robot bring the mail"
    assert [v.split(":")[0] for v in choice.verdicts] == ["rejected", "kept", "not needed"]
    lost = language.choose(["robot the", "the weather"], "mother")
    assert lost.chosen is None and len(lost.cds) == 1
    ask = lost.cds[0]
    assert ask.primitive == "SPEAK" and ask.get("TO") == "mother" and "repeat" in str(ask.get("OBJECT"))


def test_a_context_can_reject_a_hypothesis(language: Language) -> None:
    only_food = lambda r: "" if r.cds[0].get("OBJECT") == "milk" else "not food"  # noqa: E731
    choice = language.choose(["robot bring the mail", "robot bring the milk"], "mother", only_food)
    assert choice.chosen.hypothesis == "robot bring the milk"
    assert choice.verdicts[0] == "rejected: not food"


def test_an_unlikely_reading_is_passed_over_but_kept_when_nothing_fits_better(language: Language) -> None:
    from virbot_vr.language.refusals import Unlikely

    only_food = lambda r: "" if r.cds[0].get("OBJECT") == "milk" else Unlikely("not food")  # noqa: E731
    choice = language.choose(["robot bring the mail", "robot bring the milk"], "mother", only_food)
    assert choice.chosen.hypothesis == "robot bring the milk" and choice.verdicts[0] == "passed over: not food"
    alone = language.choose(["robot bring the mail", "robot bring the"], "mother", only_food)
    assert alone.chosen.hypothesis == "robot bring the mail"


@pytest.mark.parametrize("said, cds", [
    ("stop", ["(STOP (ACTOR robot))"]),
    ("robot, stop it please", ["(STOP (ACTOR robot))"]),
    ("never mind", ["(STOP (ACTOR robot))"]),
    ("stop following me", ["(STOP (ACTOR robot))"]),  # the verb after it is what is called off
    ("stop. go to the bedroom",
     ["(STOP (ACTOR robot))", "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO bedroom))"]),
])
def test_stop_alone_and_stop_doing(language: Language, said: str, cds: list[str]) -> None:
    assert [str(cd) for cd in language.read(said, "mother").cds] == cds


@pytest.mark.parametrize("said, name", [("the cup", "cup"), ("no, the glass please", "glass"), ("that one", None),
                                         ("there", None), ("the kitchen", "kitchen")])
def test_an_answer_of_one_name_or_a_deictic_word(language: Language, said: str, name: str | None) -> None:
    fragment = language.fragment(said)
    assert fragment is not None and fragment.name == name
    assert language.fragment("bring me the cup") is None and language.fragment("the cup and the glass") is None


def test_normalise_drops_punctuation_and_repeats() -> None:
    assert normalise("Robot, go go to the THE kitchen!!") == ["robot", "go", "to", "the", "kitchen"]


# ------------------------------------------------------------------------------------ CLI

def test_cli_understand_prints_the_papers_notation(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["understand", "Robot, go to the kitchen"]) == 0
    assert capsys.readouterr().out == "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))\n"


def test_cli_understand_json_and_nbest(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["understand", "--json", "--speaker", "mother", "robot bring", "bring the milk and the eggs"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["OBJECT"] for r in rows] == ["milk", "eggs"] and rows[0]["TO"] == "mother"


def test_cli_understand_asks_to_repeat(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["understand", "--explain", "robot the", "uh"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("# 'robot the': rejected:")
    assert out[-1].startswith("(SPEAK (ACTOR robot) (OBJECT \"") and "repeat" in out[-1]


def test_cli_check_passes_on_the_shipped_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check"]) == 0
    assert "no problems" in capsys.readouterr().out


# ----------------------------------------------------------------------- bad data files

def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, where, what", [
    ('[objects]\nmilk = { aliases = ["milk"] \n', ":2:", "TOML syntax"),
    ('[robot]\nrobot = {}\n[objects]\nMilk = {}\n', ":4:", "not a lower-case"),
    ('[robot]\nrobot = {}\n[objects]\nmilk = { aliases = ["x"] }\nmail = { aliases = ["x"] }\n', ":5:",
     "already names milk"),
    ('[robot]\nrobot = {}\n[things]\nmilk = {}\n', ":3:", "unknown section"),
    ('[robot]\nrobot = {}\n[objects]\n\nmilk = { colour = "white" }\n', ":5:", "unknown field 'colour'"),
])
def test_bad_vocabulary_names_file_and_line(tmp_path: Path, text: str, where: str, what: str) -> None:
    with pytest.raises(VirbotError) as e:
        load_vocabulary(write(tmp_path, "vocabulary.toml", text))
    assert f"vocabulary.toml{where}" in str(e.value) and what in str(e.value)


def test_bad_lexicon_frame_names_file_and_line(tmp_path: Path) -> None:
    good = (data_path("scenes", "lexicon.toml")).read_text()
    broken = good.replace('(GRASP (ACTOR ?actor) (OBJECT ?object) (FROM ?source) (TO ?hands))',
                          '(GRASP (ACTOR ?actor) (OBJECT ?object) (FROM ?source) (TO ?hands)')
    line = next(i for i, row in enumerate(broken.splitlines(), 1)
                if "(GRASP (ACTOR ?actor) (OBJECT ?object) (FROM ?source) (TO ?hands)" in row)
    vocab = load_vocabulary()
    with pytest.raises(VirbotError) as e:
        load_lexicon(vocab, write(tmp_path, "lexicon.toml", broken))
    assert str(e.value).startswith(f"{tmp_path}/lexicon.toml:{line}:") and "GRASP" in str(e.value)
    clash = good.replace('words = ["doing"]', 'words = ["doing", "bring"]')
    with pytest.raises(VirbotError, match="'bring' is both verb"):
        load_lexicon(vocab, write(tmp_path, "lexicon.toml", clash))
    number = good.replace('words = ["follow",', 'words = [5, "follow",')
    with pytest.raises(VirbotError, match=r"lexicon\.toml:\d+: verb follow: needs a non-empty list of words"):
        load_lexicon(vocab, write(tmp_path, "lexicon.toml", number))
    braces = good.replace('"{raising|raises|raised|', '"{{raising|raises|raised|', 1)
    line = next(i for i, row in enumerate(braces.splitlines(), 1) if "{{raising" in row)
    with pytest.raises(VirbotError, match=rf"lexicon\.toml:{line}: braces must pair and not nest"):
        load_lexicon(vocab, write(tmp_path, "lexicon.toml", braces))


def test_check_reports_every_broken_file_and_exits_nonzero(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "scenes" / "kitchen"
    scene.mkdir(parents=True)
    (scene / "vocabulary.toml").write_text(data_path("scenes", "kitchen", "vocabulary.toml").read_text())
    (scene.parent / "lexicon.toml").write_text(data_path("scenes", "lexicon.toml").read_text())
    (scene / "vocabulary.toml").write_text((scene / "vocabulary.toml").read_text() + "\n[pets]\ncat = {}\n")
    monkeypatch.setenv("VIRBOT_HOME", str(tmp_path))
    assert main(["check"]) == 2
    captured = capsys.readouterr()
    assert "scenes/kitchen/vocabulary.toml:" in captured.err and "unknown section [pets]" in captured.err
    assert "Traceback" not in captured.err
    # --speaker reads the vocabulary while the arguments are parsed: still one line, exit 2
    assert main(["understand", "--speaker", "mother", "robot go to the kitchen"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown section [pets]" in err


def test_check_finds_what_only_the_files_together_show(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    for folder in ("scenes", "fusion", "rules", "scripts_cd"):
        shutil.copytree(data_path(folder), tmp_path / folder)
    script = tmp_path / "scripts_cd" / "having-breakfast.cd"
    script.write_text(script.read_text().replace("next: tidying-up", "next: nosuch"))
    monkeypatch.setenv("VIRBOT_HOME", str(tmp_path))
    assert main(["check"]) == 2
    assert "having-breakfast.cd:10: next script 'nosuch' does not exist" in capsys.readouterr().err
    monkeypatch.setenv("VIRBOT_HOME", str(tmp_path / "nowhere"))
    assert main(["check"]) == 2
    assert "no data files here" in capsys.readouterr().err


@pytest.mark.parametrize("said, reply", [
    ("bring me the fridge", "Sorry, I cannot bring the fridge: it does not move."),
    ("put the sofa in the kitchen", "Sorry, I cannot put the sofa: it does not move."),
    ("bring me the kitchen", "Sorry, I cannot bring the kitchen: it is a room."),
])
def test_carrying_what_does_not_move_is_refused_with_the_reason(language: Language, said: str, reply: str) -> None:
    reading = language.read(said, "mother")
    assert not reading.cds and reading.say == reply
    assert language.read("move the chair to the kitchen", "mother").cds  # the chair moves


def test_tell_her_leaves_whom_to_fusion(language: Language) -> None:
    assert [str(cd) for cd in language.read("tell her that breakfast is ready", "mother").cds] == [
        '(SPEAK (ACTOR robot) (OBJECT "breakfast is ready") (TO NIL))']
