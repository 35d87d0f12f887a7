; A deffunction that calls itself without end: the C stack overflows.
(deffunction deeper (?n) (deeper (+ ?n 1)))
(defrule dive (goal) => (deeper 1))
