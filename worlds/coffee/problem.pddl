; Two cups on the kitchen table; one holds coffee, the other chocolate.
(define (problem coffee-1)
  (:domain coffee)
  (:objects cup1 cup2 - cup)
  (:init
    (on-table cup1) (on-table cup2) (handempty)
    (oneof (coffee cup1) (coffee cup2)))
  (:goal (exists (?c - cup) (and (holding ?c) (coffee ?c)))))
