"""Schank scripts in CD notation: context for speech, inference of unseen events, answers.

A script (``scripts_cd/*.cd``) is a sequence of steps, each a CD pattern with ?variables (or
alternatives). Observed and spoken CDs that match a script's trigger steps activate it for
their actor; its variables bind as CDs arrive (?actor becomes mother everywhere); each step
is observed, inferred (a later step happened, so this one must have) or pending. The active
script makes some objects likely, which picks among a recogniser's N-best list (milk, not
mail, while making breakfast); its robot steps become goals for the planner; and the step it
ends with hands over to the script that follows.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType

from ..core.cd import CD, NIL, Bindings, Filler, Quote, is_var, match, parse_all, substitute, variables
from ..core.errors import VirbotError
from ..core.events import Event
from ..core.files import data_path, display, read_text
from ..core.vocabulary import PLACE_KINDS, Kind
from ..core.world import WorldState
from ..language.understanding import Language, Reading, Refusal, Unlikely, normalise
from .answers import Answer, answer

FLAGS = frozenset({"trigger", "optional", "repeat", "robot", "ends"})
ACTIVATE = 1.0
"""The evidence a script needs before it is active for an actor, the one with the most
evidence winning. Each act adds to every script it fits: 1 for a trigger step, FITTING for
another step of a script already in view, shared among the scripts the act fits, and only
PASSING of that for someone going into a room (passing through the dining room is no
breakfast); a step whose typed variables the act leaves open ("bring me that", before the
gesture) adds nothing. So one clear act (asking for the newspaper, taking food from the
table) activates a script, walking into a room alone does not: it takes a second sign
("robot, come to the kitchen"). A sign of other things (other bindings) starts the count again."""
PASSING = 0.5
"""The weight of only going somewhere, as a share of a trigger step's."""
FITTING = 0.5
"""The weight of a script's other step (not a trigger) seen while the script is in view."""
STALE_S = 900.0
"""A script none of whose steps anyone has seen for this long (fifteen minutes) is no longer
what its actor is doing: it is set aside, and gives no context and no goals."""
HEADER_KEYS = ("script", "title", "actor", "where", "likely", "types", "next")
_STEP = re.compile(r"^\*\s*(?P<name>[a-z][a-z0-9-]*)\s*(\[(?P<flags>[^\]]*)\])?\s*:\s*(?P<text>.*)$")
_HEADER = re.compile(r"^(?P<key>[a-z]+)\s*:\s*(?P<value>.*)$")


@dataclass(frozen=True)
class Step:
    name: str
    text: str
    """What happens, in words (answers quote it)."""
    cds: tuple[CD, ...]
    """Alternative CD patterns: any one of them is this step."""
    flags: frozenset[str]
    line: int


@dataclass(frozen=True)
class Script:
    name: str
    title: str
    actor: str
    """The variable naming who performs the script (?actor)."""
    where: str
    likely: frozenset[str]
    """Categories of the objects this script makes likely (food, kitchen-tool)."""
    types: Mapping[str, frozenset[str]]
    """Variable -> the categories its value must belong to."""
    next: str | None
    steps: tuple[Step, ...]
    source: str

    def step(self, name: str) -> Step:
        return next(s for s in self.steps if s.name == name)


# ------------------------------------------------------------------------------ loading

def canonical_quotes(cd: CD, language: Language) -> CD:
    """Quotes rewritten as the language's content words, so "Robot, please come into the
    kitchen" and the script's "Robot come to the kitchen" are the same words."""
    slots = []
    for name, value in cd.slots:
        if isinstance(value, Quote):
            value = Quote(language.content(value.text))
        elif isinstance(value, CD):
            value = canonical_quotes(value, language)
        slots.append((name, value))
    return CD(cd.primitive, tuple(slots))


def load_script(path: Path, language: Language) -> Script:
    """Read one script file; every mistake names the file and line."""
    where = display(path)
    lines = read_text(path).splitlines()
    header, steps = _read_lines(lines, where, language)
    name = _check_outline(header, steps, path, len(lines), where)
    vocabulary = language.vocabulary
    categories = {c for e in vocabulary for c in e.categories}
    if "where" in header and vocabulary.kind(header["where"][0]) not in PLACE_KINDS:
        raise VirbotError(f"where: {header['where'][0]!r} is not a room or furniture of the house", where,
                          header["where"][1])
    types = _types(header, categories, where)
    _check_atoms(steps, language, where)
    nxt = header.get("next", ("none", 0))[0]
    return Script(name, header.get("title", (name, 0))[0], header["actor"][0],
                  header.get("where", ("", 0))[0],
                  _category_list(header["likely"][0], header["likely"][1], categories, where)
                  if "likely" in header else frozenset(),
                  MappingProxyType(types), None if nxt == "none" else nxt, tuple(steps), where)


_Header = dict[str, tuple[str, int]]
"""A script's header: key -> its value and line."""


def _read_lines(lines: list[str], where: str, language: Language) -> tuple[_Header, list[Step]]:
    """The header and the steps of a script file's lines, each line checked."""
    header: _Header = {}
    steps: list[Step] = []
    i = 0
    while i < len(lines):
        raw = lines[i].split(";", 1)[0].rstrip()
        i += 1
        if not raw.strip():
            continue
        m = _STEP.match(raw.strip())
        if m:
            i = _read_step(m, lines, i, steps, where, language)
            continue
        h = _HEADER.match(raw.strip())
        if not h or steps:
            raise VirbotError("expected `key: value` (before the steps) or a step `* name [flags]: text`", where, i)
        if h.group("key") not in HEADER_KEYS:
            raise VirbotError(f"unknown header {h.group('key')!r} (headers: {', '.join(HEADER_KEYS)})", where, i)
        header[h.group("key")] = (h.group("value").strip(), i)
    return header, steps


def _read_step(m: re.Match[str], lines: list[str], i: int, steps: list[Step], where: str,
               language: Language) -> int:
    """The step whose `* name [flags]: text` line ``m`` matched (line ``i``, counting from 1),
    its CDs on the lines after it, appended to ``steps``; returns the index of the line after."""
    first = i
    flags = frozenset((m.group("flags") or "").split())
    if flags - FLAGS:
        raise VirbotError(f"unknown step flag {sorted(flags - FLAGS)[0]!r} (flags: {', '.join(sorted(FLAGS))})",
                          where, first)
    body: list[tuple[str, int]] = []
    while i < len(lines) and not lines[i].lstrip().startswith("*"):
        body.append((lines[i], i + 1))
        i += 1
    alternatives = _alternatives(body, where)
    if not alternatives:
        raise VirbotError(f"step {m.group('name')} has no CD", where, first)
    if any(s.name == m.group("name") for s in steps):
        raise VirbotError(f"step {m.group('name')} is defined twice", where, first)
    cds = tuple(canonical_quotes(cd, language) for cd in alternatives)
    steps.append(Step(m.group("name"), m.group("text").strip(), cds, flags, first))
    return i


def _check_outline(header: _Header, steps: list[Step], path: Path, length: int, where: str) -> str:
    """The headers every script needs, its name (which the file's must be) and a trigger
    step; returns the name."""
    for key in ("script", "actor"):
        if key not in header:
            raise VirbotError(f"missing header `{key}:`", where, 1)
    name = header["script"][0]
    if name != path.stem:
        raise VirbotError(f"script {name!r} must live in {name}.cd", where, header["script"][1])
    if not steps:
        raise VirbotError("a script needs steps", where, length or 1)
    if not any("trigger" in s.flags for s in steps):
        raise VirbotError("no step is marked [trigger]: the script could never activate", where, steps[0].line)
    return name


def _category_list(text: str, line: int, categories: set[str], where: str) -> frozenset[str]:
    cats = frozenset(c.strip() for c in text.replace(",", " ").split() if c.strip())
    unknown = sorted(cats - categories)
    if unknown:
        raise VirbotError(f"unknown category {unknown[0]!r}", where, line)
    return cats


def _types(header: _Header, categories: set[str], where: str) -> dict[str, frozenset[str]]:
    """The `types:` header: variable -> the categories its value must belong to."""
    types: dict[str, frozenset[str]] = {}
    if "types" in header:
        text, line = header["types"]
        for part in filter(None, (p.strip() for p in text.split(","))):
            var, *cats = part.split()
            if not is_var(var) or not cats:
                raise VirbotError(f"types: expected `?variable category...`, found {part!r}", where, line)
            types[var] = _category_list(" ".join(cats), line, categories, where)
    return types


def _check_atoms(steps: list[Step], language: Language, where: str) -> None:
    """Every atom of the steps' CDs is the vocabulary's, a variable, or one of :data:`_PARTS`."""
    vocabulary = language.vocabulary
    for step in steps:
        for cd in step.cds:
            for atom in _atoms(cd):
                if atom not in vocabulary and not is_var(atom) and atom not in _PARTS:
                    raise VirbotError(f"unknown word {atom!r} in step {step.name} (not in the vocabulary)", where,
                                      step.line)


# Atoms a step may use besides the vocabulary: body parts and the robot's stand-ins.
_PARTS = frozenset({"eyes", "hand", "robot-place", "robot-hand"})


def _atoms(cd: CD) -> Iterable[str]:
    for _, v in cd.slots:
        if isinstance(v, CD):
            yield from _atoms(v)
        elif isinstance(v, str) and v not in (NIL, "?"):
            yield v


def _alternatives(body: list[tuple[str, int]], where: str) -> list[CD]:
    """The step's CDs: blocks of text separated by lines holding only `or`."""
    out: list[CD] = []
    chunk: list[tuple[str, int]] = []
    for text, line in [*body, ("or", 0)]:
        if text.split(";", 1)[0].strip().lower() == "or":
            if chunk:
                source = "\n".join(t for t, _ in chunk)
                try:
                    cds = parse_all(source, where)
                except VirbotError as e:
                    raise e.located(where, chunk[0][1] - 1) from None
                out.extend(cds)
            chunk = []
        else:
            chunk.append((text, line))
    return out


def load_scripts(language: Language, folder: Path | None = None, names: Sequence[str] | None = None,
                 named_by: str | None = None) -> dict[str, Script]:
    """Scripts by name: every one of a folder in file-name order, or those ``names`` (a
    scene's choice, in its order; ``named_by`` is the file that names them, for the error
    when one does not fit the language's words); `next` must name one of them."""
    folder = folder or data_path("scripts_cd")
    paths = sorted(folder.glob("*.cd")) if names is None else [folder / f"{n}.cd" for n in names]
    scripts: dict[str, Script] = {}
    for path in paths:
        try:
            script = load_script(path, language)
        except VirbotError as e:
            if named_by is None:
                raise
            raise VirbotError(f"names script {path.stem!r}, whose words this scene's vocabulary lacks ({e}): "
                              "name only the scripts that fit its words", named_by) from None
        scripts[script.name] = script
    for s in scripts.values():
        if s.next and s.next not in scripts:
            line = next((i for i, t in enumerate(read_text(folder / f"{s.name}.cd").splitlines(), 1)
                         if t.startswith("next:")), None)
            among = "" if names is None else f" among the scripts {named_by or 'the scene'} names"
            raise VirbotError(f"next script {s.next!r} does not exist{among}", s.source, line)
    return scripts


# ------------------------------------------------------------------------------ tracking

@dataclass(frozen=True)
class StepState:
    status: str = "pending"
    """pending, observed or inferred."""
    t: float | None = None
    cd: CD | None = None
    """The step as it happened (observed) or as the script says it must have (inferred)."""


@dataclass(frozen=True)
class Instance:
    """A script being lived through by one actor."""

    script: Script
    actor: str
    bindings: Bindings
    steps: Mapping[str, StepState]
    started: float
    last: str | None = None
    """The step that happened most recently."""
    ended: bool = False
    origin: Mapping[str, str] = field(default_factory=dict)
    """Variable -> the step that bound it: a repeated step may bind its own anew (the milk
    first, then the bread)."""

    def state(self, step: str) -> StepState:
        return self.steps.get(step, StepState())

    @property
    def last_seen(self) -> float:
        """When a step of it last happened (its start, before any did)."""
        return max((s.t for s in self.steps.values() if s.t is not None and s.status == "observed"),
                   default=self.started)


@dataclass(frozen=True)
class _Evidence:
    weight: float = 0.0
    bindings: Mapping[str, Filler] = field(default_factory=dict)
    steps: tuple[tuple[Step, CD, float], ...] = ()


@dataclass
class ScriptTracker:
    """Follows every actor's script through a stream of CDs."""

    scripts: Mapping[str, Script]
    language: Language
    active: dict[str, Instance] = field(default_factory=dict)
    finished: list[Instance] = field(default_factory=list)
    """Scripts that ended, oldest first: questions about them are still answered."""
    due: dict[tuple[str, str], CD] = field(default_factory=dict)
    """(actor, robot step) -> its goal, waiting for :meth:`goals` unless a command covers it."""
    evidence: dict[tuple[str, str], _Evidence] = field(default_factory=dict)
    """(actor, script) -> the trigger steps seen of a script not active yet, and their weight."""
    watched: frozenset[str] = frozenset()
    """People perception tracks (the VR user): where they went was seen, never inferred."""
    world: WorldState | None = None
    """The world as the interface knows it, when it observes: no inference contradicts it."""

    def __post_init__(self) -> None:
        # Trigger steps by primitive: an observation only tries the steps it could match.
        self._triggers: dict[str, list[tuple[int, int, Script, Step]]] = {}
        for n, script in enumerate(self.scripts.values()):
            for i, step in enumerate(script.steps):
                if "trigger" in step.flags:
                    for prim in dict.fromkeys(cd.primitive for cd in step.cds):
                        self._triggers.setdefault(prim, []).append((n, i, script, step))

    # -- matching
    def _fits(self, script: Script, step: Step, cd: CD, bindings: Bindings) -> dict[str, Filler] | None:
        """Bindings under which ``cd`` (its quotes canonical already) is ``step``, or None."""
        for pattern in step.cds:
            if pattern.primitive != cd.primitive:
                continue
            b = match(pattern, cd, bindings)
            if b is not None and all(self._typed(script, var, val) for var, val in b.items()
                                     if bindings.get(var) != val):
                return b
        return None

    def _typed(self, script: Script, var: str, value: object) -> bool:
        cats = script.types.get(var)
        if not cats:
            return True
        return isinstance(value, str) and any(self.language.vocabulary.in_category(value, c) for c in cats)

    def _actor_of(self, cd: CD) -> str:
        actor = cd.get("ACTOR")
        return actor if isinstance(actor, str) else NIL

    # -- the stream
    def expire(self, t: float) -> list[Event]:
        """Set aside the scripts gone stale by ``t`` (:data:`STALE_S` without a step seen)."""
        events = []
        for actor, inst in sorted(self.active.items()):
            if not inst.ended and t - inst.last_seen > STALE_S:
                events += self._set_aside(actor, t, f"none of its steps seen for {STALE_S / 60:g} minutes")
        return events

    def _set_aside(self, actor: str, t: float, why: str) -> list[Event]:
        inst = self.active.pop(actor)
        for key in [k for k in self.due if k[0] == actor and any(s.name == k[1] for s in inst.script.steps)]:
            del self.due[key]
        return [Event(t, "script", None, f"{inst.script.name} set aside for {actor}: {why}",
                      {"script": inst.script.name, "actor": actor, "status": "set aside"})]

    def observe(self, cd: CD, t: float) -> list[Event]:
        """Feed one observed or spoken CD; returns the script events it causes."""
        actor = self._actor_of(cd)
        canon = canonical_quotes(cd, self.language)
        if actor == "robot":
            events = []
            for who in sorted(self.active):
                events += self._advance(who, cd, canon, t, robot_only=True)
            return events
        inst = self.active.get(actor)
        if inst is not None and not inst.ended:
            events = self._advance(actor, cd, canon, t)
            if events:
                return events
        fits: list[tuple[float, int, int, Script, Step, dict[str, Filler]]] = []
        for n, i, script, step in self._triggers.get(cd.primitive, ()):
            if inst is not None and script.name == inst.script.name and not inst.ended:
                continue
            b = self._fits(script, step, canon, {})
            if b is not None and self._says_enough(script, step, b) and all(f[3] is not script for f in fits):
                fits.append((1.0, n, i, script, step, b))
        for n, script in enumerate(self.scripts.values()):  # a later step of a script already in view
            seen = self.evidence.get((actor, script.name))
            if seen is None or any(f[3] is script for f in fits):
                continue
            for i, step in enumerate(script.steps):
                b = None if "robot" in step.flags else self._fits(script, step, canon, seen.bindings)
                if b is not None:
                    fits.append((FITTING, n, i, script, step, b))
                    break
        if not fits:
            return []
        share = (PASSING if self._passing(cd) else 1.0) / len(fits)
        events, ranked = [], []
        for base, n, _, script, step, b in fits:
            seen = self.evidence.get((actor, script.name), _Evidence())
            if any(seen.bindings.get(k, v) != v for k, v in b.items()):
                seen = _Evidence()  # another thing, another round: the earlier signs were of something else
            seen = _Evidence(seen.weight + base * share, {**seen.bindings, **b}, (*seen.steps, (step, cd, t)))
            self.evidence[(actor, script.name)] = seen
            ranked.append((-seen.weight, n, script, seen))
            events.append(Event(t, "script", cd, f"{script.name}/{step.name} seen: evidence {seen.weight:g} of "
                                f"{ACTIVATE:g}", {"script": script.name, "step": step.name, "status": "evidence",
                                                  "weight": seen.weight}))
        _, _, script, seen = min(ranked, key=lambda r: r[:2])
        if seen.weight + 1e-9 < ACTIVATE:
            return events
        self.evidence = {k: v for k, v in self.evidence.items() if k[0] != actor}
        events = self._activate(script, actor, dict(seen.bindings), t, None, None)
        for earlier, what, _ in seen.steps:
            events += self._mark(actor, earlier, what, self.active[actor].bindings, t)
        return events

    def _unseen_walk(self, actor: str, inferred: CD) -> bool:
        """A walk a script would infer of a tracked person, who is not where it ends: their
        walks are seen, so one nobody saw did not happen (she never sat on the sofa)."""
        to = inferred.get("TO")
        if actor not in self.watched or inferred.primitive != "PTRANS" or inferred.get("OBJECT") != actor:
            return False
        here = self.world.at.get(actor) if self.world is not None else None
        return not (isinstance(to, str) and here is not None and self.world is not None
                    and (here == to or self.world.room(here) == to))

    def _says_enough(self, script: Script, step: Step, bindings: Bindings) -> bool:
        """Whether an act fitting a trigger step says what the step is about: every typed
        variable of the step bound ("bring me that" names no reading matter yet)."""
        wanted = {v for pattern in step.cds for v in variables(pattern) if v in script.types}
        return any(v in bindings and bindings[v] != NIL for v in wanted) or not wanted

    def _passing(self, cd: CD) -> bool:
        """Someone only going into a room."""
        to = cd.get("TO")
        return cd.primitive == "PTRANS" and cd.get("ACTOR") == cd.get("OBJECT") and isinstance(to, str) \
            and self.language.vocabulary.kind(to) == Kind.ROOM

    def _activate(self, script: Script, actor: str, bindings: dict, t: float, cd: CD | None,
                  step: Step | None) -> list[Event]:
        bindings = {**bindings, script.actor: actor}
        old = self.active.get(actor)
        # What the actor does now fits another script better: the one they were in is over.
        events = self._set_aside(actor, t, f"{script.name} began") if old is not None and not old.ended else []
        inst = Instance(script, actor, MappingProxyType(bindings), MappingProxyType({}), t)
        self.active[actor] = inst
        shown = ", ".join(f"{k} = {v}" for k, v in sorted(bindings.items()))
        events.append(Event(t, "script", None, f"{script.name} activated for {actor} ({shown})",
                            {"script": script.name, "actor": actor, "bindings": _json(bindings)}))
        if step is not None and cd is not None:
            events += self._mark(actor, step, cd, bindings, t)
        return events

    def _advance(self, actor: str, cd: CD, canon: CD, t: float, robot_only: bool = False) -> list[Event]:
        inst = self.active[actor]
        if inst.ended:
            return []
        fits = []
        for i, step in enumerate(inst.script.steps):
            if robot_only != ("robot" in step.flags):
                continue
            seen = inst.state(step.name).status == "observed"
            if seen and "repeat" not in step.flags:
                continue
            own = {k: v for k, v in inst.bindings.items()
                   if not (seen and inst.origin.get(k) in (step.name, *_followers(inst.script, step)))}
            b = self._fits(inst.script, step, canon, own)
            if b is not None:
                fits.append((_news(b, own), seen, i, step, {**inst.bindings, **b}))
        if not fits:
            return []
        # The most specific step wins: the one that needs the fewest new bindings to fit
        # ("the food goes to the dining table" is food-ready, not one more take-food).
        _, _, _, step, b = min(fits, key=lambda f: f[:3])
        return self._mark(actor, step, cd, b, t)

    def _mark(self, actor: str, step: Step, cd: CD, bindings: Bindings, t: float) -> list[Event]:
        inst = self.active[actor]
        script = inst.script
        new = {k: v for k, v in bindings.items() if inst.bindings.get(k) != v}
        steps = dict(inst.steps)
        steps[step.name] = StepState("observed", t, cd)
        events = [Event(t, "script", cd, f"{script.name}/{step.name} observed"
                        + (f" ({', '.join(f'{k} = {v}' for k, v in sorted(new.items()))})" if new else ""),
                        {"script": script.name, "step": step.name, "status": "observed",
                         "bindings": _json(new)})]
        index = script.steps.index(step)
        # Steps come in any order, so only a step the script requires implies the required
        # steps before it (taking the milk means the fridge was opened); the end implies all.
        required_before = [] if "optional" in step.flags else script.steps[:index]
        later = script.steps if "ends" in step.flags else required_before
        for s in later:
            if "optional" in s.flags or "robot" in s.flags or steps.get(s.name, StepState()).status != "pending":
                continue
            inferred = _instantiate(s.cds[0], bindings)
            if self._unseen_walk(actor, inferred):
                continue
            steps[s.name] = StepState("inferred", t, inferred)
            events.append(Event(t, "script", inferred, f"{script.name}/{s.name} inferred",
                                {"script": script.name, "step": s.name, "status": "inferred"}))
        origin = {**inst.origin, **{k: step.name for k in new}}
        inst = replace(inst, bindings=MappingProxyType(dict(bindings)), steps=MappingProxyType(steps),
                       last=step.name, ended="ends" in step.flags, origin=MappingProxyType(origin))
        self.active[actor] = inst
        self.due.pop((actor, step.name), None)
        if "robot" not in step.flags and index + 1 < len(script.steps):
            following = script.steps[index + 1]
            goal = _instantiate(following.cds[0], bindings)
            # A step nobody has filled yet ("bring me that" before its gesture) is no goal.
            if "robot" in following.flags and all(goal.get(slot) != NIL for slot in ("OBJECT", "TO")):
                self.due[(actor, following.name)] = goal
        if inst.ended:
            events.append(Event(t, "script", None, f"{script.name} ended",
                                {"script": script.name, "actor": actor}))
            self.finished.append(inst)
            if script.next:
                carried = {k: v for k, v in bindings.items() if k == script.actor}
                events += self._activate(self.scripts[script.next], actor, carried, t, None, None)
        return events

    def goals(self, t: float) -> list[Event]:
        """The robot steps that came due and that no command has asked for: goal CDs for the
        planner. Call it once everything of a moment (an utterance, a frame) is observed."""
        events = []
        for (actor, name), goal in sorted(self.due.items(), key=lambda kv: kv[0]):
            script = next((i.script for i in [self.active.get(actor), *self.finished]
                           if i is not None and any(s.name == name for s in i.script.steps)), None)
            label = f"{script.name}/{name}" if script else name
            events.append(Event(t, "script", goal, f"{label} due: goal for the planner",
                                {"step": name, "actor": actor, "goal": True}))
        self.due.clear()
        return events

    # -- context for speech
    def context(self, speaker: str) -> Script | None:
        inst = self.active.get(speaker)
        if inst is None and len(self.active) == 1:
            inst = next(iter(self.active.values()))
        return inst.script if inst else None

    def accept(self, script: Script | None, world: WorldState | None = None, speaker: str | None = None) -> _Context:
        """What makes sense now: in ``script``, in the ``world`` as it is, said by ``speaker``."""
        return _Context(script, self.language, world, speaker)

    # -- questions
    def answer(self, question: CD, world: WorldState | None = None) -> Answer:
        """A question answered from the scripts and ``world`` alone (no memory of the stream)."""
        return answer(question, self, world)


@dataclass(frozen=True)
class _Context:
    """Says whether a reading makes sense in a script: the objects it names must be of the
    categories the script makes likely (food and kitchen tools while making breakfast).

    Every slot counts, not only OBJECT and VALUE: a portable object can also be where
    something goes or comes from ("put the eggs in the pen" names the pen, not breakfast,
    and must lose to "put the eggs in the pan"), and acts nested in a CD are looked into.
    Only things a hand carries (:attr:`Kind.OBJECT`) are judged: rooms, furniture (a movable
    chair too: it is where things go, not what a script's work uses) and people never are."""

    script: Script | None
    language: Language
    world: WorldState | None = None
    """When known, what a reading names must be there: whoever it hands something to or goes
    with is in the house, the things it names are somewhere in it (seen there, or owned and
    not seen yet: the robot searches for those)."""
    speaker: str | None = None
    """When known, a command to bring something to the speaker, or to go to them, that names
    them is something else misheard: people say "me", not their own name ("give the mom the
    coffee", said by the mother)."""

    def __call__(self, reading: Reading) -> str | Refusal | Unlikely:
        return self._not_there(reading) or self._self_named(reading) or self._out_of_script(reading)

    def _out_of_script(self, reading: Reading) -> Unlikely | str:
        if self.script is None or not self.script.likely:
            return ""
        for cd in reading.cds:
            thing = self._unlikely(cd, self.script.likely)
            if thing:
                likely = " or ".join(sorted(self.script.likely))
                return Unlikely(f"{thing} is not {likely}: unlikely while {self.script.title}")
        return ""

    def _not_there(self, reading: Reading) -> str | Refusal:
        if self.world is None:
            return ""
        vocabulary = self.language.vocabulary
        for cd in reading.cds:
            for _, v in cd.slots:
                if not isinstance(v, str) or v in (NIL, "?"):
                    continue
                kind = vocabulary.kind(v)
                spoken = vocabulary[v].spoken if kind is not None else v
                if kind == Kind.PERSON and v not in self.world.agents:
                    return Refusal(f"the {v} is not in the house", f"Sorry, {spoken} is not in the house.")
                if kind == Kind.OBJECT and not self.world.exists(v):
                    members = [e.name for e in vocabulary.of_kind(Kind.OBJECT) if vocabulary.in_category(e.name, v)]
                    if any(self.world.exists(m) for m in members):
                        continue  # "bring me a tool": a class, and some tool is here
                    some = "are no" if members else "is no"  # "there are no tools", "there is no pizza"
                    return Refusal(f"there {some} {v} in the house",
                                   f"Sorry, there {some} {spoken.removeprefix('the ')} in the house.")
        return ""

    def _self_named(self, reading: Reading) -> str:
        if self.speaker is None or all(cd.get("TO") != self.speaker for cd in reading.cds):
            return ""
        if not any(t.kind == "entity" and t.value == self.speaker
                   for t in self.language.tokens(normalise(reading.hypothesis))):
            return ""
        return f"the {self.speaker} is speaking, and would say me"

    def _unlikely(self, cd: CD, likely: frozenset[str]) -> str | None:
        """The first object of ``cd`` (in slot order, nested CDs included) of none of the
        ``likely`` categories."""
        vocabulary = self.language.vocabulary
        for _, thing in cd.slots:
            if isinstance(thing, CD):
                found = self._unlikely(thing, likely)
                if found:
                    return found
            elif isinstance(thing, str) and vocabulary.kind(thing) == Kind.OBJECT:
                if not any(vocabulary.in_category(thing, c) for c in likely):
                    return thing
        return None


def context_for(script_name: str, language: Language, folder: Path | None = None,
                scripts: Mapping[str, Script] | None = None) -> _Context:
    """The context of a named script (``virbot understand --context making-breakfast``):
    one of ``scripts`` (a scene's) when given, else of the folder's."""
    scripts = load_scripts(language, folder) if scripts is None else scripts
    if script_name not in scripts:
        known = ", ".join(scripts) if scripts else "none: the scene names no scripts"
        raise VirbotError(f"unknown script {script_name!r} (scripts: {known})")
    return _Context(scripts[script_name], language)


def _instantiate(cd: CD, bindings: Bindings) -> CD:
    """The step with its bound variables filled, and NIL for what nobody saw."""
    done = substitute(cd, bindings)
    return substitute(done, {v: NIL for v in variables(done)})


def _followers(script: Script, step: Step) -> tuple[str, ...]:
    """The robot steps that answer ``step`` (they share its variables)."""
    i = script.steps.index(step) + 1
    out = []
    while i < len(script.steps) and "robot" in script.steps[i].flags:
        out.append(script.steps[i].name)
        i += 1
    return tuple(out)


def _news(b: Mapping[str, object], old: Mapping[str, object]) -> int:
    return sum(1 for k, v in b.items() if old.get(k) != v)


def _json(bindings: Mapping[str, object]) -> dict[str, str]:
    return {k: str(v) for k, v in sorted(bindings.items())}


# ------------------------------------------------------------------------------ answers
