; The order: a cola and a juice, to the counter.
(define (problem serve-order)
  (:domain bartender)
  (:objects rob - robot
            cola water juice - drink
            start shelf counter table - place)
  (:init (robot-at rob start) (hand-empty rob)
         (on cola shelf) (on water shelf) (on juice shelf))
  (:goal (and (on cola counter) (on juice counter))))
