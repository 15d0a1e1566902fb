; Bartender: a mobile manipulator serves drinks from a shelf to a counter.
(define (domain bartender)
  (:requirements :strips :typing)
  (:types robot drink place - object)
  (:predicates (robot-at ?r - robot ?p - place)
               (on ?d - drink ?p - place)
               (holding ?r - robot ?d - drink)
               (hand-empty ?r - robot))
  (:action move
    :parameters (?r - robot ?from - place ?to - place)
    :precondition (robot-at ?r ?from)
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?to)))
  (:action pick
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (robot-at ?r ?p) (on ?d ?p) (hand-empty ?r))
    :effect (and (holding ?r ?d) (not (on ?d ?p)) (not (hand-empty ?r))))
  (:action place
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (robot-at ?r ?p) (holding ?r ?d))
    :effect (and (on ?d ?p) (hand-empty ?r) (not (holding ?r ?d)))))
