; Blocks world on regions: a block stands on a surface (the table, the tower's base) or on
; the region on top of another block (a region that follows its block, docs/scene.md).
(define (domain tower)
  (:requirements :strips :typing)
  (:types robot block region - object
          surface top - region)
  (:predicates (on ?b - block ?g - region)        ; the block rests in the region (perceived)
               (holding ?r - robot ?b - block)
               (hand-empty ?r - robot)
               (clear ?b - block)                 ; nothing on it, not in the hand (perceived)
               (top-of ?t - top ?b - block))      ; static: region ?t is on top of ?b
  (:action pick
    :parameters (?r - robot ?b - block ?s - surface)
    :precondition (and (on ?b ?s) (clear ?b) (hand-empty ?r))
    :effect (and (holding ?r ?b) (not (on ?b ?s)) (not (clear ?b)) (not (hand-empty ?r))))
  (:action place
    :parameters (?r - robot ?b - block ?s - surface)
    :precondition (holding ?r ?b)
    :effect (and (on ?b ?s) (clear ?b) (hand-empty ?r) (not (holding ?r ?b))))
  (:action unstack
    :parameters (?r - robot ?b - block ?t - top ?u - block)
    :precondition (and (on ?b ?t) (top-of ?t ?u) (clear ?b) (hand-empty ?r))
    :effect (and (holding ?r ?b) (clear ?u) (not (on ?b ?t)) (not (clear ?b))
                 (not (hand-empty ?r))))
  (:action stack
    :parameters (?r - robot ?b - block ?t - top ?u - block)
    :precondition (and (holding ?r ?b) (top-of ?t ?u) (clear ?u))
    :effect (and (on ?b ?t) (clear ?b) (hand-empty ?r) (not (clear ?u))
                 (not (holding ?r ?b)))))
