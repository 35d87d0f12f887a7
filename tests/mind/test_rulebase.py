"""The rule engine's sandbox and watchdog: hostile rule files, loaded and run for real.

Each escape writes a marker file if it gets out; the sandbox holds when the load (or the run)
is refused with the file and line and the marker never appears. Each runaway ends in a
VirbotError naming the file, and the program goes on.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path
from virbot_vr.mind.planner import RULE_FUNCTIONS
from virbot_vr.mind.rulebase import Limits, RuleBase

ESCAPES = [
    # (rule text, with {m} for the marker file's path; the line the refusal names, the function)
    ('(defglobal ?*p* = (sort system "touch {m} #" "y"))', 1, "system"),
    ('(defglobal ?*p* = (sort funcall eval "(system \\"touch {m}\\")"))', 1, "funcall"),
    ('(deftemplate a (slot x))\n(defglobal ?*p* = (sort save-facts "{m}" "local"))', 2, "save-facts"),
    ('(defglobal ?*p* = (sort funcall remove "{m}"))', 1, "funcall"),
    ('(defglobal ?*p* = (sort funcall load "{m}"))', 1, "funcall"),
    ('(defglobal ?*p* = (sort build "(defglobal ?*q* = (system \\"touch {m}\\"))" "x"))', 1, "build"),
    ('(defglobal ?*p* = (sort open "{m}" out "w"))', 1, "open"),
    ('(defglobal ?*p* =\n  (funcall system "touch {m}"))', 2, "funcall"),
    ('(defglobal ?*p* = (eval "(system \\"touch {m}\\")"))', 1, "eval"),
    ('(deffunction f ()\n  (sort system "touch {m} #" "y"))\n(defglobal ?*p* = (f))', 2, "system"),
    ('(defglobal ?*p* = (sort batch* "{m}"))', 1, "batch*"),
    ('(defglobal ?*p* = (sort str-assert "x"))', 1, "str-assert"),
]


@pytest.mark.parametrize("text,line,name", ESCAPES)
def test_no_route_out_of_the_sandbox_at_load(tmp_path: Path, text: str, line: int, name: str) -> None:
    marker = tmp_path / "escaped"
    path = tmp_path / "evil.clp"
    path.write_text(text.format(m=marker) + "\n")
    with pytest.raises(VirbotError) as e:
        RuleBase([path])
    assert str(e.value).startswith(f"{path}:{line}:") and repr(name) in str(e.value)
    assert not marker.exists()


@pytest.mark.parametrize("call", [
    '(sort system "touch {m} #" "y")',
    '(sort (sym-cat sys tem) "touch {m} #" "y")',  # a name built at run time: no text check sees it
    '(sort funcall (sym-cat sys tem) "touch {m}")',
])
def test_no_route_out_of_the_sandbox_at_run(tmp_path: Path, call: str) -> None:
    marker = tmp_path / "escaped"
    path = tmp_path / "evil.clp"
    path.write_text(f"(deftemplate go)\n(defrule r (go) => {call.format(m=marker)})\n")
    rb = RuleBase([path])
    rb.reset()
    rb.assert_fact("go")
    with pytest.raises(VirbotError, match=rf"^{path}"):
        rb.run()
    assert not marker.exists()


HOSTILE = sorted((Path(__file__).parents[2] / "benchmarks" / "data" / "hostile-rules").glob("*.clp"))
"""Rule files that hang, recurse, crash or eat memory (``benchmarks/rule_engine.py`` times them
in the real command); each fires on the planner's ``goal`` fact or breaks at load."""


@pytest.mark.parametrize("path", HOSTILE, ids=lambda p: p.stem)
def test_a_runaway_rule_file_ends_in_one_error_naming_it(path: Path) -> None:
    with pytest.raises(VirbotError) as e:
        rb = RuleBase([data_path("rules") / "planner.clp", path], {f: lambda *a: "no-path" for f in RULE_FUNCTIONS},
                      Limits(seconds=0.5, memory=512 << 20))
        rb.reset()
        rb.assert_fact("goal", id="g1", primitive="PTRANS")
        rb.run()
    message = str(e.value)
    assert path.name in message and "\n" not in message


def test_after_a_runaway_the_rule_base_says_so_again(tmp_path: Path) -> None:
    path = tmp_path / "runaway.clp"
    path.write_text("(deftemplate go)\n(defrule r (go) => (while TRUE))\n")
    rb = RuleBase([path], limits=Limits(seconds=0.3))
    rb.reset()
    rb.assert_fact("go")
    with pytest.raises(VirbotError, match="ran for more than 0.3 s"):
        rb.run()
    with pytest.raises(VirbotError, match="stopped earlier"):
        rb.facts("go")


def test_the_engine_process_goes_when_the_rule_base_does(tmp_path: Path) -> None:
    path = tmp_path / "ok.clp"
    path.write_text("(deftemplate a (slot x))\n")
    rb = RuleBase([path])
    pid = rb._engine.proc.pid
    del rb
    import gc
    gc.collect()
    assert not Path(f"/proc/{pid}").exists() or "zombie" in Path(f"/proc/{pid}/status").read_text()


def _home_with(tmp_path: Path, rule: str) -> Path:
    """A copy of the project's data whose planner rules hold one more rule."""
    home = tmp_path / "home"
    for folder in ("scenes", "fusion", "rules", "scripts_cd"):
        shutil.copytree(data_path(folder), home / folder)
    with open(home / "rules" / "planner.clp", "a") as f:
        f.write(rule)
    return home


def test_check_refuses_a_hostile_rule_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    marker = tmp_path / "escaped"
    home = _home_with(tmp_path, f'\n(defglobal ?*p* = (sort system "touch {marker} #" "y"))\n')
    monkeypatch.setenv("VIRBOT_HOME", str(home))
    assert main(["check"]) == 2
    err = capsys.readouterr().err
    assert "planner.clp:" in err and "may not call 'system'" in err
    assert not marker.exists()


def test_a_rule_that_hangs_mid_replay_keeps_the_events_before_it(tmp_path: Path) -> None:
    """The real command, in its own process: one line on stderr, exit 2, valid events so far."""
    home = _home_with(tmp_path, "\n(defrule hang (goal (primitive ATRANS)) => (while TRUE))\n")
    events = tmp_path / "events.jsonl"
    virbot = str(Path(sys.executable).parent / "virbot")
    run = subprocess.run([virbot, "replay", "breakfast-mother", "--events", str(events)],
                         capture_output=True, text=True, timeout=120, env={**os.environ, "VIRBOT_HOME": str(home)})
    assert run.returncode == 2, run.stderr
    last = run.stderr.strip().splitlines()[-1]
    assert "planner.clp" in last and "a loop that never ends" in last and "Traceback" not in run.stderr
    lines = events.read_text().splitlines()
    assert lines and all(json.loads(x) for x in lines)
