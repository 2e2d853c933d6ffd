; car1 enters on the lower road at its west end and passes under the bridge; car2 drives
; the upper road over the bridge. The roads share no node. Task: follow car1 to the east
; end of its road.
(define (problem follow-car1)
  (:domain traffic)
  (:objects
    car1 car2 - car
    west under-bridge east south on-bridge north - node)
  (:init
    (road west under-bridge) (road under-bridge east)
    (road south on-bridge) (road on-bridge north)
    (at car1 west) (at car2 south))
  (:goal (followed car1 east)))
