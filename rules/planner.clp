;;; The actions planner (Savage et al., section 3.1): a goal CD and the world model in, sub-task
;;; CDs and micro-instructions out, one at a time. Each micro-instruction is carried out in the
;;; simulation; what the simulation then shows comes back as facts, and further rules fire,
;;; "until the robot reaches the place where the object is supposed to be".
;;;
;;; Python gives these rules two functions: (movements-planner FROM TO), the best global path
;;; (Dijkstra over the place graph) as a multifield of places, or the symbol no-path; and
;;; (place-node X), the place node where the robot stands to reach X, or nil: furniture's
;;; stop, a room's or node's own, and for a thing or person that of where the world model
;;; has it (its furniture, its holder). Python works it out, the rules keep no copy. And
;;; (where-is X): where the model has X, as the sentence a question's answer says too;
;;; (path-length A B), metres along the best path between two nodes; (places-said $?P), the
;;; places searched as people say them ("on the shelf and the coffee table in the living room").
;;;
;;; The world model is the robot's beliefs, not the simulation's truth: a thing it has not
;;; seen (in another room, in a closed cabinet) has no `at` fact until it is seen; finding it
;;; is the search below.

;; ------------------------------------------------------------------------ the world model
(deftemplate at "where a thing or agent is: a place, a furniture item, or an agent holding it"
  (slot thing) (slot place))
(deftemplate is "a name of the vocabulary: its kind (room, furniture, object, person, robot,
  gesture), its role (what a command does with it: object, place or person) and its number
  (singular or plural), all as Python's vocabulary and English say"
  (slot name) (slot kind) (slot role) (slot number))
(deftemplate door "a cabinet's door: open or closed" (slot of) (slot state))
(deftemplate observe "what the simulation shows after an action: replaces the old fact"
  (slot thing) (slot place))
(deftemplate observe-door (slot of) (slot state))
(deftemplate forget "the robot looked where it believed the thing and did not see it: its place
  is unknown again" (slot thing))
(deftemplate category "an object's vocabulary category" (slot name) (slot of))
(deftemplate measure "an object's size and weight: bounding-box volume (m3), mass (kg), its
  smallest extent (m)" (slot thing) (slot volume) (slot mass) (slot thickness))
(deftemplate keeps "things of a category are kept at a furniture item (its vocabulary category
  stores-C: an arena's object class kept there, the kitchen's own), in a room"
  (slot place) (slot category) (slot room))

;; ------------------------------------------------------------------------------ the goal
(deftemplate goal "a goal CD's slots; question and of are those of an (ANSWER (QUESTION q) (OF x))
  the robot is to find out and say; leader, the person whose walk the robot follows (the CD's
  (INSTRUMENT (PTRANS (ACTOR x)))); a person described, not named, is a description's id;
  by, who asked for it"
  (slot id) (slot primitive) (slot actor) (slot object) (slot from) (slot to) (slot by (default user))
  (slot question (default nil)) (slot of (default nil)) (slot result (default nil)) (slot leader (default nil))
  (slot phase (default start)) (slot tries (default 0)))

;; ------------------------------------------------------------------------------ outputs
;; Sub-task CDs, queries to the movements planner and its answers, the robot's words, in the
;; order issued (seq), and the micro-instruction waiting for the simulation.
(deftemplate subtask "a sub-task CD; result: the state a PROPEL leaves its object in (open, closed)"
  (slot seq) (slot primitive) (slot actor) (slot object) (slot from) (slot to) (slot result (default nil)))
(deftemplate query (slot seq) (slot from) (slot to))
(deftemplate answer (slot seq) (multislot places))
(deftemplate say "words the robot says, to a person (nil: to whoever hears)" (slot seq) (slot text) (slot to (default nil)))
(deftemplate action (slot seq) (slot op) (slot object) (slot from) (slot to) (slot status (default pending)))
(deftemplate outcome (slot seq) (slot ok) (slot why))
(deftemplate done (slot goal) (slot ok) (slot why))

(defglobal ?*seq* = 0)
(deffunction next-seq () (bind ?*seq* (+ ?*seq* 1)) ?*seq*)

;; ------------------------------------------------------------------ keeping the model true
(defrule observed-place "the simulation's word replaces the model's"
  (declare (salience 100))
  ?o <- (observe (thing ?x) (place ?p))
  =>
  (do-for-all-facts ((?a at)) (eq ?a:thing ?x) (retract ?a))
  (assert (at (thing ?x) (place ?p)))
  (retract ?o))

(defrule observed-gone "looked, and the thing was not there"
  (declare (salience 100))
  ?o <- (forget (thing ?x))
  =>
  (do-for-all-facts ((?a at)) (eq ?a:thing ?x) (retract ?a))
  (retract ?o))

(defrule observed-door
  (declare (salience 100))
  ?o <- (observe-door (of ?f) (state ?s))
  ?d <- (door (of ?f))
  =>
  (modify ?d (state ?s))
  (retract ?o))

(deffunction forget-reported (?n)
  "Python has read every output up to ?n: drop those facts."
  (do-for-all-facts ((?f subtask)) (<= ?f:seq ?n) (retract ?f))
  (do-for-all-facts ((?f query)) (<= ?f:seq ?n) (retract ?f))
  (do-for-all-facts ((?f answer)) (<= ?f:seq ?n) (retract ?f))
  (do-for-all-facts ((?f say)) (<= ?f:seq ?n) (retract ?f)))

(deffunction act (?op ?object ?from ?to)
  (assert (action (seq (next-seq)) (op ?op) (object ?object) (from ?from) (to ?to))))

(deffunction subtask (?prim ?actor ?object ?from ?to)
  (assert (subtask (seq (next-seq)) (primitive ?prim) (actor ?actor) (object ?object) (from ?from) (to ?to))))

(deftemplate opened "a cabinet the robot opened for a goal: it closes it when done with it"
  (slot goal) (slot of))

(deffunction propel (?box ?state)
  "(PROPEL (ACTOR robot) (OBJECT box) (FROM robot-hand) (TO NIL) (RESULT (STATE (OBJECT box) (VALUE state))))"
  (assert (subtask (seq (next-seq)) (primitive PROPEL) (actor robot) (object ?box) (from robot-hand) (to NIL)
                   (result ?state)))
  (act (if (eq ?state open) then open else close) ?box robot-hand ?box))

(deffunction open-for (?id ?box)
  "Open a cabinet to reach into it or look in it, and remember to close it again."
  (propel ?box open)
  (assert (opened (goal ?id) (of ?box))))

(deffunction speak (?text)
  (assert (say (seq (next-seq)) (text ?text))))

(deffunction speak-to (?text ?who)
  (assert (say (seq (next-seq)) (text ?text) (to ?who))))

(deffunction be (?thing) "is or are, by the thing's number: the eggs are, the glass is"
  (bind ?known (find-fact ((?i is)) (eq ?i:name ?thing)))
  (if (and (> (length$ ?known) 0) (eq (fact-slot-value (nth$ 1 ?known) number) plural))
    then "are" else "is"))

;; ---------------------------------------------------- searching (the rules are below)
(deftemplate search "a goal's search: the thing, the room it is limited to (or nil), the
  place being visited (or nil), the places looked at, in order"
  (slot goal) (slot thing) (slot room (default nil)) (slot at (default nil)) (multislot looked))
(deftemplate candidate "a place to look at: rank 0 believed or told, 1 where such things are kept"
  (slot goal) (slot place) (slot rank))

(deffunction kind-of (?name)
  (bind ?f (find-fact ((?i is)) (eq ?i:name ?name)))
  (if (> (length$ ?f) 0) then (fact-slot-value (nth$ 1 ?f) kind) else nil))

(deftemplate sent-to "the goal of the same command before this one sent the robot to this place:
  a look or a count is of it ('go to the desk and count the drinks')" (slot place))

(deffunction sent-to-place ()
  (bind ?f (find-fact ((?s sent-to)) TRUE))
  (if (> (length$ ?f) 0) then (fact-slot-value (nth$ 1 ?f) place) else nil))

(deffunction is-a (?thing ?x)
  "Whether ?thing is an ?x: itself, a thing of category ?x (an arena's class: a beverage), or,
  for ?x object, any object."
  (or (eq ?thing ?x)
      (and (eq ?x object) (eq (kind-of ?thing) object))
      (any-factp ((?c category)) (and (eq ?c:name ?thing) (eq ?c:of ?x)))))

(deffunction search-room (?id ?room ?looked)
  "The rest of a room a search is limited to, after the likely places: every placement in it
  (a scene that marks none: every furniture item in it), so that a thing put where nobody
  keeps such things is still found."
  (bind ?marked (any-factp ((?c category)) (eq ?c:of placement)))
  (do-for-all-facts ((?i is))
      (and (eq ?i:kind furniture) (eq (room-of ?i:name) ?room) (neq (place-node ?i:name) nil)
           (or (not ?marked) (any-factp ((?c category)) (and (eq ?c:name ?i:name) (eq ?c:of placement))))
           (not (member$ ?i:name ?looked))
           (not (any-factp ((?o candidate)) (and (eq ?o:goal ?id) (eq ?o:place ?i:name)))))
    (assert (candidate (goal ?id) (place ?i:name) (rank 2)))))

(deffunction start-search (?id ?x ?from ?only)
  "The search fact and the likely places, each place once, those looked at already left out;
  with ?only, only ?from (the place the command sent the robot to)."
  (bind ?room (if (or ?only (eq (kind-of ?from) room)) then ?from else nil))
  (bind ?looked (create$))
  (do-for-all-facts ((?s search)) (eq ?s:goal ?id) (bind ?looked ?s:looked) (retract ?s))
  (assert (search (goal ?id) (thing ?x) (room ?room) (looked ?looked)))
  (if (and (eq (kind-of ?from) furniture) (not (member$ ?from ?looked)))
   then (assert (candidate (goal ?id) (place ?from) (rank 0))))
  (do-for-all-facts ((?k keeps))
      (and (or (eq ?k:category ?x) (any-factp ((?c category)) (and (eq ?c:name ?x) (eq ?c:of ?k:category))))
           (or (eq ?room nil) (eq ?k:room ?room))
           (not (member$ ?k:place ?looked))
           (not (any-factp ((?o candidate)) (and (eq ?o:goal ?id) (eq ?o:place ?k:place)))))
    (assert (candidate (goal ?id) (place ?k:place) (rank 1))))
  (if (neq ?room nil) then (search-room ?id ?room ?looked)))

(deffunction a-class (?x)
  "Whether ?x names a class of things (an arena's beverages, the kitchen's fruit) or any object:
  a command about one of them means one thing of it. A name that is also a thing in the house
  (one with a measure: the kitchen's food, the dish on the counter) means that thing."
  (and (not (any-factp ((?m measure)) (eq ?m:thing ?x)))
       (or (eq ?x object) (any-factp ((?c category)) (eq ?c:of ?x)))))

(deffunction nearest-candidate (?id ?here)
  "The place to look at next: the lowest rank, then the shortest way from here."
  (bind ?best nil) (bind ?rank 0) (bind ?metres 0.0)
  (do-for-all-facts ((?c candidate)) (eq ?c:goal ?id)
    (bind ?m (path-length ?here (place-node ?c:place)))
    (if (or (eq ?best nil) (< ?c:rank ?rank) (and (= ?c:rank ?rank) (< ?m ?metres)))
     then (bind ?best ?c:place) (bind ?rank ?c:rank) (bind ?metres ?m)))
  ?best)

;; ------------------------------------------------------------- going somewhere, leg by leg
(deftemplate going (slot goal) (slot to) (multislot legs))

(defrule plan-path "(MOVEMENTS-PLANNER get-best-global-path here to there)"
  ?g <- (going (goal ?id) (to ?there) (legs))
  (at (thing robot) (place ?here&~?there))
  (not (action (status pending)))
  (not (routed ?id ?there))
  =>
  (assert (query (seq (next-seq)) (from ?here) (to ?there)))
  (bind ?path (movements-planner ?here ?there))
  (assert (routed ?id ?there))
  (if (eq ?path no-path)
   then (speak (str-cat "I cannot find a way from " (spoken ?here) " to " (spoken ?there) "."))
        (retract ?g)
        (assert (blocked ?id ?there))
   else (assert (answer (seq (next-seq)) (places ?path)))
        (modify ?g (legs (rest$ ?path)))))

(defrule next-leg "one PTRANS per leg, FROM and TO chained"
  ?g <- (going (goal ?id) (legs ?next $?rest))
  (at (thing robot) (place ?here))
  (not (action (status pending)))
  (not (outcome))
  =>
  (subtask PTRANS robot robot ?here ?next)
  (act move robot ?here ?next)
  (modify ?g (legs ?rest)))

(defrule leg-failed "the way is blocked: say so and look for another way"
  (declare (salience 10))
  ?o <- (outcome (ok FALSE) (why blocked))
  ?a <- (action (op move) (from ?from) (to ?to) (status failed))
  ?g <- (going (goal ?id) (to ?there))
  ?r <- (routed ?id ?there)
  =>
  (speak (str-cat "The way from " (spoken ?from) " to " (spoken ?to) " is blocked; I will go around."))
  (retract ?o ?a ?r)
  (modify ?g (legs)))

(defrule no-way-there "no path at all: the goal cannot be reached"
  ?g <- (goal (id ?id) (phase ?ph&~failed&~finished))
  ?b <- (blocked ?id ?there)
  =>
  (retract ?b)
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why no-path))))

(defrule arrived
  ?g <- (going (goal ?id) (to ?there) (legs))
  (at (thing robot) (place ?there))
  (not (action (status pending)))
  =>
  (retract ?g)
  (do-for-all-facts ((?r routed)) (eq (nth$ 1 ?r:implied) ?id) (retract ?r))
  (assert (arrived ?id ?there)))

(defrule action-failed "the simulation could not carry it out: the rules below decide what next"
  (declare (salience 60))
  (outcome (seq ?s) (ok FALSE))
  ?a <- (action (seq ?s) (status pending))
  =>
  (modify ?a (status failed)))

(defrule unexpected-failure "no rule knows better: say so and give the goal up"
  (declare (salience -50))
  ?o <- (outcome (seq ?s) (ok FALSE) (why ?why))
  ?a <- (action (seq ?s) (op ?op) (object ?x))
  ?g <- (goal (id ?id) (phase ~failed&~finished))
  =>
  (retract ?o ?a)
  (speak (str-cat "I could not " ?op " " (spoken ?x) ": " ?why "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why ?why))))

(defrule action-succeeded "a micro-instruction the simulation carried out"
  (declare (salience 50))
  ?o <- (outcome (seq ?s) (ok TRUE))
  ?a <- (action (seq ?s))
  =>
  (retract ?o ?a))

;; -------------------------------------------------------------------------- PTRANS robot
(defrule go-to-place "Robot, go to the kitchen"
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (to ?to) (leader nil) (phase start))
  (test (neq (place-node ?to) nil))
  =>
  (modify ?g (phase going))
  (assert (going (goal ?id) (to (place-node ?to)))))

(defrule go-nowhere-known
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (to ?to) (leader nil) (phase start))
  (test (eq (place-node ?to) nil))
  =>
  (speak (str-cat "I do not know where the " ?to " " (be ?to) "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why unknown-place))))

(defrule went
  ?g <- (goal (id ?id) (primitive PTRANS) (object robot) (phase going))
  ?a <- (arrived ?id ?p)
  =>
  (retract ?a)
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why arrived))))

;; ------------------------------------------------------ fetching: go to a thing, grasp it
(defrule fetch "ATRANS, PTRANS of an object and GRASP all start by going to the object"
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o&~robot) (phase start))
  (is (name ?o) (role object))
  (at (thing ?o) (place ?where&~robot))
  (not (is (name ?where) (role person)))
  =>
  (modify ?g (phase fetching))
  (assert (going (goal ?id) (to (place-node ?where)))))

(defrule told-where "the command says where the thing is (FROM) and the robot believes it
  nowhere: it believes what it was told, and goes there (a wrong word is a failed grasp)"
  (declare (salience 20))
  (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o) (from ?from) (phase start))
  (is (name ?o) (kind object))
  (not (at (thing ?o)))
  (test (and (eq (kind-of ?from) furniture) (not (a-class ?o))))
  =>
  (assert (at (thing ?o) (place ?from))))

(defrule one-of-class-held "a thing of the class is in the hand (taken by the step before): it is the one"
  (declare (salience 40))
  ?g <- (goal (primitive ATRANS|PTRANS|GRASP) (object ?c) (phase start))
  (test (a-class ?c))
  (at (thing ?t) (place robot))
  (test (and (neq ?t ?c) (is-a ?t ?c)))
  =>
  (modify ?g (object ?t)))

(defrule one-of-class-told "a thing of the class is believed where the command says to take it from"
  (declare (salience 39))
  ?g <- (goal (primitive ATRANS|PTRANS|GRASP) (object ?c) (from ?from) (phase start))
  (test (a-class ?c))
  (at (thing ?t) (place ?from))
  (test (and (neq ?t ?c) (is-a ?t ?c)))
  =>
  (modify ?g (object ?t)))

(defrule one-of-class-here "no place told: a thing of the class where the robot is (just found)"
  (declare (salience 38))
  ?g <- (goal (primitive ATRANS|PTRANS|GRASP) (object ?c) (from NIL|nil) (phase start))
  (test (a-class ?c))
  (at (thing robot) (place ?here))
  (at (thing ?t) (place ?p&~robot))
  (test (and (neq ?t ?c) (is-a ?t ?c) (eq (place-node ?p) ?here)))
  (not (is (name ?p) (role person)))
  =>
  (modify ?g (object ?t)))

(defrule already-holding
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o) (phase start))
  (at (thing ?o) (place robot))
  =>
  (modify ?g (phase holding)))

(defrule already-has-it "the recipient holds the thing already: nothing to do"
  (declare (salience 10))
  ?g <- (goal (id ?id) (primitive ATRANS) (object ?o) (to ?who) (by ?by) (phase start))
  (at (thing ?o) (place ?who))
  =>
  (speak-to (sentence (str-cat (if (eq ?who ?by) then "you have" else (str-cat (spoken ?who) " has"))
                               " " (spoken ?o) " already")) ?by)
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why already-there))))

(defrule take-from-person "another person holds it: the robot goes to them and asks for it"
  (declare (salience 6))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o) (to ?who) (phase start))
  (at (thing ?o) (place ?holder&~?who&~robot))
  (is (name ?holder) (role person))
  (at (thing ?holder) (place ?p))
  (test (neq (place-node ?holder) nil))
  =>
  (modify ?g (phase receiving))
  (assert (going (goal ?id) (to (place-node ?holder)))))

(defrule receive "beside them: (ATRANS (ACTOR holder) (OBJECT o) (FROM holder) (TO robot))"
  ?g <- (goal (id ?id) (object ?o) (phase receiving))
  ?a <- (arrived ?id ?p)
  (at (thing ?o) (place ?holder))
  (is (name ?holder) (role person))
  (not (action (status pending)))
  =>
  (retract ?a)
  (speak (str-cat "Please give me " (spoken ?o) "."))
  (subtask ATRANS ?holder ?o ?holder robot)
  (act receive ?o ?holder robot)
  (modify ?g (phase grasping)))

(defrule not-given "the person's hand held nothing the robot could take"
  ?g <- (goal (id ?id) (object ?o) (phase grasping))
  ?out <- (outcome (seq ?s) (ok FALSE))
  ?a <- (action (seq ?s) (op receive) (from ?holder))
  =>
  (retract ?out ?a)
  (speak (str-cat "I could not take " (spoken ?o) " from " (spoken ?holder) "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why not-given))))

(defrule someone-else-has-it "another person holds it, and the robot does not know where they are"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o) (to ?who) (phase start))
  (at (thing ?o) (place ?holder&~?who&~robot))
  (is (name ?holder) (role person))
  =>
  (speak (sentence (str-cat (spoken ?holder) " has " (spoken ?o))))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why someone-else-has-it))))

(defrule search-to-fetch "a thing of the house the robot believes nowhere: search for it first"
  (declare (salience -10))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o&~robot) (from ?from) (phase start))
  (is (name ?o) (kind object))
  =>
  (modify ?g (phase searching))
  (start-search ?id ?o ?from FALSE))

(defrule nowhere-to-fetch
  (declare (salience -20))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (object ?o&~robot) (phase start))
  =>
  (speak (str-cat "I do not know where " (spoken ?o) " " (be ?o) "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why unknown-object))))

(defrule open-before-taking "the thing is in a closed fridge or cupboard: open it first"
  (declare (salience 5))
  ?g <- (goal (id ?id) (object ?o) (phase fetching))
  (arrived ?id ?p)
  (at (thing ?o) (place ?box&:(eq (place-node ?box) ?p)))
  (door (of ?box) (state closed))
  (not (action (status pending)))
  =>
  (open-for ?id ?box))

(defrule seen-elsewhere "on the way the robot saw the thing somewhere else: go there instead"
  ?g <- (goal (id ?id) (object ?o) (phase fetching) (tries ?n))
  ?a <- (arrived ?id ?p)
  (at (thing ?o) (place ?where&~robot))
  (test (neq (place-node ?where) ?p))
  (not (action (status pending)))
  =>
  (retract ?a)
  (speak (sentence (str-cat (spoken ?o) " " (be ?o) " not at " (spoken ?p) "; I saw it at " (spoken ?where))))
  (modify ?g (phase start) (tries (+ ?n 1))))

(defrule grasp-it "GRASP (ACTOR robot) (OBJECT o) (FROM o's place) (TO robot-hand)"
  ?g <- (goal (id ?id) (object ?o) (phase fetching))
  ?a <- (arrived ?id ?p)
  (at (thing ?o) (place ?where&~robot))
  (test (eq (place-node ?where) ?p))
  (not (door (of ?where) (state closed)))
  (not (action (status pending)))
  =>
  (subtask GRASP robot ?o ?where robot-hand)
  (act grasp ?o ?where robot-hand)
  (retract ?a)
  (modify ?g (phase grasping)))

(defrule not-where-believed "arrived, and the simulation does not show the thing there"
  ?g <- (goal (id ?id) (object ?o) (phase grasping) (tries ?n))
  ?out <- (outcome (seq ?s) (ok FALSE) (why not-there))
  ?a <- (action (seq ?s) (op grasp) (from ?where))
  =>
  (retract ?out ?a)
  (do-for-all-facts ((?b at)) (and (eq ?b:thing ?o) (eq ?b:place ?where)) (retract ?b))
  (speak (sentence (str-cat (spoken ?o) " " (be ?o) " not at " (spoken ?where))))
  (if (< ?n 1)
   then (modify ?g (phase start) (tries (+ ?n 1)))
   else (speak (str-cat "I cannot find " (spoken ?o) ". Where is it?"))
        (modify ?g (phase failed))
        (assert (done (goal ?id) (ok FALSE) (why not-found)))))

(defrule grasped
  ?g <- (goal (id ?id) (object ?o) (phase grasping))
  (at (thing ?o) (place robot))
  (not (action (status pending)))
  =>
  (modify ?g (phase holding)))

;; ----------------------------------------------------------- delivering: ATRANS to a person
(defrule deliver-to-person
  ?g <- (goal (id ?id) (primitive ATRANS) (to ?who) (phase holding))
  (is (name ?who) (role person))
  (at (thing ?who) (place ?p))
  =>
  (modify ?g (phase delivering))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule nobody-to-give-to
  ?g <- (goal (id ?id) (primitive ATRANS) (object ?o) (to ?who) (phase holding))
  (not (at (thing ?who)))
  =>
  (speak (str-cat "I cannot find " (spoken ?who) " to give " (spoken ?o) " to. I will keep it."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why nobody))))

(defrule hand-over "the object changes hands: (ATRANS (ACTOR robot) (OBJECT o) (FROM robot) (TO who))"
  ?g <- (goal (id ?id) (primitive ATRANS) (object ?o) (to ?who) (phase delivering))
  ?a <- (arrived ?id ?p)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATRANS robot ?o robot ?who)
  (act hand-over ?o robot ?who)
  (modify ?g (phase handing)))

(defrule handed
  ?g <- (goal (id ?id) (primitive ATRANS) (object ?o) (to ?who) (phase handing))
  (at (thing ?o) (place ?who))
  (not (action (status pending)))
  =>
  (speak (str-cat "Here " (be ?o) " " (spoken ?o) "."))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why delivered))))

;; ---------------------------------------------------------- carrying: PTRANS to a place
(defrule carry-to-place
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?o&~robot) (to ?to) (phase holding))
  (test (neq (place-node ?to) nil))
  =>
  (modify ?g (phase carrying))
  (assert (going (goal ?id) (to (place-node ?to)))))

(defrule open-before-putting "put it in the fridge or the cupboard: open its door first"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?o) (to ?to) (phase carrying))
  (arrived ?id ?p)
  (door (of ?to) (state closed))
  (not (action (status pending)))
  =>
  (open-for ?id ?to))

(defrule put-down "PTRANS (ACTOR robot) (OBJECT o) (FROM robot-hand) (TO place)"
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?o) (to ?to) (phase carrying))
  ?a <- (arrived ?id ?p)
  (not (door (of ?to) (state closed)))
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask PTRANS robot ?o robot-hand ?to)
  (act place ?o robot ?to)
  (modify ?g (phase placing)))

(defrule placed
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?o) (to ?to) (phase placing))
  (at (thing ?o) (place ?to))
  (not (action (status pending)))
  =>
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why placed))))

(defrule grasp-only
  ?g <- (goal (id ?id) (primitive GRASP) (phase holding))
  =>
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why holding))))

;; ---------------------------------------------------------------- finding: ATTEND to a thing
;; The robot knows only what it saw. To find a thing it goes to the likely places in turn (the
;; place it believes the thing at, the place it was told, then the furniture that keeps the
;; thing's categories, in the room asked about when there is one), nearest first, opens a
;; closed cabinet, looks (ATTEND), and stops when it sees the thing; when none is left it
;; says where it looked. A fetch whose thing is believed nowhere searches the same way.
(defrule find-thing "ATTEND to a thing of the house: find it"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive ATTEND) (actor robot) (from ?from) (to ?x) (phase start))
  (is (name ?x) (kind object))
  =>
  (modify ?g (phase searching))
  (bind ?here (sent-to-place))
  (if (and (eq ?from NIL) (neq ?here nil))
   then (start-search ?id ?x ?here TRUE)
   else (start-search ?id ?x ?from FALSE)))

(defrule find-held "a person, or the robot, holds the thing: nothing to search"
  (declare (salience 10))
  ?g <- (goal (id ?id) (primitive ATTEND) (to ?x) (phase searching))
  ?s <- (search (goal ?id) (thing ?x) (at nil))
  (at (thing ?x) (place ?holder))
  (is (name ?holder) (role person))
  =>
  (speak (str-cat (if (eq ?holder robot) then (str-cat "I have " (spoken ?x)) else (where-is ?x)) "."))
  (do-for-all-facts ((?c candidate)) (eq ?c:goal ?id) (retract ?c))
  (retract ?s)
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why found))))

(defrule search-seen "the robot believes the thing somewhere it has not looked in this search
  (seen before, or on the way): look there first"
  (declare (salience 15))
  (goal (id ?id) (phase searching))
  (search (goal ?id) (thing ?x) (room ?room) (looked $?looked))
  (at (thing ?t) (place ?p))
  (test (and (is-a ?t ?x) (not (member$ ?p ?looked)) (neq (place-node ?p) nil)
             (or (eq (kind-of ?p) furniture) (eq (kind-of ?p) room))
             (or (eq ?room nil) (eq ?p ?room)
                 (any-factp ((?k keeps)) (and (eq ?k:place ?p) (eq ?k:room ?room))))))
  (not (candidate (goal ?id) (place ?p) (rank 0)))
  =>
  (assert (candidate (goal ?id) (place ?p) (rank 0))))

(defrule search-next "go to the nearest place still to look at, the likeliest first"
  (goal (id ?id) (phase searching))
  ?s <- (search (goal ?id) (at nil))
  (candidate (goal ?id))
  (at (thing robot) (place ?here))
  (not (going (goal ?id)))
  (not (action (status pending)))
  =>
  (bind ?p (nearest-candidate ?id ?here))
  (modify ?s (at ?p))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule search-open "the place to look in is a closed cabinet: open it first"
  (declare (salience 5))
  (goal (id ?id) (phase searching))
  (search (goal ?id) (at ?p&~nil))
  (arrived ?id ?node)
  (door (of ?p) (state closed))
  (not (action (status pending)))
  =>
  (open-for ?id ?p))

(defrule search-look "ATTEND (ACTOR robot) (OBJECT eyes) (TO place): look at it"
  ?g <- (goal (id ?id) (phase searching))
  (search (goal ?id) (at ?p&~nil))
  ?a <- (arrived ?id ?node)
  (not (door (of ?p) (state closed)))
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?p)
  (act look eyes robot ?p)
  (modify ?g (phase looking-for)))

(defrule search-looked "the look is over: that place is searched"
  ?g <- (goal (id ?id) (phase looking-for))
  ?s <- (search (goal ?id) (at ?p&~nil) (looked $?l))
  (not (action (status pending)))
  (not (outcome))
  =>
  (do-for-all-facts ((?c candidate)) (and (eq ?c:goal ?id) (eq ?c:place ?p)) (retract ?c))
  (modify ?s (at nil) (looked ?l ?p))
  (modify ?g (phase searching)))

(defrule search-found "ATTEND: the robot saw the thing where it looked"
  (declare (salience 20))
  ?g <- (goal (id ?id) (primitive ATTEND) (phase searching))
  ?s <- (search (goal ?id) (thing ?x) (at nil) (looked $? ?p $?))
  (at (thing ?t) (place ?p))
  (test (is-a ?t ?x))
  (not (action (status pending)))
  =>
  (speak (str-cat "I found " (spoken ?t) " " (places-said ?p) "."))
  (do-for-all-facts ((?c candidate)) (eq ?c:goal ?id) (retract ?c))
  (retract ?s)
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why found))))

(defrule search-found-to-fetch "a fetch: the thing is believed somewhere now: go and take it"
  (declare (salience 20))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (phase searching))
  ?s <- (search (goal ?id) (thing ?x) (at nil))
  (at (thing ?x) (place ?p&~robot))
  (test (neq (place-node ?p) nil))
  (not (is (name ?p) (role person)))
  (not (action (status pending)))
  =>
  (do-for-all-facts ((?c candidate)) (eq ?c:goal ?id) (retract ?c))
  (modify ?g (phase fetching))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule search-found-one-to-fetch "a fetch of one thing of a class: the first seen where the robot
  looked is the one to take"
  (declare (salience 21))
  ?g <- (goal (id ?id) (primitive ATRANS|PTRANS|GRASP) (phase searching))
  ?s <- (search (goal ?id) (thing ?x) (at nil) (looked $? ?p $?))
  (test (a-class ?x))
  (at (thing ?t) (place ?p))
  (test (and (neq ?t ?x) (is-a ?t ?x) (neq (place-node ?p) nil)))
  (not (action (status pending)))
  =>
  (do-for-all-facts ((?c candidate)) (eq ?c:goal ?id) (retract ?c))
  (retract ?s)
  (modify ?g (object ?t) (phase fetching))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule search-failed "nowhere left to look: say where the robot looked"
  (declare (salience -5))
  ?g <- (goal (id ?id) (phase searching))
  ?s <- (search (goal ?id) (thing ?x) (at nil) (looked $?l))
  (not (candidate (goal ?id)))
  (not (going (goal ?id)))
  (not (action (status pending)))
  =>
  (retract ?s)
  (modify ?g (phase failed))
  (if (> (length$ ?l) 0)
   then (speak (str-cat "I looked " (places-said ?l) " and did not find " (spoken ?x) "."))
        (assert (done (goal ?id) (ok FALSE) (why not-found)))
   else (speak (str-cat "I do not know where to look for " (spoken ?x) "."))
        (assert (done (goal ?id) (ok FALSE) (why unknown-object)))))

;; ------------------------------------------------------- following, looking, speaking
(defrule follow-person "go with the father: PTRANS robot robot TO the father's place"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (to ?who) (leader nil) (phase start))
  (is (name ?who) (role person))
  (at (thing ?who) (place ?p))
  =>
  (modify ?g (phase going))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule look-here "ATTEND to any object after the command sent the robot somewhere: look there"
  (declare (salience 6))
  ?g <- (goal (id ?id) (primitive ATTEND) (actor robot) (to object) (phase start))
  (sent-to (place ?p))
  =>
  (subtask ATTEND robot eyes NIL ?p)
  (act look eyes robot ?p)
  (modify ?g (phase looking)))

(defrule look "ATTEND: turn the robot's eyes to the target"
  ?g <- (goal (id ?id) (primitive ATTEND) (actor robot) (to ?x) (phase start))
  =>
  (subtask ATTEND robot eyes NIL ?x)
  (act look eyes robot ?x)
  (modify ?g (phase looking)))

(defrule looked
  ?g <- (goal (id ?id) (primitive ATTEND) (phase looking))
  (not (action (status pending)))
  =>
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why looked))))

;; ------------------------------------------------------------------------------ questions
(defrule where-is "LOC (OBJECT x) (AT ?): answered from the world model"
  ?g <- (goal (id ?id) (primitive LOC) (object ?x) (phase start))
  (at (thing ?x) (place ?p))
  =>
  (speak (str-cat (where-is ?x) "."))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why answered))))

(defrule where-is-unknown
  ?g <- (goal (id ?id) (primitive LOC) (object ?x) (phase start))
  (not (at (thing ?x)))
  =>
  (speak (str-cat (where-is ?x) "."))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok FALSE) (why unknown))))

;; ------------------------------------------------------------- people: who is meant
;; A person named is known where they are (the VR system tracks people); what they look like
;; the robot knows only from its camera (the looks facts). A person described, not named
;; ("the waving person in the office"), is the person the robot has seen who fits; when it
;; has seen nobody who does, it goes to the room they are said to be in, looks round, and
;; takes the first who fits, or says it did not find them.
(deftemplate description "a person described (PERSON (GESTURE waving) (AT office)), by the id a
  goal's slot holds; nil where the command says nothing"
  (slot id) (slot name (default nil)) (slot pose (default nil)) (slot gesture (default nil))
  (slot colour (default nil)) (slot garment (default nil)) (slot at (default nil)))
(deftemplate looks "how the robot's camera saw a person (none where there is nothing to say)"
  (slot person) (slot pose) (slot gesture) (slot colour) (slot garment))
(deftemplate observe-looks "the camera saw a person anew: replaces the old looks"
  (slot person) (slot pose) (slot gesture) (slot colour) (slot garment))
(deftemplate seek "a goal's described person the robot has not seen: it goes to look for them"
  (slot goal) (slot description) (slot slot) (slot state (default going)))
(deftemplate message "what the robot is to say, worked out: said when it is with the person; ok
  FALSE for a refusal (the goal then fails, after the robot has said why); then listen: a
  question to them, whose answer the robot waits for (a quiz)"
  (slot goal) (slot text) (slot ok (default TRUE)) (slot then (default nil)))
(deftemplate knows "what the robot knows of itself, as it says it (its team's name, country,
  affiliation)" (slot question) (slot text))
(deftemplate quiz-list "the robot has the competition's quiz list: it asks a person for their
  question and answers it from the list" (slot size))
(deftemplate heard "what a person said when the robot asked them" (slot goal) (slot words))

(defrule observed-looks
  (declare (salience 100))
  ?o <- (observe-looks (person ?p) (pose ?po) (gesture ?ge) (colour ?c) (garment ?ga))
  =>
  (do-for-all-facts ((?l looks)) (eq ?l:person ?p) (retract ?l))
  (assert (looks (person ?p) (pose ?po) (gesture ?ge) (colour ?c) (garment ?ga)))
  (retract ?o))

(deffunction fits (?d ?person ?place)
  "Whether ?person, standing at ?place, fits description ?d as the robot saw them."
  (bind ?x (nth$ 1 (find-fact ((?f description)) (eq ?f:id ?d))))
  (bind ?seen (find-fact ((?f looks)) (eq ?f:person ?person)))
  (if (= (length$ ?seen) 0) then (return FALSE))
  (bind ?l (nth$ 1 ?seen))
  (foreach ?s (create$ pose gesture colour garment)
    (bind ?want (fact-slot-value ?x ?s))
    (if (and (neq ?want nil) (neq ?want (fact-slot-value ?l ?s))) then (return FALSE)))
  (bind ?at (fact-slot-value ?x at))
  (bind ?name (fact-slot-value ?x name))
  (and (or (eq ?name nil) (eq ?name ?person))
       (or (eq ?at nil) (eq ?at ?place) (eq (room-of ?place) ?at))))

(deffunction fitting (?d)
  "The people the robot has seen who fit ?d, in name order (the order Python asserts looks in)."
  (bind ?out (create$))
  (do-for-all-facts ((?l looks)) TRUE
    (bind ?where (find-fact ((?a at)) (eq ?a:thing ?l:person)))
    (if (and (> (length$ ?where) 0) (fits ?d ?l:person (fact-slot-value (nth$ 1 ?where) place)))
     then (bind ?out (create$ ?out ?l:person))))
  ?out)

(deffunction described-said (?d)
  "A description as the robot says it: 'Itzel', 'a person waving', 'a sitting person'."
  (bind ?x (nth$ 1 (find-fact ((?f description)) (eq ?f:id ?d))))
  (if (neq (fact-slot-value ?x name) nil)
   then (spoken (fact-slot-value ?x name))
   else (str-cat "a " (people-said -1 (fact-slot-value ?x pose) (fact-slot-value ?x gesture)
                                   (fact-slot-value ?x colour) (fact-slot-value ?x garment)))))

(deffunction seek-where (?d)
  "Where to look for a described person: the room they are said to be in (a place in a room:
  its room, looked round from the middle), else the room the robot is in."
  (bind ?at (fact-slot-value (nth$ 1 (find-fact ((?f description)) (eq ?f:id ?d))) at))
  (if (and (neq ?at nil) (neq (room-of ?at) nil)) then (room-of ?at) else (room-of robot)))

(defrule described-seen "the robot has seen someone who fits: the goal means them"
  (declare (salience 30))
  ?g <- (goal (id ?id) (phase start) (to ?d))
  (description (id ?d))
  (test (> (length$ (fitting ?d)) 0))
  =>
  (modify ?g (to (nth$ 1 (fitting ?d)))))

(defrule described-of-seen "a question about someone described whom the robot has seen (a count
  is of everyone who fits: it keeps the description)"
  (declare (salience 30))
  ?g <- (goal (id ?id) (phase start) (of ?d) (question ?q&~count))
  (description (id ?d))
  (test (> (length$ (fitting ?d)) 0))
  =>
  (modify ?g (of (nth$ 1 (fitting ?d)))))

(defrule described-from "a person described, to be guided or followed FROM a place: that is
  where they are said to be ('escort the person waving from the bathtub')"
  (declare (salience 35))
  (goal (id ?id) (phase start) (from ?from&~NIL) (object ?o) (leader ?l))
  ?d <- (description (id ?x&:(or (eq ?x ?o) (eq ?x ?l))) (at nil))
  (test (neq (place-node ?from) nil))
  =>
  (modify ?d (at ?from)))

(defrule described-person-seen "the person to guide or follow is described: the one seen who fits"
  (declare (salience 30))
  ?g <- (goal (id ?id) (phase start) (object ?o) (leader ?l))
  (description (id ?d&:(or (eq ?d ?o) (eq ?d ?l))))
  (test (> (length$ (fitting ?d)) 0))
  =>
  (if (eq ?d ?o)
   then (modify ?g (object (nth$ 1 (fitting ?d))))
   else (modify ?g (leader (nth$ 1 (fitting ?d))))))

(defrule seek-described-person "nobody seen fits the person to guide or follow: go and look"
  (declare (salience 25))
  ?g <- (goal (id ?id) (phase start) (object ?o) (leader ?l))
  (description (id ?d&:(or (eq ?d ?o) (eq ?d ?l))))
  (test (= (length$ (fitting ?d)) 0))
  =>
  (modify ?g (phase seeking))
  (assert (seek (goal ?id) (description ?d) (slot (if (eq ?d ?o) then object else leader))))
  (assert (going (goal ?id) (to (place-node (seek-where ?d))))))

(defrule seek-described "nobody the robot has seen fits: go and look where they are said to be"
  (declare (salience 25))
  ?g <- (goal (id ?id) (phase start) (to ?d))
  (description (id ?d))
  (test (= (length$ (fitting ?d)) 0))
  =>
  (modify ?g (phase seeking))
  (assert (seek (goal ?id) (description ?d) (slot to)))
  (assert (going (goal ?id) (to (place-node (seek-where ?d))))))

(defrule seek-described-of
  (declare (salience 25))
  ?g <- (goal (id ?id) (phase start) (of ?d) (question ?q&~count))
  (description (id ?d))
  (test (= (length$ (fitting ?d)) 0))
  =>
  (modify ?g (phase seeking))
  (assert (seek (goal ?id) (description ?d) (slot of)))
  (assert (going (goal ?id) (to (place-node (seek-where ?d))))))

(defrule seek-look "in the room: look round it (ATTEND to the room)"
  (goal (id ?id) (phase seeking))
  ?s <- (seek (goal ?id) (description ?d) (state going))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (bind ?room (seek-where ?d))
  (subtask ATTEND robot eyes NIL ?room)
  (act look eyes robot ?room)
  (modify ?s (state looking)))

(defrule seek-found "someone there fits: the goal goes on with them"
  ?g <- (goal (id ?id) (phase seeking))
  ?s <- (seek (goal ?id) (description ?d) (slot ?slot) (state looking))
  (not (action (status pending)))
  (not (outcome))
  (test (> (length$ (fitting ?d)) 0))
  =>
  (retract ?s)
  (bind ?who (nth$ 1 (fitting ?d)))
  (switch ?slot
    (case to then (modify ?g (phase start) (to ?who)))
    (case object then (modify ?g (phase start) (object ?who)))
    (case leader then (modify ?g (phase start) (leader ?who)))
    (default (modify ?g (phase start) (of ?who)))))

(defrule seek-failed "nobody there fits: say where it looked and for whom"
  ?g <- (goal (id ?id) (phase seeking))
  ?s <- (seek (goal ?id) (description ?d) (state looking))
  (not (action (status pending)))
  (not (outcome))
  (test (= (length$ (fitting ?d)) 0))
  =>
  (retract ?s)
  (bind ?at (fact-slot-value (nth$ 1 (find-fact ((?f description)) (eq ?f:id ?d))) at))
  (speak (str-cat "I looked " (places-said (seek-where ?d)) " and did not find " (described-said ?d)
                  (if (eq (kind-of ?at) furniture) then (str-cat " at " (spoken ?at)) else "") "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why not-found))))

;; ---------------------------------------------------------- meeting and finding a person
(defrule find-person "ATTEND to a person (find, meet): go to them and look at them"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive ATTEND) (actor robot) (to ?who&~robot) (phase start))
  (is (name ?who) (role person))
  (at (thing ?who) (place ?p))
  =>
  (modify ?g (phase meeting))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule find-person-nowhere "a person the robot has nowhere (not in the house)"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive ATTEND) (actor robot) (to ?who) (phase start))
  (is (name ?who) (role person))
  (not (at (thing ?who)))
  =>
  (speak (sentence (str-cat "I do not know where " (spoken ?who) " is")))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why nobody))))

(defrule meet-look "with the person: look at them (ATTEND)"
  ?g <- (goal (id ?id) (primitive ATTEND) (to ?who) (phase meeting))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?who)
  (act look eyes robot ?who)
  (modify ?g (phase meeting-look)))

(defrule met
  ?g <- (goal (id ?id) (primitive ATTEND) (to ?who) (phase meeting-look))
  (at (thing ?who) (place ?p))
  (not (action (status pending)))
  (not (outcome))
  =>
  (speak (str-cat "I found " (spoken ?who) " " (places-said (room-of ?p)) "."))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why found))))

;; -------------------------------------------------- telling, greeting, answering: SPEAK
;; The message is worked out first (said words, or the answer to a question, below); then
;; the robot goes to the person, turns to them (ATTEND) and says it to them. Someone the
;; model has nowhere hears nothing: the robot says why.
(defrule tell-message "SPEAK a message of words: the sentence to say"
  (declare (salience 10))
  (goal (id ?id) (primitive SPEAK) (actor robot) (object ?text) (question nil) (phase start))
  (test (neq ?text (sym-cat "?")))
  (not (message (goal ?id)))
  =>
  (assert (message (goal ?id) (text (sentence ?text)))))

(defrule tell-go "the person is known somewhere: go to them first"
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who&~robot) (phase start))
  (message (goal ?id))
  (is (name ?who) (role person))
  (at (thing ?who) (place ?p))
  =>
  (modify ?g (phase telling))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule tell-face "with the person: turn to them"
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase telling))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?who)
  (act look eyes robot ?who)
  (modify ?g (phase facing)))

(defrule tell-ask "a question to the person (their quiz question, please): ask, and listen"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase facing))
  ?m <- (message (goal ?id) (text ?text) (then listen))
  (not (action (status pending)))
  (not (outcome))
  =>
  (retract ?m)
  (speak-to ?text ?who)
  (act listen ?who robot nil)
  (modify ?g (phase listening)))

(defrule quiz-answer "heard their question: the list's answer, or that the robot does not know it"
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase listening))
  ?h <- (heard (goal ?id) (words ?w))
  (not (action (status pending)))
  =>
  (retract ?h)
  (bind ?a (if (eq ?w "") then "" else (quiz-answer ?w)))
  (if (neq ?a "")
   then (speak-to ?a ?who)
        (modify ?g (phase finished))
        (assert (done (goal ?id) (ok TRUE) (why said)))
   else (speak-to (if (eq ?w "") then "You did not ask me anything." else "Sorry, I do not know the answer to that question.") ?who)
        (modify ?g (phase failed))
        (assert (done (goal ?id) (ok FALSE) (why no-answer)))))

(defrule tell-say "SPEAK (ACTOR robot) (OBJECT words) (TO person)"
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase facing))
  ?m <- (message (goal ?id) (text ?text) (ok ?ok))
  (not (action (status pending)))
  (not (outcome))
  =>
  (retract ?m)
  (speak-to ?text ?who)
  (modify ?g (phase (if ?ok then finished else failed)))
  (assert (done (goal ?id) (ok ?ok) (why (if ?ok then said else no-answer)))))

(defrule tell-here "nobody of the house to go to (a speaker the scene does not place): say it here"
  (declare (salience -10))
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase start))
  ?m <- (message (goal ?id) (text ?text) (ok ?ok))
  (not (is (name ?who) (role person)))
  =>
  (retract ?m)
  (speak ?text)
  (modify ?g (phase (if ?ok then finished else failed)))
  (assert (done (goal ?id) (ok ?ok) (why (if ?ok then said else no-answer)))))

(defrule tell-nobody "a person the model has nowhere: the robot cannot reach them, and says so"
  (declare (salience -10))
  ?g <- (goal (id ?id) (primitive SPEAK) (to ?who) (phase start))
  ?m <- (message (goal ?id))
  (is (name ?who) (role person))
  (not (at (thing ?who)))
  =>
  (retract ?m)
  (speak (sentence (str-cat "I do not know where " (spoken ?who) " is, so I could not tell them")))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why nobody))))

(defrule answer-about-me "(ANSWER (QUESTION about-yourself)): what the robot is and does"
  ?g <- (goal (id ?id) (primitive SPEAK) (question about-yourself) (phase start))
  (not (message (goal ?id)))
  =>
  (assert (message (goal ?id) (text "I am a service robot: I find, fetch and carry things, and I take messages to people."))))

(defrule answer-known "(ANSWER (QUESTION team-name|team-country|team-affiliation)): what the robot
  knows of itself"
  ?g <- (goal (id ?id) (primitive SPEAK) (question ?q) (phase start))
  (knows (question ?q) (text ?text))
  (not (message (goal ?id)))
  =>
  (assert (message (goal ?id) (text ?text))))

(defrule answer-from-clock "(ANSWER (QUESTION time|today|tomorrow|day-of-week|day-of-month)): the
  robot's clock"
  ?g <- (goal (id ?id) (primitive SPEAK) (question ?q&time|today|tomorrow|day-of-week|day-of-month) (phase start))
  (not (message (goal ?id)))
  (test (neq (clock-said ?q) ""))
  =>
  (assert (message (goal ?id) (text (clock-said ?q)))))

(defrule answer-quiz "(ANSWER (QUESTION question)) of a person, with the quiz list: ask for their
  question, then answer it"
  ?g <- (goal (id ?id) (primitive SPEAK) (question question) (to ?who&~user) (phase start))
  (quiz-list)
  (not (message (goal ?id)))
  =>
  (assert (message (goal ?id) (text "What is your question?") (then listen))))

(defrule answer-unknowable "a question the robot has nothing to answer from: it says why, and the
  goal fails"
  (declare (salience -5))
  ?g <- (goal (id ?id) (primitive SPEAK)
              (question ?q&time|today|tomorrow|day-of-week|day-of-month|team-name|team-country|team-affiliation|question)
              (phase start))
  (not (message (goal ?id)))
  =>
  (bind ?why (switch ?q
    (case time then "Sorry, I cannot tell the time: I have no clock.")
    (case question then "Sorry, I cannot answer quiz questions: I know nothing to answer them from.")
    (case team-name then "Sorry, I cannot say: nobody told me my team's name.")
    (case team-country then "Sorry, I cannot say: nobody told me my team's country.")
    (case team-affiliation then "Sorry, I cannot say: nobody told me my team's affiliation.")
    (default "Sorry, I cannot say: I have no calendar.")))
  (assert (message (goal ?id) (text ?why) (ok FALSE))))

(defrule tell-what "SPEAK (OBJECT (ANSWER ...)): a question no rule here can work out"
  (declare (salience -20))
  ?g <- (goal (id ?id) (primitive SPEAK) (actor robot) (object ?text) (phase start))
  (not (message (goal ?id)))
  =>
  (speak "I do not know the answer to that.")
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why no-answer))))

;; --------------------------------------------------------------------------- counting
;; How many: the robot goes to the place (where the command sent it; else where it stands: the
;; furniture there, or the room), opens a shut cabinet, looks (a room: round it), and says how
;; many it sees, its beliefs just brought up to date by the look. People are counted by
;; description in the room they are said to be in.
(deftemplate counting "a count under way: the place it is of, and how far it has got"
  (slot goal) (slot where) (slot state (default going)))

(deffunction count-where ()
  (bind ?p (sent-to-place))
  (if (neq ?p nil) then ?p else (furniture-at (place-node robot))))

(defrule count-things "ANSWER (QUESTION count) (OF x): go to the place and look"
  ?g <- (goal (id ?id) (primitive SPEAK) (question count) (of ?x) (phase start))
  (not (description (id ?x)))
  (not (message (goal ?id)))
  =>
  (bind ?where (count-where))
  (assert (counting (goal ?id) (where ?where)))
  (modify ?g (phase counting))
  (assert (going (goal ?id) (to (place-node ?where)))))

(defrule count-people "ANSWER (QUESTION count) (OF (PERSON ...)): look round their room"
  ?g <- (goal (id ?id) (primitive SPEAK) (question count) (of ?d) (phase start))
  (description (id ?d))
  (not (message (goal ?id)))
  =>
  (bind ?room (seek-where ?d))
  (assert (counting (goal ?id) (where ?room)))
  (modify ?g (phase counting))
  (assert (going (goal ?id) (to (place-node ?room)))))

(defrule count-open "the place is a shut cabinet: open it to see inside"
  (declare (salience 5))
  (goal (id ?id) (phase counting))
  (counting (goal ?id) (where ?p) (state going))
  (arrived ?id ?)
  (door (of ?p) (state closed))
  (not (action (status pending)))
  =>
  (open-for ?id ?p))

(defrule count-look "ATTEND to the place: what is there is what the robot sees now, from its stop
  and from beside it (a survey: a count must not miss the thing behind another)"
  (goal (id ?id) (phase counting))
  ?c <- (counting (goal ?id) (where ?p) (state going))
  ?a <- (arrived ?id ?)
  (not (door (of ?p) (state closed)))
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?p)
  (act survey eyes robot ?p)
  (modify ?c (state looking)))

(defrule count-things-said "the things of the kind believed there, after the look"
  ?g <- (goal (id ?id) (phase counting) (question count) (of ?x))
  (not (description (id ?x)))
  ?c <- (counting (goal ?id) (where ?p) (state looking))
  (not (action (status pending)))
  (not (outcome))
  =>
  (bind ?n 0)
  (bind ?room (eq (kind-of ?p) room))
  (do-for-all-facts ((?a at))
      (and (is-a ?a:thing ?x) (eq (kind-of ?a:thing) object)
           (or (eq ?a:place ?p) (and ?room (neq ?a:place robot) (eq (room-of ?a:place) ?p))))
    (bind ?n (+ ?n 1)))
  (retract ?c)
  (assert (message (goal ?id) (text (str-cat "I see " (counted ?n ?x) " " (places-said ?p) "."))))
  (modify ?g (phase start)))

(defrule count-people-said "the people seen there who fit, after the look"
  ?g <- (goal (id ?id) (phase counting) (question count) (of ?d))
  (description (id ?d) (pose ?po) (gesture ?ge) (colour ?co) (garment ?ga) (at ?at))
  ?c <- (counting (goal ?id) (where ?p) (state looking))
  (not (action (status pending)))
  (not (outcome))
  =>
  (retract ?c)
  (assert (message (goal ?id) (text (str-cat "I see " (people-said (length$ (fitting ?d)) ?po ?ge ?co ?ga) " "
                                             (places-said (if (eq ?at nil) then ?p else ?at)) "."))))
  (modify ?g (phase start)))

;; ------------------------------------------------------------------- finding out
;; A question the robot cannot answer from what it has seen ("what is in the fridge?" before
;; it has been in the kitchen, "is the cupboard open?"): it goes and looks, as a count does,
;; and tells the one who asked. (ANSWER (QUESTION contents) (OF place)): what lies there, a
;; shut cabinet opened to see inside; (ANSWER (QUESTION door) (OF cabinet)): whether its door
;; is open, seen and left as it is.
(deffunction things-said ($?things) "'the bread, the cup and the onions'"
  (bind ?n (length$ ?things))
  (bind ?out "")
  (loop-for-count (?i 1 ?n)
    (bind ?out (str-cat ?out (if (= ?i 1) then "" else (if (= ?i ?n) then " and " else ", "))
                        (spoken (nth$ ?i ?things)))))
  ?out)

(defrule contents-go "what is on or in a place: go there and look"
  ?g <- (goal (id ?id) (primitive SPEAK) (question contents) (of ?p) (phase start))
  (not (message (goal ?id)))
  =>
  (assert (counting (goal ?id) (where ?p)))
  (modify ?g (phase counting))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule contents-said "the things believed there after the look, or nothing"
  ?g <- (goal (id ?id) (phase counting) (question contents) (of ?p))
  ?c <- (counting (goal ?id) (where ?p) (state looking))
  (not (action (status pending)))
  (not (outcome))
  =>
  (bind ?things (create$))
  (do-for-all-facts ((?a at)) (and (eq ?a:place ?p) (eq (kind-of ?a:thing) object))
    (bind ?things (create$ ?things ?a:thing)))
  (retract ?c)
  (assert (message (goal ?id) (text (if (= (length$ ?things) 0) then (str-cat "I see nothing " (places-said ?p) ".")
                                        else (str-cat "I see " (things-said ?things) " " (places-said ?p) ".")))))
  (modify ?g (phase start)))

(defrule door-go "whether a cabinet's door is open: go and see"
  ?g <- (goal (id ?id) (primitive SPEAK) (question door) (of ?p) (phase start))
  (not (message (goal ?id)))
  =>
  (modify ?g (phase seeing))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule door-look "there: look at it (ATTEND)"
  ?g <- (goal (id ?id) (phase seeing) (question door) (of ?p))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?p)
  (act look eyes robot ?p)
  (modify ?g (phase seen)))

(defrule door-said "the door as the robot saw it"
  ?g <- (goal (id ?id) (phase seen) (question door) (of ?p))
  (door (of ?p) (state ?s))
  (not (action (status pending)))
  (not (outcome))
  =>
  (assert (message (goal ?id) (text (sentence (str-cat (spoken ?p) " " (be ?p) " " ?s)))))
  (modify ?g (phase start)))

;; ------------------------------------------------------------------------- describing
;; A person's name, pose or gesture is said as the camera saw them (the robot goes to them
;; and looks first when it has not seen them); an object's property (the biggest, the
;; lightest...) compares the things the robot sees at the place, by the sizes and weights
;; of the scene (the measure facts: what SAPIEN builds each object with). A tie is said to
;; be one, and the goal fails: the robot cannot tell.

(deffunction person-where (?node)
  "Where a person stands, as said: 'at the piano', 'in the kitchen'."
  (bind ?f (furniture-at ?node))
  (if (eq (kind-of ?f) furniture) then (str-cat "at " (spoken ?f)) else (str-cat "in " (spoken ?f))))

(defrule describe-person-go "a question about a person the robot has not seen: go to them"
  ?g <- (goal (id ?id) (primitive SPEAK) (question name|pose|gesture) (of ?p) (phase start))
  (is (name ?p) (role person))
  (at (thing ?p))
  (not (looks (person ?p)))
  (not (message (goal ?id)))
  =>
  (modify ?g (phase describing))
  (assert (going (goal ?id) (to (place-node ?p)))))

(defrule describe-person-look "with them: look at them (ATTEND)"
  ?g <- (goal (id ?id) (phase describing) (of ?p))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask ATTEND robot eyes NIL ?p)
  (act look eyes robot ?p)
  (modify ?g (phase describing-look)))

(defrule describe-person-unseen "looked, and the camera did not see them: say so"
  ?g <- (goal (id ?id) (phase describing-look) (of ?p))
  (not (looks (person ?p)))
  (not (action (status pending)))
  (not (outcome))
  =>
  (assert (message (goal ?id) (ok FALSE)
                   (text (sentence (str-cat "I went to " (spoken ?p) " but could not see them well enough to tell")))))
  (modify ?g (phase start)))

(defrule describe-person "(ANSWER (QUESTION name|pose|gesture) (OF person)), as the robot saw them"
  ?g <- (goal (id ?id) (primitive SPEAK) (question ?q&name|pose|gesture) (of ?p) (phase start|describing-look))
  (looks (person ?p) (pose ?pose) (gesture ?gesture))
  (at (thing ?p) (place ?where))
  (not (message (goal ?id)))
  (not (action (status pending)))
  (not (outcome))
  =>
  (bind ?who (spoken ?p))
  (assert (message (goal ?id) (text (sentence (switch ?q
    (case name then (str-cat "the person " (person-where ?where) " is " ?who))
    (case pose then (str-cat ?who " is " ?pose))
    (default (str-cat ?who " is " (gesture-said ?gesture))))))))
  (modify ?g (phase start)))

(deffunction score (?thing ?q)
  "How much of what ?q asks for ?thing has: the largest score is the answer."
  (bind ?m (find-fact ((?f measure)) (eq ?f:thing ?thing)))
  (if (= (length$ ?m) 0) then (return nil))
  (bind ?m (nth$ 1 ?m))
  (switch ?q
    (case heaviest then (fact-slot-value ?m mass))
    (case lightest then (- 0 (fact-slot-value ?m mass)))
    (case smallest then (- 0 (fact-slot-value ?m volume)))
    (case thinnest then (- 0 (fact-slot-value ?m thickness)))
    (default (fact-slot-value ?m volume))))

(defrule compare-things "ANSWER (QUESTION heaviest...) (OF x): go to the place and look, as a count does"
  ?g <- (goal (id ?id) (primitive SPEAK) (question biggest|largest|smallest|heaviest|lightest|thinnest)
              (of ?x) (phase start))
  (not (description (id ?x)))
  (not (message (goal ?id)))
  =>
  (bind ?where (count-where))
  (assert (counting (goal ?id) (where ?where)))
  (modify ?g (phase counting))
  (assert (going (goal ?id) (to (place-node ?where)))))

(defrule compared "the thing seen there with the most of it; a tie, or nothing there, said so"
  ?g <- (goal (id ?id) (phase counting) (question ?q&biggest|largest|smallest|heaviest|lightest|thinnest) (of ?x))
  ?c <- (counting (goal ?id) (where ?p) (state looking))
  (not (action (status pending)))
  (not (outcome))
  =>
  (bind ?room (eq (kind-of ?p) room))
  (bind ?best nil) (bind ?top 0) (bind ?ties 0) (bind ?n 0)
  (do-for-all-facts ((?a at))
      (and (is-a ?a:thing ?x) (eq (kind-of ?a:thing) object) (neq (score ?a:thing ?q) nil)
           (or (eq ?a:place ?p) (and ?room (neq ?a:place robot) (eq (room-of ?a:place) ?p))))
    (bind ?s (score ?a:thing ?q))
    (bind ?n (+ ?n 1))
    (if (or (eq ?best nil) (> ?s ?top)) then (bind ?best ?a:thing) (bind ?top ?s) (bind ?ties 1)
     else (if (= ?s ?top) then (bind ?ties (+ ?ties 1)))))
  (retract ?c)
  (bind ?there (places-said ?p))
  (if (= ?n 0)
   then (assert (message (goal ?id) (ok FALSE) (text (str-cat "I see " (counted 0 ?x) " " ?there "."))))
   else (if (> ?ties 1)
    then (assert (message (goal ?id) (ok FALSE) (text (str-cat "I cannot tell which " (one-said ?x) " " ?there
                  " is the " ?q ": " (counted ?ties ?x) " I see there "
                  (switch ?q (case heaviest then "weigh the same") (case lightest then "weigh the same")
                             (case thinnest then "are as thin as each other") (default "are the same size")) "."))))
    else (assert (message (goal ?id) (text (sentence (str-cat "the " ?q " " (one-said ?x) " " ?there " is "
                                                          (spoken ?best))))))))
  (modify ?g (phase start)))

;; ------------------------------------------------------------------ opening and closing
;; Schank's PROPEL has no direction: the goal says the state its object is to end in, the CD's
;; (RESULT (STATE (OBJECT fridge) (VALUE open))) (docs/arenas.md). The robot goes to the
;; cabinet, and opens or closes its door unless it is so already. What it opened to take a
;; thing out, put one in or look inside, it closes when done there; a door it was told to open
;; stays open.
(defrule propel-go "PROPEL a cabinet to a state: go to it"
  ?g <- (goal (id ?id) (primitive PROPEL) (actor robot) (object ?box) (result open|closed) (phase start))
  (door (of ?box))
  =>
  (modify ?g (phase propelling))
  (assert (going (goal ?id) (to (place-node ?box)))))

(defrule propel-already "there, and the door is as asked already"
  (declare (salience 5))
  ?g <- (goal (id ?id) (primitive PROPEL) (object ?box) (result ?state) (phase propelling))
  ?a <- (arrived ?id ?)
  (door (of ?box) (state ?state))
  (not (action (status pending)))
  =>
  (retract ?a)
  (speak (sentence (str-cat (spoken ?box) " is " (if (eq ?state open) then "open" else "closed") " already")))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why already-there))))

(defrule propel-it "there: open or close the door"
  ?g <- (goal (id ?id) (primitive PROPEL) (object ?box) (result ?state) (phase propelling))
  ?a <- (arrived ?id ?)
  (door (of ?box) (state ~?state))
  (not (action (status pending)))
  =>
  (retract ?a)
  (propel ?box ?state)
  (modify ?g (phase propelled)))

(defrule propelled "the simulation shows the door as asked"
  ?g <- (goal (id ?id) (primitive PROPEL) (object ?box) (result ?state) (phase propelled))
  (door (of ?box) (state ?state))
  (not (action (status pending)))
  (not (outcome))
  =>
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why (if (eq ?state open) then opened else closed)))))

(defrule propel-which-way "a PROPEL of a cabinet that says no state: open it or close it? ask"
  ?g <- (goal (id ?id) (primitive PROPEL) (actor robot) (object ?box) (result nil) (phase start))
  (door (of ?box))
  =>
  (speak (str-cat "Do you want me to open " (spoken ?box) " or to close it?"))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why which-way))))

(defrule close-after-taking "the thing is in the hand: close what was opened to take it"
  (declare (salience 5))
  (goal (id ?id) (phase holding))
  ?o <- (opened (goal ?id) (of ?box))
  (door (of ?box) (state open))
  (not (action (status pending)))
  =>
  (retract ?o)
  (propel ?box closed))

(defrule close-after-putting "the thing is put in: close the door again"
  (declare (salience 5))
  (goal (id ?id) (primitive PTRANS) (object ?x) (to ?box) (phase placing))
  (at (thing ?x) (place ?box))
  ?o <- (opened (goal ?id) (of ?box))
  (door (of ?box) (state open))
  (not (action (status pending)))
  (not (outcome))
  =>
  (retract ?o)
  (propel ?box closed))

(defrule close-after-looking "looked inside, and there is nothing to take from it: close it"
  (declare (salience 25))
  (goal (id ?id) (primitive ?prim) (phase searching))
  (search (goal ?id) (thing ?x) (at nil) (looked $? ?p))
  ?o <- (opened (goal ?id) (of ?p))
  (door (of ?p) (state open))
  (not (action (status pending)))
  (not (outcome))
  (test (or (eq ?prim ATTEND) (not (any-factp ((?a at)) (and (eq ?a:place ?p) (is-a ?a:thing ?x))))))
  =>
  (retract ?o)
  (propel ?p closed))

(defrule close-after-counting "counted inside: close it before saying so"
  (declare (salience 5))
  (goal (id ?id) (phase counting))
  (counting (goal ?id) (where ?p) (state looking))
  ?o <- (opened (goal ?id) (of ?p))
  (door (of ?p) (state open))
  (not (action (status pending)))
  (not (outcome))
  =>
  (retract ?o)
  (propel ?p closed))

;; ------------------------------------------------------------------------------ guiding
;; (PTRANS (ACTOR robot) (OBJECT father) (TO kitchen)): the robot moves the person (docs/gpsr.md's
;; guide). It goes to them, turns to them and asks them to follow, leads (the person walks
;; behind it in SAPIEN), goes to the place and tells them they are there.
(defrule guide-go-to-them "PTRANS a person: go to them first"
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object ?who&~robot) (to ?to) (phase start))
  (is (name ?who) (role person))
  (at (thing ?who))
  (test (neq (place-node ?to) nil))
  =>
  (modify ?g (phase meeting-guest))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule guide-nobody "a person to guide whom the model has nowhere"
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object ?who&~robot) (phase start))
  (is (name ?who) (role person))
  (not (at (thing ?who)))
  =>
  (speak (sentence (str-cat "I do not know where " (spoken ?who) " is, so I cannot take them anywhere")))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why nobody))))

(defrule guide-ask "with them: ask them to follow, and lead"
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?who) (phase meeting-guest))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (speak-to "Please follow me." ?who)
  (act lead ?who robot ?who)
  (modify ?g (phase leading)))

(defrule guide-lead "they follow: go to the place"
  ?g <- (goal (id ?id) (primitive PTRANS) (to ?to) (phase leading))
  (not (action (status pending)))
  (not (outcome))
  =>
  (modify ?g (phase guiding))
  (assert (going (goal ?id) (to (place-node ?to)))))

(defrule guide-there "arrived with them: stop leading and tell them"
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?who) (to ?to) (phase guiding))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (act release ?who robot ?to)
  (speak-to (sentence (str-cat "here is " (spoken ?to))) ?who)
  (modify ?g (phase guided)))

(defrule guided
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?who) (phase guided))
  (not (action (status pending)))
  (not (outcome))
  =>
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why guided))))

;; ---------------------------------------------------------------------- moving furniture
;; (PTRANS (ACTOR robot) (OBJECT chair) (TO living-room)), the chair movable furniture (its
;; vocabulary category): the robot goes to it, takes hold of it, pushes it to the place and
;; lets go there. The model then has it where it was put: going to it goes there.
(defrule move-furniture "PTRANS movable furniture: go to it first"
  (declare (salience 7))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object ?x) (to ?to) (phase start))
  (is (name ?x) (kind furniture))
  (category (name ?x) (of movable))
  (test (neq (place-node ?to) nil))
  =>
  (modify ?g (phase to-furniture))
  (assert (going (goal ?id) (to (place-node ?x)))))

(defrule move-fixed-furniture "PTRANS of furniture the robot cannot push: say why"
  (declare (salience 7))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object ?x) (phase start))
  (is (name ?x) (kind furniture))
  (not (category (name ?x) (of movable)))
  =>
  (speak (str-cat "I cannot move " (spoken ?x) ": it is fixed in place."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why fixed))))

(defrule move-furniture-hold "at it: take hold of it"
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?x) (phase to-furniture))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (subtask GRASP robot ?x NIL robot-hand)
  (act hold ?x robot robot)
  (modify ?g (phase holding-furniture)))

(defrule move-furniture-push "holding it: push it to the place"
  ?g <- (goal (id ?id) (primitive PTRANS) (to ?to) (phase holding-furniture))
  (not (action (status pending)))
  (not (outcome))
  =>
  (modify ?g (phase pushing))
  (assert (going (goal ?id) (to (place-node ?to)))))

(defrule move-furniture-there "arrived with it: let go"
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?x) (to ?to) (phase pushing))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (act let-go ?x robot ?to)
  (modify ?g (phase pushed)))

(defrule moved-furniture
  ?g <- (goal (id ?id) (primitive PTRANS) (object ?x) (to ?to) (phase pushed))
  (not (action (status pending)))
  (not (outcome))
  =>
  (speak (str-cat "I moved " (spoken ?x) " to " (spoken ?to) "."))
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why moved))))

;; ---------------------------------------------------------------------------- following
;; (PTRANS (ACTOR robot) (OBJECT robot) (FROM f) (TO t) (INSTRUMENT (PTRANS (ACTOR who)))): the
;; robot goes where someone else walks. It finds them (a named person where the VR system
;; tracks them, a described one as a find does, above), goes to them, tells them it will
;; follow, and follows: the `follow` micro-instruction, during which they walk to TO (or, TO
;; NIL, to a place of their own) and the base keeps about a metre behind them on their way.
;; When they stop it says where they are.
(deffunction where-we-are (?node)
  "Where the robot stands, as said: 'at the workbench in the garage', 'in the patio'."
  (bind ?f (furniture-at ?node))
  (if (eq (kind-of ?f) furniture)
   then (str-cat (person-where ?node) " in " (spoken (room-of ?f)))
   else (person-where ?node)))

(defrule follow-go-to-them "a person to follow, known somewhere: go to them first"
  (declare (salience 10))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (leader ?who&~nil) (to ?to) (phase start))
  (is (name ?who) (role person))
  (at (thing ?who))
  (test (or (eq ?to NIL) (neq (place-node ?to) nil)))
  =>
  (modify ?g (phase meeting-leader))
  (assert (going (goal ?id) (to (place-node ?who)))))

(defrule follow-nowhere-known "follow someone to a place the robot does not know"
  (declare (salience 10))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (leader ~nil) (to ?to&~NIL) (phase start))
  (test (eq (place-node ?to) nil))
  =>
  (speak (str-cat "I do not know where the " ?to " " (be ?to) "."))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why unknown-place))))

(defrule follow-nobody "a person to follow whom the model has nowhere"
  (declare (salience 10))
  ?g <- (goal (id ?id) (primitive PTRANS) (actor robot) (object robot) (leader ?who&~nil) (phase start))
  (is (name ?who) (role person))
  (not (at (thing ?who)))
  =>
  (speak (sentence (str-cat "I do not know where " (spoken ?who) " is, so I cannot follow them")))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why nobody))))

(defrule follow-tell "with them: say it will follow them, and follow"
  ?g <- (goal (id ?id) (leader ?who) (to ?to) (phase meeting-leader))
  ?a <- (arrived ?id ?)
  (not (action (status pending)))
  =>
  (retract ?a)
  (speak-to "I will follow you." ?who)
  (act follow ?who robot (if (eq ?to NIL) then NIL else (place-node ?to)))
  (modify ?g (phase following)))

(defrule follow-lost "they got away: say so"
  (declare (salience 10))
  ?g <- (goal (id ?id) (leader ?who) (phase following))
  ?o <- (outcome (ok FALSE) (why ?why))
  ?a <- (action (op follow) (status failed))
  =>
  (retract ?o ?a)
  (speak (sentence (str-cat "I lost " (spoken ?who) " on the way")))
  (modify ?g (phase failed))
  (assert (done (goal ?id) (ok FALSE) (why ?why))))

(defrule followed "they stopped, the robot behind them: say where they are"
  ?g <- (goal (id ?id) (leader ?who) (phase following))
  (at (thing robot) (place ?here))
  (not (action (status pending)))
  (not (outcome))
  =>
  (speak-to (sentence (str-cat "we are " (where-we-are ?here))) ?who)
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why followed))))

;; ------------------------------------------------------------------------------ stopping
;; (STOP (ACTOR robot)): "halt", "stop it". The robot (Python) cancels the goal under way at
;; once, ending it `stopped`, drops those waiting, and tells these rules what it cancelled.
(deftemplate stopped "the goal that was under way when the robot was told to stop" (slot primitive))

(defrule stop "the goal under way was cancelled: say so"
  ?g <- (goal (id ?id) (primitive STOP) (phase start))
  (stopped)
  =>
  (speak "I stopped.")
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why stopped))))

(defrule stop-idle "nothing was under way"
  ?g <- (goal (id ?id) (primitive STOP) (phase start))
  (not (stopped))
  =>
  (speak "I was not doing anything.")
  (modify ?g (phase finished))
  (assert (done (goal ?id) (ok TRUE) (why idle))))
