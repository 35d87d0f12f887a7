; A multifield tripled until memory runs out (faster than the string).
(defrule swell (goal) => (bind ?s (create$ a b c d)) (while TRUE (bind ?s (create$ ?s ?s ?s))))
