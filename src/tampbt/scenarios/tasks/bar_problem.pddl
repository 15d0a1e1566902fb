; A cola poured at the counter, then the bottle left there.
(define (problem pour-cola)
  (:domain bar)
  (:objects rob - robot
            cola water juice - drink
            start shelf counter table - place)
  (:init (robot-at rob start) (hand-empty rob)
         (on cola shelf) (on water shelf) (on juice shelf))
  (:goal (and (poured cola counter) (on cola counter))))
