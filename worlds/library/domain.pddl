; Retrospective book cataloguing with FRIEND (Intelligent Object Anchoring using Relative
; Anchors, Section III): Tasks 1-5 per book. The user moves the robot between the book cart
; and the book holder; the robot takes a book from the cart's first shelf, places it on the
; holder, the holder opens it, the user catalogues it, the holder closes it, and the robot puts
; it back on the cart's second shelf. A finished cart is replaced by the next one (Sec. III).
(define (domain library)
  (:requirements :strips :typing :contingent)
  (:types book place load)
  (:constants cart holder - place)
  (:predicates
    (robot-at ?p - place)
    (on-shelf1 ?b - book)
    (on-shelf2 ?b - book)
    (holding ?b - book)
    (handempty)
    (on-holder ?b - book)
    (holder-free)
    (open ?b - book)
    (closed ?b - book)
    (catalogued ?b - book)
    (on-cart ?b - book ?l - load)
    (cart-present ?l - load)
    (next-cart ?l ?m - load))
  (:action user-moves-robot
    :parameters (?from ?to - place)
    :precondition (robot-at ?from)
    :effect (and (robot-at ?to) (not (robot-at ?from))))
  (:action take-from-cart
    :parameters (?b - book ?l - load)
    :precondition (and (robot-at cart) (cart-present ?l) (on-cart ?b ?l) (on-shelf1 ?b) (handempty))
    :effect (and (holding ?b) (not (on-shelf1 ?b)) (not (handempty))))
  (:action place-on-holder
    :parameters (?b - book)
    :precondition (and (robot-at holder) (holding ?b) (holder-free))
    :effect (and (on-holder ?b) (handempty) (not (holding ?b)) (not (holder-free))))
  (:action open-book
    :parameters (?b - book)
    :precondition (and (robot-at holder) (on-holder ?b) (closed ?b))
    :effect (and (open ?b) (not (closed ?b))))
  (:action catalog-book
    :parameters (?b - book)
    :precondition (and (robot-at holder) (on-holder ?b) (open ?b))
    :effect (catalogued ?b))
  (:action close-book
    :parameters (?b - book)
    :precondition (and (robot-at holder) (on-holder ?b) (open ?b) (catalogued ?b))
    :effect (and (closed ?b) (not (open ?b))))
  (:action take-from-holder
    :parameters (?b - book)
    :precondition (and (robot-at holder) (on-holder ?b) (closed ?b) (catalogued ?b) (handempty))
    :effect (and (holding ?b) (holder-free) (not (on-holder ?b)) (not (handempty))))
  (:action put-on-cart
    :parameters (?b - book ?l - load)
    :precondition (and (robot-at cart) (cart-present ?l) (on-cart ?b ?l) (holding ?b))
    :effect (and (on-shelf2 ?b) (handempty) (not (holding ?b))))
  (:action replace-cart
    :parameters (?l ?m - load)
    :precondition (and (robot-at cart) (cart-present ?l) (next-cart ?l ?m) (handempty) (holder-free))
    :effect (and (cart-present ?m) (not (cart-present ?l)))))
