;;; Multimodal fusion (Savage et al., section 2.3): the NIL slots of a spoken command are
;;; filled by CDs of other modalities close in time, and FROM by the world state.
;;; "Put the newspaper over there" + pointing at the coffee table becomes
;;; (PTRANS (ACTOR robot) (OBJECT newspaper) (FROM <where it lies>) (TO coffee-table)).
;;; When two targets compete, or none fits, the robot asks instead of guessing.

;; How far from the utterance a gesture still counts, in seconds: pointing may come before
;; the words, while they are said, or just after them.
(deftemplate fusion-window (slot before) (slot after))
(deffacts fusion-settings (fusion-window (before 3.0) (after 2.0)))

;; The command being fused: its slots, NIL where the words left them open. `time` and `end`
;; are when the utterance began and ended (the speech record's, or its end estimated from the
;; words: docs/formats.md).
;; `leader`: who the robot follows (the CD's INSTRUMENT (PTRANS (ACTOR x))), else NIL; a slot
;; holding a person described, not named, is `described`; one holding words or an act (a
;; message, the answer to a question to be found out) is `said`. `deixis`: how the words
;; pointed: this (the thing at hand), that (a thing shown), it (a thing said before), or NIL.
(deftemplate command
  (slot id) (slot time) (slot end) (slot speaker)
  (slot primitive) (slot actor) (slot object) (slot from) (slot to) (slot leader (default NIL))
  (slot deixis (default NIL)))
;; What the speaker holds (the world state): what "this" means in their hand.
(deftemplate held (slot thing) (slot by))
;; The speaker's answer to the robot's question about this command ("the cup"), with its role.
(deftemplate answer (slot name) (slot role))
;; A gesture: an ATTEND percept of the speaker, one thing it may mean and that thing's role
;; (object, place or person: what a command does with it, the vocabulary's Role), with its
;; likelihood given the ray (perception's, 1 for what the ray meets; one fact per thing and
;; role: a movable furniture item, a chair, is an object and a place).
(deftemplate gesture (slot id) (slot time) (slot actor) (slot target) (slot role) (slot weight (default 1.0)))
;; Pointing is rough: a thing is taken when it is this many times likelier than every other
;; thing of the role the slot needs that a gesture in the window may mean; two closer than
;; that make the robot ask.
(deftemplate pointing-odds (slot commit))
(deffacts pointing-settings (pointing-odds (commit 3.0)))
;; Something said before, most recent last: what "it" can mean without a gesture.
(deftemplate mentioned (slot name) (slot role) (slot time))
;; The world state: where each thing or agent is; which room each furniture item stands in.
(deftemplate at (slot thing) (slot place))
(deftemplate within (slot thing) (slot room))
;; The answers.
(deftemplate filled (slot slot) (slot value) (slot how))
(deftemplate ask (slot slot) (slot why) (multislot options))
;; What the robot says when it must ask; ~1 and ~2 stand for the competing options, as the
;; robot names them ("the cup", "John").
(deftemplate question (slot slot) (slot why) (slot text))
(deffacts questions
  (question (slot object) (why two-targets) (text "Which one do you mean, ~1 or ~2?"))
  (question (slot object) (why nothing-fits) (text "What do you mean? Please point at it."))
  (question (slot to) (why two-targets) (text "Where do you mean, ~1 or ~2?"))
  (question (slot to) (why two-people) (text "Who do you mean, ~1 or ~2?"))
  (question (slot to) (why nothing-fits) (text "Where do you mean? Please point at the place."))
  (question (slot to) (why nobody-fits) (text "Who do you mean? Please point at them.")))

(defrule gesture-in-window
  "A gesture of the speaker within the window of the command: found before any slot is filled."
  (declare (salience 10))
  (command (id ?c) (time ?t) (end ?e) (speaker ?who))
  (fusion-window (before ?b) (after ?a))
  (gesture (id ?g) (time ?gt&:(and (>= ?gt (- ?t ?b)) (<= ?gt (+ ?e ?a)))) (actor ?who))
  =>
  (assert (near ?g)))

;; ------------------------------------------------------------------ slots from pointing
;; Which role a NIL slot takes from pointing, and why the robot asks when two compete.
(deftemplate wants (slot slot) (slot role) (slot why))

(defrule object-wants-pointing
  (command (object NIL) (primitive ~ISA))
  =>
  (assert (wants (slot object) (role object) (why two-targets))))

(defrule place-wants-pointing
  (command (primitive PTRANS) (to NIL))
  =>
  (assert (wants (slot to) (role place) (why two-targets))))

(defrule person-wants-pointing
  (command (primitive ATRANS|SPEAK) (to NIL))
  =>
  (assert (wants (slot to) (role person) (why two-people))))

(defrule the-room-around-it
  "A room shown beside a furniture item in it, about as likely, is no other place: 'go there'
  at the kitchen floor by the counter means the counter's end of the kitchen, not a choice
  between them."
  (declare (salience 8))
  (pointing-odds (commit ?k))
  (near ?h) (gesture (id ?h) (target ?room) (role place) (weight ?w))
  (near ?g) (gesture (id ?g) (target ?f&~?room) (role place) (weight ?v&:(>= (* ?k ?v) ?w)))
  (within (thing ?f) (room ?room))
  =>
  (assert (around ?h)))

(defrule slot-from-answer
  "What the speaker named when the robot asked: said, so surer than any gesture."
  (declare (salience 5))
  (wants (slot ?s) (role ?r))
  (answer (name ?x) (role ?r))
  (not (filled (slot ?s)))
  =>
  (assert (filled (slot ?s) (value ?x) (how answer))))

(defrule anything-from-pointing
  "'What is that?' asks about whatever the gesture shows: a thing, a furniture item, a
  person; the likeliest, far likelier than every other thing shown (a cup on the table
  and the table compete: the robot asks which)."
  (command (primitive ISA) (object NIL))
  (pointing-odds (commit ?k))
  (near ?g) (gesture (id ?g) (target ?x) (weight ?w))
  (not (and (near ?h) (gesture (id ?h) (target ~?x) (weight ?v&:(> (* ?k ?v) ?w)))))
  (not (filled (slot object)))
  =>
  (assert (filled (slot object) (value ?x) (how pointing))))

(defrule anything-two-candidates
  "'What is that?' with two things shown too close to tell apart, whatever their roles."
  (command (primitive ISA) (object NIL))
  (pointing-odds (commit ?k))
  (near ?g) (gesture (id ?g) (target ?x) (weight ?w))
  (not (and (near ?i) (gesture (id ?i) (target ~?x) (weight ?u&:(> ?u ?w)))))
  (near ?h) (gesture (id ?h) (target ?y&~?x) (weight ?v&:(and (<= ?v ?w) (>= (* ?k ?v) ?w))))
  (not (and (near ?j) (gesture (id ?j) (target ~?x&~?y) (weight ?u&:(> ?u ?v)))))
  (not (filled (slot object)))
  (not (ask (slot object)))
  =>
  (assert (ask (slot object) (why two-targets) (options ?x ?y))))

(defrule object-in-hand
  "'Take this to the kitchen' said holding the mail: this is the mail. Not a thing brought
  to the one who holds it."
  (declare (salience 5))
  (command (object NIL) (deixis this) (speaker ?who) (to ?to&~?who) (primitive PTRANS|ATRANS|GRASP|PROPEL|ATTEND|ISA))
  (held (thing ?x) (by ?who))
  (not (held (thing ~?x) (by ?who)))
  (not (filled (slot object)))
  =>
  (assert (filled (slot object) (value ?x) (how held))))

(defrule slot-from-pointing
  "A thing of the role the slot needs, far likelier than every other such thing shown."
  (wants (slot ?s) (role ?r))
  (pointing-odds (commit ?k))
  (near ?g) (not (around ?g)) (gesture (id ?g) (target ?x) (role ?r) (weight ?w))
  (not (and (near ?h) (not (around ?h)) (gesture (id ?h) (target ~?x) (role ?r) (weight ?v&:(> (* ?k ?v) ?w)))))
  (not (filled (slot ?s)))
  =>
  (assert (filled (slot ?s) (value ?x) (how pointing))))

(defrule slot-two-candidates
  "The likeliest thing and the next: too close to tell apart."
  (wants (slot ?s) (role ?r) (why ?why))
  (pointing-odds (commit ?k))
  (near ?g) (not (around ?g)) (gesture (id ?g) (target ?x) (role ?r) (weight ?w))
  (not (and (near ?i) (not (around ?i)) (gesture (id ?i) (target ~?x) (role ?r) (weight ?u&:(> ?u ?w)))))
  (near ?h) (not (around ?h)) (gesture (id ?h) (target ?y&~?x) (role ?r)
                                       (weight ?v&:(and (<= ?v ?w) (>= (* ?k ?v) ?w))))
  (not (and (near ?j) (not (around ?j)) (gesture (id ?j) (target ~?x&~?y) (role ?r) (weight ?u&:(> ?u ?v)))))
  (not (filled (slot ?s)))
  (not (ask (slot ?s)))
  =>
  (assert (ask (slot ?s) (why ?why) (options ?x ?y))))

(defrule object-from-mention
  "No gesture names an object: 'it' is what was said last ('that' is what was shown: asked)."
  (declare (salience -10))
  (command (object NIL) (time ?t) (deixis ~that))
  (not (and (near ?g) (gesture (id ?g) (role object))))
  (mentioned (name ?x) (role object) (time ?m&:(< ?m ?t)))
  (not (mentioned (role object) (time ?n&:(and (> ?n ?m) (< ?n ?t)))))
  (not (filled (slot object)))
  (not (ask (slot object)))
  =>
  (assert (filled (slot object) (value ?x) (how mentioned))))

;; ------------------------------------------------------------------ FROM from the world
(defrule robot-from-where-it-stands
  "FROM of the robot going somewhere; not when it follows someone: that FROM is theirs"
  (command (actor robot) (object robot) (from NIL) (leader NIL))
  (at (thing robot) (place ?p))
  =>
  (assert (filled (slot from) (value ?p) (how world))))

(defrule object-from-where-it-lies
  "FROM of a thing moved or handed over is where the world model has it."
  (declare (salience -20))
  (command (object ?o&~NIL&~robot) (from NIL) (primitive PTRANS|ATRANS|GRASP))
  (at (thing ?o) (place ?p))
  (not (filled (slot from)))
  =>
  (assert (filled (slot from) (value ?p) (how world))))

(defrule pointed-object-from-where-it-lies
  (declare (salience -20))
  (command (object NIL) (from NIL) (primitive PTRANS|ATRANS|GRASP))
  (filled (slot object) (value ?o))
  (at (thing ?o) (place ?p))
  (not (filled (slot from)))
  =>
  (assert (filled (slot from) (value ?p) (how world))))

;; ----------------------------------------------------------------------- nothing fits
(defrule object-unknown
  (declare (salience -30))
  (command (object NIL) (primitive ATRANS|PTRANS|GRASP|PROPEL|ATTEND|ISA))
  (not (filled (slot object)))
  (not (ask (slot object)))
  =>
  (assert (ask (slot object) (why nothing-fits))))

(defrule person-unknown
  "TO NIL of a hand-over or a message: to whom?"
  (declare (salience -30))
  (command (to NIL) (primitive ATRANS|SPEAK))
  (not (filled (slot to)))
  (not (ask (slot to)))
  =>
  (assert (ask (slot to) (why nobody-fits))))

(defrule place-unknown
  "TO NIL: where? Not when the robot follows someone: they know where they are going"
  (declare (salience -30))
  (command (to NIL) (primitive PTRANS) (leader NIL))
  (not (filled (slot to)))
  (not (ask (slot to)))
  =>
  (assert (ask (slot to) (why nothing-fits))))
