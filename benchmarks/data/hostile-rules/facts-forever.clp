; A rule asserting new facts for ever (each one different, so none merge).
(deftemplate tally (slot n))
(defrule count-on (goal) => (bind ?i 0) (while TRUE (assert (tally (n ?i))) (bind ?i (+ ?i 1))))
