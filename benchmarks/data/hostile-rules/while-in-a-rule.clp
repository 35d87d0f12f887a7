; A rule whose action never ends.
(defrule hang (goal) => (while TRUE))
