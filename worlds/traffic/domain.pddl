; The UAV task of Coradeschi & Saffiotti, Section 4.2: a helicopter follows a car along
; the road network. Roads are directed edges between nodes; a car moves only along the
; road it is on (it changes road only at a node two roads share), so following it from
; one node to the next keeps it on its road.
(define (domain traffic)
  (:requirements :strips :typing)
  (:types car node)
  (:predicates
    (road ?from ?to - node)
    (at ?c - car ?n - node)
    (followed ?c - car ?n - node))
  (:action follow
    :parameters (?c - car ?from ?to - node)
    :precondition (and (at ?c ?from) (road ?from ?to))
    :effect (and (at ?c ?to) (not (at ?c ?from)) (followed ?c ?to))))
