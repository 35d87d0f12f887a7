; A global whose value never comes: the engine hangs while the file loads.
(defglobal ?*x* = (progn (while TRUE) 1))
