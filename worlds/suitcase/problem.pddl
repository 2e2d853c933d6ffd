; A is a large green suitcase, B and C are small black ones. The world model holds nothing
; about labels: exactly one of B and C carries a white label (which one is unknown), and
; nothing is known of A's label either.
(define (problem suitcase-1)
  (:domain suitcase)
  (:objects a b c - suitcase)
  (:init
    (large a) (green a)
    (small b) (black b)
    (small c) (black c)
    (unknown (white-label a))
    (oneof (white-label c) (white-label b)))
  (:goal (exists (?x - suitcase)
           (and (small ?x) (black ?x) (white-label ?x) (near ?x)))))
