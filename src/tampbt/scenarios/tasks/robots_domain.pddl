; Pick and place with one fixed arm: the built-in robots' task (xarm-table, kuka-gripper).
(define (domain robots)
  (:requirements :strips :typing)
  (:types robot item area - object)
  (:predicates (in ?i - item ?a - area) (holding ?r - robot ?i - item) (hand-empty ?r - robot))
  (:action pick
    :parameters (?r - robot ?i - item ?a - area)
    :precondition (and (in ?i ?a) (hand-empty ?r))
    :effect (and (holding ?r ?i) (not (in ?i ?a)) (not (hand-empty ?r))))
  (:action place
    :parameters (?r - robot ?i - item ?a - area)
    :precondition (holding ?r ?i)
    :effect (and (in ?i ?a) (hand-empty ?r) (not (holding ?r ?i)))))
