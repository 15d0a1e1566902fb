; Both crates from room 2 to room 1.
(define (problem two-crates)
  (:domain rooms)
  (:objects cart - robot
            crate1 crate2 - crate
            room1 room2 - room)
  (:init (at cart room1) (handEmpty cart)
         (in crate1 room2) (in crate2 room2))
  (:goal (and (in crate1 room1) (in crate2 room1))))
