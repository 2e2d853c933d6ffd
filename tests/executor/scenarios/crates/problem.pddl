(define (problem crates-1) (:domain crates)
  (:objects me - robot left right - crate)
  (:init (blue left) (blue right) (oneof (marked left) (marked right)))
  (:goal (exists (?x - crate) (and (marked ?x) (near me ?x)))))
