; A fixed arm moving chess pieces between squares, then folding up out of the way
; (tampbt's own example for the public Kautham chess problems; docs/kautham.md,
; "Configurations of our own"). retractarm is one of ktmpb's own actions: its
; configuration's <Retractarm> entry gives the arm's start and end controls.
(define (domain chess)
  (:requirements :typing)
  (:types robot obstacle location armpose)
  (:constants work rest - armpose)
  (:predicates (handEmpty) (holding ?rob - robot ?obs - obstacle)
               (in ?obs - obstacle ?loc - location) (armat ?rob - robot ?p - armpose))
  (:action pick
    :parameters (?rob - robot ?obs - obstacle ?from - location)
    :precondition (and (handEmpty) (in ?obs ?from) (armat ?rob work))
    :effect (and (holding ?rob ?obs) (not (handEmpty)) (not (in ?obs ?from))))
  (:action place
    :parameters (?rob - robot ?obs - obstacle ?to - location)
    :precondition (holding ?rob ?obs)
    :effect (and (handEmpty) (in ?obs ?to) (not (holding ?rob ?obs))))
  (:action retractarm
    :parameters (?rob - robot ?from - armpose ?to - armpose)
    :precondition (and (handEmpty) (armat ?rob ?from))
    :effect (and (armat ?rob ?to) (not (armat ?rob ?from)))))
