; "Fetch my cup of coffee" (Coradeschi & Saffiotti, Section 1): two cups look alike; only the
; electronic nose, which works near a cup, tells coffee from chocolate.
(define (domain coffee)
  (:requirements :strips :typing :conditional-effects :contingent)
  (:types cup)
  (:predicates
    (coffee ?c - cup)
    (near ?c - cup)
    (on-table ?c - cup)
    (holding ?c - cup)
    (handempty))
  (:action gonear
    :parameters (?c - cup)
    :effect (and (near ?c)
                 (forall (?d - cup) (when (not (= ?d ?c)) (not (near ?d))))))
  (:action smell
    :parameters (?c - cup)
    :precondition (near ?c)
    :observe (coffee ?c))
  (:action grasp
    :parameters (?c - cup)
    :precondition (and (near ?c) (on-table ?c) (handempty))
    :effect (and (holding ?c) (not (on-table ?c)) (not (handempty))))
  (:action release
    :parameters (?c - cup)
    :precondition (and (near ?c) (holding ?c))
    :effect (and (on-table ?c) (handempty) (not (holding ?c)))))
