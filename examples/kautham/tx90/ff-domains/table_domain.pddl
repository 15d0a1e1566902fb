; A fixed arm moving objects between spots of a table (tampbt's own example for the public
; Kautham TX90 problems; docs/kautham.md, "Configurations of our own").
(define (domain table)
  (:requirements :typing)
  (:types robot obstacle location)
  (:predicates (handEmpty) (holding ?rob - robot ?obs - obstacle)
               (in ?obs - obstacle ?loc - location))
  (:action pick
    :parameters (?rob - robot ?obs - obstacle ?from - location)
    :precondition (and (handEmpty) (in ?obs ?from))
    :effect (and (holding ?rob ?obs) (not (handEmpty)) (not (in ?obs ?from))))
  (:action place
    :parameters (?rob - robot ?obs - obstacle ?to - location)
    :precondition (holding ?rob ?obs)
    :effect (and (handEmpty) (in ?obs ?to) (not (holding ?rob ?obs)))))
