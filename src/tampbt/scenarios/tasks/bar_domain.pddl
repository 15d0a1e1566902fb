; Bar: the bartender's Move, Pick and Place plus three user-defined kinds (bar_tamp.xml):
; approach (the drink held over the glass area), pour, retract (the arm back).
(define (domain bar)
  (:requirements :strips :typing)
  (:types robot drink place - object)
  (:predicates (robot-at ?r - robot ?p - place)
               (on ?d - drink ?p - place)
               (holding ?r - robot ?d - drink)
               (hand-empty ?r - robot)
               (over ?d - drink ?p - place)
               (pouring ?d - drink ?p - place)
               (poured ?d - drink ?p - place))
  (:action move
    :parameters (?r - robot ?from - place ?to - place)
    :precondition (robot-at ?r ?from)
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?to)))
  (:action pick
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (robot-at ?r ?p) (on ?d ?p) (hand-empty ?r))
    :effect (and (holding ?r ?d) (not (on ?d ?p)) (not (hand-empty ?r))))
  (:action approach
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (robot-at ?r ?p) (holding ?r ?d))
    :effect (over ?d ?p))
  (:action pour
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (holding ?r ?d) (over ?d ?p))
    :effect (pouring ?d ?p))
  ; the perceived (over) changes while the arm backs off: retract needs only bookkeeping
  (:action retract
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (holding ?r ?d) (pouring ?d ?p))
    :effect (and (not (over ?d ?p)) (not (pouring ?d ?p)) (poured ?d ?p)))
  (:action place
    :parameters (?r - robot ?d - drink ?p - place)
    :precondition (and (robot-at ?r ?p) (holding ?r ?d))
    :effect (and (on ?d ?p) (hand-empty ?r) (not (holding ?r ?d)))))
