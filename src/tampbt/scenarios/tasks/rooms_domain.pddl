; Rooms: a robot without an arm moves between rooms and carries crates (it picks by
; attaching them), as the Kautham Table_Rooms problems.
(define (domain rooms)
  (:requirements :strips :typing)
  (:types robot crate room - object)
  (:predicates (at ?r - robot ?m - room)
               (in ?c - crate ?m - room)
               (holding ?r - robot ?c - crate)
               (handEmpty ?r - robot))
  (:action move
    :parameters (?r - robot ?from - room ?to - room)
    :precondition (at ?r ?from)
    :effect (and (not (at ?r ?from)) (at ?r ?to)))
  (:action pick
    :parameters (?r - robot ?c - crate ?m - room)
    :precondition (and (at ?r ?m) (in ?c ?m) (handEmpty ?r))
    :effect (and (holding ?r ?c) (not (in ?c ?m)) (not (handEmpty ?r))))
  (:action place
    :parameters (?r - robot ?c - crate ?m - room)
    :precondition (and (at ?r ?m) (holding ?r ?c))
    :effect (and (in ?c ?m) (handEmpty ?r) (not (holding ?r ?c)))))
