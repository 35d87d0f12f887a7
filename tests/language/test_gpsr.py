"""The RoboCup@Home GPSR arena as a second lexicon: the XML reader and the Category I score."""

from __future__ import annotations

import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

from virbot_vr.core.errors import VirbotError
from virbot_vr.core.vocabulary import OBJECT_CLASS, load_gpsr_vocabulary

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
GPSR = BENCHMARKS / "data" / "gpsr"
"""Category I commands with the reference primitive sequence, as measured (of 60). Before the
lexicon was extended for GPSR it was 20; it must not fall."""


def load_benchmark():
    spec = importlib.util.spec_from_file_location("gpsr_benchmark", BENCHMARKS / "gpsr.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need the module registered
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def gpsr():
    return load_benchmark()


def test_the_reader_turns_the_xml_into_entries() -> None:
    vocab = load_gpsr_vocabulary(GPSR)
    assert vocab.kind("kitchen") == "room" and vocab.kind("corridor") == "room"
    assert vocab.kind("storage-table") == "furniture"
    assert vocab.in_category("storage-table", "in-kitchen") and vocab.in_category("storage-table", "placement")
    assert vocab.kind("chocolate-drink") == "object" and vocab.in_category("chocolate-drink", "drinks")
    assert vocab.kind("drinks") == "object" and vocab.in_category("drinks", OBJECT_CLASS)
    assert "drink" in vocab["drinks"].aliases and vocab.kind("cleaning-stuff") == "object"
    assert vocab.kind("mary") == "person" and vocab.in_category("mary", "female")
    assert vocab.in_category("alex", "female") and vocab.in_category("alex", "male")  # listed twice
    assert vocab.kind("raising-their-left-arm") == "gesture"
    assert len(vocab.of_kind("person")) == 15 and len(vocab.of_kind("room")) == 5


def test_class_names_read_as_objects_and_gestures_as_people(gpsr) -> None:
    language = gpsr.gpsr_language()
    cds = language.read("bring me the drinks").cds
    assert [str(c) for c in cds] == ["(ATRANS (ACTOR robot) (OBJECT drinks) (FROM NIL) (TO user))"]
    cds = language.read("say hello to the person waving in the bedroom").cds
    assert cds[0].primitive == "SPEAK" and cds[0].get("TO") == "NIL"


@pytest.mark.parametrize("file, text, line, what", [
    ("Objects.xml", '<?xml version="1.0"?>\n<categories>\n  <category name="drinks">\n'
                    '    <object nam="coke" />\n  </category>\n</categories>\n', 4, "without a name"),
    ("Names.xml", "<names>\n  <name>Mary</name>\n  <name>Mary\n</names>\n", 4, "XML syntax"),
    ("Locations.xml", '<rooms>\n<!-- <room name="x"> -->\n  <room name="kitchen">\n'
                      '    <location name="kitchen" />\n  </room>\n</rooms>\n', 4, "is a furniture here and a room"),
    ("Gestures.xml", "<gesture name='waving' />\n", 1, "expected <gestures>"),
])
def test_bad_xml_names_file_and_line(tmp_path: Path, file: str, text: str, line: int, what: str) -> None:
    for name in ("Locations.xml", "Names.xml", "Objects.xml", "Gestures.xml"):
        shutil.copy(GPSR / name, tmp_path / name)
    (tmp_path / file).write_text(text)
    with pytest.raises(VirbotError) as e:
        load_gpsr_vocabulary(tmp_path)
    assert f"{file}:{line}" in str(e.value) and what in str(e.value), str(e.value)


def test_a_missing_file_is_a_user_error(tmp_path: Path) -> None:
    with pytest.raises(VirbotError, match="no such file"):
        load_gpsr_vocabulary(tmp_path)


def test_category_one_differs_from_its_reference_only_where_docs_gpsr_moved_a_place(gpsr) -> None:
    # The 2018 reference goes to the room before looking at a person there; docs/gpsr.md
    # keeps where a person is in their description, (PERSON (AT kitchen)), with no go-there.
    outcomes = gpsr.score_cat1(gpsr.gpsr_language())
    assert len(outcomes) == 60
    for o in outcomes:
        if not o.right:
            assert o.want[0] == "PTRANS" and o.got == o.want[1:], (o.command, o.cause)
            assert o.reading.cds[0].get("TO").primitive == "PERSON", o.command


def test_the_benchmark_prints_its_figures(gpsr, capsys: pytest.CaptureFixture[str]) -> None:
    assert gpsr.main([]) == 0
    out = capsys.readouterr().out
    assert "Category I: " in out and "/60 commands" in out and "ANY CD sequence" in out
