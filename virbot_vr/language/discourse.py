"""What people do around the words of a command, undone before its clauses are read.

Speakers correct themselves ("the kitchen, no, the office"; "the apple, not the banana"),
say who someone is in passing ("tell Ana, the lady by the microwave, that..."), ask by
naming the choices ("is she sitting or standing?") and name a class by its use
("something to drink"). Each pass below rewrites the token stream into the command that was
meant, so the reader's frames never see the slip. Commas are gone by now (recognisers give
none), so each pass keys on words alone, and only where both sides are of one sort.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

from ..core.cd import CD
from ..core.vocabulary import PLACE_KINDS, Kind, Vocabulary
from .descriptions import COPULAS
from .lexicon import Lexicon
from .tokens import Token

_SKIPPED = frozenset({"ignore", "goal", "source", "transparent", "with", "for"})
"""Between a correction word and the correction: "or rather on the shelf"."""
_CORRECTABLE = frozenset({"gesture", "pose", "compare", "info", "talk", "garment", "colour"})
"""Words of these lists correct one another ("waving, no, raising their left arm")."""
_USES = {"drink": ("drinks", "drink", "beverages"), "eat": ("food", "snacks", "fruits")}
""""something to drink": the first of these classes the arena has."""
_SEGMENT = re.compile(r"[^,;:.!?]+[,;:.!?]*")
_SUBJECTS = frozenset({"i", "i'm", "im", "mi", "he", "she", "they", "we", "it", "it's", "he's", "she's", "they're",
                       "we're", "you're", "is", "are", "was", "were", "am"})
"""Words that make a stretch of words a statement of its own: a subject or a copula."""
_OPENERS = frozenset({"i", "i'm", "im", "i've", "i'd", "we", "we've", "we're", "my", "our", "he", "she", "they",
                      "he's", "she's", "they're", "they've", "it's", "there's", "honestly", "poor", "bless"})
"""First words of a story told around a command ("My grandma is visiting and she gets shy,
so ..."): a stretch that opens so, holds a word nobody here knows and names nothing is the
story, whatever verbs are in it."""
_CAN = frozenset({"can", "could", "will", "may", "might", "won't", "doesn't", "don't"})
_IN_REMARKS = frozenset({"unknown", "ignore", "negation", "speaker", "robot", "thing_deictic", "person_deictic",
                         "sentence", "goal", "source", "transparent", "with", "for", "correction", "yes_no"})
"""What a remark may hold: nothing named, no verb, no clause of a command."""
_NAMING = frozenset({"entity", "described", "info", "compare", "talk", "any_object", "gesture", "pose", "colour",
                     "garment"})
"""What a story around a command does not hold: a name, a question's words, what someone
is doing or wearing."""
_RELATIVE_WORDS = frozenset({"that", "which", "who"})
_SLIPS = frozenset({"correction", "hesitation", "negation", "pose", "gesture"})
_PREPOSITIONS = frozenset({"goal", "source", "with", "for", "transparent"})
_RESTARTING = frozenset({"ignore", "correction", "hesitation"})
"""Between a phrase broken off and the same phrase said again: "to the, no, I mean, to the"."""
_THING_WORDS = frozenset({"object", "item", "thing"})


def undo_slips(toks: list[Token], ws: Sequence[str], vocabulary: Vocabulary) -> list[Token]:
    """``toks`` as meant, before people are described: corrections made, choices asked.
    Each pass runs only where its words are (most commands have none: the reader stays fast).
    ``toks`` is the reader's own list: a pass makes a new one, none copies it."""
    out = toks
    if "so" in ws:
        out = _purposes(out, ws)
    kinds = [t.kind for t in out]
    present = set(kinds)
    if not present & _SLIPS:
        return out
    if present & {"correction", "hesitation", "negation"}:
        out = _corrections(out, vocabulary)
    if ("pose" in present and kinds.count("pose") > 1) or ("gesture" in present and kinds.count("gesture") > 1):
        out = _choices(out, ws)
    return out


def revise(toks: list[Token], ws: Sequence[str], said: frozenset[str], vocabulary: Vocabulary) -> list[Token]:
    """Described ``toks`` as meant: appositions joined, relative "that is" dropped, a way's
    start found, uses named (each pass only where its words are: one look at the tokens says
    which). ``said``: the sentence's words, as a set."""
    out = toks
    kinds = [t.kind for t in out]
    if "be" in said and "verb" in kinds:
        out = _passives(out, ws)
        kinds = [t.kind for t in out]
    if "prior" in kinds or "later" in kinds:
        out = _done_first(out, ws, vocabulary)
        kinds = [t.kind for t in out]
    if "sentence" in kinds and "verb" in kinds:
        out = _fragments(out, ws)
        kinds = [t.kind for t in out]
    entities = kinds.count("entity")
    apposition = postposition = False
    if "described" in kinds and entities:
        apposition = any(kinds[k - 1] == "entity" or (kinds[k - 1] == "ignore" and k > 1 and kinds[k - 2] == "entity")
                         for k in [k for k, kind in enumerate(kinds) if kind == "described"] if k)
    verb_first = next((kind for kind in kinds if kind != "ignore" and kind != "robot"), "") == "verb"
    if entities and (not verb_first or "sentence" in kinds or "clause" in kinds):  # postpositions come verb-last
        for k in [k for k, kind in enumerate(kinds) if kind == "goal" or kind == "source"]:
            j = k - 2 if k > 1 and kinds[k - 1] == "ignore" else k - 1
            if j >= 0 and kinds[j] == "entity" and _sort(out[j], vocabulary) == "place":
                postposition = True
                break
    if apposition:
        out = _appositions(out, vocabulary)
    if said & _RELATIVE_WORDS and any(
            kinds[k - 1] == "entity" for k, kind in enumerate(kinds)
            if k and (kind == "thing_deictic" or kind == "verb") and ws[out[k].start] in _RELATIVE_WORDS):
        out = _relatives(out, ws, vocabulary)
    if said & _THING_WORDS:  # "acquire the object dishwasher tab": the dishwasher tab
        out = [t for k, t in enumerate(out) if not (t.kind == "thing_deictic" and ws[t.start] in _THING_WORDS
                                                    and k + 1 < len(out) and _sort(out[k + 1], vocabulary) == "object")]
    if "something" in said or "anything" in said:
        out = _uses(out, ws, vocabulary)
    if entities > 1 and "of" in said:
        out = _of_places(out, ws, vocabulary)
    if postposition:
        out = _postpositions(out, vocabulary)
    if entities > 1 and "to" in said and "from" not in said:  # a way said with its start needs none found
        tos = [k for k, t in enumerate(out) if t.kind == "goal" and t.value == "to"]
        if tos:
            out = _spans(out, tos, vocabulary)
    return out


_MODALS = frozenset({"has", "have", "had", "needs", "need", "must", "should", "is", "are", "was", "were", "to", "be",
                     "been", "will", "would", "can", "could", "shall", "got", "gets", "get"})
"""The words of a passive's "has to be", "needs to be", "must be", "is to be"."""


def _passives(toks: list[Token], ws: Sequence[str]) -> list[Token]:
    """"Robin needs to be taken to the exit", "the people standing in the bedroom must be
    counted", "Adriana is to be met at the tv stand": the verb, then what it is done to."""
    out = list(toks)
    for v, t in enumerate(toks):
        if t.kind != "verb" or t.start == 0 or ws[t.start - 1] != "be":
            continue
        start = v
        while start > 0 and out[start - 1].kind not in ("clause", "sentence"):
            start -= 1
        frame = v
        while frame > start and all(ws[k] in _MODALS for k in range(out[frame - 1].start, out[frame - 1].end)):
            frame -= 1
        subject = out[start:frame]
        if not subject or any(u.kind == "verb" for u in subject) or frame == v:
            continue
        return [*out[:start], t, *subject, *out[v + 1:]]  # one passive a sentence is plenty
    return out


def _done_first(toks: list[Token], ws: Sequence[str], vocabulary: Vocabulary) -> list[Token]:
    """Goal first, then what comes before: "On the dinner table, once you've picked up the
    bowl from the dishwasher, put it." is the pick-up, then the put on the dinner table (the
    clause after "once you've" is done first; the words before it, with no verb of their own,
    belong to the last verb). After a command, "after you've"/"after" says what comes first:
    "put the lemonade on the sideboard after you've taken it from the table" takes it first
    (its "it" is the lemonade). A sentence opening with "before" says what comes later:
    "Before you go to the garage, greet Mateo" greets him first."""
    out: list[Token] = []
    sentences, stops = _sentences(toks)
    for n, sentence in enumerate(sentences):
        p = next((k for k, t in enumerate(sentence) if t.kind == "prior"), None)
        if p is not None:
            rest = sentence[p + 1:]
            last = max((k for k, t in enumerate(rest) if t.kind == "verb"), default=0)
            if not any(t.kind == "verb" for t in sentence[:p]):
                if last:
                    then = Token("clause", "and", rest[last].start, rest[last].start)
                    sentence = [*rest[:last], then, *rest[last:], *sentence[:p]]
            elif rest and rest[0].kind == "verb" and sum(t.kind == "verb" for t in rest) == 1 and (
                    sentence[p].value != "after" or ws[rest[0].start].endswith("ing")):
                # "after taking it", "after you've taken it", ending the sentence ("and after, say ..." is later)
                then = Token("clause", "and", sentence[p].start, sentence[p].start)
                sentence = [*_named_forward(rest, sentence[:p], vocabulary), then, *sentence[:p]]
        later = next((k for k, t in enumerate(sentence) if t.kind == "later"), None)
        if later is not None and not any(t.kind == "verb" for t in sentence[:later]):
            verbs = [k for k in range(later + 1, len(sentence)) if sentence[k].kind == "verb"]
            # the verb after the "before" clause's own starts what is done first ("before the
            # guests arrive, ..." names no act of the robot's: its verb does not open the clause)
            if len(verbs) > 1 and verbs[0] == later + 1:
                then = Token("clause", "and", sentence[verbs[1]].start, sentence[verbs[1]].start)
                first = _named_forward(sentence[verbs[1]:], sentence[later + 1:verbs[1]], vocabulary)
                sentence = [*sentence[:later], *first, then, *sentence[later + 1:verbs[1]]]
        out += [t for t in sentence if t.kind != "prior" and t.kind != "later"]
        out += stops[n:n + 1]
    return out


def _named_forward(part: list[Token], after: list[Token], vocabulary: Vocabulary) -> list[Token]:
    """``part``, now said first, with its first "it" the thing ``after`` names ("after you've
    taken it": the lemonade of "put the lemonade on the sideboard")."""
    thing = next((t for t in after if t.kind == "entity" and vocabulary.kind(t.value) == Kind.OBJECT), None)
    said = next((k for k, t in enumerate(part) if t.kind == "thing_deictic"), None)
    if thing is None or said is None:
        return part
    return [*part[:said], thing._replace(start=part[said].start, end=part[said].end), *part[said + 1:]]


def _sentences(toks: list[Token]) -> tuple[list[list[Token]], list[Token]]:
    """The sentences of ``toks`` and the sentence tokens between them (one fewer)."""
    sentences: list[list[Token]] = [[]]
    stops: list[Token] = []
    for t in toks:
        if t.kind == "sentence":
            sentences.append([])
            stops.append(t)
        else:
            sentences[-1].append(t)
    return sentences, stops


_FRAGMENT_KINDS = frozenset({"entity", "described", "speaker", "goal", "source", "transparent", "person_deictic",
                             "info", "talk", "compare", "ignore", "any_object"})
"""What a sentence of a telegraphic command holds: names, where, what is asked."""


def _fragments(toks: list[Token], ws: Sequence[str]) -> list[Token]:
    """Telegraphic commands: "Kitchen. Go.", "Lime. Kitchen. Find.", "Follow Valentina.
    Patio to garage.". Sentences of names alone (no verb, no copula) are the roles of the
    verb said in the sentence after them, or, after the last verb, of the one before; a
    sentence that states something ("There are people on the patio.") leaves the command
    as it is."""
    sentences, stops = _sentences(toks)
    ends = [t.start for t in stops] + [len(ws)]  # where each ends in ``ws`` (a description may take its words)
    verbs = [any(t.kind == "verb" for t in s) for s in sentences]
    for s, has_verb, end in zip(sentences, verbs, ends):
        if not has_verb and not (s and all(t.kind in _FRAGMENT_KINDS for t in s)
                                 and not COPULAS.intersection(ws[s[0].start:end])):
            return toks
    if all(verbs) or all(t.kind == "ignore" for s, has_verb in zip(sentences, verbs) if not has_verb for t in s):
        return toks  # ("Thanks. Go to the kitchen.": no names to give)
    merged: list[list[Token]] = []
    pending: list[Token] = []
    for s, has_verb in zip(sentences, verbs):
        if has_verb:
            merged.append(s + pending)
            pending = []
        else:
            pending += s
    merged[-1] += pending
    out: list[Token] = []
    for s in merged:
        if out:
            out.append(Token("sentence", "", s[0].start, s[0].start))
        out += s
    return out


def _purposes(toks: list[Token], ws: Sequence[str]) -> list[Token]:
    """"escort Susan to the exit so that she can leave": why, not what to do ("so that you
    can fetch it" is a clause of its own, in the lexicon's clause words)."""
    out: list[Token] = []
    dropping = False
    for t in toks:
        if t.kind in ("sentence", "clause"):
            dropping = False
        elif ws[t.start] == "so" and (
                (ws[t.start + 1:t.start + 2] == ["that"] and ws[t.start + 2:t.start + 3] != ["you"])
                or (ws[t.start + 1:t.start + 2] != ["you"] and ws[t.start + 2:t.start + 3] != [] and
                    ws[t.start + 1] in _SUBJECTS and ws[t.start + 2] in _CAN)):  # "so he can stretch his legs"
            dropping = True
        if not dropping:
            out.append(t)
    return out


def _sort(t: Token, vocabulary: Vocabulary) -> str:
    """What ``t`` names, coarsely: a place, a person, an object, or the list its word is of
    (a gesture, a pose, what is compared or asked); "" for anything else."""
    if t.kind in _CORRECTABLE:
        return t.kind
    if t.kind != "entity":
        return ""
    kind = vocabulary.kind(t.value)
    if kind in PLACE_KINDS:
        return "place"
    if kind == Kind.PERSON:
        return "person"
    return "object" if kind == Kind.OBJECT else ""


def _corrections(toks: list[Token], vocabulary: Vocabulary) -> list[Token]:
    """"go to the kitchen, no, the office": the office. A correction word ("no", "I mean",
    "or rather") followed by a thing replaces the last thing of that sort said before it; so
    does "not" with the thing it denies after another ("the apple, not the banana": the
    apple). A hesitation ("the biggest, uh, the thinnest") corrects only the word right
    before it with the word right after. A correction word with nothing to correct is a filler."""
    out: list[Token] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        contrast = t.kind == "negation" and t.value == "not"
        if t.kind not in ("correction", "hesitation") and not contrast:
            out.append(t)
            i += 1
            continue
        near = t.kind == "hesitation"
        said_last = next((k for k in range(len(out) - 1, -1, -1) if out[k].kind != "ignore"), None)
        k = i + 1
        while k < len(toks) and toks[k].kind in _RESTARTING:
            k += 1
        if not contrast and said_last is not None and k < len(toks) and (
                (out[said_last].kind in _PREPOSITIONS and toks[k].kind in _PREPOSITIONS)
                or out[said_last][:2] == toks[k][:2]):
            # a phrase broken off and said again: "to the, I mean, to the hallway", "the person,
            # um, the person standing": the broken one is dropped, nothing else is corrected
            del out[said_last:]
            i = k
            continue
        j = i + 1
        while j < len(toks) and (toks[j].kind == "ignore" or (not near and toks[j].kind in _SKIPPED)):
            j += 1
        sort = _sort(toks[j], vocabulary) if j < len(toks) else ""
        if not contrast and j < len(toks) and toks[j].kind == "verb" and said_last is not None \
                and out[said_last].kind == "sentence":
            # "Go to the bedroom. Actually, no, go to the office.": the sentence said again instead
            start = next((k + 1 for k in range(said_last - 1, -1, -1) if out[k].kind == "sentence"), 0)
            if next((u.value for u in out[start:said_last] if u.kind == "verb"), None) == toks[j].value:
                del out[start:said_last + 1]
                i = j
                continue
        before: Sequence[int] = range(len(out) - 1, -1, -1)
        if near:  # only the word said last
            before = [k for k in before if out[k].kind != "ignore"][:1]
        earlier = next((k for k in before if sort and _sort(out[k], vocabulary) == sort), None)
        if earlier is None and sort and not contrast and said_last is not None and out[said_last].kind == "unknown":
            earlier = said_last  # "go to the kitchen, no, the patio", with no kitchen here: the patio
        between = out[earlier + 1:] if earlier is not None else []
        cut = next((k for k, u in enumerate(between) if u.kind == "sentence"), len(between))
        if earlier is None or any(u.kind == "verb" for u in between) \
                or not all(u.kind in ("sentence", "ignore") for u in between[cut:]):
            # (a correction may open the next sentence: "... on the TV table. No wait, on the cabinet.")
            out.append(t if contrast else t._replace(kind="ignore"))  # "not" stays a negation
            i += 1
            continue
        if contrast:  # "the apple, not the banana (but the pear)": the banana is dropped
            i = j + 1
            if i < len(toks) and toks[i].value == "but":
                out.pop(earlier)
                i += 1
            continue
        out.pop(earlier)
        out[earlier:] = [u for u in out[earlier:] if u.kind != "sentence"]  # the correction goes on the sentence
        i += 1
    return out


def _appositions(toks: list[Token], vocabulary: Vocabulary) -> list[Token]:
    """"Ana, the lady by the microwave": one person, named and described."""
    out: list[Token] = []
    for t in toks:
        named = len(out) - 1
        while named >= 0 and out[named].kind == "ignore":
            named -= 1
        if t.kind == "described" and t.cd is not None and t.cd.get("NAME") == "NIL" and named >= 0 \
                and out[named].kind == "entity" and vocabulary.kind(out[named].value) == Kind.PERSON:
            base = out[named]
            cd = CD("PERSON", (("NAME", base.value), *t.cd.slots))
            out[named:] = [Token("described", "person", base.start, t.end, cd)]
            continue
        out.append(t)
    return out


def _choices(toks: Sequence[Token], ws: Sequence[str]) -> list[Token]:
    """"sitting or standing": asks which pose; "waving or pointing": which gesture. Two or
    more words of one such list in a row, or joined by "or", are the question of that list (before people
    are described, so no description takes the first choice as said of them)."""
    out: list[Token] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        j, n = i + 1, 1
        while t.kind in ("pose", "gesture") and j < len(toks):  # "sitting, standing or lying"
            k = j + 1 if ws[toks[j].start] == "or" else j
            if k >= len(toks) or toks[k].kind != t.kind:
                break
            j, n = k + 1, n + 1
        if n > 1:
            out.append(Token("info", t.kind, t.start, toks[j - 1].end))
            i = j
            continue
        out.append(t)
        i += 1
    return out


def _relatives(toks: list[Token], ws: Sequence[str], vocabulary: Vocabulary) -> list[Token]:
    """"the apple that is on the coffee table": the apple on the coffee table ("that" is no
    second thing; nor is "who" in "the milk who is on the cabinet", French "qui")."""
    out: list[Token] = []
    for i, t in enumerate(toks):
        if t.kind in ("thing_deictic", "verb") and ws[t.start] in _RELATIVE_WORDS and out \
                and _sort(out[-1], vocabulary) == "object" \
                and (ws[t.end - 1] in COPULAS or (i + 1 < len(toks) and ws[toks[i + 1].start] in COPULAS)):
            continue  # "who is" may be one phrase
        out.append(t)
    return out


def _postpositions(toks: list[Token], vocabulary: Vocabulary) -> list[Token]:
    """"Garage to please go", "Study in, Emiliano meet", "the lounge chair from the exit to
    guide" (Korean, Japanese, Turkish order): a preposition after a place, with no place
    after it, belongs before the place ("from" always: "refrigerator from milk bring"); with
    a thing after it, the thing is there ("kitchen counter on sausages": the sausages from it).
    Read from the end, so that "A from B to" becomes "from A to B"."""
    out = list(toks)
    for k in range(len(out) - 1, 0, -1):
        t = out[k]
        if t.kind not in ("goal", "source"):
            continue
        prev = next((j for j in range(k - 1, -1, -1) if out[j].kind != "ignore"), None)
        nxt = next((u for u in out[k + 1:] if u.kind != "ignore"), None)
        if prev is None or _sort(out[prev], vocabulary) != "place" or (prev and out[prev - 1].kind in _SKIPPED):
            continue
        after = _sort(nxt, vocabulary) if nxt is not None else ""
        if after not in ("place", "object") or (t.kind == "source" and after == "object"):
            out[prev], out[k] = out[k], out[prev]
        elif nxt is not None and after == "object" and t.kind == "goal":  # "kitchen counter on sausages": on it
            j = out.index(nxt, k + 1)
            out[prev], out[k], out[j] = nxt, t._replace(kind="source"), out[prev]
    return out


def _spans(toks: list[Token], tos: list[int], vocabulary: Vocabulary) -> list[Token]:
    """"follow Kevin, entrance to office": from the entrance. A place said right after the
    person or thing moved (or first), then "to" another place, is where the way starts
    ("move the chair to the kitchen" moves the chair)."""
    starts: list[int] = []
    for k in tos:
        said = [i for i in range(max(k - 4, 0), k) if toks[i].kind != "ignore"][-2:]
        after = [u for u in toks[k + 1:k + 3] if u.kind != "ignore"]
        if not (said and after and _sort(toks[said[-1]], vocabulary) == _sort(after[0], vocabulary) == "place"):
            continue
        first = toks[said[0]]
        if len(said) == 1 or first.kind == "sentence" or _sort(first, vocabulary) in ("person", "object"):
            starts.append(said[-1])
    if not starts:
        return toks
    out: list[Token] = []
    for i, t in enumerate(toks):
        if i in starts:
            out.append(Token("source", "from", t.start, t.start))
        out.append(t)
    return out


def _of_places(toks: list[Token], ws: Sequence[str], vocabulary: Vocabulary) -> list[Token]:
    """"take the mug of the dining table": from it (Spanish "de", French "de"). "of" between a
    thing and a place says where the thing is."""
    out: list[Token] = []
    for i, t in enumerate(toks):
        if t.kind == "ignore" and ws[t.start] == "of" and out and _sort(out[-1], vocabulary) == "object":
            after = next((u for u in toks[i + 1:] if u.kind != "ignore"), None)
            if after is not None and _sort(after, vocabulary) == "place":
                t = Token("source", "from", t.start, t.end)
        out.append(t)
    return out


def _uses(toks: list[Token], ws: Sequence[str], vocabulary: Vocabulary) -> list[Token]:
    """"something to drink", "anything to eat": the arena's class for that use."""
    out: list[Token] = []
    i = 0
    while i < len(toks):
        t = toks[i]
        said = " ".join(ws[t.start:t.end])
        rest = toks[i + 1:i + 3]
        if said in ("something", "anything") and len(rest) == 2 and ws[rest[0].start] == "to":
            use = ws[rest[1].start]
            cls = next((c for c in _USES.get(use, ()) if vocabulary.kind(c) == Kind.OBJECT), None)
            if cls is not None:
                out.append(Token("entity", cls, t.start, rest[1].end))
                i += 3
                continue
        out.append(t)
        i += 1
    return out


def without_remarks(text: str, tokens: Callable[[str], Sequence[Token]], lexicon: Lexicon) -> str | None:
    """``text`` without the remarks in it that hold words nobody here knows, or None if it
    has none. A remark is a stretch between punctuation that states something of its own
    (a subject or a copula) and names nothing and asks nothing: "escort me to the exit,
    please, my legs are not what they were" is the escort. "Bring me the apple and the
    pizza" keeps the pizza (no statement of its own): the robot says it does not know it. What
    follows tell or say is kept: it may be the message ("tell Renata, ..., that lunch is ready")."""
    kept: list[str] = []
    dropped = telling = False
    after_name = False  # the stretch before ended with a name: "the pancake mix, the box with the blue label,"
    segments = _SEGMENT.findall(text)
    # "The dog has been barking since dawn and I've got a headache, so could you fetch me ...": what
    # comes before "so" is why
    so = next((k for k, segment in enumerate(segments) if segment.lower().split()[:1] == ["so"] and k), 0)
    for n, segment in enumerate(segments):
        toks = tokens(segment)
        said = [w.strip(",;:.!?") for w in segment.lower().split()]
        if not said:
            kept.append(segment)
            continue
        unknown = any(t.kind == "unknown" for t in toks)
        remark = unknown and not telling and (
            (all(t.kind in _IN_REMARKS for t in toks) and any(w in _SUBJECTS for w in said))
            # a story opening so, or any before ", so ...": "My grandma is visiting, so ..."
            or ((said[0] in _OPENERS or n < so) and not any(t.kind in _NAMING for t in toks))
            # a whole sentence of story, with no verb: "We just finished dinner and the table is a mess."
            # (but "It's on the coffee table." says where a thing is)
            or (said[0] in _OPENERS and segment.rstrip()[-1:] in ".!?" and bool(_SUBJECTS.intersection(said))
                and not any(t.kind in ("verb", "goal", "source", "transparent", "described") for t in toks)
                and any(t.kind == "unknown" and t.value not in _SUBJECTS and t.value not in _OPENERS for t in toks)))
        # said of a thing in passing: "the pancake mix, the box with the blue label, from ..."
        remark = remark or (unknown and after_name and said[0] in lexicon.determiners
                            and all(t.kind in _IN_REMARKS or t.kind in ("garment", "colour") for t in toks))
        named = [t for t in toks if t.kind != "ignore"]
        after_name = bool(named) and named[-1].kind == "entity" and segment.rstrip()[-1:] == ","
        telling = telling or (any(t.kind == "verb" and lexicon.verbs[t.value].message for t in toks)
                              and not any(t.kind in ("talk", "info", "compare") for t in toks))  # asked, not told
        if remark:
            dropped = True
        else:
            kept.append(segment)
    return "".join(kept) if dropped and kept else None
