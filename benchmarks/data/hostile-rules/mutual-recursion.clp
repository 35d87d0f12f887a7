; Two deffunctions calling each other without end.
(deffunction ping (?n))
(deffunction pong (?n) (ping (+ ?n 1)))
(deffunction ping (?n) (pong (+ ?n 1)))
(defrule rally (goal) => (ping 1))
