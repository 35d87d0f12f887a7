"""GPSR commands in an arena of their own: the importer (virbot import-arena), the CDs of
docs/gpsr.md's table, refusals that say which word failed, and the slot-level scorer. Runs
on the project's own arena (benchmarks/data/gpsr/arenas/Tlalpan2026), so without ../shared."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from benchmarks.gpsr_eval import Labelled, read_labelled, score, slot_tally
from benchmarks.gpsr_generator import generate
from virbot_vr.cli import main
from virbot_vr.core.arena import read_arena
from virbot_vr.core.cd import parse_all
from virbot_vr.core.errors import VirbotError
from virbot_vr.language.understanding import Language, load_language

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
TLALPAN = BENCHMARKS / "data" / "gpsr" / "arenas" / "Tlalpan2026"
LABELLED = [BENCHMARKS / "data" / "gpsr" / split for split in ("test", "dev")]


@pytest.fixture(scope="module")
def scene(tlalpan: Path) -> Path:
    return tlalpan


@pytest.fixture(scope="module")
def language(scene: Path) -> Language:
    return load_language(scene)


def test_import_writes_one_vocabulary_with_the_arenas_words(scene: Path, capsys: pytest.CaptureFixture[str]) -> None:
    vocabulary = load_language(scene).vocabulary
    assert vocabulary.in_category("workbench", "placement") and not vocabulary.in_category("piano", "placement")
    assert vocabulary.kind("tomas") == "person" and "tomás" in vocabulary["tomas"].aliases
    assert vocabulary.in_category("tape-measure", "tools") and "toiletry" in vocabulary["toiletries"].aliases
    assert "fridge" not in vocabulary  # the kitchen's words stay in the kitchen


@pytest.mark.parametrize(("file", "text", "line", "what"), [
    ("objects/objects.md", "| hammer | x |\n", 1, "before any '# Class' heading"),
    ("objects/objects.md", "# Tools\n", 1, "expected a heading '# Class PLURAL (SINGULAR)'"),
    ("maps/room_names.md", "## Rooms\n", None, "no rows in the table"),
    ("maps/location_names.md", "| N | Name |\n| - | - |\n| 1 | garage (p) |\n", 3,
     "both one of the rooms and one of the locations"),
])
def test_a_broken_arena_is_one_line_at_its_file_and_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         file: str, text: str, line: int | None, what: str) -> None:
    folder = tmp_path / "arena"
    shutil.copytree(TLALPAN, folder)
    (folder / file).write_text(text)
    assert main(["import-arena", str(folder), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and what in err and "Traceback" not in err, err
    assert f"{file}:{line}:" in err if line else f"{file}:" in err


def test_a_missing_list_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "arena"
    shutil.copytree(TLALPAN, folder)
    (folder / "names" / "names.md").unlink()
    assert main(["import-arena", str(folder), "--out", str(tmp_path / "out")]) == 2
    assert "names/names.md" in capsys.readouterr().err


@pytest.mark.parametrize(("command", "cds"), [
    # docs/gpsr.md's table, in this arena's words
    ("take the hammer from the workbench and put it on the tool rack",
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     "(PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("find a person raising their left arm in the study and follow them",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (GESTURE raising-left-arm) (AT study))))"
     "(PTRANS (ACTOR robot) (OBJECT robot)"
     " (INSTRUMENT (PTRANS (ACTOR (PERSON (GESTURE raising-left-arm) (AT study))))))"),
    ("tell me how many beverages there are on the sideboard",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO sideboard)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO beverages))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF beverages))) (TO user))"),
    ("tell the pose of the person at the piano to the person at the hammock",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION pose) (OF (PERSON (AT piano))))) (TO (PERSON (AT hammock))))"),
    ("greet the person wearing a red shirt in the patio and answer a quiz",
     "(SPEAK (ACTOR robot) (OBJECT \"hello\") (TO (PERSON (COLOUR red) (GARMENT shirt) (AT patio))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION question)))"
     " (TO (PERSON (COLOUR red) (GARMENT shirt) (AT patio))))"),
    ("follow Ximena from the front door to the garage",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM front-door) (TO garage) (INSTRUMENT (PTRANS (ACTOR ximena))))"),
    ("guide the sitting person from the armchair to the study",
     "(PTRANS (ACTOR robot) (OBJECT (PERSON (POSE sitting))) (FROM armchair) (TO study))"),
    ("What time is it?", "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION time))) (TO user))"),
    ("There is a lady in a blue coat in the garage. Find her.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (COLOUR blue) (GARMENT coat) (AT garage))))"),
    # spoken as people speak: fragments, verbs around their person, referring back
    ("The horchata from the sideboard, please.",
     "(ATRANS (ACTOR robot) (OBJECT horchata) (FROM sideboard) (TO user))"),
    ("Could you move the mug from the dining table to the sideboard?",
     "(GRASP (ACTOR robot) (OBJECT mug) (FROM dining-table) (TO robot-hand))"
     "(PTRANS (ACTOR robot) (OBJECT mug) (TO sideboard))"),
    ("Show Mateo the way from the armchair to the study.",
     "(PTRANS (ACTOR robot) (OBJECT mateo) (FROM armchair) (TO study))"),
    ('Let Renata know "lunch is ready".', '(SPEAK (ACTOR robot) (OBJECT "lunch is ready") (TO renata))'),
    ("Greet the person waving in the garage. Then guide the same person to the study.",
     "(SPEAK (ACTOR robot) (OBJECT \"hello\") (TO (PERSON (GESTURE waving) (AT garage))))"
     "(PTRANS (ACTOR robot) (OBJECT (PERSON (GESTURE waving) (AT garage))) (TO study))"),
    ("Who is waving in the garage? Tell me their name.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (GESTURE waving) (AT garage))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION name) (OF (PERSON (GESTURE waving) (AT garage))))) (TO user))"),
    ("Answer Tomás's quiz. He's in the study.",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION question))) (TO (PERSON (NAME tomas) (AT study))))"),
    ("Find the smallest tool on the workbench and tell me what it is.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO workbench)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO tools))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION smallest) (OF tools))) (TO user))"),
])
def test_commands_become_the_cds_of_docs_gpsr(language: Language, command: str, cds: str) -> None:
    _reads_as(language, command, cds)


def _reads_as(language: Language, command: str, cds: str) -> None:
    reading = language.read(command)
    assert reading.ok, reading.problem
    assert reading.cds == tuple(parse_all(cds)), " ".join(map(str, reading.cds))


@pytest.mark.parametrize(("command", "cds"), [
    # how people say it (language/discourse.py): the command meant, not the slip
    ("go to the garage, no, the study", "(PTRANS (ACTOR robot) (OBJECT robot) (TO study))"),
    ("bring me the hammer, sorry, I mean the stapler", "(ATRANS (ACTOR robot) (OBJECT stapler) (TO user))"),
    ("bring me the hammer, not the stapler", "(ATRANS (ACTOR robot) (OBJECT hammer) (TO user))"),
    ("Tell Renata, the lady by the piano, that lunch is ready.",
     '(SPEAK (ACTOR robot) (OBJECT "lunch is ready") (TO (PERSON (NAME renata) (AT piano))))'),
    ("Is the person at the hammock sitting, standing or lying?",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT hammock))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION pose) (OF (PERSON (AT hammock))))) (TO user))"),
    ("bring me something to drink", "(ATRANS (ACTOR robot) (OBJECT beverages) (TO user))"),
    ("Young man, what time is it?", "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION time))) (TO user))"),
    ("Could you find Itzel? She was last seen in the patio.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME itzel) (AT patio))))"),
    ("Escort me to the front door, please, my knees are not what they were.",
     "(PTRANS (ACTOR robot) (OBJECT user) (TO front-door))"),
    ("Look at the person by the piano and tell Mateo in the garage whether they are sitting or standing.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"  # looked at once
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION pose) (OF (PERSON (AT piano)))))"
     " (TO (PERSON (NAME mateo) (AT garage))))"),
    ("Hang on... right, could you take the mug on the sideboard and put it in the bathtub?",
     "(GRASP (ACTOR robot) (OBJECT mug) (FROM sideboard) (TO robot-hand))"
     "(PTRANS (ACTOR robot) (OBJECT mug) (TO bathtub))"),
    ("tell Mateo how many people are sitting in the garage",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE sitting) (AT garage))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (POSE sitting) (AT garage))))) (TO mateo))"),
    ("In the garage, greet the person wearing an orange blouse.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (COLOUR orange) (GARMENT blouse) (AT garage))))'),
    ("Itzel is heading from the patio to the study, tag along behind her.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM patio) (TO study) (INSTRUMENT (PTRANS (ACTOR itzel))))"),
    ("Go to the kitchen, no, the patio", "(PTRANS (ACTOR robot) (OBJECT robot) (TO patio))"),  # no kitchen here
    ("Say to Itzel the time, she is in the garage.",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION time))) (TO (PERSON (NAME itzel) (AT garage))))"),
    ("Quickly go to the garage so that you can fetch the hammer from the workbench.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage))"
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"),
    ("Escort Mateo from the patio to the front door so that he can leave.",
     "(PTRANS (ACTOR robot) (OBJECT mateo) (FROM patio) (TO front-door))"),
    ("Study in, Emiliano meet please.",  # verb-final order
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME emiliano) (AT study))))"),
    ("Who is at the piano? Tell me their name.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION name) (OF (PERSON (AT piano))))) (TO user))"),
    ("I want the hammer. It's on the workbench. Bring it to me.",
     "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO user))"),
    ("robot give me the hammer from the workbench I want the hammer please",
     "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO user))"),
    ("bring Mateo from the patio to the study", "(PTRANS (ACTOR robot) (OBJECT mateo) (FROM patio) (TO study))"),
    ("Say bonjour to Itzel, she is in the garage.",  # a greeting told is a greeting
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME itzel) (AT garage))))'),
    ("Garage. Go. Now.", "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage))"),  # telegraphic
    ("Follow Mateo. Patio to study.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM patio) (TO study) (INSTRUMENT (PTRANS (ACTOR mateo))))"),
    ("Hammer. Workbench to tool rack.",  # a move without a verb
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("My grandma is visiting this weekend and she gets shy around gadgets, so could you bring me the hammer "
     "from the workbench?", "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO user))"),  # a story around it
    ("On the tool rack, once you've picked up the hammer from the workbench, put it.",  # goal first
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("Mateo, garage. Meet. Follow him, study.",  # a person described stays described
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME mateo) (AT garage))))"
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO study)"
     " (INSTRUMENT (PTRANS (ACTOR (PERSON (NAME mateo) (AT garage))))))"),
    ("Accompany Itzel from the patio to the study.", "(PTRANS (ACTOR robot) (OBJECT itzel) (FROM patio) (TO study))"),
    ("Accompany Itzel to the study.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO study) (INSTRUMENT (PTRANS (ACTOR itzel))))"),
    ("Pick up the hammer. It's on the workbench. Put it on the tool rack.",  # from there once
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("Itzel needs to get to the study. She's at the patio. Guide her.",  # where she wants to go
     "(PTRANS (ACTOR robot) (OBJECT (PERSON (NAME itzel) (AT patio))) (TO study))"),
    ("Mateo was cooking all day and now he is resting in the garage. Bring him the hammer from the workbench.",
     "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO (PERSON (NAME mateo) (AT garage))))"),
    ("Check the sideboard and tell me how many sweets are on it.",  # a look at a place before a look: go there
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO sideboard)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO sweets))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF sweets))) (TO user))"),
    ("Perform person detection in the garage, count subjects in lying pose, report back.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE lying) (AT garage))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (POSE lying) (AT garage))))) (TO user))"),
    ("How many persons with the shirt red there are in the garage?",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (COLOUR red) (GARMENT shirt) (AT garage))))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (COLOUR red) (GARMENT shirt) (AT garage)))))"
     " (TO user))"),
    ("Give a big g'day to the person wearing a green jacket in the garage",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (COLOUR green) (GARMENT jacket) (AT garage))))'),
    ("We just finished dinner and the sideboard is a mess. Take the mug from the sideboard and put it in the "
     "bathtub.", "(GRASP (ACTOR robot) (OBJECT mug) (FROM sideboard) (TO robot-hand))"
                 " (PTRANS (ACTOR robot) (OBJECT mug) (TO bathtub))"),
    ("Take the hammer, the one with the red sticker, from the workbench and put it on the tool rack.",  # said of it
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("Go check the lady wey dey lie down for the patio.",  # Nigerian Pidgin: "wey dey for", who is at
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE lying) (AT patio))))"),
    ("Itzel needs to be taken to the study. She is waiting at the patio.",  # passive
     "(PTRANS (ACTOR robot) (OBJECT (PERSON (NAME itzel) (AT patio))) (TO study))"),
    ("The robot has to pick up the hammer from the workbench and place it on the tool rack.",  # a task card
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("If you see Itzel in the garage, tell her that lunch is ready.",  # a condition: look, then tell
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME itzel) (AT garage))))"
     '(SPEAK (ACTOR robot) (OBJECT "lunch is ready") (TO (PERSON (NAME itzel) (AT garage))))'),
    ("Once you are at the sideboard, count the sweets on it.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO sideboard)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO sweets))"
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF sweets))) (TO user))"),
    ("The hammer. It's on the workbench. Take it and put it on the sideboard. No wait, on the tool rack.",
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),  # a correction opening the next sentence
    ("Take the hammer from the workbench, put it on the tool rack, don't put it anywhere else.",
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("The neighbours' dog has been barking since dawn and I've got a pounding headache, so could you fetch me the "
     "hammer from the workbench?", "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO user))"),  # why, then so
    ("If Mateo starts walking from the patio to the study, follow him.",  # where he goes, said with a condition
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM patio) (TO study) (INSTRUMENT (PTRANS (ACTOR mateo))))"),
    ("Follow Renata! She's going to the patio!",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO patio) (INSTRUMENT (PTRANS (ACTOR renata))))"),
    ("Greet please the man, who in the garage a red jacket wears.",  # German order
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (COLOUR red) (GARMENT jacket) (AT garage))))'),
    ("Hands, hands! Get me the hammer off the workbench, now!",  # a chef's call beside the command
     "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO user))"),
    ("Greet Itzel by the piano, she'll be cross if you don't.",  # a trailing "don't" negates nothing
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME itzel) (AT piano))))'),
    ("Tell di man wid di red shirt inna di garage wah time it is.",  # Jamaican
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION time))) (TO (PERSON (COLOUR red) (GARMENT shirt) (AT garage))))"),
    ("Robot, go garage can or not?", "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage))"),  # Singaporean English
    ("Go to the garage. Actually, no, go to the study.", "(PTRANS (ACTOR robot) (OBJECT robot) (TO study))"),
    ("Execute follow behaviour on target person Mateo, start location patio, end location study.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM patio) (TO study) (INSTRUMENT (PTRANS (ACTOR mateo))))"),
    ("Execute a grasp of the hammer at the workbench, then deposit the payload on the tool rack.",  # jargon
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    # a non-native speaker: articles dropped, the present continuous, a verb without its person
    ("You are telling Santiago in study what is day of week.",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION day-of-week))) (TO (PERSON (NAME santiago) (AT study))))"),
    ("You are telling me how many person is waving in patio.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (GESTURE waving) (AT patio))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (GESTURE waving) (AT patio))))) (TO user))"),
    ("You are finding person wearing green coat in garage and guiding to front door.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (COLOUR green) (GARMENT coat) (AT garage))))"
     " (PTRANS (ACTOR robot) (OBJECT (PERSON (COLOUR green) (GARMENT coat) (AT garage))) (TO front-door))"),
    ("Please you are looking person who is sitting in patio.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE sitting) (AT patio))))"),
    # spontaneous speech: a phrase broken off and said again, fillers
    ("Follow, uh, follow Rodrigo from the patio to the, I mean, to the garage.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (FROM patio) (TO garage) (INSTRUMENT (PTRANS (ACTOR rodrigo))))"),
    ("Find the person, um, the person standing in the garage and greet them.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE standing) (AT garage))))"
     ' (SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (POSE standing) (AT garage))))'),
    ("How many, um, people are, you know, lying in the study?",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE lying) (AT study))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (POSE lying) (AT study))))) (TO user))"),
    # British and Australian idiom, nested politeness
    ("Whip over to the bathroom, there's a good robot.", "(PTRANS (ACTOR robot) (OBJECT robot) (TO bathroom))"),
    ("Have a squiz at the workbench and tell us how many tools are on it.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO workbench)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO tools))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF tools))) (TO user))"),
    ("Suss out the pose of the person by the piano and let us know.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION pose) (OF (PERSON (AT piano))))) (TO user))"),
    ("Rodrigo's got a question for you in the patio, go and have a crack at it.",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION question))) (TO (PERSON (NAME rodrigo) (AT patio))))"),
    ("Pop the napkin from the sideboard onto the dining table, cheers.",
     "(GRASP (ACTOR robot) (OBJECT napkin) (FROM sideboard) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT napkin) (TO dining-table))"),
    ("I wonder if you'd be kind enough to bring the ladle from the dining table to Ximena in the patio.",
     "(ATRANS (ACTOR robot) (OBJECT ladle) (FROM dining-table) (TO (PERSON (NAME ximena) (AT patio))))"),
    ("Would it be at all possible for you to look for a tool in the garage?",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO tools))"),
    ("Might I ask you to answer the quiz of the person lying in the patio?",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION question))) (TO (PERSON (POSE lying) (AT patio))))"),
    # who someone is, said after them: "she's the one/lady ..."
    ("Say hi to Renata! She's the one on the hammock.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME renata) (AT hammock))))'),
    ("Get the mug from the sideboard and give it to Itzel. She's the lady sitting on the armchair.",
     "(GRASP (ACTOR robot) (OBJECT mug) (FROM sideboard) (TO robot-hand))"
     " (ATRANS (ACTOR robot) (OBJECT mug) (TO (PERSON (NAME itzel) (POSE sitting) (AT armchair))))"),
    # slips of the keys in words that name something; a message is left as typed
    ("folow mateo to the garaje",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage) (INSTRUMENT (PTRANS (ACTOR mateo))))"),
    ("bring me teh horchata from the sidebaord",
     "(ATRANS (ACTOR robot) (OBJECT horchata) (FROM sideboard) (TO user))"),
    ("tell Mateo that lunch is served", '(SPEAK (ACTOR robot) (OBJECT "lunch is served") (TO mateo))'),
    # kin words and titles before a name; "say hi" to the one just found
    ("Say hi to my big sister Itzel. She's on the hammock.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME itzel) (AT hammock))))'),
    ("Can you tell Ate Citlali at the bathtub what day of the week it is po?",
     "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION day-of-week))) (TO (PERSON (NAME citlali) (AT bathtub))))"),
    ("find the waving person in the patio, say hi, and then escort them to the study",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (GESTURE waving) (AT patio))))"
     ' (SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (GESTURE waving) (AT patio))))'
     " (PTRANS (ACTOR robot) (OBJECT (PERSON (GESTURE waving) (AT patio))) (TO study))"),
    ("Tek di mug from di sideboard an gi it to Mateo inna di study.",  # Jamaican "inna": in
     "(GRASP (ACTOR robot) (OBJECT mug) (FROM sideboard) (TO robot-hand))"
     " (ATRANS (ACTOR robot) (OBJECT mug) (TO (PERSON (NAME mateo) (AT study))))"),
    ("Conduct Tomás from the armchair until the garage.",  # accents dropped, as the arena's names drop them
     "(PTRANS (ACTOR robot) (OBJECT tomas) (FROM armchair) (TO garage))"),
    ("How many people dey sit down for the study? Count dem tell me.",  # Pidgin "dem": them
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (POSE sitting) (AT study))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF (PERSON (POSE sitting) (AT study))))) (TO user))"),
    ('Let Joaquin on the patio know "the barbecue is hot".',
     '(SPEAK (ACTOR robot) (OBJECT "the barbecue is hot") (TO (PERSON (NAME joaquin) (AT patio))))'),
    ("It would be lovely if you said hi to Renata over at the piano.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME renata) (AT piano))))'),
    ("Send greetings to the person in the blue jacket in the garage.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (COLOUR blue) (GARMENT jacket) (AT garage))))'),
    # everyday synonyms of the rulebook's verbs
    ("Usher Mateo from the front door to the study.",
     "(PTRANS (ACTOR robot) (OBJECT mateo) (FROM front-door) (TO study))"),
    ("Shadow Itzel to the garage.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage) (INSTRUMENT (PTRANS (ACTOR itzel))))"),
    ("Ascertain the pose of the person at the piano and inform me.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION pose) (OF (PERSON (AT piano))))) (TO user))"),
    ("Notify Mateo in the study that dinner is ready.",
     '(SPEAK (ACTOR robot) (OBJECT "dinner is ready") (TO (PERSON (NAME mateo) (AT study))))'),
    ("Tally the tools on the workbench.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO workbench)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO tools))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF tools))) (TO user))"),
    ("Wave to Renata in the patio.", '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME renata) (AT patio))))'),
    ("Keep an eye out for the hammer in the garage.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO garage)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO hammer))"),
    # the order done, when the order said is another
    ("Put the hammer on the tool rack after taking it from the workbench.",
     "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT hammer) (TO tool-rack))"),
    ("Before you go to the garage, greet Mateo in the study.",
     '(SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME mateo) (AT study))))'
     " (PTRANS (ACTOR robot) (OBJECT robot) (TO garage))"),
    ("Before the guests arrive, take the mug from the sideboard and put it on the dining table.",
     "(GRASP (ACTOR robot) (OBJECT mug) (FROM sideboard) (TO robot-hand))"
     " (PTRANS (ACTOR robot) (OBJECT mug) (TO dining-table))"),
    # what is asked, said around its person or thing
    ("Tell me what the person at the piano is called.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (AT piano))))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION name) (OF (PERSON (AT piano))))) (TO user))"),
    ("Tell me which object on the sideboard is the heaviest.",
     "(PTRANS (ACTOR robot) (OBJECT robot) (TO sideboard)) (ATTEND (ACTOR robot) (OBJECT eyes) (TO object))"
     " (SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION heaviest) (OF object))) (TO user))"),
    ("Say to Mateo hello.", '(SPEAK (ACTOR robot) (OBJECT "hello") (TO mateo))'),  # the message after "to PERSON"
    ("Say to Mateo that lunch is ready.", '(SPEAK (ACTOR robot) (OBJECT "lunch is ready") (TO mateo))'),
    ("Mateo is where? Find him in the study and greet.",
     "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME mateo) (AT study))))"
     ' (SPEAK (ACTOR robot) (OBJECT "hello") (TO (PERSON (NAME mateo) (AT study))))'),
])
def test_what_people_say_around_a_command_is_undone(language: Language, command: str, cds: str) -> None:
    _reads_as(language, command, cds)


def test_a_remark_does_not_hide_a_thing_nobody_knows(language: Language) -> None:
    assert language.read("bring me the pizza, I'm hungry").say == "Sorry, I do not know what 'pizza' is."
    assert language.read("How many pillows are on the sideboard?").say == "Sorry, I do not know what 'pillows' is."
    assert language.read("Bring me please the pizza, which on the sideboard lies.").say == \
        "Sorry, I do not know what 'pizza' is."
    assert language.read("bring me the hammer and the pizza").say == "Sorry, I do not know what 'pizza' is."


def test_a_question_about_a_thing_nobody_knows_names_it(language: Language) -> None:
    """No verb, but a question: the robot says which word it does not know, not "repeat that"."""
    for question in ("what is blorp", "What is a blorp?", "where is the blorp"):
        assert language.read(question).say == "Sorry, I do not know what 'blorp' is.", question
    assert language.read("blah blah").say == ""  # no question: a request to repeat


def test_a_word_near_two_known_words_is_no_slip(language: Language) -> None:
    # "gave" and "game" are a letter apart, but short words are words of their own
    assert not language.read("Let's play a game! Follow me to the garage!").ok


def test_the_food_is_ready_is_no_request(language: Language) -> None:
    assert not language.read("The horchata is ready.").ok  # a statement: nothing to bring


def test_a_capitalised_word_nobody_knows_is_refused_as_a_name(language: Language) -> None:
    reading = language.read("Find Maria in the study.")  # no Maria in this arena
    assert not reading.ok and "'maria'" in reading.problem


def test_a_question_is_found_out_not_parroted(language: Language) -> None:
    cds = language.read("tell me what is the lightest object on the writing desk").cds
    assert [cd.primitive for cd in cds] == ["PTRANS", "ATTEND", "SPEAK"]
    assert str(cds[-1].get("OBJECT")) == "(ANSWER (QUESTION lightest) (OF object))"


@pytest.mark.parametrize(("command", "say"), [
    ("bring me the pizza from the sideboard", "Sorry, I do not know what 'pizza' is."),
    ("follow", "Sorry, you said 'follow' but not who."),
    ("tell", "Sorry, you said 'tell' but not what to say."),
])
def test_a_refusal_says_which_word_or_slot_failed(language: Language, command: str, say: str) -> None:
    choice = language.choose([command])
    assert choice.chosen is None
    assert choice.cds[0].primitive == "SPEAK" and choice.cds[0].get("OBJECT").text == say


@pytest.mark.parametrize("command", ["Don't go to the garage.", "please do not bring me the hammer",
                                     "Never follow Ximena."])
def test_a_negated_command_is_not_carried_out(language: Language, command: str) -> None:
    choice = language.choose([command])
    assert choice.chosen is None and choice.cds[0].get("OBJECT").text == "All right, I will not do that."


@pytest.mark.parametrize("command", ["Why don't you go to the garage?", "Don't forget to go to the garage."])
def test_a_suggestion_is_no_negation(language: Language, command: str) -> None:
    assert language.read(command).cds == tuple(parse_all("(PTRANS (ACTOR robot) (OBJECT robot) (TO garage))"))


def test_a_negated_clause_is_only_said(language: Language) -> None:
    cds = language.read("I cannot find Ximena anywhere. Could you look for her in the study?").cds
    assert cds == tuple(parse_all("(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (NAME ximena) (AT study))))"))


def test_hypotheses_refused_for_different_reasons_get_a_request_to_repeat(language: Language) -> None:
    choice = language.choose(["bring me the pizza", "follow"])
    assert choice.chosen is None and choice.cds[0].get("OBJECT").text == language.lexicon.repeat


def test_the_scorer_counts_slots_and_order(language: Language) -> None:
    item = Labelled("go to the garage", tuple(parse_all("(PTRANS (ACTOR robot) (OBJECT robot) (TO garage))")),
                    "go", "Tlalpan2026", "here")
    wrong = Labelled("go to the garage", tuple(parse_all("(PTRANS (ACTOR robot) (OBJECT robot) (TO study))")),
                     "go", "Tlalpan2026", "here")
    right, missed = score(language, [item, wrong])
    assert right.right and not missed.right
    _, good, confused = slot_tally([right, missed])
    assert confused == {("TO", "study", "garage"): 1} and good["ACTOR"] == 2


def test_generated_commands_read_without_a_crash(language: Language) -> None:
    for item in generate(read_arena(TLALPAN), 5, 500):
        language.read(item.command)


@pytest.mark.parametrize("path", sorted(p for folder in LABELLED for p in folder.glob("*.txt")), ids=lambda p: p.name)
def test_every_labelled_file_reads(path: Path) -> None:
    items = read_labelled(path)
    assert items and all(it.arena and it.kind for it in items)


def test_a_label_has_the_kind_and_arena_written_above_it(tmp_path: Path) -> None:
    labelled = tmp_path / "two.txt"
    labelled.write_text("@arena A\n@kind go\ngo to the garage\n    (PTRANS (ACTOR robot) (TO garage))\n"
                        "@arena B\n@kind follow\nfollow Mateo\n    (PTRANS (ACTOR robot) (OBJECT robot)"
                        " (INSTRUMENT (PTRANS (ACTOR mateo))))\n")
    assert [(i.arena, i.kind) for i in read_labelled(labelled)] == [("A", "go"), ("B", "follow")]


def test_a_broken_label_is_an_error_at_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("@arena X\n@kind go\ngo to the garage\n    (PTRANS (ACTOR robot) (TO garage)\n")
    with pytest.raises(VirbotError, match=r"bad\.txt:4"):
        read_labelled(bad)
