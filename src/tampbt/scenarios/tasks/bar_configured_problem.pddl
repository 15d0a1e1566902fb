; A cola to the counter, every action given its configurations (bar_configured_tamp.xml).
(define (problem serve-order)
  (:domain bartender)
  (:objects rob - robot
            cola water juice - drink
            start shelf counter table - place)
  (:init (robot-at rob start) (hand-empty rob)
         (on cola shelf) (on water shelf) (on juice shelf))
  (:goal (on cola counter)))
