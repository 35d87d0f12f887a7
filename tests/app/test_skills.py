"""The robot's GPSR skills (issue 14, part 4) in the kitchen house and in an imported arena:
words, fusion, the CLIPS planner's rules, the Dijkstra movements planner and SAPIEN physics,
no mocks. Each command's events are read as a person would: what was said, to whom, from
where."""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.app.session import Session, SessionResult
from virbot_vr.body.robot import Robot, SimBody
from virbot_vr.cli import main
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event, Source


def said(events: Iterable[Event]) -> list[tuple[str, str]]:
    """(words, to whom) of everything the robot said; "" for no one in particular."""
    return [(e.text, str(e.cd.get("TO")) if e.cd is not None and e.cd.get("TO") != "NIL" else "")
            for e in events if e.source == Source.SAY]


def planned(events: Iterable[Event]) -> list[str]:
    return [str(e.cd) for e in events if e.source == Source.PLANNER and e.cd is not None and e.text != "goal"]


def near(house: House, person: str, within: float = 1.6) -> bool:
    """The robot's base is within ``within`` metres of the person's figure."""
    chest = house.sim.people_present()[person]
    return math.dist(house.sim.robot_pose.p[:2], chest[:2]) <= within


def clean(result: SessionResult) -> None:
    """What the robot says never holds NIL, a variable or a slot's symbol."""
    for text, _ in said(result.events):
        assert "NIL" not in text and "?" not in text.rstrip("?") and "nil" not in text.split(), text


# ------------------------------------------------------------------ the kitchen house
def test_tell_the_father_goes_to_him_then_speaks_to_him(house: House) -> None:
    """The father sits on the sofa in the living room; the robot starts in the bedroom."""
    result = house.say("tell the father 'breakfast is ready'", "mother")
    assert said(result.events) == [("Breakfast is ready.", "father")]
    steps = planned(result.events)
    assert steps[-1] == "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO father))"  # turned to him
    assert "(PTRANS (ACTOR robot) (OBJECT robot) (FROM living-room) (TO sofa))" in steps
    spoken = next(e for e in result.events if e.source == Source.SAY)
    assert spoken.t > 10.0  # not from the bedroom: after the walk
    assert result.ok and result.world.at["robot"] == "sofa" and near(house, "father")
    clean(result)


def test_greet_the_father_says_hello_to_him(house: House) -> None:
    result = house.say("greet the father", "mother")
    assert said(result.events) == [("Hello.", "father")]
    assert result.ok and result.world.at["robot"] == "sofa" and near(house, "father")


def test_find_the_mother_and_tell_her_speaks_to_the_mother(house: House) -> None:
    result = house.say("find the mother and tell her that dinner is ready", "father")
    assert said(result.events) == [("I found the mother in the kitchen.", ""), ("Dinner is ready.", "mother")]
    assert result.ok and house.scene.room_at(*house.sim.robot_pose.p[:2]) == "kitchen"
    assert "mother" in result.world.looks  # its camera saw her
    clean(result)


def test_someone_the_robot_has_nowhere_is_not_told_and_it_says_why(house: House) -> None:
    """A body that tracks nobody (the father out of the model): the robot says it cannot
    reach him, and the goal fails."""
    house.sim.reset(60.0, "mother")
    robot = Robot(house.planner, SimBody(house.sim, people={"mother": "kitchen"}))
    house.planner.reset()
    robot.submit(parse('(SPEAK (ACTOR robot) (OBJECT "breakfast is ready") (TO father))'), 0.0)
    events: list[Event] = []
    while robot.busy and house.sim.t < 30:
        house.sim.idle(1 / 60)
        events += robot.advance(house.sim.t, 1 / 60)
    assert said(events) == [("I do not know where the father is, so I could not tell them.", "")]
    assert not robot.results[-1].ok and robot.results[-1].status == "nobody"


# ------------------------------------------------------------------------- an arena
@pytest.fixture(scope="module")
def arena(tlalpan: Path) -> House:
    """Tlalpan2026, seed 0: itzel sits on the study's armchair raising her right arm,
    valentina stands at the piano pointing right, tomas at the workbench pointing right."""
    return House(str(tlalpan))


def test_a_described_person_is_the_one_seen_to_fit_by_looking_in_that_room(arena: House) -> None:
    """The robot has not seen the study: it goes there, looks round (ATTEND to the room),
    and greets the one who fits; no one else is greeted."""
    facts = arena.scene.people_facts["itzel"]
    assert (facts.room, facts.gesture) == ("study", "raising-right-arm")
    result = arena.say("greet the person raising their right arm in the study")
    steps = planned(result.events)
    look = steps.index("(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO study))")
    assert steps.index("(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO itzel))") > look
    assert said(result.events) == [("Hello.", "itzel")]
    assert result.ok and near(arena, "itzel")


def test_nobody_fitting_is_said_so_after_looking(arena: House) -> None:
    """Tomas, in the garage, points right; nobody there waves."""
    result = arena.say("find the waving person in the garage")
    assert said(result.events) == [("I looked in the garage and did not find a person waving.", "")]
    assert not result.ok and result.robot.results[-1].status == "not-found"
    assert "tomas" in result.world.looks  # seen, and found not to fit


# ------------------------------------------------------------------------- counting
def test_how_many_plates_goes_looks_and_says_the_count_it_sees(house: House) -> None:
    result = house.say("how many plates are on the kitchen table", "mother")
    steps = planned(result.events)
    assert "(PTRANS (ACTOR robot) (OBJECT robot) (FROM kitchen) (TO kitchen-table))" in steps
    assert steps.count("(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO kitchen-table))") == 2  # find, count
    assert said(result.events)[-1] == ("I see one plate on the kitchen table in the kitchen.", "mother")
    assert result.ok and result.world.at["robot"] == "kitchen"  # back with the mother to tell her
    clean(result)


def test_a_count_is_of_what_the_robot_sees_there_now(house: House) -> None:
    """The plate moved to the counter before the robot looks: none on the table; the find
    looks only at the table (where the command sent it) and says so."""
    session = house.session("mother")
    counter = house.scene.boxes["counter"]
    house.sim.move_object("plate", (counter.lo[0] + 0.15, (counter.lo[1] + counter.hi[1]) / 2, counter.hi[2] + 0.03))
    session.say("how many plates are on the kitchen table")
    assert said(session.events) == [
        ("I looked on the kitchen table in the kitchen and did not find the plate.", ""),
        ("I see no plates on the kitchen table in the kitchen.", "mother")]
    session.say("how many objects are on the kitchen table")
    truth = [n for n in house.scene.objects if house.scene.support_at(house.sim.object_pose(n).p) == "kitchen-table"]
    assert len(truth) == 4
    assert said(session.events)[-1] == ("I see four objects on the kitchen table in the kitchen.", "mother")


def test_a_count_looks_past_what_hides_a_thing_from_the_stop(house: House) -> None:
    """The spoon laid just behind the glass, on the line from the table's stop: the camera at
    the stop cannot see it (the look a find makes misses it), and the count still does, from
    beside the stop."""
    session = house.session("mother")
    glass = house.sim.object_pose("glass").p
    house.sim.move_object("spoon", (glass[0] + 0.12, glass[1], 0.76))
    for _ in range(60):
        house.sim.idle(1 / 60)
    body = session.robot.body
    assert isinstance(body, SimBody)
    stop = house.scene.places["kitchen-table"].xy
    house.sim.set_robot(stop[0], stop[1], 0.0)  # facing the table, as at its stop
    body.looked_at("kitchen-table")
    assert "spoon" not in body.beliefs.at and "glass" in body.beliefs.at
    house.sim.set_robot(*house.scene.places[house.scene.start["robot"].at].xy, house.scene.start["robot"].yaw)
    session.say("how many objects are on the kitchen table")
    assert said(session.events)[-1] == ("I see five objects on the kitchen table in the kitchen.", "mother")
    assert "(survey eyes robot kitchen-table)" in [e.text for e in session.events if e.source == Source.ROBOT]


def test_a_look_into_a_bookcase_lowers_the_camera_to_its_bottom_shelf(arena: House) -> None:
    """The pencil put on the bookcase's floor: the board above hides it from the head at the
    stop; the planner's look from there lowers the camera (a second longer) and sees it."""
    session = arena.session()
    case = arena.scene.furniture["bookcase"]
    arena.sim.move_object("pencil", case.pose.transform((0.3, 0.0, case.kind.shelves[0] + 0.03)))
    for _ in range(60):
        arena.sim.idle(1 / 60)
    body = session.robot.body
    assert isinstance(body, SimBody)
    stop, centre = arena.scene.places["bookcase"].xy, case.pose.p
    arena.sim.set_robot(stop[0], stop[1], math.atan2(centre[1] - stop[1], centre[0] - stop[0]))
    body.looked_at("bookcase")
    assert "pencil" not in body.beliefs.at and "stapler" in body.beliefs.at  # from the head: not seen
    events = _goal(arena, session, "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO bookcase))")
    look = [e for e in events if e.source == Source.ROBOT]
    assert [e.text for e in look] == ["(look eyes robot bookcase)"] and look[0].t - events[0].t > 1.9
    assert session.world.at.get("pencil") == "bookcase"


def test_an_arena_counts_a_class_on_a_placement_and_people_in_a_room(arena: House) -> None:
    words = arena.language.vocabulary
    truth = [n for n, o in arena.scene.objects.items()
             if o.support == "sideboard" and words.in_category(n, "beverages")]
    assert len(truth) == 5
    result = arena.say("how many beverages are on the sideboard")
    assert said(result.events)[-1] == ("I see five beverages on the sideboard in the dining room.", "user")
    assert result.world.at["robot"] == "front-door"  # told at the entrance, where the operator waits
    result = arena.say("tell me how many people are pointing to the right in the dining room")
    assert said(result.events)[-1] == ("I see one person pointing to the right in the dining room.", "user")
    clean(result)


# ----------------------------------------------------------------------- describing
def test_the_heaviest_object_is_the_heaviest_the_robot_sees_there(house: House) -> None:
    """By the scene's masses (what SAPIEN builds each object with), among what is on the table."""
    on_table = [n for n, o in house.scene.objects.items() if o.support == "kitchen-table"]
    heaviest = max(on_table, key=lambda n: house.scene.objects[n].kind.mass)
    assert heaviest == "plate"
    result = house.say("what is the heaviest object on the kitchen table", "mother")
    assert said(result.events) == [("The heaviest object on the kitchen table in the kitchen is the plate.", "mother")]
    result = house.say("what is the thinnest object on the kitchen table", "mother")  # the spoon and the knife
    assert said(result.events) == [("I cannot tell which object on the kitchen table in the kitchen is the "
                                    "thinnest: two objects I see there are as thin as each other.", "mother")]
    assert not result.ok


def test_a_persons_pose_is_said_as_the_camera_saw_it(house: House) -> None:
    session = house.session("mother")
    assert "father" not in session.world.looks  # not seen from the bedroom
    session.say("tell me the pose of the father")
    assert said(session.events)[-1] == ("The father is sitting.", "mother")
    assert session.world.looks["father"].pose == "sitting"


def test_an_arena_persons_name_and_gesture(arena: House) -> None:
    truth = arena.scene.people_facts
    assert truth["valentina"].at == "piano" and truth["itzel"].gesture == "raising-right-arm"
    result = arena.say("tell me the name of the person at the piano")
    assert said(result.events)[-1] == ("The person at the piano is Valentina.", "user")
    result = arena.say("tell me the gesture of the person in the study")
    assert said(result.events)[-1] == ("Itzel is raising their right arm.", "user")
    clean(result)


# -------------------------------------------------------------- opening and closing
OPEN = "(PROPEL (ACTOR robot) (OBJECT fridge) (FROM robot-hand) (TO NIL) (RESULT (STATE (OBJECT fridge) (VALUE {}))))"


def _goal(house: House, session: Session, cd: str) -> list[Event]:
    """A goal CD given to the robot as fusion would give it (the reader has no open or close
    of its own yet: see docs/arenas.md), carried out to its end."""
    start = len(session.events)
    session.emit(session.robot.submit(parse(cd), session.last_t))
    session.settle()
    return session.events[start:]


def test_open_and_close_the_fridge_leave_it_so_and_say_so_in_the_cd(house: House) -> None:
    session = house.session("mother")
    events = _goal(house, session, OPEN.format("open"))
    assert OPEN.format("open") in planned(events)  # the sub-task, with its result state
    assert session.robot.results[-1].status == "opened" and session.robot.results[-1].ok
    assert house.sim.door_angles()["fridge"] > math.radians(30) and "fridge" in session.world.open
    events = _goal(house, session, OPEN.format("open"))
    assert said(events) == [("The fridge is open already.", "")]
    events = _goal(house, session, OPEN.format("closed"))
    assert OPEN.format("closed") in planned(events)
    assert session.robot.results[-1].status == "closed"
    assert house.sim.door_angles()["fridge"] < math.radians(5) and "fridge" not in session.world.open


def test_a_propel_with_no_result_state_is_asked_about(house: House) -> None:
    session = house.session("mother")
    events = _goal(house, session, "(PROPEL (ACTOR robot) (OBJECT fridge) (FROM robot-hand) (TO NIL))")
    assert said(events) == [("Do you want me to open the fridge or to close it?", "")]
    assert session.robot.results[-1].status == "which-way"


def test_a_fetch_closes_the_fridge_it_opened(house: House) -> None:
    result = house.say("robot bring me the milk", "mother")
    steps = planned(result.events)
    grasp = steps.index("(GRASP (ACTOR robot) (OBJECT milk) (FROM fridge) (TO robot-hand))")
    assert steps.index(OPEN.format("open")) < grasp < steps.index(OPEN.format("closed"))
    assert result.ok and house.sim.door_angles()["fridge"] < math.radians(5)
    assert "fridge" not in result.world.open and result.world.at["milk"] == "mother"


# ------------------------------------------------------------------------- guiding
def test_take_the_father_to_the_kitchen_guides_him_walking_behind(house: House) -> None:
    gaps: list[float] = []  # the father's distance from the robot at the end of each leg he walks
    leading = []

    def leg(e: Event) -> None:
        if e.source == Source.ROBOT and e.text.startswith("(lead"):
            leading.append(e.t)
        elif e.source == Source.ROBOT and e.text.startswith("(move") and leading:
            gaps.append(math.dist(house.sim.people_present()["father"][:2], house.sim.robot_pose.p[:2]))

    session = house.session("mother", on_event=leg)
    assert house.scene.room_at(*house.sim.people_present()["father"][:2]) == "living-room"
    session.say("take the father to the kitchen")
    result = session.result()
    assert said(result.events) == [("Please follow me.", "father"), ("Here is the kitchen.", "father")]
    assert result.ok and result.robot.results[-1].status == "guided"
    father = house.sim.people_present()["father"]
    assert house.scene.room_at(*father[:2]) == "kitchen" and session.world.at["father"] == "kitchen"
    assert len(gaps) == 5 and all(0.8 < g < 1.2 for g in gaps)  # behind the robot all the way, not on it


# -------------------------------------------------------------------- moving furniture
def test_go_to_the_chair_finds_the_way_between_the_table_and_the_wall(house: House) -> None:
    result = house.say("go to the chair", "mother")
    assert result.ok and result.world.at["robot"] == "chair"
    assert math.dist(house.sim.robot_pose.p[:2], house.scene.places["chair"].xy) < 0.05


def test_move_the_chair_to_the_living_room_pushes_it_there_and_it_is_found_there(house: House) -> None:
    session = house.session("mother")
    start = house.sim.furniture_pose("chair")
    session.say("move the chair to the living room")
    steps = planned(session.events)
    assert steps.index("(PTRANS (ACTOR robot) (OBJECT robot) (FROM dining-room) (TO chair))") \
        < steps.index("(GRASP (ACTOR robot) (OBJECT chair) (FROM NIL) (TO robot-hand))") \
        < steps.index("(PTRANS (ACTOR robot) (OBJECT robot) (FROM door-living-dining) (TO living-room))")
    assert said(session.events)[-1] == ("I moved the chair to the living room.", "")
    chair = house.sim.furniture_pose("chair").p
    assert house.scene.room_at(chair[0], chair[1]) == "living-room" and abs(chair[2]) < 1e-6
    assert session.world.at["chair"] == "living-room" and session.world.room("chair") == "living-room"
    session.say("go to the chair")  # where it was put, not its old stop in the dining room
    assert session.world.at["robot"] == "living-room"
    assert math.dist(house.sim.robot_pose.p[:2], chair[:2]) < 1.2
    house.reset()
    assert house.sim.furniture_pose("chair") == start


def test_furniture_that_is_not_movable_is_refused_with_the_reason(house: House) -> None:
    session = house.session("mother")
    events = _goal(house, session, "(PTRANS (ACTOR robot) (OBJECT sofa) (FROM NIL) (TO kitchen))")
    assert said(events) == [("I cannot move the sofa: it is fixed in place.", "")]
    assert session.robot.results[-1].status == "fixed"
    assert house.sim.furniture_pose("sofa") == house.scene.furniture["sofa"].pose


# ------------------------------------------------------------------------ following
Frame = tuple[float, tuple[float, float], tuple[float, float]]
"""(simulation time, the robot's base, the person's chest) at one frame, metres."""


def _frames(h: House, command: str, person: str) -> tuple[Session, list[Frame]]:
    """A command carried out as :meth:`Session.say` does, with the robot and the person
    recorded at every frame of the robot's work."""
    session = h.session()
    session.emit(session.interface.speech(session.last_t, "user", [command]))
    while session.interface.waiting() is not None:
        session.idle()
    session.emit(session.interface.finish(session.last_t))
    frames: list[Frame] = []
    while session.robot.busy:
        t = session.idle()
        frames.append((t, tuple(h.sim.robot_pose.p[:2]), tuple(h.sim.people_present()[person][:2])))
    return session, frames


def _lapses(frames: list[Frame], since: float) -> list[tuple[float, float]]:
    """(time, distance) of each simulated second from ``since`` on when the robot was more
    than 2 m from the person, and at the end when it was more than 1.5 m."""
    out, due = [], since
    for t, robot, person in frames:
        if t >= due:
            due += 1.0
            if math.dist(robot, person) > 2.0:
                out.append((t, math.dist(robot, person)))
    t, robot, person = frames[-1]
    return out + ([(t, math.dist(robot, person))] if math.dist(robot, person) > 1.5 else [])


def _through_walls(h: House, frames: list[Frame], who: int) -> list[tuple[float, str, str]]:
    """Each frame where the robot (``who`` 1) or the person (2) went from one room into another
    more than 0.6 m from any door."""
    doors = [p.xy for p in h.scene.places.values() if p.name.startswith("door-")]
    out = []
    for a, b in zip(frames, frames[1:]):
        ra, rb = h.scene.room_at(*a[who]), h.scene.room_at(*b[who])
        if ra and rb and ra != rb and min(math.dist(b[who], d) for d in doors) > 0.6:
            out.append((b[0], ra, rb))
    return out


@pytest.mark.parametrize(("command", "person", "room"), [
    ("follow tomas to the patio", "tomas", "patio"),         # standing at the workbench, in the garage
    ("follow itzel to the garage", "itzel", "garage")])     # sitting on the study's armchair
def test_follow_goes_to_them_then_keeps_behind_them_all_the_way(arena: House, command: str, person: str,
                                                               room: str) -> None:
    """The person walks (their figure, in SAPIEN, at their speed) through the doors to the
    place; the robot is within 2 m of them every simulated second once it follows, and
    within 1.5 m when they stop. Neither goes through a wall."""
    start = arena.scene.room_at(*arena.sim.people_present()[person][:2])
    session, frames = _frames(arena, command, person)
    result = session.result()
    assert said(result.events) == [("I will follow you.", person), (f"We are in the {room}.", person)]
    assert result.ok and result.robot.results[-1].status == "followed"
    follow = next(e.t for e in result.events if e.source == Source.SAY)
    assert arena.scene.room_at(*next(f for f in frames if f[0] >= follow)[1]) == start  # it went to them
    assert _lapses(frames, follow) == []
    assert _through_walls(arena, frames, 1) == [] and _through_walls(arena, frames, 2) == []
    assert arena.scene.room_at(*frames[-1][2]) == room and arena.scene.room_at(*frames[-1][1]) == room
    assert result.world.at[person] == result.world.at["robot"] == room
    clean(result)


def test_a_robot_that_goes_to_the_place_on_its_own_is_no_follower(arena: House) -> None:
    """The omniscient shortcut (to tomas, then straight to the patio, knowing where he is
    going, while he stays) fails the same checks from the moment it was with him."""
    session = arena.session()
    for to in ("tomas", "patio"):
        session.emit(session.robot.submit(parse(f"(PTRANS (ACTOR robot) (OBJECT robot) (TO {to}))"), session.last_t))
    frames: list[Frame] = []
    while session.robot.busy:
        t = session.idle()
        frames.append((t, tuple(arena.sim.robot_pose.p[:2]), tuple(arena.sim.people_present()["tomas"][:2])))
    met = next(t for t, robot, person in frames if math.dist(robot, person) < 0.5)
    assert arena.scene.room_at(*frames[-1][1]) == "patio" and _lapses(frames, met) != []


def test_follow_a_described_person_looks_for_them_and_goes_to_a_place_of_their_own(arena: House) -> None:
    """No TO: tomas walks to the room after his in the scene's list (the garage's next is the
    dining room); the robot found him by looking round the garage first."""
    assert [r.name for r in arena.scene.rooms][:2] == ["garage", "dining-room"]
    session, frames = _frames(arena, "find the person pointing to the right in the garage and follow them", "tomas")
    result = session.result()
    steps = planned(result.events)
    assert "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO garage))" in steps
    assert said(result.events)[-2:] == [("I will follow you.", "tomas"), ("We are in the dining room.", "tomas")]
    follow = next(e.t for e in result.events if e.source == Source.SAY and e.text == "I will follow you.")
    assert _lapses(frames, follow) == [] and result.world.at["tomas"] == "dining-room"
    clean(result)


def test_follow_someone_the_robot_has_nowhere_says_why(arena: House) -> None:
    assert "citlali" not in arena.scene.start  # seed 0 places three people, not her
    result = arena.say("follow citlali from the sideboard to the garage")
    assert said(result.events) == [("I do not know where Citlali is, so I cannot follow them.", "")]
    assert not result.ok and result.robot.results[-1].status == "nobody"


def test_go_with_the_father_still_goes_to_him(house: House) -> None:
    """The kitchen's PTRANS to a person (no INSTRUMENT): the robot goes to where he is."""
    result = house.say("go with the father", "mother")
    assert result.ok and result.world.at["robot"] == "sofa" and near(house, "father")


@pytest.fixture(scope="module")
def arena5(tmp_path_factory: pytest.TempPathFactory) -> House:
    """Tlalpan2026, seed 5: tomas stands at the bathroom's towel rail, waving."""
    arena = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"
    out = tmp_path_factory.mktemp("arena5") / "tlalpan"
    assert main(["import-arena", str(arena), "--out", str(out), "--seed", "5"]) == 0
    return House(str(out))


def test_escort_a_described_person_finds_the_one_who_fits_then_guides_them(arena5: House) -> None:
    facts = arena5.scene.people_facts["tomas"]
    assert (facts.at, facts.gesture) == ("towel-rail", "waving")
    result = arena5.say("escort the person waving from the towel rail to the garage")
    steps = planned(result.events)
    assert "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO bathroom))" in steps  # looked first
    assert said(result.events) == [("Please follow me.", "tomas"), ("Here is the garage.", "tomas")]
    assert result.ok and result.robot.results[-1].status == "guided"
    assert arena5.scene.room_at(*arena5.sim.people_present()["tomas"][:2]) == "garage"
    assert result.world.at["tomas"] == "garage"


def test_escort_nobody_fitting_there_is_said_so_after_looking(arena5: House) -> None:
    """Tomas waves at the towel rail, not at the bathtub: nobody to take."""
    result = arena5.say("escort the person waving from the bathtub to the garage")
    assert said(result.events) == [("I looked in the bathroom and did not find a person waving at the bathtub.", "")]
    assert not result.ok and result.robot.results[-1].status == "not-found"
    assert "tomas" in result.world.looks and result.world.at["tomas"] == "towel-rail"  # seen, left where he is


# ------------------------------------------------------------------------- stopping
def test_halt_cancels_the_goal_under_way_and_the_robot_says_it_stopped(arena: House) -> None:
    """Told to stop while it follows tomas: both stand where they were, the follow ends
    `stopped`; a stop with nothing under way says so."""
    session = arena.session()
    session.emit(session.interface.speech(0.0, "user", ["follow tomas to the patio"]))
    while not any(e.source == Source.SAY for e in session.events):  # until it follows
        session.idle()
    for _ in range(90):
        session.idle()
    session.emit(session.interface.speech(session.last_t, "user", ["robot, stop that"]))
    session.settle()
    assert said(session.events) == [("I will follow you.", "tomas"), ("I stopped.", "")]
    assert [(r.goal.primitive, r.status) for r in session.robot.results] == [("PTRANS", "stopped"), ("STOP", "stopped")]
    robot, tomas = tuple(arena.sim.robot_pose.p[:2]), tuple(arena.sim.people_present()["tomas"][:2])
    for _ in range(120):
        session.idle()
    assert math.dist(robot, arena.sim.robot_pose.p[:2]) < 1e-6  # it stays stopped, and so does he
    assert math.dist(tomas, arena.sim.people_present()["tomas"][:2]) < 1e-6
    assert arena.scene.room_at(*tomas) != "patio" and session.world.at["tomas"] != "patio"
    session.say("halt")
    assert said(session.events)[-1] == ("I was not doing anything.", "")
    assert session.robot.results[-1].status == "idle"


def test_the_same_command_gives_the_same_events(house: House, arena: House) -> None:
    for h, command in ((house, "how many plates are on the kitchen table"),
                       (arena, "greet the person raising their right arm in the study"),
                       (arena, "follow tomas to the patio")):
        first = [e.line() for e in h.say(command).events]
        assert first == [e.line() for e in h.say(command).events]


# ------------------------------------------------------------------------- the quiz
def test_a_quiz_question_is_asked_for_heard_and_answered_from_the_list(arena: House) -> None:
    """Itzel (seed 0) asks the arena list's question on the highest mountain: the robot goes to
    her, asks for her question, hears it (a speech event of hers) and says the list's answer."""
    asks = arena.scene.people["itzel"].asks
    answer = dict(arena.scene.quiz)[asks]
    result = arena.say("answer the question of the person raising their right arm in the study")
    assert said(result.events) == [("What is your question?", "itzel"), (answer, "itzel")]
    heard = [e for e in result.events if e.source == Source.SPEECH and e.data.get("speaker") == "itzel"]
    assert [e.text for e in heard] == [asks]
    assert result.ok and near(arena, "itzel")
