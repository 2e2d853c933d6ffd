; The suitcase problem as the seed paper states it (Coradeschi & Saffiotti, Section 4.1):
; "the world model does not contain any information about labels", so any of the three
; suitcases may carry a white label, or none. Unlike problem.pddl there is no oneof: in the
; worlds where neither B nor C has a label no plan exists, and the plan ends in (:fail)
; there (anchorplan plan --allow-fail).
(define (problem suitcase-seed)
  (:domain suitcase)
  (:objects a b c - suitcase)
  (:init
    (large a) (green a)
    (small b) (black b)
    (small c) (black c)
    (unknown (white-label a))
    (unknown (white-label b))
    (unknown (white-label c)))
  (:goal (exists (?x - suitcase)
           (and (small ?x) (black ?x) (white-label ?x) (near ?x)))))
