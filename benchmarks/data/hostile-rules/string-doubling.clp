; A string doubled until memory runs out.
(defrule grow (goal) => (bind ?s "x") (while TRUE (bind ?s (str-cat ?s ?s))))
