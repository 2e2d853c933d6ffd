; The suitcase domain of Coradeschi & Saffiotti, Section 4.1: three suitcases; labels can be
; perceived only from close by, so the robot must go near a suitcase before observing it.
(define (domain suitcase)
  (:requirements :strips :typing :conditional-effects :contingent)
  (:types suitcase)
  (:predicates
    (small ?x - suitcase) (large ?x - suitcase)
    (black ?x - suitcase) (green ?x - suitcase)
    (white-label ?x - suitcase)
    (near ?x - suitcase))
  (:action gonear
    :parameters (?x - suitcase)
    :effect (and (near ?x)
                 (forall (?y - suitcase) (when (not (= ?y ?x)) (not (near ?y))))))
  (:action observe
    :parameters (?x - suitcase)
    :precondition (near ?x)
    :observe (white-label ?x)))
